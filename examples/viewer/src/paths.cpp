// paths.cpp — `unirelo view`'s URL → file mapping and the data folder's listing (viewer/server.hpp).
// Kept apart from the HTTP server so the fuzzer (fuzz/fuzz_view_target.cpp) builds it alone.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include "viewer/server.hpp"

namespace unirelo::viewer {
namespace {

namespace fs = std::filesystem;

/// Percent-decodes a URL path; nullopt for a malformed escape or an encoded NUL.
std::optional<std::string> percent_decode(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out.push_back(s[i]);
      continue;
    }
    if (i + 2 >= s.size()) return std::nullopt;
    const int hi = hex(s[i + 1]), lo = hex(s[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    const char c = static_cast<char>(hi * 16 + lo);
    if (c == '\0') return std::nullopt;
    out.push_back(c);
    i += 2;
  }
  return out;
}

/// True if `rel` (a '/'-separated relative path) has no ".." segment, no backslash, no NUL and does
/// not start with '/' (std::filesystem would read it as absolute).
bool safe_relative(const std::string& rel) {
  if ((!rel.empty() && rel[0] == '/') || rel.find('\\') != std::string::npos || rel.find('\0') != std::string::npos) return false;
  std::size_t start = 0;
  while (start <= rel.size()) {
    const std::size_t end = std::min(rel.find('/', start), rel.size());
    if (rel.compare(start, end - start, "..") == 0 && end - start == 2) return false;
    start = end + 1;
  }
  return true;
}

/// True if the canonical path `real` is `root` or lies inside it.
bool under(const fs::path& root, const fs::path& real) {
  const std::string rs = real.string(), roots = root.string();
  return !real.empty() && rs.compare(0, roots.size(), roots) == 0 &&
         (rs.size() == roots.size() || rs[roots.size()] == '/' || roots == "/");
}

/// The file `rel` under `base` if it exists and lies inside base after following symlinks.
Resolved inside(const std::string& base, const std::string& rel) {
  Resolved r;
  if (!safe_relative(rel)) return {403, "", false};
  std::error_code ec;
  const fs::path root = fs::canonical(base, ec);
  if (ec) return {404, "", false};
  fs::path p = root / fs::path(rel);
  if (fs::is_directory(p, ec)) p /= "index.html";
  const fs::path real = fs::canonical(p, ec);
  if (ec || !fs::is_regular_file(real, ec)) return {404, "", false};
  // A symlink may point anywhere: the resolved file must still be under the root.
  if (!under(root, real)) return {403, "", false};
  r.path = real.string();
  return r;
}

}  // namespace

Resolved resolve_target(const ServeOptions& o, const std::string& target) {
  std::string path = target.substr(0, target.find_first_of("?#"));
  if (path.empty() || path[0] != '/') return {400, "", false};
  const auto decoded = percent_decode(path);
  if (!decoded) return {400, "", false};
  path = decoded->substr(1);  // relative to the served root
  if (path == "api/files") return {200, "", true};
  const std::string data_prefix = "data/";
  if (path == "data") path = data_prefix;
  if (path.compare(0, data_prefix.size(), data_prefix) == 0) return inside(o.data_dir, path.substr(data_prefix.size()));
  return inside(o.site_dir, path);
}

std::string list_data_dir(const std::string& data_dir) {
  nlohmann::json files = nlohmann::json::array();
  std::error_code ec;
  const fs::path root = fs::canonical(data_dir, ec);
  if (!ec) {
    fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec), end;
    for (; !ec && it != end && files.size() < 20000; it.increment(ec)) {
      if (it.depth() >= 4) it.disable_recursion_pending();
      if (!it->is_regular_file(ec)) continue;
      const std::string name = it->path().filename().string();
      if (it->path().extension() != ".rollout" && name != "index.json" && name != "train_log.csv") continue;
      // A symlink that leads out of the folder is not served (403), so it is not listed either:
      // neither its name, nor its target's size.
      std::error_code link_ec;
      if (it->is_symlink(link_ec) && !under(root, fs::canonical(it->path(), link_ec))) continue;
      files.push_back({{"path", it->path().lexically_relative(root).generic_string()},
                       {"bytes", static_cast<std::uint64_t>(it->file_size(ec))}});
    }
  }
  return nlohmann::json({{"root", root.filename().string()}, {"files", files}}).dump();
}

}  // namespace unirelo::viewer
