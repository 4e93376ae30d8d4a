// trainer/rl_core.hpp — the framework-free pieces of the learner: deterministic RNG helpers, the
// running (Welford) observation normalizer, GAE, the replay buffer of policy AMP windows with their
// progress α, and a small binary writer/reader used by checkpoints. No torch here, so tests of these
// compile fast.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "unirelo/sampler.hpp"  // unirelo::Xoshiro256ss (serializable generator)

namespace trainer {

using Rng = unirelo::Xoshiro256ss;

/// Standard normal variate by Box–Muller from two uniforms (no cached state, so the generator state
/// alone determines the stream and a checkpoint needs nothing else).
[[nodiscard]] inline double rng_normal(Rng& rng) noexcept {
  double u1 = rng.uniform01<double>();
  if (u1 < 1e-300) u1 = 1e-300;
  const double u2 = rng.uniform01<double>();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}
/// Uniform integer in [0, n) (n ≥ 1) by multiply-shift (bias < n / 2^64).
[[nodiscard]] inline std::uint64_t rng_below(Rng& rng, std::uint64_t n) noexcept {
  return static_cast<std::uint64_t>((static_cast<unsigned __int128>(rng.next()) * n) >> 64);
}
[[nodiscard]] inline double rng_uniform(Rng& rng, double lo, double hi) noexcept {
  return lo + (hi - lo) * rng.uniform01<double>();
}

// ------------------------------------------------------------------------------------------------
// Binary serialization (little-endian host assumed; checkpoints are not meant to be portable).
// ------------------------------------------------------------------------------------------------

class ByteWriter {
 public:
  template <typename T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  template <typename T>
  void vec(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    buf_.append(s);
  }
  [[nodiscard]] const std::string& bytes() const noexcept { return buf_; }
  [[nodiscard]] std::string take() { return std::move(buf_); }

 private:
  std::string buf_;
};

/// Reads what ByteWriter wrote. Every length read from the bytes is checked against what remains
/// before anything is allocated or copied (no arithmetic that can wrap: `n > remaining / size`), so
/// a hostile input costs at most its own size. Any overrun throws std::runtime_error naming `what`.
class ByteReader {
 public:
  ByteReader(const std::string& bytes, std::string what) : data_(bytes), what_(std::move(what)) {}
  template <typename T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> vec(std::size_t max_elems = std::size_t(1) << 34) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = pod<std::uint64_t>();
    if (n > max_elems || n > remaining() / sizeof(T))
      fail("vector length " + std::to_string(n) + " exceeds the limit " + std::to_string(max_elems) + " or the " +
           std::to_string(remaining()) + " bytes left");
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n) std::memcpy(v.data(), data_.data() + pos_, static_cast<std::size_t>(n) * sizeof(T));
    pos_ += static_cast<std::size_t>(n) * sizeof(T);
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > remaining()) fail("string length " + std::to_string(n) + " exceeds the " + std::to_string(remaining()) + " bytes left");
    std::string s = data_.substr(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  /// A finite double (NaN and ±inf are rejected with `name` and the value in the message).
  double finite(const char* name) {
    const double v = pod<double>();
    if (!std::isfinite(v)) fail(std::string(name) + " is not finite (" + std::to_string(v) + ")");
    return v;
  }
  [[nodiscard]] std::size_t remaining() const noexcept { return data_.size() - pos_; }
  [[nodiscard]] bool done() const noexcept { return pos_ == data_.size(); }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(what_ + ": malformed (" + why + " at byte " + std::to_string(pos_) + ")");
  }

 private:
  void need(std::size_t n) const {
    if (n > remaining()) fail("truncated, need " + std::to_string(n) + " more bytes");
  }
  const std::string& data_;
  std::string what_;
  std::size_t pos_ = 0;
};

// ------------------------------------------------------------------------------------------------
// Running normalizer
// ------------------------------------------------------------------------------------------------

/// Per-dimension running mean/variance (Chan et al. parallel Welford merge of batch moments), in
/// double. Normalization: y = clamp((x − μ) / (σ + eps), ±clip) with σ the population std. The eps
/// floor keeps constant inputs (e.g. a zero command) from exploding when they first change.
class RunningNorm {
 public:
  static constexpr double kEps = 1e-2;
  static constexpr double kClip = 10.0;

  RunningNorm() = default;
  explicit RunningNorm(int dim) : mean_(static_cast<std::size_t>(dim), 0.0), m2_(static_cast<std::size_t>(dim), 0.0) {}

  [[nodiscard]] int dim() const noexcept { return static_cast<int>(mean_.size()); }
  [[nodiscard]] double count() const noexcept { return count_; }
  [[nodiscard]] double mean(int i) const { return mean_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] double var(int i) const { return count_ > 0 ? m2_[static_cast<std::size_t>(i)] / count_ : 1.0; }
  [[nodiscard]] double stddev(int i) const { return count_ > 0 ? std::sqrt(var(i)) : 1.0; }

  /// Merges n samples (row-major [n, dim], sample-contiguous). Non-finite samples must be filtered
  /// by the caller (the trainer replaces such envs before they reach here).
  void update(const float* x, int n) {
    if (n <= 0) return;
    std::vector<double> bm(mean_.size()), bm2(mean_.size());
    batch_moments(x, n, bm.data(), bm2.data());
    merge(n, bm.data(), bm2.data());
  }

  /// The batch half of update(): per dimension the mean and Σ (x − mean)² of n ≥ 1 samples.
  void batch_moments(const float* x, int n, double* bm, double* bm2) const {
    const auto d = mean_.size();
    std::fill(bm, bm + d, 0.0);
    std::fill(bm2, bm2 + d, 0.0);
    for (int k = 0; k < n; ++k)
      for (std::size_t i = 0; i < d; ++i) bm[i] += x[static_cast<std::size_t>(k) * d + i];
    for (std::size_t i = 0; i < d; ++i) bm[i] /= n;
    for (int k = 0; k < n; ++k)
      for (std::size_t i = 0; i < d; ++i) {
        const double e = x[static_cast<std::size_t>(k) * d + i] - bm[i];
        bm2[i] += e * e;
      }
  }

  /// The merge half of update() (Chan et al.'s parallel formula): folds in a batch of nb > 0 samples
  /// given its mean and Σ (x − mean)² (data-parallel training merges every rank's batch into one).
  void merge(double nb, const double* bm, const double* bm2) {
    const double na = count_, nt = na + nb;
    for (std::size_t i = 0; i < mean_.size(); ++i) {
      const double delta = bm[i] - mean_[i];
      mean_[i] += delta * nb / nt;
      m2_[i] += bm2[i] + delta * delta * na * nb / nt;
    }
    count_ = nt;
  }

  /// y = clamp((x − μ)/(σ + eps), ±clip), in place, n samples.
  void normalize(float* x, int n) const {
    const auto d = mean_.size();
    std::vector<float> mu(d), inv(d);
    for (std::size_t i = 0; i < d; ++i) {
      mu[i] = static_cast<float>(mean_[i]);
      inv[i] = static_cast<float>(1.0 / (stddev(static_cast<int>(i)) + kEps));
    }
    for (int k = 0; k < n; ++k)
      for (std::size_t i = 0; i < d; ++i) {
        float& v = x[static_cast<std::size_t>(k) * d + i];
        v = (v - mu[i]) * inv[i];
        v = v > kClip ? static_cast<float>(kClip) : (v < -kClip ? static_cast<float>(-kClip) : v);
      }
  }

  void save(ByteWriter& w) const {
    w.pod(count_);
    w.vec(mean_);
    w.vec(m2_);
  }
  /// Reads what save() wrote; rejects a count that is neither 0 nor finite and >= 1, a non-finite
  /// mean and a negative or non-finite m2 or variance (the state is left unchanged then).
  void load(ByteReader& r, int expected_dim) {
    const double count = r.pod<double>();
    auto mean = r.vec<double>();
    auto m2 = r.vec<double>();
    if (static_cast<int>(mean.size()) != expected_dim || mean.size() != m2.size())
      r.fail("normalizer dimension " + std::to_string(mean.size()) + " != expected " + std::to_string(expected_dim));
    // a sample count: 0 (nothing merged yet) or at least 1, so m2 / count cannot overflow to inf
    if (!(std::isfinite(count) && (count == 0 || count >= 1)))
      r.fail("normalizer count " + std::to_string(count) + " is neither 0 nor a finite count >= 1");
    for (std::size_t i = 0; i < mean.size(); ++i)
      if (!std::isfinite(mean[i]) || !(std::isfinite(m2[i]) && m2[i] >= 0) || (count > 0 && !std::isfinite(m2[i] / count)))
        r.fail("normalizer entry " + std::to_string(i) + " not finite (mean " + std::to_string(mean[i]) + ", m2 " +
               std::to_string(m2[i]) + ")");
    count_ = count;
    mean_ = std::move(mean);
    m2_ = std::move(m2);
  }

 private:
  double count_ = 0;
  std::vector<double> mean_, m2_;
};

// ------------------------------------------------------------------------------------------------
// GAE
// ------------------------------------------------------------------------------------------------

/// Generalized advantage estimation over a [T, N] rollout (time-major, env-contiguous):
///   δ_t = r_t + γ (1 − d_t) V_{t+1} − V_t,   A_t = δ_t + γ λ (1 − d_t) A_{t+1},   R_t = A_t + V_t,
/// with V_T = last_values and d_t = 1 if the episode ended after step t (time-outs are handled by
/// the caller by adding γ V(s_T) to r_t before calling this). Writes advantages and returns.
inline void compute_gae(const std::vector<float>& rewards, const std::vector<float>& values,
                        const std::vector<std::uint8_t>& dones, const std::vector<float>& last_values, int T, int N,
                        double gamma, double lam, std::vector<float>& advantages, std::vector<float>& returns) {
  advantages.assign(static_cast<std::size_t>(T) * N, 0.f);
  returns.assign(static_cast<std::size_t>(T) * N, 0.f);
  for (int e = 0; e < N; ++e) {
    double next_adv = 0.0;
    double next_value = last_values[static_cast<std::size_t>(e)];
    for (int t = T - 1; t >= 0; --t) {
      const std::size_t k = static_cast<std::size_t>(t) * N + e;
      const double not_done = dones[k] ? 0.0 : 1.0;
      const double delta = rewards[k] + gamma * not_done * next_value - values[k];
      next_adv = delta + gamma * lam * not_done * next_adv;
      advantages[k] = static_cast<float>(next_adv);
      returns[k] = static_cast<float>(next_adv + values[k]);
      next_value = values[k];
    }
  }
}

// ------------------------------------------------------------------------------------------------
// Replay buffer of policy windows
// ------------------------------------------------------------------------------------------------

/// FIFO ring of policy AMP windows (each `window_dim` floats = H_max frames, oldest first) and the
/// progress α at the window's last frame. Sampling is uniform with replacement from the stored ones.
class ReplayBuffer {
 public:
  ReplayBuffer() = default;
  ReplayBuffer(int capacity, int window_dim)
      : cap_(capacity), dim_(window_dim), data_(static_cast<std::size_t>(capacity) * window_dim), alpha_(capacity) {}

  [[nodiscard]] int size() const noexcept { return size_; }
  [[nodiscard]] int capacity() const noexcept { return cap_; }
  [[nodiscard]] int window_dim() const noexcept { return dim_; }

  void push(const float* window, float alpha) {
    std::memcpy(data_.data() + static_cast<std::size_t>(head_) * dim_, window, sizeof(float) * dim_);
    alpha_[static_cast<std::size_t>(head_)] = alpha;
    head_ = (head_ + 1) % cap_;
    if (size_ < cap_) ++size_;
  }
  [[nodiscard]] const float* window(int i) const { return data_.data() + static_cast<std::size_t>(i) * dim_; }
  [[nodiscard]] float alpha(int i) const { return alpha_[static_cast<std::size_t>(i)]; }

  /// Draws `count` indices uniformly (size() must be ≥ 1).
  void sample_indices(Rng& rng, int count, std::vector<int>& out) const {
    out.resize(static_cast<std::size_t>(count));
    for (auto& i : out) i = static_cast<int>(rng_below(rng, static_cast<std::uint64_t>(size_)));
  }

  void save(ByteWriter& w) const {
    w.pod(cap_);
    w.pod(dim_);
    w.pod(head_);
    w.pod(size_);
    w.vec(data_);
    w.vec(alpha_);
  }
  void load(ByteReader& r) {
    const int cap = r.pod<int>(), dim = r.pod<int>();
    if (cap != cap_ || dim != dim_)
      r.fail("replay buffer shape " + std::to_string(cap) + "x" + std::to_string(dim) + " != configured " +
             std::to_string(cap_) + "x" + std::to_string(dim_));
    head_ = r.pod<int>();
    size_ = r.pod<int>();
    data_ = r.vec<float>();
    alpha_ = r.vec<float>();
    if (data_.size() != static_cast<std::size_t>(cap_) * dim_ || alpha_.size() != static_cast<std::size_t>(cap_) ||
        head_ < 0 || head_ >= cap_ || size_ < 0 || size_ > cap_)
      r.fail("replay buffer content (head " + std::to_string(head_) + ", size " + std::to_string(size_) + ")");
    for (int i = 0; i < size_; ++i) {  // stored windows only (the rest of the ring is never read)
      const float a = alpha_[static_cast<std::size_t>(i)];
      if (!std::isfinite(a)) r.fail("replay alpha of window " + std::to_string(i) + " is not finite");
      for (int k = 0; k < dim_; ++k)
        if (!std::isfinite(data_[static_cast<std::size_t>(i) * dim_ + k]))
          r.fail("replay window " + std::to_string(i) + " holds a non-finite value");
    }
  }

 private:
  int cap_ = 0, dim_ = 0, head_ = 0, size_ = 0;
  std::vector<float> data_;
  std::vector<float> alpha_;
};

}  // namespace trainer
