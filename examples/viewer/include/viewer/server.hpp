// viewer/server.hpp — `unirelo view`: a small HTTP/1.0 file server on localhost (a thread per
// connection, one request each) for the browser viewer. It serves the built viewer page (the "site" folder) at / and one data
// directory (an evaluation recorded with `unirelo eval --record`, a training run, or any folder of
// rollout files) under /data/, plus /api/files, a JSON listing of that directory. Nothing outside
// those two folders is reachable: URL paths are percent-decoded, ".." segments are refused and the
// resolved file must lie inside its folder after following symlinks.
#pragma once

#include <atomic>
#include <optional>
#include <string>

namespace unirelo::viewer {

struct ServeOptions {
  std::string site_dir;            ///< the built viewer folder (index.html, app.js, model/...).
  std::string data_dir;            ///< served under /data/.
  std::string host = "127.0.0.1";  ///< listen address (localhost only by default).
  int port = 8000;                 ///< 0 = any free port (Server::port() tells which).
  bool log_requests = false;       ///< one line per request on stderr.
};

/// The site folder compiled into this build (where the viewer page was bundled).
[[nodiscard]] std::string default_site_dir();

/// A parsed request target mapped to a file, or why not.
struct Resolved {
  int status = 200;       ///< 200, 403 (outside the served folders), 404 (no such file).
  std::string path;       ///< the file (status 200).
  bool listing = false;   ///< /api/files: the data directory listing (path unused).
};

/// Maps a request target ("/", "/app.js", "/data/run/index.json?x=1") to a file under the site or
/// data folder. Pure apart from file-system lookups; never throws.
[[nodiscard]] Resolved resolve_target(const ServeOptions& options, const std::string& target);

/// JSON listing of the data directory: {"root": name, "files": [{"path", "bytes"}, ...]} with the
/// rollout files (*.rollout), index.json and train_log.csv files up to 4 levels deep (at most 20000).
[[nodiscard]] std::string list_data_dir(const std::string& data_dir);

class Server {
 public:
  /// Checks both folders and binds the listening socket.
  /// @throws std::runtime_error with a clear message if a folder is missing, the site is not built,
  /// the port is in use or the address cannot be bound.
  explicit Server(ServeOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] int port() const noexcept { return port_; }
  /// http://host:port/
  [[nodiscard]] std::string url() const;

  /// Accepts and answers requests until stop() (checked every 200 ms), then waits for the
  /// connections in flight.
  void serve();
  /// Makes serve() return; callable from another thread or a signal handler.
  void stop() noexcept { stop_.store(true); }

 private:
  void handle(int fd) const;
  ServeOptions o_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> active_{0};
  static constexpr int kMaxConnections = 64;
};

/// `unirelo view DIR [--port N] [--host H] [--site S]`: serves until interrupted; prints the URL.
/// Returns non-zero with a message on stderr for a missing folder, an unbuilt site or a port in use.
int run_view(const ServeOptions& options);

}  // namespace unirelo::viewer
