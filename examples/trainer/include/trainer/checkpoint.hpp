// trainer/checkpoint.hpp — the checkpoint container: named binary sections behind a magic, a format
// version, the payload length and an FNV-1a 64 checksum. Written atomically (temp file in the same
// directory, fsync, rename, fsync of the directory), so a failed write never destroys the previous
// file. Torch-free: torch state enters as opaque serialized sections.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "file_checksum/fnv1a.hpp"

namespace trainer {

inline constexpr std::uint32_t kCheckpointVersion = 1;
/// Largest checkpoint file read (a real one with the replay buffer is ~30 MB).
inline constexpr std::uint64_t kMaxCheckpointBytes = std::uint64_t(4) << 30;

using Sections = std::map<std::string, std::string>;

/// @throws std::runtime_error naming `path` if any step fails (the previous file is kept).
void write_checkpoint_file(const std::string& path, const Sections& sections);
/// @throws std::runtime_error "checkpoint <path>: <what>" for a missing, non-regular (directory,
///   FIFO, device), oversized, truncated, padded, corrupt or foreign file.
[[nodiscard]] Sections read_checkpoint_file(const std::string& path);
/// The container parser behind read_checkpoint_file, on bytes already in memory (`path` only names
/// them in errors). Every length is checked against the bytes left before use; duplicate section
/// names are rejected. @throws std::runtime_error as read_checkpoint_file.
[[nodiscard]] Sections parse_checkpoint_bytes(const std::string& bytes, const std::string& path);
/// Reads a whole regular file of at most `max_bytes` (a directory, FIFO or device is refused, so
/// /dev/zero cannot grow memory). @throws std::runtime_error "<what> <path>: ...".
[[nodiscard]] std::string read_whole_file(const std::string& path, const std::string& what, std::uint64_t max_bytes);
/// Deletes `<name>.bin.tmp.<pid>` files in `dir` left by a writer that no longer runs (a kill during
/// write_checkpoint_file): only regular files that are empty or begin with the checkpoint magic; a
/// live process's temp and every other file (a user's `notes.tmp.123`) are kept. Returns the
/// removed paths.
std::vector<std::string> remove_stale_checkpoint_temps(const std::string& dir);
/// Section lookup with an error naming the file and the missing section.
[[nodiscard]] const std::string& section(const Sections& s, const std::string& name, const std::string& path);
/// The files' checksum (file_checksum/fnv1a.hpp, the examples' shared room).
using file_checksum::fnv1a64;
using file_checksum::kFnv1a64Basis;
using file_checksum::kFnv1a64LegacyBasis;

}  // namespace trainer
