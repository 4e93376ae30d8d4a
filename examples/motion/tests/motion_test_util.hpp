// Shared helpers of the motion tests: the model path and temp files.
#pragma once

#include <gtest/gtest.h>

#include <stdlib.h>  // mkdtemp

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "motion/kinematics.hpp"

namespace motion_test {

/// The G1 URDF: $UNIRELO_G1_URDF if set, else the repository's examples/models/g1/g1_29dof.urdf.
inline std::string urdf_path() {
  if (const char* env = std::getenv("UNIRELO_G1_URDF")) return env;
  return UNIRELO_G1_URDF_DEFAULT;
}

/// The model, loaded once; nullptr if the URDF file is absent (tests then GTEST_SKIP).
inline const motion::Kinematics* model() {
  static const std::unique_ptr<motion::Kinematics> kin = []() -> std::unique_ptr<motion::Kinematics> {
    if (!std::filesystem::exists(urdf_path())) return nullptr;
    return std::make_unique<motion::Kinematics>(motion::Kinematics::from_urdf_file(urdf_path()));
  }();
  return kin.get();
}

#define MOTION_REQUIRE_MODEL(kin)                                                  \
  const motion::Kinematics* kin = motion_test::model();                            \
  if (!kin) GTEST_SKIP() << "G1 URDF not found at " << motion_test::urdf_path()

/// A fresh directory under the system temp dir, removed at destruction.
struct TempDir {
  std::filesystem::path path;
  TempDir() {  // mkdtemp: unique even when two builds run the same test at once
    std::string t = (std::filesystem::temp_directory_path() /
                     (std::string("unirelo_motion_") + ::testing::UnitTest::GetInstance()->current_test_info()->name() +
                      "_XXXXXX"))
                        .string();
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + t);
    path = t;
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (path / name).string();
    std::ofstream(p) << text;
    return p;
  }
};

}  // namespace motion_test
