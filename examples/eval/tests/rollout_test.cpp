// rollout_test.cpp — the rollout file (eval/rollout.hpp): round trip, truncated / foreign / corrupt
// files rejected with a message saying so, and a trial recorded by run_rollout read back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <sys/stat.h>

#include "eval/eval.hpp"
#include "eval/rollout.hpp"
#include "recorder.hpp"

namespace {

using unirelo::eval::Rollout;
namespace fs = std::filesystem;

Rollout sample_rollout(int frames, int hf) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(-3.0f, 3.0f);
  Rollout r;
  r.channels = {"t", "a", "b"};
  for (int k = 0; k < frames; ++k)
    r.push_frame({0.02f * static_cast<float>(k), U(rng), U(rng)}, static_cast<std::uint32_t>(rng()));
  r.hf_nx = hf;
  r.hf_ny = hf + 1;
  for (int i = 0; i < hf * (hf + 1); ++i) r.heightfield.push_back(U(rng));
  r.header["terrain"] = {{"type", "gravel"}, {"seed", 42}};
  r.header["outcome"] = {{"tts", std::nan("")}};  // NaN is not JSON: stored as null
  return r;
}

std::string bytes_of(const Rollout& r) { return unirelo::eval::rollout_bytes(r); }

void expect_error(const std::string& bytes, const std::string& needle) {
  try {
    (void)unirelo::eval::parse_rollout(bytes, "x.rollout");
    FAIL() << "accepted a bad file (expected \"" << needle << "\")";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("x.rollout"), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

TEST(RolloutFile, RoundTripIsExact) {
  Rollout r = sample_rollout(37, 5);
  Rollout frame_major = r;  // kept frame-major to check the transposition
  const std::string path = "rollout_roundtrip.rollout";
  unirelo::eval::write_rollout(path, r);
  const Rollout back = unirelo::eval::read_rollout(path);
  ASSERT_EQ(back.frames, 37);
  ASSERT_EQ(back.channels, r.channels);
  for (int k = 0; k < 37; ++k)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(back.at(c, k), frame_major.data[static_cast<std::size_t>(k * 3 + c)]) << "c " << c << " k " << k;
  EXPECT_EQ(back.contacts, r.contacts);
  EXPECT_EQ(back.hf_nx, 5);
  EXPECT_EQ(back.hf_ny, 6);
  EXPECT_EQ(back.heightfield, r.heightfield);
  EXPECT_EQ(back.header.at("terrain").at("seed"), 42);
  EXPECT_TRUE(back.header.at("outcome").at("tts").is_null());
  EXPECT_EQ(back.header.at("format"), "unirelo-rollout");
  EXPECT_EQ(back.channel("b"), 2);
  EXPECT_THROW((void)back.channel("nope"), std::out_of_range);
  // The body starts 4-byte aligned (the viewer maps it with Float32Array).
  const std::string b = bytes_of(r);
  std::uint32_t h = 0;
  std::memcpy(&h, b.data() + 20, 4);
  EXPECT_EQ((24 + h) % 4, 0u);
  EXPECT_EQ(b.size(), 24 + h + 4 * (3 * 37 + 37 + 30));
  fs::remove(path);
}

TEST(RolloutFile, TruncatedFileIsReported) {
  const std::string b = bytes_of(sample_rollout(20, 0));
  expect_error(b.substr(0, b.size() - 1), "truncated");
  expect_error(b.substr(0, b.size() - 200), "truncated");
  expect_error(b.substr(0, 30), "truncated");
  expect_error(b.substr(0, 10), "not a unirelo rollout file");
  expect_error(b + "xxxx", "unexpected bytes");
}

TEST(RolloutFile, ForeignAndCorruptFilesAreReported) {
  expect_error("", "not a unirelo rollout file");
  expect_error("\x89PNG\r\n\x1a\n and some more bytes of a picture", "not a unirelo rollout file");
  std::string b = bytes_of(sample_rollout(4, 0));
  std::string v = b;
  v[16] = 9;  // version 9
  expect_error(v, "version 9");
  std::string j = b;
  j[24] = '#';  // the JSON header's opening brace
  expect_error(j, "bad JSON header");
  EXPECT_THROW((void)unirelo::eval::read_rollout("does/not/exist.rollout"), std::runtime_error);
}

/// A rollout file with the given "body" JSON and `body_bytes` zero bytes after the header.
std::string crafted(const std::string& body_json, std::size_t body_bytes) {
  std::string json = "{\"body\": " + body_json + "}";
  while (json.size() % 4 != 0) json.push_back(' ');
  std::string out(unirelo::eval::kRolloutMagic, unirelo::eval::kRolloutMagicSize);
  const std::uint32_t v = unirelo::eval::kRolloutVersion, h = static_cast<std::uint32_t>(json.size());
  out.append(reinterpret_cast<const char*>(&v), 4);
  out.append(reinterpret_cast<const char*>(&h), 4);
  return out + json + std::string(body_bytes, '\0');
}

std::string error_of(const std::string& bytes) {
  try {
    (void)unirelo::eval::parse_rollout(bytes, "x.rollout");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "accepted";
}

// 4 · (3 · 2^30 + 2^30 + (2^31 - 1)^2) is 2^64 + 4: it wrapped to 4 bytes in 64-bit arithmetic,
// so a 4-byte body passed the old size check and the reader then copied 12 GiB out of it.
TEST(RolloutFile, BodySizeThatWrapsIsRefusedBeforeAllocating) {
  const std::string b = crafted(
      R"({"frames": 1073741824, "channels": ["a", "b", "c"], "heightfield": {"nx": 2147483647, "ny": 2147483647}})", 4);
  EXPECT_EQ(error_of(b),
            "x.rollout: the header describes a body larger than 2^64 bytes (body.frames 1073741824 × 3 body.channels, "
            "body.heightfield.nx 2147483647 × body.heightfield.ny 2147483647); the file holds 4 bytes after the header");
  // The same through read_rollout (the file on disk).
  const std::string path = "rollout_wrap.rollout";
  std::ofstream(path, std::ios::binary) << b;
  try {
    (void)unirelo::eval::read_rollout(path);
    ADD_FAILURE() << "read a wrapping header";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": the header describes a body larger than 2^64 bytes", 0), 0u)
        << e.what();
  }
  fs::remove(path);
  // No wrap, but far more than the file holds: truncated, said before any allocation.
  EXPECT_EQ(error_of(crafted(R"({"frames": 2147483647, "channels": ["a"], "heightfield": {"nx": 0, "ny": 0}})", 8)),
            "x.rollout: truncated: the header announces 2147483647 frames × 1 channels (17179869176 body bytes), the "
            "file holds 8");
}

TEST(RolloutFile, BodyFieldsOfTheWrongTypeOrRangeAreNamed) {
  const auto body = [](const std::string& frames, const std::string& nx) {
    return crafted(R"({"frames": )" + frames + R"(, "channels": ["t"], "heightfield": {"nx": )" + nx + R"(, "ny": 1}})",
                   0);
  };
  EXPECT_EQ(error_of(body("\"abc\"", "0")),
            "x.rollout: header field body.frames is \"abc\", expected an integer in [0, 2147483647]");
  EXPECT_EQ(error_of(body("1e20", "0")),
            "x.rollout: header field body.frames is 1e+20, expected an integer in [0, 2147483647]");
  EXPECT_EQ(error_of(body("2.5", "0")),
            "x.rollout: header field body.frames is 2.5, expected an integer in [0, 2147483647]");
  EXPECT_EQ(error_of(body("4294967296", "0")),
            "x.rollout: header field body.frames is 4294967296, expected an integer in [0, 2147483647]");
  EXPECT_EQ(error_of(body("1", "-1")),
            "x.rollout: header field body.heightfield.nx is -1, expected an integer in [0, 2147483647]");
  EXPECT_EQ(error_of(body("1", "\"abc\"")),
            "x.rollout: header field body.heightfield.nx is \"abc\", expected an integer in [0, 2147483647]");
  EXPECT_EQ(error_of(crafted(R"({"frames": 1, "channels": [], "heightfield": {"nx": 0, "ny": 0}})", 4)),
            "x.rollout: header field body.channels is empty, expected at least one channel name");
  // A well-formed one of these sizes is accepted: 1 frame × 1 channel + 1 contact word + 2 × 1 heights.
  const Rollout r = unirelo::eval::parse_rollout(
      crafted(R"({"frames": 1, "channels": ["t"], "heightfield": {"nx": 2, "ny": 1}})", 16), "x.rollout");
  EXPECT_EQ(r.frames, 1);
  EXPECT_EQ(r.heightfield.size(), 2u);
}

TEST(RolloutFile, SpecialFilesAreRefused) {
  const std::string dir = "rollout_dir.rollout", fifo = "rollout_fifo.rollout";
  fs::remove_all(dir);
  fs::remove(fifo);
  fs::create_directory(dir);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& p : {dir, fifo}) {
    try {
      (void)unirelo::eval::read_rollout(p);
      ADD_FAILURE() << "read " << p;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()),
                p + ": not a regular file (a directory, FIFO or device cannot be a rollout file)");
    }
  }
  fs::remove_all(dir);
  fs::remove(fifo);
}

TEST(RolloutFile, FrameWithWrongWidthIsRejected) {
  Rollout r;
  r.channels = {"t", "a"};
  EXPECT_THROW(r.push_frame({1.0f}, 0), std::invalid_argument);
}

// A 1 s gravel trial recorded by `unirelo rollout`'s entry point and read back: frame count, the
// documented channels, a heightfield, finite values, gates summing to one, α in [0, 1], contacts.
TEST(RolloutRecording, RecordedTrialReadsBack) {
  unirelo::eval::RolloutOptions o;
  o.policy = "zero";
  o.terrain = "gravel";
  o.posture = "standing";
  o.seconds = 1.0;
  o.out = "rec_test/gravel.rollout";
  ASSERT_EQ(unirelo::eval::run_rollout(o), 0);
  const Rollout r = unirelo::eval::read_rollout(o.out);
  EXPECT_EQ(r.frames, 51);  // reset frame + 50 control steps
  EXPECT_EQ(r.channels, unirelo::eval::rollout_channels());
  EXPECT_EQ(r.header.at("terrain").at("type"), "gravel");
  EXPECT_EQ(r.header.at("model").at("joint_names").size(), 29u);
  EXPECT_EQ(r.header.at("model").at("bodies").size(), 30u);
  EXPECT_EQ(r.header.at("model").at("bodies")[0], "pelvis");
  EXPECT_EQ(r.header.at("policy").at("source"), "zero");
  EXPECT_GT(r.hf_nx, 10);
  EXPECT_EQ(r.heightfield.size(), static_cast<std::size_t>(r.hf_nx * r.hf_ny));
  const int ca = r.channel("alpha"), g0 = r.channel("gate.frame"), pz = r.channel("base.pz");
  int feet = 0;
  for (int k = 0; k < r.frames; ++k) {
    for (int c = 0; c < static_cast<int>(r.channels.size()); ++c)
      ASSERT_TRUE(std::isfinite(r.at(c, k))) << r.channels[static_cast<std::size_t>(c)] << " frame " << k;
    EXPECT_NEAR(r.at(g0, k) + r.at(g0 + 1, k) + r.at(g0 + 2, k), 1.0f, 1e-5f);
    EXPECT_GE(r.at(ca, k), 0.0f);
    EXPECT_LE(r.at(ca, k), 1.0f);
    EXPECT_NEAR(r.at(r.channel("t"), k), 0.02f * static_cast<float>(k), 1e-4f);
    EXPECT_GT(r.at(pz, k), 0.3f);  // standing start under PD: the pelvis stays up in 1 s
    // bodies 6 and 12 are the ankle-roll links (feet)
    if (r.contacts[static_cast<std::size_t>(k)] & ((1u << 6) | (1u << 12))) ++feet;
  }
  EXPECT_GT(feet, 40);
  // Under 1 MB for 10 s: this file's bytes per frame, times 501 frames.
  const double per_frame = static_cast<double>(fs::file_size(o.out) - 4 * r.heightfield.size()) / r.frames;
  EXPECT_LT(per_frame * 501 + 4.0 * static_cast<double>(r.heightfield.size()), 1.0e6);
}

TEST(RolloutRecording, TheCommandOfAProtocolBRolloutIsTheOneAskedFor) {
  unirelo::eval::RolloutOptions o;
  o.policy = "zero";
  o.posture = "standing";
  o.seconds = 0.2;
  o.command_protocol = true;
  o.forward_cmd = 0.4;
  o.lateral_cmd = -0.2;
  o.yaw_cmd = 0.5;
  o.out = "rec_test/command.rollout";
  ASSERT_EQ(unirelo::eval::run_rollout(o), 0);
  const Rollout r = unirelo::eval::read_rollout(o.out);
  for (int k = 0; k < r.frames; ++k) {
    EXPECT_FLOAT_EQ(r.at(r.channel("cmd.vx"), k), 0.4f);
    EXPECT_FLOAT_EQ(r.at(r.channel("cmd.vy"), k), -0.2f);
    EXPECT_FLOAT_EQ(r.at(r.channel("cmd.wz"), k), 0.5f);
  }
  o.command_protocol = false;  // Protocol A: the zero command, whatever the parts say
  o.out = "rec_test/zero.rollout";
  ASSERT_EQ(unirelo::eval::run_rollout(o), 0);
  const Rollout z = unirelo::eval::read_rollout(o.out);
  for (int k = 0; k < z.frames; ++k) {
    EXPECT_EQ(z.at(z.channel("cmd.vy"), k), 0.0f);
    EXPECT_EQ(z.at(z.channel("cmd.wz"), k), 0.0f);
  }
  o.command_protocol = true;
  o.yaw_cmd = 1e300;
  testing::internal::CaptureStderr();
  EXPECT_NE(unirelo::eval::run_rollout(o), 0);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--yaw-cmd"), std::string::npos) << err;
}

TEST(RolloutRecording, BadOptionsFailWithMessage) {
  unirelo::eval::RolloutOptions o;
  o.terrain = "moon";
  testing::internal::CaptureStderr();
  EXPECT_NE(unirelo::eval::run_rollout(o), 0);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("unknown terrain"), std::string::npos) << err;
}

}  // namespace
