// fuzz_rollout.cpp — libFuzzer harness: the rollout file reader (examples/eval, eval::parse_rollout).
// Whatever it accepts must have arrays of exactly the sizes its header announces, and must survive
// a write and a second read unchanged (bit for bit, NaN included).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "eval/rollout.hpp"

namespace {

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  unirelo::eval::Rollout r;
  try {
    r = unirelo::eval::parse_rollout(bytes, "fuzz.rollout");
  } catch (const std::runtime_error&) {
    return 0;
  }
  const std::size_t C = r.channels.size(), N = static_cast<std::size_t>(r.frames);
  if (r.frames < 0 || r.hf_nx < 0 || r.hf_ny < 0 || C == 0) __builtin_trap();
  if (r.data.size() != C * N || r.contacts.size() != N ||
      r.heightfield.size() != static_cast<std::size_t>(r.hf_nx) * static_cast<std::size_t>(r.hf_ny))
    __builtin_trap();
  const unirelo::eval::Rollout back = unirelo::eval::parse_rollout(unirelo::eval::rollout_bytes(r), "again.rollout");
  if (back.frames != r.frames || back.channels != r.channels || back.hf_nx != r.hf_nx || back.hf_ny != r.hf_ny ||
      !same_bits(back.data, r.data) || !same_bits(back.contacts, r.contacts) ||
      !same_bits(back.heightfield, r.heightfield))
    __builtin_trap();
  return 0;
}
