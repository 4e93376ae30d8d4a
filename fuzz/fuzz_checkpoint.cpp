// fuzz_checkpoint.cpp — libFuzzer harness: the checkpoint container and the torch-free section
// readers. The first input byte picks the target (so one corpus covers all of them):
//   0: the whole file as read from disk (magic, version, length, checksum, sections);
//   1: the payload alone, wrapped in a valid header and checksum by the harness, so mutations reach
//      the section table instead of stopping at the checksum;
//   2: the episode log, 3: the running normalizer (dimension 4), 4: the replay buffer (8 windows of
//      4 floats), 5: the assist schedule — each as a section body.
// Any crash, hang, sanitizer report or an exception other than std::exception is a finding.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "assist.hpp"
#include "episode_log.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/rl_core.hpp"

namespace {

std::string wrapped(const std::string& payload) {
  trainer::ByteWriter w;
  for (char c : std::string("UNIRELOC")) w.pod(c);
  w.pod<std::uint32_t>(trainer::kCheckpointVersion);
  w.pod<std::uint64_t>(payload.size());
  std::string out = w.take() + payload;
  const std::uint64_t sum = trainer::fnv1a64(payload.data(), payload.size());
  out.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 6) {
      case 0: (void)trainer::parse_checkpoint_bytes(body, "fuzz.bin"); break;
      case 1: (void)trainer::parse_checkpoint_bytes(wrapped(body), "fuzz.bin"); break;
      case 2: {
        trainer::ByteReader r(body, "log");
        trainer::EpisodeLog log;
        log.load(r);
        break;
      }
      case 3: {
        trainer::ByteReader r(body, "norm");
        trainer::RunningNorm norm(4);
        norm.load(r, 4);
        for (int i = 0; i < 4; ++i)
          if (!std::isfinite(norm.stddev(i))) __builtin_trap();  // accepted state must normalize finitely
        break;
      }
      case 4: {
        trainer::ByteReader r(body, "replay");
        trainer::ReplayBuffer replay(8, 4);
        replay.load(r);
        break;
      }
      default: {
        trainer::ByteReader r(body, "assist");
        trainer::AssistConfig cfg;
        cfg.force = 100;
        trainer::AssistSchedule a(cfg);
        a.load(r);
        break;
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}
