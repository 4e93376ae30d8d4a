// checkpoint.cpp — atomic, checksummed container of named sections.
#include "trainer/checkpoint.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "trainer/rl_core.hpp"

namespace trainer {
namespace {

constexpr char kMagic[8] = {'U', 'N', 'I', 'R', 'E', 'L', 'O', 'C'};

[[noreturn]] void ckpt_fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("checkpoint " + path + ": " + what);
}

void write_all(int fd, const char* p, std::size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      ckpt_fail(path, std::string("write failed: ") + std::strerror(errno));
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

/// An empty file, or one that begins with the checkpoint magic (what a writer killed mid-write leaves).
bool starts_like_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[sizeof kMagic] = {};
  in.read(head, sizeof head);
  const auto n = in.gcount();
  return n == 0 || std::memcmp(head, kMagic, static_cast<std::size_t>(n)) == 0;
}

}  // namespace


void write_checkpoint_file(const std::string& path, const Sections& sections) {
  ByteWriter payload;
  payload.pod<std::uint64_t>(sections.size());
  for (const auto& [name, bytes] : sections) {
    payload.str(name);
    payload.str(bytes);
  }
  const std::string& body = payload.bytes();
  ByteWriter head;
  for (char c : kMagic) head.pod(c);
  head.pod<std::uint32_t>(kCheckpointVersion);
  head.pod<std::uint64_t>(body.size());
  const std::uint64_t sum = fnv1a64(body.data(), body.size());

  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash == 0 ? 1 : slash);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ckpt_fail(path, "cannot create temp file " + tmp + ": " + std::strerror(errno));
  try {
    write_all(fd, head.bytes().data(), head.bytes().size(), path);
    write_all(fd, body.data(), body.size(), path);
    write_all(fd, reinterpret_cast<const char*>(&sum), sizeof sum, path);
    if (::fsync(fd) != 0) ckpt_fail(path, std::string("fsync failed: ") + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    ckpt_fail(path, std::string("close failed: ") + std::strerror(errno));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    ckpt_fail(path, "rename from " + tmp + " failed: " + err);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

std::string read_whole_file(const std::string& path, const std::string& what, std::uint64_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error(what + " " + path + ": cannot open (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) throw std::runtime_error(what + " " + path + ": not a regular file");
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    throw std::runtime_error(what + " " + path + ": " + std::to_string(st.st_size) + " bytes, more than the " +
                             std::to_string(max_bytes) + " this reader accepts");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(what + " " + path + ": cannot open");
  std::string all(static_cast<std::size_t>(st.st_size), '\0');
  in.read(all.data(), static_cast<std::streamsize>(all.size()));
  if (in.gcount() != static_cast<std::streamsize>(all.size()) || in.peek() != std::char_traits<char>::eof())
    throw std::runtime_error(what + " " + path + ": changed size while being read");
  return all;
}

Sections read_checkpoint_file(const std::string& path) {
  return parse_checkpoint_bytes(read_whole_file(path, "checkpoint", kMaxCheckpointBytes), path);
}

Sections parse_checkpoint_bytes(const std::string& all, const std::string& path) {
  constexpr std::size_t kHead = sizeof kMagic + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  constexpr std::size_t kTail = sizeof(std::uint64_t);
  if (all.size() < kHead + kTail)
    ckpt_fail(path, "truncated (" + std::to_string(all.size()) + " bytes, header and checksum need " +
                        std::to_string(kHead + kTail) + ")");
  if (std::memcmp(all.data(), kMagic, sizeof kMagic) != 0) ckpt_fail(path, "not a unirelo checkpoint (bad magic)");
  std::uint32_t version;
  std::uint64_t len;
  std::memcpy(&version, all.data() + sizeof kMagic, sizeof version);
  std::memcpy(&len, all.data() + sizeof kMagic + sizeof version, sizeof len);
  if (version != kCheckpointVersion)
    ckpt_fail(path, "format version " + std::to_string(version) + ", this build reads " +
                        std::to_string(kCheckpointVersion));
  const std::size_t held = all.size() - kHead - kTail;  // no wrap: size >= kHead + kTail above
  if (len != held)
    ckpt_fail(path, "truncated or padded: header announces " + std::to_string(len) + " payload bytes, file holds " +
                        std::to_string(held));
  std::uint64_t sum;
  std::memcpy(&sum, all.data() + kHead + held, sizeof sum);
  if (fnv1a64(all.data() + kHead, held) != sum && fnv1a64(all.data() + kHead, held, kFnv1a64LegacyBasis) != sum)
    ckpt_fail(path, "corrupt (checksum mismatch)");
  const std::string body = all.substr(kHead, held);
  ByteReader r(body, "checkpoint " + path);
  Sections out;
  const auto n = r.pod<std::uint64_t>();
  // each section costs at least two 8-byte lengths, so a count above that bound cannot be honest
  if (n > r.remaining() / (2 * sizeof(std::uint64_t))) r.fail("section count " + std::to_string(n));
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string name = r.str();
    if (out.count(name)) r.fail("duplicate section '" + name + "'");
    out[name] = r.str();
  }
  if (!r.done()) ckpt_fail(path, "trailing bytes after the last section");
  return out;
}

std::vector<std::string> remove_stale_checkpoint_temps(const std::string& dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    // Only what write_checkpoint_file makes: "<name>.bin.tmp.<pid>" holding the container's magic
    // (or nothing yet, if the writer died right after creating it). A user's "notes.tmp.123" stays.
    const std::string name = e.path().filename().string();
    const auto at = name.rfind(".bin.tmp.");
    if (at == std::string::npos || at == 0 || at + 9 >= name.size()) continue;
    const std::string pid_text = name.substr(at + 9);
    if (pid_text.find_first_not_of("0123456789") != std::string::npos || pid_text.size() > 9) continue;
    const long pid = std::stol(pid_text);
    if (pid <= 0) continue;
    // a live writer (this process or another) keeps its temp; a dead one's is an orphan
    if (pid == static_cast<long>(::getpid()) || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    if (!e.is_regular_file(ec) || !starts_like_checkpoint(e.path().string())) continue;
    if (std::filesystem::remove(e.path(), ec)) removed.push_back(e.path().string());
  }
  return removed;
}

const std::string& section(const Sections& s, const std::string& name, const std::string& path) {
  const auto it = s.find(name);
  if (it == s.end()) ckpt_fail(path, "missing section '" + name + "'");
  return it->second;
}

}  // namespace trainer
