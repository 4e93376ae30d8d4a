// trainer/checkpoint.hpp — the checkpoint container: named binary sections behind a magic, a format
// version, the payload length and an FNV-1a 64 checksum. Written atomically (temp file in the same
// directory, fsync, rename, fsync of the directory), so a failed write never destroys the previous
// file. Torch-free: torch state enters as opaque serialized sections.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace trainer {

inline constexpr std::uint32_t kCheckpointVersion = 1;

using Sections = std::map<std::string, std::string>;

/// @throws std::runtime_error naming `path` if any step fails (the previous file is kept).
void write_checkpoint_file(const std::string& path, const Sections& sections);
/// @throws std::runtime_error "<path>: <what>" for a missing, truncated, corrupt or foreign file.
[[nodiscard]] Sections read_checkpoint_file(const std::string& path);
/// Section lookup with an error naming the file and the missing section.
[[nodiscard]] const std::string& section(const Sections& s, const std::string& name, const std::string& path);
[[nodiscard]] std::uint64_t fnv1a64(const char* data, std::size_t n, std::uint64_t h = 1469598103934665603ull);

}  // namespace trainer
