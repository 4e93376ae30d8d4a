// fuzz_manifest.cpp — libFuzzer harness: the motion manifest parser. Whatever it accepts must be
// in its documented ranges (rate and fps in [kMinClipFps, kMaxClipFps], horizons in [1, max]).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "motion/reference_set.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const motion::Manifest m = motion::read_manifest(in, "fuzz/manifest.txt");
    if (!(m.target_fps >= motion::kMinClipFps && m.target_fps <= motion::kMaxClipFps)) __builtin_trap();
    for (const auto& c : m.clips)
      if (!(c.fps >= motion::kMinClipFps && c.fps <= motion::kMaxClipFps) || c.first < 0) __builtin_trap();
    for (int h : m.horizon)
      if (h < 1 || h > motion::kMaxManifestHorizon) __builtin_trap();
  } catch (const std::exception&) {
  }
  return 0;
}
