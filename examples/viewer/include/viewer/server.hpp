// viewer/server.hpp — `unirelo view`: the HTTP file server of the browser viewer, on cpp-httplib.
// It serves the built viewer page (the "site" folder) at / and one data directory (an evaluation
// recorded with `unirelo eval --record`, a training run, or any folder of rollout files) under
// /data/, plus /api/files, a JSON listing of that directory. Nothing outside those two folders is
// reachable: URL paths are percent-decoded, ".." segments are refused and the resolved file must
// lie inside its folder after following symlinks (the listing leaves out symlinks that point out).
//
// Limits (ServeLimits): it listens on 127.0.0.1 unless told otherwise; a fixed pool of worker
// threads answers one request per connection, with a bounded queue in front (a connection beyond
// it gets 503 at once); a request must arrive whole within a total deadline however slowly it
// trickles, and is at most max_request_bytes; a response stalls at most write_timeout_s per
// write; files are streamed in 64 KiB pieces, never read whole into memory. stop() (also from a
// signal handler) ends every connection at once, trickling or not.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace unirelo::viewer {

/// The server's resource limits (the defaults are what `unirelo view` uses).
struct ServeLimits {
  int workers = 128;                        ///< connections answered at once (threads of the pool).
  int queue = 256;                          ///< accepted connections waiting for a worker; beyond: 503.
  double request_timeout_s = 10.0;          ///< the whole request (line and headers) must arrive within this.
  double write_timeout_s = 10.0;            ///< a response write that makes no progress for this long ends it.
  std::size_t max_request_bytes = 16 * 1024;  ///< request line + headers; beyond: 400.
};

struct ServeOptions {
  std::string site_dir;            ///< the built viewer folder (index.html, app.js, model/...).
  std::string data_dir;            ///< served under /data/.
  std::string host = "127.0.0.1";  ///< listen address (IPv4; localhost only by default).
  int port = 8000;                 ///< 0 = any free port (Server::port() tells which).
  bool log_requests = false;       ///< one line per request on stderr.
  ServeLimits limits;
};

/// The site folder compiled into this build (where the viewer page was bundled).
[[nodiscard]] std::string default_site_dir();

/// A parsed request target mapped to a file, or why not.
struct Resolved {
  int status = 200;       ///< 200, 400 (malformed target), 403 (outside the served folders), 404 (no such file).
  std::string path;       ///< the file (status 200).
  bool listing = false;   ///< /api/files: the data directory listing (path unused).
};

/// Maps a request target ("/", "/app.js", "/data/run/index.json?x=1") to a file under the site or
/// data folder. Pure apart from file-system lookups; never throws.
[[nodiscard]] Resolved resolve_target(const ServeOptions& options, const std::string& target);

/// JSON listing of the data directory: {"root": name, "files": [{"path", "bytes"}, ...]} with the
/// rollout files (*.rollout), index.json and train_log.csv files up to 4 levels deep (at most
/// 20000). A symlink is listed only if its target lies inside the data directory.
[[nodiscard]] std::string list_data_dir(const std::string& data_dir);

/// The warning `unirelo view` prints when `host` is not a loopback address (127.0.0.0/8), or ""
/// for a loopback one.
[[nodiscard]] std::string exposure_warning(const std::string& host, const std::string& data_dir);

class Server {
 public:
  /// Checks both folders and the limits, and binds the listening socket.
  /// @throws std::runtime_error with a clear message if a folder is missing, the site is not built,
  /// a limit is out of range, the port is in use or the address cannot be bound.
  explicit Server(ServeOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] int port() const noexcept { return port_; }
  /// http://host:port/
  [[nodiscard]] std::string url() const;
  /// The address the listening socket is bound to, read back from the socket ("127.0.0.1:8000").
  [[nodiscard]] std::string bound_address() const;

  /// Accepts and answers requests until stop(); returns once every connection is closed.
  void serve();
  /// Makes serve() return at once, ending the connections in flight; async-signal-safe.
  void stop() noexcept;

 private:
  struct Impl;
  ServeOptions o_;
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

/// Runs server.serve() with SIGINT and SIGTERM calling server.stop() (the previous handlers are
/// restored on return).
void serve_until_interrupted(Server& server);

/// `unirelo view DIR [--port N] [--host H] [--site S]`: serves until interrupted; prints the URL.
/// Returns non-zero with a message on stderr for a missing folder, an unbuilt site or a port in use.
int run_view(const ServeOptions& options);

}  // namespace unirelo::viewer
