// fuzz_config.cpp — libFuzzer harness: the trainer config parser (yaml-cpp, duplicate-key walk,
// every key's range check, the cross-field validation) on arbitrary text. Any exception other than
// std::exception, any crash, hang or sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "trainer/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const trainer::TrainConfig cfg = trainer::parse_config(text, "fuzz.yaml");
    // what parses must round-trip (the checkpoint stores to_yaml and resume parses it back)
    if (trainer::to_yaml(trainer::parse_config(trainer::to_yaml(cfg), "roundtrip")) != trainer::to_yaml(cfg))
      __builtin_trap();
  } catch (const std::exception&) {
  }
  return 0;
}
