// unirelo/sampler.hpp — terrain-pose plasticity-aware initialization (TPP, Sec. III-D): the
// plasticity score I_j of Eq. (12) and the sampling distribution P(j, ξ) of Eq. (13) as free
// functions over plain per-cell statistics (for any simulator), and TppSampler built on them: an
// O(log n) sum tree, the seeded generator of random.hpp and exact state serialization.
// Eigen/Core only; not a per-step kernel (called once per episode / reset).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "unirelo/core.hpp"
#include "unirelo/random.hpp"

namespace unirelo {

// =================================================================================================
// Parameters
// =================================================================================================

/// kTpp: Eq. (13). kUniform: the "w/o TPP Init." ablation (Sec. IV-C) — every (template, terrain)
/// cell has the same probability 1/(J·K), i.e. uniform over terrains and over templates. Statistics
/// (p̂, V̂, N, I) are still tracked in uniform mode so both variants log the same quantities.
enum class SamplerMode : std::uint8_t { kTpp = 0, kUniform = 1 };

/// How the moving-average return R̄_{j,ξ} is mapped to V̂_{j,ξ} ∈ [0, 1] (Eq. (13) says only
/// "normalized moving-average return").
///   kRunningMinMax: V̂ = clamp((R̄ − R_lo) / (R_hi − R_lo), 0, 1) with [R_lo, R_hi] the range of all
///                   raw episode returns reported so far (it only widens; when it widens every
///                   weight is recomputed, O(n)). Scale-free, no tuning.
///   kFixed:         the same with the fixed [return_min, return_max] of TppParams.
/// In both, a visited cell gets V̂ = 1/2 while the range is degenerate (R_hi − R_lo ≤ ε·max(1,|R|)),
/// and an unvisited cell gets V̂ = `value_unvisited`.
enum class ReturnNormalization : std::uint8_t { kRunningMinMax = 0, kFixed = 1 };

/// Weights and rates of the TPP sampler. Defaults are documented in docs/parameters.md (rows from
/// notes/params-h3.md); the paper gives no numeric values for any of them.
template <typename Scalar>
struct TppParams {
  /// λ_v: weight of the difficulty term (1 − V̂). (1 − V̂) ∈ [0, 1].
  Scalar lambda_v = Scalar(1);
  /// λ_i: weight of the plasticity term I_j. I_j is a population variance of values in [0, 1], so
  /// I_j ∈ [0, 1/4]; λ_i = 4 gives this term the same [0, 1] range as the other two.
  Scalar lambda_i = Scalar(4);
  /// λ_u: weight of the exploration term (N + 1)^{-1/2} ∈ (0, 1].
  Scalar lambda_u = Scalar(1);
  /// β: EMA rate of p̂ and R̄. The effective rate of the N-th visit is max(β, 1/N), so the first
  /// 1/β visits give the exact sample mean and later ones an exponential moving average with a
  /// memory of ~1/β episodes (tracks the improving policy).
  Scalar ema_rate = Scalar(0.05);
  /// p̂ of a never-visited cell (the first visit overwrites it, since its rate is 1).
  Scalar p_prior = Scalar(0.5);
  /// V̂ of a never-visited cell (0: treated as maximally hard, so it is emphasized).
  Scalar value_unvisited = Scalar(0);
  ReturnNormalization normalization = ReturnNormalization::kRunningMinMax;
  /// Range used when normalization == kFixed (must satisfy return_min < return_max).
  Scalar return_min = Scalar(0);
  Scalar return_max = Scalar(1);
  /// Floor: w_{j,ξ} = max(raw Eq. (13) weight, floor_weight) > 0, so no cell is ever starved even
  /// with λ_u = 0 (and the sampler stays defined when all λ are 0: it is then uniform).
  Scalar floor_weight = Scalar(0.01);
  SamplerMode mode = SamplerMode::kTpp;
};

/// One (template, terrain) pair: j ∈ [0, J), ξ ∈ [0, K). With K = kNumTerrains, ξ is the integer
/// value of `Terrain` (0 flat, 1 gravel, 2 slope10, 3 slope15).
struct TppCell {
  int template_index = 0;
  int terrain_index = 0;
  [[nodiscard]] Terrain terrain() const noexcept { return static_cast<Terrain>(terrain_index); }
  friend bool operator==(const TppCell& a, const TppCell& b) noexcept {
    return a.template_index == b.template_index && a.terrain_index == b.terrain_index;
  }
  friend bool operator!=(const TppCell& a, const TppCell& b) noexcept { return !(a == b); }
};

/// Most cells J·K accepted by the TPP functions and by TppSampler (2^24). Together with the bound on
/// the parameters checked by validation it keeps Σ w finite (see tpp_priority()).
inline constexpr std::int64_t kTppMaxCells = std::int64_t(1) << 24;

namespace detail {

template <typename Scalar>
inline void tpp_validate_params(const TppParams<Scalar>& p) {
  auto finite = [](Scalar v) { return std::isfinite(v); };
  UNIRELO_THROW_UNLESS(finite(p.lambda_v) && p.lambda_v >= Scalar(0), "lambda_v =", p.lambda_v);
  UNIRELO_THROW_UNLESS(finite(p.lambda_i) && p.lambda_i >= Scalar(0), "lambda_i =", p.lambda_i);
  UNIRELO_THROW_UNLESS(finite(p.lambda_u) && p.lambda_u >= Scalar(0), "lambda_u =", p.lambda_u);
  UNIRELO_THROW_UNLESS(p.ema_rate > Scalar(0) && p.ema_rate <= Scalar(1), "ema_rate =", p.ema_rate);
  UNIRELO_THROW_UNLESS(p.p_prior >= Scalar(0) && p.p_prior <= Scalar(1), "p_prior =", p.p_prior);
  UNIRELO_THROW_UNLESS(p.value_unvisited >= Scalar(0) && p.value_unvisited <= Scalar(1),
                       "value_unvisited =", p.value_unvisited);
  UNIRELO_THROW_UNLESS(finite(p.floor_weight) && p.floor_weight > Scalar(0), "floor_weight =", p.floor_weight);
  // Every weight is ≤ λ_v + λ_i/4 + λ_u + w_floor (see tpp_priority), so this bound keeps the sum
  // over kTppMaxCells cells, and with it every node of the sampler's sum tree, finite.
  const Scalar max_weight = p.lambda_v + p.lambda_i / Scalar(4) + p.lambda_u + p.floor_weight;
  UNIRELO_THROW_UNLESS(finite(max_weight * static_cast<Scalar>(kTppMaxCells)),
                       "lambda_v + lambda_i/4 + lambda_u + floor_weight =", max_weight,
                       "would overflow the total weight of", kTppMaxCells, "cells");
  UNIRELO_THROW_UNLESS(p.normalization == ReturnNormalization::kRunningMinMax ||
                           p.normalization == ReturnNormalization::kFixed,
                       "normalization =", static_cast<int>(p.normalization));
  UNIRELO_THROW_UNLESS(p.mode == SamplerMode::kTpp || p.mode == SamplerMode::kUniform,
                       "mode =", static_cast<int>(p.mode));
  if (p.normalization == ReturnNormalization::kFixed) {
    UNIRELO_THROW_UNLESS(finite(p.return_min) && finite(p.return_max) && p.return_min < p.return_max,
                         "return_min =", p.return_min, "return_max =", p.return_max);
  }
}

// One moving-average step m + r (x − m), r ∈ (0, 1]. When x − m overflows (finite values of opposite
// sign near ±max) it is evaluated as the convex combination (1 − r) m + r x and kept within
// [min(m, x), max(m, x)], so finite inputs always give a finite result. The ordinary path is unchanged
// (bit for bit), so statistics saved by earlier versions evolve identically.
template <typename Scalar>
[[nodiscard]] inline Scalar tpp_ema(Scalar m, Scalar x, Scalar r) noexcept {
  const Scalar d = x - m;
  if (std::isfinite(d)) return m + r * d;
  const Scalar y = (Scalar(1) - r) * m + r * x;
  return std::clamp(y, std::min(m, x), std::max(m, x));
}

// Raw-bit text encoding of floats: exact, locale-free (libstdc++ cannot read std::hexfloat back).
template <typename Scalar>
struct TppBits;
template <>
struct TppBits<float> {
  using Int = std::uint32_t;
  static constexpr const char* kName = "float";
};
template <>
struct TppBits<double> {
  using Int = std::uint64_t;
  static constexpr const char* kName = "double";
};

template <typename Scalar>
[[nodiscard]] inline std::string tpp_to_hex(Scalar v) {
  typename TppBits<Scalar>::Int bits;
  std::memcpy(&bits, &v, sizeof bits);
  static const char* kDigits = "0123456789abcdef";
  std::string s(2 * sizeof bits, '0');
  for (std::size_t i = 0; i < s.size(); ++i) {
    s[s.size() - 1 - i] = kDigits[(bits >> (4 * i)) & 0xF];
  }
  return s;
}

[[noreturn]] inline __attribute__((noinline, cold)) void tpp_load_error(const std::string& what) {
  throw std::runtime_error("TppSampler::load: " + what);
}

inline std::string tpp_read_token(std::istream& is, const char* field) {
  std::string tok;
  if (!(is >> tok)) tpp_load_error(std::string("unexpected end of input while reading '") + field + "'");
  return tok;
}

inline void tpp_expect(std::istream& is, const char* key) {
  const std::string tok = tpp_read_token(is, key);
  if (tok != key) tpp_load_error(std::string("expected field '") + key + "', got '" + tok + "'");
}

// Exactly `digits` hex digits (save() always writes fixed width, so a short token is corruption).
inline std::uint64_t tpp_parse_hex(const std::string& tok, std::size_t digits, const char* field) {
  if (tok.size() != digits) {
    tpp_load_error(std::string("field '") + field + "': expected " + std::to_string(digits) +
                   " hex digits, got '" + tok + "'");
  }
  std::uint64_t v = 0;
  for (char c : tok) {
    int d;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    else tpp_load_error(std::string("field '") + field + "': expected hex digits, got '" + tok + "'");
    v = (v << 4) | static_cast<std::uint64_t>(d);
  }
  return v;
}

inline std::int64_t tpp_parse_int(const std::string& tok, const char* field, std::int64_t lo, std::int64_t hi) {
  bool ok = !tok.empty() && tok.size() <= 18;
  std::int64_t v = 0;
  std::size_t i = 0;
  bool neg = false;
  if (ok && tok[0] == '-') { neg = true; i = 1; ok = tok.size() > 1; }
  for (; ok && i < tok.size(); ++i) {
    if (tok[i] < '0' || tok[i] > '9') { ok = false; break; }
    v = v * 10 + (tok[i] - '0');
  }
  if (neg) v = -v;
  if (!ok || v < lo || v > hi) {
    tpp_load_error(std::string("field '") + field + "': expected an integer in [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "], got '" + tok + "'");
  }
  return v;
}

template <typename Scalar>
inline Scalar tpp_read_scalar(std::istream& is, const char* field) {
  const std::string tok = tpp_read_token(is, field);
  using Int = typename TppBits<Scalar>::Int;
  const Int bits = static_cast<Int>(tpp_parse_hex(tok, 2 * sizeof(Int), field));
  Scalar v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

}  // namespace detail

// =================================================================================================
// Eq. (12)-(13) on plain per-cell statistics (TppSampler is built on these)
// =================================================================================================

/// Eq. (12) for one template j: the population variance of its K terrain success probabilities,
///   I_j = Var_ξ p̂_{j,ξ} = (1/K) Σ_ξ (p̂_{j,ξ} − p̄_j)²,   p̄_j = (1/K) Σ_ξ p̂_{j,ξ},
/// computed in two passes (mean, then squared deviations), coefficient by coefficient in ξ order.
/// `p_hat_j` is any Eigen vector expression of length K (e.g. column j of a K × J table, or a Map
/// over a simulator's buffer). p̂ ∈ [0, 1] gives I_j ∈ [0, 1/4]. K = 0 gives 0; NaN entries
/// propagate. Never throws, never allocates.
template <typename Derived>
[[nodiscard]] typename Derived::Scalar tpp_plasticity(const Eigen::MatrixBase<Derived>& p_hat_j) noexcept {
  using Scalar = typename Derived::Scalar;
  const Eigen::Index k = p_hat_j.size();
  if (k == 0) return Scalar(0);
  Scalar mean = Scalar(0);
  for (Eigen::Index i = 0; i < k; ++i) mean += p_hat_j.coeff(i);
  mean /= static_cast<Scalar>(k);
  Scalar var = Scalar(0);
  for (Eigen::Index i = 0; i < k; ++i) {
    const Scalar d = p_hat_j.coeff(i) - mean;
    var += d * d;
  }
  return var / static_cast<Scalar>(k);
}

/// V̂ of a visited cell (the "normalized moving-average return" of Eq. (13)): its moving-average
/// return R̄ mapped to [0, 1] by a return range [R_lo, R_hi],
///   V̂ = clamp((R̄ − R_lo) / (R_hi − R_lo), 0, 1),
/// and V̂ = 1/2 when the range is degenerate, R_hi − R_lo ≤ ε · max(1, |R_lo|, |R_hi|) with
/// ε = Constants::epsilon() (also for R_lo > R_hi, a non-finite bound or a NaN R̄: no information).
/// Overflow-safe: when R_hi − R_lo overflows (bounds near ±max), R̄, R_lo and R_hi are first divided
/// by max(|R_lo|, |R_hi|), which leaves the ratio unchanged. R̄ = ±∞ gives 1 / 0. The result is in
/// [0, 1] for every input. Never throws, never allocates.
template <typename Scalar>
[[nodiscard]] inline Scalar tpp_normalized_return(Scalar mean_return, Scalar return_lo, Scalar return_hi) noexcept {
  const Scalar half = Scalar(0.5);
  if (!(std::isfinite(return_lo) && std::isfinite(return_hi)) || std::isnan(mean_return)) return half;
  Scalar scale = std::max({Scalar(1), std::abs(return_lo), std::abs(return_hi)});
  Scalar range = return_hi - return_lo;
  Scalar num = mean_return - return_lo;
  if (!std::isfinite(range)) {
    // |R_lo|, |R_hi| ≥ max/2 here, so s ≥ 1 and every scaled difference is at most 2 in magnitude.
    const Scalar s = std::max(std::abs(return_lo), std::abs(return_hi));
    range = return_hi / s - return_lo / s;
    num = mean_return / s - return_lo / s;
    scale = Scalar(1);
  }
  if (!(range > Constants<Scalar>::epsilon() * scale)) return half;
  const Scalar v = num / range;  // ±∞ when R̄ is far outside a small range; never NaN
  return v < Scalar(0) ? Scalar(0) : (v > Scalar(1) ? Scalar(1) : v);
}

/// Eq. (13) weight of one cell (j, ξ), before normalization:
///   kTpp:     w_{j,ξ} = max(λ_v (1 − V̂_{j,ξ}) + λ_i I_j + λ_u (N_{j,ξ} + 1)^{-1/2}, w_floor),
///   kUniform: w_{j,ξ} = 1 (the "w/o TPP Init." ablation).
/// Inputs are read within their ranges: V̂ clipped to [0, 1] (NaN → params.value_unvisited, an
/// unknown value), I_j clipped to [0, 1/4] (NaN → 0), N clipped to [0, ∞) (NaN → 0; +∞ makes the
/// exploration term 0). Hence every term is bounded and, for parameters that pass TppSampler's
/// validation, w is finite and in [w_floor, λ_v + λ_i/4 + λ_u + w_floor] for every input.
/// `params` is not validated here (see tpp_priorities for the checked entry point).
/// Never throws, never allocates.
template <typename Scalar>
[[nodiscard]] inline Scalar tpp_priority(Scalar v_hat, Scalar plasticity, Scalar visits,
                                         const TppParams<Scalar>& params) noexcept {
  if (params.mode == SamplerMode::kUniform) return Scalar(1);
  const Scalar v = std::isnan(v_hat) ? params.value_unvisited
                                     : (v_hat < Scalar(0) ? Scalar(0) : (v_hat > Scalar(1) ? Scalar(1) : v_hat));
  const Scalar i = plasticity > Scalar(0) ? (plasticity < Scalar(0.25) ? plasticity : Scalar(0.25)) : Scalar(0);
  const Scalar n = visits > Scalar(0) ? visits : Scalar(0);  // NaN → 0
  const Scalar explore = Scalar(1) / std::sqrt(n + Scalar(1));
  const Scalar raw = params.lambda_v * (Scalar(1) - v) + params.lambda_i * i + params.lambda_u * explore;
  return std::max(raw, params.floor_weight);
}

namespace detail {

template <typename DP, typename DV, typename DN, typename DW>
void tpp_check_table(const Eigen::MatrixBase<DP>& p_hat, const Eigen::MatrixBase<DV>& v_hat,
                     const Eigen::MatrixBase<DN>& visits, const Eigen::MatrixBase<DW>& out) {
  const Eigen::Index k = p_hat.rows(), j = p_hat.cols();
  UNIRELO_THROW_UNLESS(k >= 1 && j >= 1 && k * j <= kTppMaxCells, "table K x J =", k, "x", j, "max cells =",
                       kTppMaxCells);
  UNIRELO_THROW_UNLESS(v_hat.rows() == k && v_hat.cols() == j, "v_hat is", v_hat.rows(), "x", v_hat.cols(),
                       "expected", k, "x", j);
  UNIRELO_THROW_UNLESS(visits.rows() == k && visits.cols() == j, "visits is", visits.rows(), "x", visits.cols(),
                       "expected", k, "x", j);
  UNIRELO_THROW_UNLESS(out.rows() == k && out.cols() == j, "output is", out.rows(), "x", out.cols(), "expected", k,
                       "x", j);
}

}  // namespace detail

/// Eq. (12)-(13) over a whole table of plain per-cell statistics, for a simulator that keeps its own
/// statistics instead of using TppSampler. Layout: K × J, one column per template j, one row per
/// terrain ξ; with column-major storage, cell (j, ξ) is element j·K + ξ of the buffer (the
/// row-major cell order of TppSampler), so an Eigen::Map over a flat [J][K] array fits directly.
///   p_hat   p̂_{j,ξ} ∈ [0, 1], empirical recovery-success probability (enters I_j, Eq. 12);
///   v_hat   V̂_{j,ξ} ∈ [0, 1], normalized moving-average return (see tpp_normalized_return);
///   visits  N_{j,ξ} ≥ 0, visit counts of any arithmetic type (converted to the output Scalar).
/// Writes w_{j,ξ} = tpp_priority(V̂_{j,ξ}, I_j, N_{j,ξ}) into `weights` (K × J, may be a Map or a
/// block; it is not resized) and returns Σ w, which is finite and ≥ J·K·w_floor > 0.
/// Does not allocate.
/// @throws std::invalid_argument if the table is empty or has more than kTppMaxCells cells, the
///         shapes differ, or params are out of range (the checks of TppSampler's constructor).
template <typename DP, typename DV, typename DN, typename DW>
typename DW::Scalar tpp_priorities(const Eigen::MatrixBase<DP>& p_hat, const Eigen::MatrixBase<DV>& v_hat,
                                   const Eigen::MatrixBase<DN>& visits,
                                   const TppParams<typename DW::Scalar>& params,
                                   const Eigen::MatrixBase<DW>& weights) {
  using Scalar = typename DW::Scalar;
  detail::tpp_check_table(p_hat, v_hat, visits, weights);
  detail::tpp_validate_params(params);
  auto& w = const_cast<Eigen::MatrixBase<DW>&>(weights);  // Eigen's idiom for writable expressions
  Scalar total = Scalar(0);
  for (Eigen::Index j = 0; j < p_hat.cols(); ++j) {
    const Scalar i_j = static_cast<Scalar>(tpp_plasticity(p_hat.col(j)));
    for (Eigen::Index xi = 0; xi < p_hat.rows(); ++xi) {
      w(xi, j) = tpp_priority(static_cast<Scalar>(v_hat(xi, j)), i_j, static_cast<Scalar>(visits(xi, j)), params);
      total += w(xi, j);
    }
  }
  return total;
}

/// The sampling distribution of Eq. (13): P(j, ξ) = w_{j,ξ} / Σ w, with w from tpp_priorities
/// (same inputs and layout). The entries of `probabilities` are positive and sum to one (up to
/// rounding). `probabilities` must not alias an input. Does not allocate.
/// @throws std::invalid_argument as tpp_priorities.
template <typename DP, typename DV, typename DN, typename DW>
void tpp_probabilities(const Eigen::MatrixBase<DP>& p_hat, const Eigen::MatrixBase<DV>& v_hat,
                       const Eigen::MatrixBase<DN>& visits, const TppParams<typename DW::Scalar>& params,
                       const Eigen::MatrixBase<DW>& probabilities) {
  using Scalar = typename DW::Scalar;
  const Scalar total = tpp_priorities(p_hat, v_hat, visits, params, probabilities);
  auto& pr = const_cast<Eigen::MatrixBase<DW>&>(probabilities);
  pr /= total;
}

// =================================================================================================
// Sampler
// =================================================================================================

/// Terrain-pose plasticity-aware sampler over J fallen-pose templates × K terrains (Sec. III-D).
///
/// Per cell (j, ξ) it keeps the visit count N_{j,ξ}, the empirical recovery-success probability
/// p̂_{j,ξ} and the moving-average return R̄_{j,ξ} (both with rate max(β, 1/N), see TppParams), and
///   Eq. (12)  I_j = Var_ξ p̂_{j,ξ} = (1/K) Σ_ξ (p̂_{j,ξ} − p̄_j)²      (population variance)
///   Eq. (13)  w_{j,ξ} = max(λ_v (1 − V̂_{j,ξ}) + λ_i I_j + λ_u (N_{j,ξ} + 1)^{-1/2}, w_floor),
///             P(j, ξ) = w_{j,ξ} / Σ w,
/// evaluated by the free functions tpp_plasticity, tpp_normalized_return and tpp_priority above (the
/// same code a simulator with its own statistics calls through tpp_priorities / tpp_probabilities).
///
/// Weights live in an implicit complete binary sum tree (leaves = cells in row-major order
/// c = j·K + ξ, padded with zero leaves to a power of two). Every internal node is recomputed as
/// left + right on update (never by adding deltas), so the tree is an exact deterministic function
/// of the leaves: no floating drift, and a reloaded sampler has a bit-identical tree. sample() is an
/// O(log n) descent; update() rewrites the K leaves of template j, O(K log n) (O(n) when the running
/// return range widens). Draws do not allocate and do not throw.
template <typename Scalar>
class TppSampler {
  static_assert(std::is_same_v<Scalar, float> || std::is_same_v<Scalar, double>,
                "TppSampler supports float and double");

 public:
  using Cell = TppCell;
  using Params = TppParams<Scalar>;
  static constexpr int kFormatVersion = 1;
  static constexpr std::int64_t kMaxCells = kTppMaxCells;

  /// @throws std::invalid_argument if num_templates < 1, num_terrains < 1, J·K > 2^24, or any
  ///         parameter is out of its documented range (negative or non-finite λ, β ∉ (0, 1], ...).
  TppSampler(int num_templates, int num_terrains, const Params& params = Params{}, std::uint64_t seed = 0)
      : params_(params), rng_(seed) {
    UNIRELO_THROW_UNLESS(num_templates >= 1, "num_templates =", num_templates);
    UNIRELO_THROW_UNLESS(num_terrains >= 1, "num_terrains =", num_terrains);
    UNIRELO_THROW_UNLESS(std::int64_t(num_templates) * num_terrains <= kMaxCells, "num_templates =",
                         num_templates, "num_terrains =", num_terrains);
    detail::tpp_validate_params(params_);
    J_ = num_templates;
    K_ = num_terrains;
    allocate();
    rebuild_all();
  }

  // ---- sampling ---------------------------------------------------------------------------------

  /// Draws one cell from P(j, ξ) with the sampler's own generator. O(log n), no allocation.
  [[nodiscard]] Cell sample() noexcept { return sample_at(rng_.template uniform01<Scalar>()); }

  /// The cell selected by a given uniform variate u ∈ [0, 1): the first cell c (row-major) whose
  /// inclusive cumulative weight exceeds u · Σw. u outside [0, 1) or NaN is clamped to [0, 1)
  /// (NaN → 0). Deterministic; lets callers supply their own variates.
  [[nodiscard]] Cell sample_at(Scalar u) const noexcept {
    if (!(u > Scalar(0))) u = Scalar(0);
    if (u >= Scalar(1)) u = Scalar(1) - std::numeric_limits<Scalar>::epsilon() / Scalar(2);
    Scalar target = u * tree_[1];
    std::size_t i = 1;
    while (i < leaves_) {
      const std::size_t l = 2 * i;
      // Go right only if the target is past the left mass and the right subtree has real cells
      // (a zero-sum subtree is padding only, since every real leaf is ≥ floor_weight > 0).
      if (target < tree_[l] || tree_[l + 1] <= Scalar(0)) {
        i = l;
      } else {
        target -= tree_[l];
        i = l + 1;
      }
    }
    const auto c = static_cast<int>(i - leaves_);
    return Cell{c / K_, c % K_};
  }

  // ---- statistics update ----------------------------------------------------------------------

  /// Reports the outcome of one episode started from `cell`: N += 1; with r = max(β, 1/N),
  /// p̂ ← p̂ + r (1[success] − p̂), R̄ ← R̄ + r (R − R̄); then I_j and the K weights of template j are
  /// recomputed (all weights if the running return range widened). Any finite return is accepted, up
  /// to ±max: if R − R̄ overflows, R̄ is updated as the convex combination (1 − r) R̄ + r R, so R̄, V̂
  /// and every weight stay finite and the state always reloads.
  /// @throws std::invalid_argument if the cell is out of range or episode_return is not finite.
  void update(const Cell& cell, bool success, Scalar episode_return) {
    check_cell(cell.template_index, cell.terrain_index);
    UNIRELO_THROW_UNLESS(std::isfinite(episode_return), "episode_return =", episode_return);
    const std::size_t c = index(cell.template_index, cell.terrain_index);
    visits_[c] += 1;
    const Scalar inv_n = Scalar(1) / static_cast<Scalar>(visits_[c]);
    const Scalar r = std::max(params_.ema_rate, inv_n);
    p_hat_[c] += r * ((success ? Scalar(1) : Scalar(0)) - p_hat_[c]);
    p_hat_[c] = std::clamp(p_hat_[c], Scalar(0), Scalar(1));
    mean_return_[c] = visits_[c] == 1 ? episode_return : detail::tpp_ema(mean_return_[c], episode_return, r);

    bool widened = false;
    if (!has_range_) {
      has_range_ = true;
      range_lo_ = range_hi_ = episode_return;
      widened = true;
    } else if (episode_return < range_lo_) {
      range_lo_ = episode_return;
      widened = true;
    } else if (episode_return > range_hi_) {
      range_hi_ = episode_return;
      widened = true;
    }
    recompute_plasticity(cell.template_index);
    if (widened && params_.normalization == ReturnNormalization::kRunningMinMax) {
      rebuild_all();
    } else {
      for (int xi = 0; xi < K_; ++xi) set_leaf(index(cell.template_index, xi), compute_weight(cell.template_index, xi));
    }
  }

  // ---- accessors (all @throws std::invalid_argument on an out-of-range index) ------------------

  [[nodiscard]] int num_templates() const noexcept { return J_; }
  [[nodiscard]] int num_terrains() const noexcept { return K_; }
  [[nodiscard]] int num_cells() const noexcept { return J_ * K_; }
  [[nodiscard]] const Params& params() const noexcept { return params_; }
  /// Σ_{j,ξ} w_{j,ξ} (the sum-tree root).
  [[nodiscard]] Scalar total_weight() const noexcept { return tree_[1]; }
  /// w_{j,ξ} of Eq. (13) including the floor (1 in uniform mode).
  [[nodiscard]] Scalar weight(int j, int xi) const { check_cell(j, xi); return tree_[leaves_ + index(j, xi)]; }
  /// P(j, ξ) = w_{j,ξ} / Σ w.
  [[nodiscard]] Scalar probability(int j, int xi) const { return weight(j, xi) / tree_[1]; }
  /// p̂_{j,ξ}: empirical recovery-success probability (p_prior before the first visit).
  [[nodiscard]] Scalar success_probability(int j, int xi) const { check_cell(j, xi); return p_hat_[index(j, xi)]; }
  /// R̄_{j,ξ}: moving-average raw episode return (0 before the first visit).
  [[nodiscard]] Scalar mean_return(int j, int xi) const { check_cell(j, xi); return mean_return_[index(j, xi)]; }
  /// V̂_{j,ξ} ∈ [0, 1]: normalized moving-average return (see ReturnNormalization).
  [[nodiscard]] Scalar normalized_value(int j, int xi) const { check_cell(j, xi); return value_of(index(j, xi)); }
  /// N_{j,ξ}: number of update() calls for this cell.
  [[nodiscard]] std::int64_t visits(int j, int xi) const { check_cell(j, xi); return visits_[index(j, xi)]; }
  /// I_j of Eq. (12).
  [[nodiscard]] Scalar plasticity(int j) const {
    UNIRELO_THROW_UNLESS(j >= 0 && j < J_, "template j =", j, "num_templates =", J_);
    return plasticity_[static_cast<std::size_t>(j)];
  }
  /// Running [R_lo, R_hi] of all reported returns; `has_return_range()` is false before the first.
  [[nodiscard]] bool has_return_range() const noexcept { return has_range_; }
  [[nodiscard]] Scalar return_range_min() const noexcept { return range_lo_; }
  [[nodiscard]] Scalar return_range_max() const noexcept { return range_hi_; }
  [[nodiscard]] const Xoshiro256ss& rng() const noexcept { return rng_; }

  // ---- serialization ----------------------------------------------------------------------------

  /// Writes the complete state (sizes, parameters, generator state, per-cell N, p̂, R̄, return range)
  /// in a versioned, whitespace-separated text format. Floats are written as the hex digits of
  /// their raw IEEE-754 bits, so load() restores them exactly; weights, I_j and the tree are
  /// recomputed by the same code and are therefore bit-identical.
  void save(std::ostream& os) const {
    using detail::tpp_to_hex;
    os << "unirelo_tpp_sampler " << kFormatVersion << "\n";
    os << "scalar " << detail::TppBits<Scalar>::kName << "\n";
    os << "templates " << J_ << "\nterrains " << K_ << "\n";
    os << "mode " << static_cast<int>(params_.mode) << "\n";
    os << "normalization " << static_cast<int>(params_.normalization) << "\n";
    os << "lambda_v " << tpp_to_hex(params_.lambda_v) << "\n";
    os << "lambda_i " << tpp_to_hex(params_.lambda_i) << "\n";
    os << "lambda_u " << tpp_to_hex(params_.lambda_u) << "\n";
    os << "ema_rate " << tpp_to_hex(params_.ema_rate) << "\n";
    os << "p_prior " << tpp_to_hex(params_.p_prior) << "\n";
    os << "value_unvisited " << tpp_to_hex(params_.value_unvisited) << "\n";
    os << "return_min " << tpp_to_hex(params_.return_min) << "\n";
    os << "return_max " << tpp_to_hex(params_.return_max) << "\n";
    os << "floor_weight " << tpp_to_hex(params_.floor_weight) << "\n";
    os << "range " << (has_range_ ? 1 : 0) << " " << tpp_to_hex(range_lo_) << " " << tpp_to_hex(range_hi_) << "\n";
    os << "rng";
    for (std::uint64_t w : rng_.state()) os << " " << tpp_to_hex_u64(w);
    os << "\ncells " << num_cells() << "\n";
    for (int j = 0; j < J_; ++j) {
      for (int xi = 0; xi < K_; ++xi) {
        const std::size_t c = index(j, xi);
        os << j << " " << xi << " " << visits_[c] << " " << tpp_to_hex(p_hat_[c]) << " "
           << tpp_to_hex(mean_return_[c]) << "\n";
      }
    }
    os << "end\n";
    if (!os) throw std::runtime_error("TppSampler::save: stream write failed");
  }

  /// Restores a sampler written by save().
  /// @throws std::runtime_error naming the field (and expected vs got) on truncated input, a wrong
  ///         header/version/scalar type, invalid sizes or parameters, an invalid generator state,
  ///         or a non-finite / out-of-range cell value.
  [[nodiscard]] static TppSampler load(std::istream& is) {
    using detail::tpp_expect;
    using detail::tpp_load_error;
    using detail::tpp_parse_int;
    using detail::tpp_read_scalar;
    using detail::tpp_read_token;
    tpp_expect(is, "unirelo_tpp_sampler");
    {
      const std::string v = tpp_read_token(is, "version");
      if (v != std::to_string(kFormatVersion)) {
        tpp_load_error("format version: expected " + std::to_string(kFormatVersion) + ", got '" + v + "'");
      }
    }
    tpp_expect(is, "scalar");
    {
      const std::string s = tpp_read_token(is, "scalar");
      if (s != detail::TppBits<Scalar>::kName) {
        tpp_load_error(std::string("scalar type: expected '") + detail::TppBits<Scalar>::kName + "', got '" + s + "'");
      }
    }
    tpp_expect(is, "templates");
    const auto J = static_cast<int>(tpp_parse_int(tpp_read_token(is, "templates"), "templates", 1, kMaxCells));
    tpp_expect(is, "terrains");
    const auto K = static_cast<int>(tpp_parse_int(tpp_read_token(is, "terrains"), "terrains", 1, kMaxCells));
    if (std::int64_t(J) * K > kMaxCells) tpp_load_error("templates x terrains exceeds 2^24");
    Params p;
    tpp_expect(is, "mode");
    p.mode = static_cast<SamplerMode>(tpp_parse_int(tpp_read_token(is, "mode"), "mode", 0, 1));
    tpp_expect(is, "normalization");
    p.normalization =
        static_cast<ReturnNormalization>(tpp_parse_int(tpp_read_token(is, "normalization"), "normalization", 0, 1));
    const auto read_field = [&is](const char* key) {
      detail::tpp_expect(is, key);
      return tpp_read_scalar<Scalar>(is, key);
    };
    p.lambda_v = read_field("lambda_v");
    p.lambda_i = read_field("lambda_i");
    p.lambda_u = read_field("lambda_u");
    p.ema_rate = read_field("ema_rate");
    p.p_prior = read_field("p_prior");
    p.value_unvisited = read_field("value_unvisited");
    p.return_min = read_field("return_min");
    p.return_max = read_field("return_max");
    p.floor_weight = read_field("floor_weight");
    try {
      detail::tpp_validate_params(p);
    } catch (const std::invalid_argument& e) {
      tpp_load_error(std::string("invalid parameters: ") + e.what());
    }
    TppSampler s(J, K, p, 0);
    tpp_expect(is, "range");
    s.has_range_ = tpp_parse_int(tpp_read_token(is, "range"), "range", 0, 1) == 1;
    s.range_lo_ = tpp_read_scalar<Scalar>(is, "range.min");
    s.range_hi_ = tpp_read_scalar<Scalar>(is, "range.max");
    if (s.has_range_ && !(std::isfinite(s.range_lo_) && std::isfinite(s.range_hi_) && s.range_lo_ <= s.range_hi_)) {
      tpp_load_error("field 'range': expected finite min <= max, got " + std::to_string(s.range_lo_) + " " +
                     std::to_string(s.range_hi_));
    }
    if (!s.has_range_) s.range_lo_ = s.range_hi_ = Scalar(0);
    tpp_expect(is, "rng");
    Xoshiro256ss::State st{};
    for (auto& w : st) w = detail::tpp_parse_hex(tpp_read_token(is, "rng"), 16, "rng");
    if (st[0] == 0 && st[1] == 0 && st[2] == 0 && st[3] == 0) tpp_load_error("field 'rng': all-zero generator state");
    s.rng_.set_state(st);
    tpp_expect(is, "cells");
    {
      const std::int64_t n = tpp_parse_int(tpp_read_token(is, "cells"), "cells", 0, kMaxCells);
      if (n != s.num_cells()) {
        tpp_load_error("field 'cells': expected " + std::to_string(s.num_cells()) + " (templates x terrains), got " +
                       std::to_string(n));
      }
    }
    for (int j = 0; j < J; ++j) {
      for (int xi = 0; xi < K; ++xi) {
        const std::string where = "cell (" + std::to_string(j) + "," + std::to_string(xi) + ")";
        const std::int64_t jj = tpp_parse_int(tpp_read_token(is, "cell.template"), "cell.template", 0, kMaxCells);
        const std::int64_t kk = tpp_parse_int(tpp_read_token(is, "cell.terrain"), "cell.terrain", 0, kMaxCells);
        if (jj != j || kk != xi) {
          tpp_load_error(where + ": expected indices " + std::to_string(j) + " " + std::to_string(xi) + ", got " +
                         std::to_string(jj) + " " + std::to_string(kk));
        }
        const std::size_t c = s.index(j, xi);
        s.visits_[c] = tpp_parse_int(tpp_read_token(is, "cell.visits"), "cell.visits", 0,
                                     std::numeric_limits<std::int64_t>::max() / 2);
        s.p_hat_[c] = tpp_read_scalar<Scalar>(is, "cell.p_hat");
        s.mean_return_[c] = tpp_read_scalar<Scalar>(is, "cell.mean_return");
        if (!(s.p_hat_[c] >= Scalar(0) && s.p_hat_[c] <= Scalar(1))) {
          tpp_load_error(where + " p_hat: expected a value in [0, 1], got " + std::to_string(s.p_hat_[c]));
        }
        if (!std::isfinite(s.mean_return_[c])) {
          tpp_load_error(where + " mean_return: expected a finite value, got " + std::to_string(s.mean_return_[c]));
        }
      }
    }
    tpp_expect(is, "end");
    for (int j = 0; j < J; ++j) s.recompute_plasticity(j);
    s.rebuild_all();
    return s;
  }

 private:
  static std::string tpp_to_hex_u64(std::uint64_t w) {
    static const char* kDigits = "0123456789abcdef";
    std::string s(16, '0');
    for (int i = 0; i < 16; ++i) s[static_cast<std::size_t>(15 - i)] = kDigits[(w >> (4 * i)) & 0xF];
    return s;
  }

  void allocate() {
    const auto n = static_cast<std::size_t>(J_) * static_cast<std::size_t>(K_);
    leaves_ = 1;
    while (leaves_ < n) leaves_ *= 2;
    tree_.assign(2 * leaves_, Scalar(0));
    visits_.assign(n, 0);
    p_hat_.assign(n, params_.p_prior);
    mean_return_.assign(n, Scalar(0));
    plasticity_.assign(static_cast<std::size_t>(J_), Scalar(0));
  }

  void check_cell(int j, int xi) const {
    UNIRELO_THROW_UNLESS(j >= 0 && j < J_ && xi >= 0 && xi < K_, "cell (j, xi) =", j, xi, "sizes =", J_, K_);
  }

  [[nodiscard]] std::size_t index(int j, int xi) const noexcept {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(K_) + static_cast<std::size_t>(xi);
  }

  // Eq. (12) over p̂_{j,·}.
  void recompute_plasticity(int j) {
    const Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> row(p_hat_.data() + index(j, 0), K_);
    plasticity_[static_cast<std::size_t>(j)] = tpp_plasticity(row);
  }

  [[nodiscard]] Scalar value_of(std::size_t c) const noexcept {
    if (visits_[c] == 0) return params_.value_unvisited;
    Scalar lo, hi;
    if (params_.normalization == ReturnNormalization::kFixed) {
      lo = params_.return_min;
      hi = params_.return_max;
    } else {
      if (!has_range_) return Scalar(0.5);
      lo = range_lo_;
      hi = range_hi_;
    }
    return tpp_normalized_return(mean_return_[c], lo, hi);
  }

  // Eq. (13) (tpp_priority; 1 in uniform mode).
  [[nodiscard]] Scalar compute_weight(int j, int xi) const noexcept {
    const std::size_t c = index(j, xi);
    return tpp_priority(value_of(c), plasticity_[static_cast<std::size_t>(j)], static_cast<Scalar>(visits_[c]),
                        params_);
  }

  void set_leaf(std::size_t c, Scalar w) noexcept {
    std::size_t i = leaves_ + c;
    tree_[i] = w;
    for (i /= 2; i >= 1; i /= 2) tree_[i] = tree_[2 * i] + tree_[2 * i + 1];
  }

  void rebuild_all() noexcept {
    for (int j = 0; j < J_; ++j) {
      for (int xi = 0; xi < K_; ++xi) tree_[leaves_ + index(j, xi)] = compute_weight(j, xi);
    }
    for (std::size_t i = leaves_ - 1; i >= 1; --i) tree_[i] = tree_[2 * i] + tree_[2 * i + 1];
  }

  Params params_;
  Xoshiro256ss rng_;
  int J_ = 0;
  int K_ = 0;
  std::size_t leaves_ = 1;
  std::vector<Scalar> tree_;  // 1-based implicit sum tree; tree_[leaves_ + c] = w_c
  std::vector<std::int64_t> visits_;
  std::vector<Scalar> p_hat_;
  std::vector<Scalar> mean_return_;
  std::vector<Scalar> plasticity_;
  bool has_range_ = false;
  Scalar range_lo_ = Scalar(0);
  Scalar range_hi_ = Scalar(0);
};

using TppSamplerf = TppSampler<float>;
using TppSamplerd = TppSampler<double>;

}  // namespace unirelo
