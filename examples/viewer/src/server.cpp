// server.cpp — the `unirelo view` HTTP file server (POSIX sockets, one request per connection).
#include "viewer/server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <chrono>
#include <system_error>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#ifndef UNIRELO_VIEWER_SITE_DIR
#define UNIRELO_VIEWER_SITE_DIR ""
#endif

namespace unirelo::viewer {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxRequestBytes = 16 * 1024;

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
  const std::string rs = real.string(), roots = root.string();
  if (rs.compare(0, roots.size(), roots) != 0 || (rs.size() > roots.size() && rs[roots.size()] != '/'))
    return {403, "", false};
  r.path = rs;
  return r;
}

const char* content_type(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".csv" || ext == ".txt" || ext == ".md") return "text/plain; charset=utf-8";
  if (ext == ".urdf" || ext == ".xml") return "application/xml";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  return "application/octet-stream";
}

bool send_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::send(fd, data, n, MSG_NOSIGNAL);
    if (k <= 0) {
      if (k < 0 && errno == EINTR) continue;
      return false;
    }
    data += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

void respond(int fd, int status, const char* type, const std::string& body, bool head) {
  const char* reason = status == 200   ? "OK"
                       : status == 400 ? "Bad Request"
                       : status == 403 ? "Forbidden"
                       : status == 404 ? "Not Found"
                       : status == 405 ? "Method Not Allowed"
                                       : "Internal Server Error";
  std::ostringstream h;
  h << "HTTP/1.0 " << status << " " << reason << "\r\nContent-Type: " << type
    << "\r\nContent-Length: " << body.size()
    << "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n";
  const std::string hs = h.str();
  if (send_all(fd, hs.data(), hs.size()) && !head) send_all(fd, body.data(), body.size());
}

void error_page(int fd, int status, const std::string& what, bool head) {
  respond(fd, status, "text/plain; charset=utf-8", what + "\n", head);
}

Server* g_active = nullptr;
extern "C" void on_signal(int) {
  if (g_active) g_active->stop();
}

}  // namespace

std::string default_site_dir() { return UNIRELO_VIEWER_SITE_DIR; }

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
      files.push_back({{"path", fs::relative(it->path(), root, ec).generic_string()},
                       {"bytes", static_cast<std::uint64_t>(it->file_size(ec))}});
    }
  }
  return nlohmann::json({{"root", root.filename().string()}, {"files", files}}).dump();
}

Server::Server(ServeOptions options) : o_(std::move(options)) {
  std::error_code ec;
  if (o_.site_dir.empty() || !fs::is_regular_file(fs::path(o_.site_dir) / "index.html", ec))
    throw std::runtime_error("the viewer page is not built (no index.html in \"" + o_.site_dir +
                             "\"): build the target unirelo_viewer_site (it needs node and npm), or pass --site DIR");
  if (!fs::is_directory(o_.data_dir, ec))
    throw std::runtime_error("\"" + o_.data_dir + "\" is not a directory (give an evaluation directory written by "
                             "`unirelo eval --record`, a training run, or a folder of .rollout files)");
  if (o_.port < 0 || o_.port > 65535) throw std::runtime_error("port " + std::to_string(o_.port) + " is out of range");

  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(o_.port));
  if (::inet_pton(AF_INET, o_.host.c_str(), &addr.sin_addr) != 1)
    throw std::runtime_error("\"" + o_.host + "\" is not an IPv4 address (use 127.0.0.1)");
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(std::string("socket(): ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // restart after TIME_WAIT
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    if (err == EADDRINUSE)
      throw std::runtime_error("port " + std::to_string(o_.port) + " on " + o_.host +
                               " is already in use (another `unirelo view`?): choose another with --port N, or "
                               "--port 0 for any free port");
    throw std::runtime_error("cannot listen on " + o_.host + ":" + std::to_string(o_.port) + ": " +
                             std::strerror(err));
  }
  if (::listen(listen_fd_, 16) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw std::runtime_error(std::string("listen(): ") + std::strerror(err));
  }
  socklen_t len = sizeof addr;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

Server::~Server() {
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

std::string Server::url() const { return "http://" + o_.host + ":" + std::to_string(port_) + "/"; }

void Server::serve() {
  while (!stop_.load()) {
    pollfd p{listen_fd_, POLLIN, 0};
    const int n = ::poll(&p, 1, 200);
    if (n <= 0) continue;  // timeout or EINTR: re-check stop_
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    // Browsers open spare connections and send nothing on them for a while: every connection gets
    // its own thread (at most kMaxConnections at once), so an idle one never holds up the others.
    if (active_.load() >= kMaxConnections) {
      ::close(fd);
      continue;
    }
    timeval tv{10, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    ++active_;
    std::thread([this, fd] {
      try {
        handle(fd);
      } catch (const std::exception& e) {
        std::cerr << "unirelo view: " << e.what() << "\n";
      }
      ::close(fd);
      --active_;
    }).detach();
  }
  // Let the connections in flight finish (each ends within its socket timeouts).
  while (active_.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

void Server::handle(int fd) const {
  std::string req;
  char buf[4096];
  while (req.find("\r\n\r\n") == std::string::npos && req.find("\n\n") == std::string::npos) {
    const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      if (req.empty()) return;  // a spare connection closed or timed out unused: nothing to answer
      break;
    }
    req.append(buf, static_cast<std::size_t>(k));
    if (req.size() > kMaxRequestBytes) return error_page(fd, 400, "request too large", false);
  }
  std::istringstream line(req.substr(0, req.find_first_of("\r\n")));
  std::string method, target, version;
  line >> method >> target >> version;
  const bool head = method == "HEAD";
  if (method.empty() || target.empty()) return error_page(fd, 400, "bad request", false);
  if (method != "GET" && !head) return error_page(fd, 405, "only GET and HEAD", false);
  const Resolved r = resolve_target(o_, target);
  if (o_.log_requests) std::cerr << "[view] " << method << " " << target << " -> " << r.status << "\n";
  if (r.listing) return respond(fd, 200, "application/json", list_data_dir(o_.data_dir), head);
  if (r.status == 403) return error_page(fd, 403, "forbidden: outside the served folders", head);
  if (r.status == 400) return error_page(fd, 400, "bad request path", head);
  if (r.status != 200) return error_page(fd, 404, "not found: " + target, head);
  std::ifstream f(r.path, std::ios::binary);
  if (!f) return error_page(fd, 404, "not found: " + target, head);
  std::ostringstream body;
  body << f.rdbuf();
  respond(fd, 200, content_type(r.path), body.str(), head);
}

int run_view(const ServeOptions& options) {
  try {
    Server server(options);
    std::cout << "unirelo view: serving " << fs::absolute(options.data_dir).string() << "\n"
              << "open " << server.url() << "\n"
              << "(remote machine: ssh -L " << server.port() << ":localhost:" << server.port()
              << " <host>, then open the same URL locally; Ctrl-C stops)" << std::endl;
    g_active = &server;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    server.serve();
    g_active = nullptr;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "unirelo view: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace unirelo::viewer
