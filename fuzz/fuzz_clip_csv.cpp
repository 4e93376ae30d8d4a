// fuzz_clip_csv.cpp — libFuzzer harness: the LAFAN1-G1 clip CSV reader, then what the trainer does
// with a clip (resample to 50 Hz, finite-difference velocities), which must stay finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "motion/clip.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    motion::MotionClip clip = motion::resample(motion::read_lafan_g1_csv(in, "fuzz.csv", 30.0), 50.0);
    motion::finite_difference_velocities(clip);
    if (!clip.p_WR.allFinite() || !clip.q.allFinite() || !clip.v_WR.allFinite() || !clip.w_WR.allFinite() ||
        !clip.qd.allFinite())
      __builtin_trap();  // an accepted clip must give finite signals
  } catch (const std::exception&) {
  }
  return 0;
}
