// unirelo/core.hpp — shared basics: scalar traits, error macros, terrain classes, Eigen aliases.
// Every other header includes this one; it depends on Eigen/Core only.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace unirelo {

/// Per-scalar tolerances (Sophus-style `Constants`). Never write a tolerance literal in a kernel.
template <typename Scalar>
struct Constants;

template <>
struct Constants<double> {
  /// Guard added to denominators that may vanish (the paper's ε).
  static constexpr double epsilon() { return 1e-9; }
  /// Below this squared norm a direction is considered degenerate (e.g. a zero normal).
  static constexpr double degenerate_sq() { return 1e-18; }
  /// Geometric tolerance for "same point" / "collinear" decisions, in metres.
  static constexpr double geometric() { return 1e-9; }
};

template <>
struct Constants<float> {
  static constexpr float epsilon() { return 1e-6f; }
  static constexpr float degenerate_sq() { return 1e-12f; }
  static constexpr float geometric() { return 1e-5f; }
};

/// The paper's terrain set 𝒦 (Sec. III-A). The integer values are stable and serialized.
enum class Terrain : std::uint8_t { kFlat = 0, kGravel = 1, kSlope10 = 2, kSlope15 = 3 };
inline constexpr int kNumTerrains = 4;

/// χ_ξ of Eq. (8): 1 for inclined terrain, 0 otherwise.
[[nodiscard]] constexpr bool is_inclined(Terrain xi) noexcept {
  return xi == Terrain::kSlope10 || xi == Terrain::kSlope15;
}

[[nodiscard]] inline const char* terrain_name(Terrain xi) noexcept {
  switch (xi) {
    case Terrain::kFlat: return "flat";
    case Terrain::kGravel: return "gravel";
    case Terrain::kSlope10: return "slope10";
    case Terrain::kSlope15: return "slope15";
  }
  return "unknown";
}

template <typename Scalar>
using Vec2 = Eigen::Matrix<Scalar, 2, 1>;
template <typename Scalar>
using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar>
using Mat3 = Eigen::Matrix<Scalar, 3, 3>;

namespace detail {

/// `T` in a non-deduced context (std::type_identity_t of C++20): lets optional pointer arguments
/// take a plain `nullptr` while Scalar is deduced from the other arguments.
template <typename T>
struct TypeIdentity {
  using type = T;
};
template <typename T>
using NonDeduced = typename TypeIdentity<T>::type;

// Cold, out-of-line throw path so the always-on checks cost one predictable branch in hot code.
[[noreturn]] inline __attribute__((noinline, cold)) void throw_invalid_argument(const char* file, int line,
                                                                              const char* cond,
                                                                              const std::string& values) {
  std::ostringstream os;
  os << "unirelo: check failed: " << cond << " (" << file << ":" << line << ")";
  if (!values.empty()) os << ": " << values;
  throw std::invalid_argument(os.str());
}

inline void append_values(std::ostringstream&) {}
template <typename T, typename... Rest>
void append_values(std::ostringstream& os, const T& v, const Rest&... rest) {
  os << v;
  if constexpr (sizeof...(rest) > 0) os << " ";
  append_values(os, rest...);
}

template <typename... Ts>
[[nodiscard]] inline __attribute__((noinline, cold)) std::string format_values(const Ts&... vs) {
  std::ostringstream os;
  append_values(os, vs...);
  return os.str();
}

}  // namespace detail
}  // namespace unirelo

/// Always-on boundary check. Extra arguments are printed in the message, e.g.
/// `UNIRELO_THROW_UNLESS(n > 0, "n =", n);` throws std::invalid_argument naming the condition,
/// the file and line, and the values.
#define UNIRELO_THROW_UNLESS(cond, ...)                                                               \
  do {                                                                                                \
    if (__builtin_expect(!(cond), 0))                                                                 \
      ::unirelo::detail::throw_invalid_argument(__FILE__, __LINE__, #cond,                            \
                                                ::unirelo::detail::format_values(__VA_ARGS__));       \
  } while (false)

/// Debug-only internal invariant.
#ifndef NDEBUG
#include <cassert>
#define UNIRELO_ASSERT(cond) assert(cond)
#else
#define UNIRELO_ASSERT(cond) ((void)0)
#endif
