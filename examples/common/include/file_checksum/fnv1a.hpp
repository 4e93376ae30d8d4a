// file_checksum/fnv1a.hpp — FNV-1a 64, the checksum of the files the trainer writes and the
// evaluator reads (checkpoints, policy.pt / policy.onnx through their policy.json sidecar).
// Header-only, in the examples' shared lower room so that no part includes another for it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace file_checksum {

/// FNV-1a 64's standard offset basis (what fnv1a64 starts from and what new files record).
inline constexpr std::uint64_t kFnv1a64Basis = 14695981039346656037ull;
/// The basis earlier checkpoints and exports used (a digit short of the standard one); readers
/// accept a checksum made with either, so old files still load.
inline constexpr std::uint64_t kFnv1a64LegacyBasis = 1469598103934665603ull;
/// FNV-1a 64 prime.
inline constexpr std::uint64_t kFnv1a64Prime = 1099511628211ull;

/// h ← (h ⊕ byte) · prime over the n bytes, from `h` (the basis, or a running value to continue).
[[nodiscard]] inline std::uint64_t fnv1a64(const char* data, std::size_t n, std::uint64_t h = kFnv1a64Basis) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= kFnv1a64Prime;
  }
  return h;
}

}  // namespace file_checksum
