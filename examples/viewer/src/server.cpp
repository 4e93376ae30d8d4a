// server.cpp — the `unirelo view` HTTP file server: cpp-httplib parses and answers the requests;
// this file maps URLs to files, streams them, and bounds what a client can hold (see server.hpp).
#include "viewer/server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <deque>
#include <filesystem>
#include <functional>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

#include <httplib.h>

#ifndef UNIRELO_VIEWER_SITE_DIR
#define UNIRELO_VIEWER_SITE_DIR ""
#endif

namespace unirelo::viewer {
namespace {

namespace fs = std::filesystem;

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

using Clock = std::chrono::steady_clock;

int to_ms(double seconds) { return static_cast<int>(std::lround(seconds * 1000.0)); }

/// Waits until `fd` is ready for `events` or the wake-up descriptor (stop) fires. 1: ready,
/// 0: timed out, -1: stopping or an error.
int wait_for(int fd, short events, int wake_fd, int timeout_ms) {
  pollfd p[2] = {{fd, events, 0}, {wake_fd, POLLIN, 0}};
  for (;;) {
    const int n = ::poll(p, 2, std::max(timeout_ms, 0));
    if (n < 0 && errno == EINTR) continue;  // the deadline is re-checked by the caller's next wait
    if (n <= 0) return n;
    if (p[1].revents != 0) return -1;
    return (p[0].revents & (events | POLLHUP | POLLERR)) != 0 ? 1 : -1;
  }
}

/// cpp-httplib's view of one connection. Reading has a total deadline for the whole request (a
/// client that trickles a byte at a time cannot extend it) and a byte budget; a write fails after
/// write_timeout without progress; both give up at once when the server stops.
class ConnectionStream final : public httplib::Stream {
 public:
  ConnectionStream(int fd, int wake_fd, const ServeLimits& l)
      : fd_(fd), wake_fd_(wake_fd), deadline_(Clock::now() + std::chrono::milliseconds(to_ms(l.request_timeout_s))),
        write_timeout_ms_(to_ms(l.write_timeout_s)), budget_(l.max_request_bytes) {}

  bool is_readable() const override { return pos_ < len_ || wait_for(fd_, POLLIN, wake_fd_, left_ms()) > 0; }
  bool is_writable() const override { return wait_for(fd_, POLLOUT, wake_fd_, write_timeout_ms_) > 0; }

  ssize_t read(char* ptr, size_t size) override {
    if (pos_ == len_) {
      if (budget_ == 0) return -1;  // the request is larger than max_request_bytes
      if (wait_for(fd_, POLLIN, wake_fd_, left_ms()) <= 0) return -1;
      ssize_t k;
      do k = ::recv(fd_, buf_, std::min(sizeof buf_, budget_), 0);
      while (k < 0 && errno == EINTR);
      if (k <= 0) return k < 0 ? -1 : 0;
      pos_ = 0;
      len_ = static_cast<std::size_t>(k);
      budget_ -= len_;
    }
    const std::size_t n = std::min(size, len_ - pos_);
    std::memcpy(ptr, buf_ + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    std::size_t done = 0;
    while (done < size) {
      if (wait_for(fd_, POLLOUT, wake_fd_, write_timeout_ms_) <= 0) return -1;
      const ssize_t k = ::send(fd_, ptr + done, size - done, MSG_NOSIGNAL);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) return -1;
      done += static_cast<std::size_t>(k);
    }
    return static_cast<ssize_t>(done);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { address(::getpeername, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { address(::getsockname, ip, port); }
  socket_t socket() const override { return fd_; }

 private:
  int left_ms() const {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - Clock::now()).count();
    return static_cast<int>(std::max<long long>(left, 0));
  }
  template <typename Get>
  void address(Get get, std::string& ip, int& port) const {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    char text[INET_ADDRSTRLEN] = "";
    if (get(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0 && a.sin_family == AF_INET &&
        ::inet_ntop(AF_INET, &a.sin_addr, text, sizeof text)) {
      ip = text;
      port = ntohs(a.sin_port);
    }
  }

  int fd_, wake_fd_;
  Clock::time_point deadline_;
  int write_timeout_ms_;
  std::size_t budget_;
  char buf_[4096];
  std::size_t pos_ = 0, len_ = 0;
};

/// Set by WorkerPool on the accepting thread while it turns a connection away (the queue is full).
thread_local bool t_turn_away = false;

/// A fixed number of worker threads and a bounded queue of accepted connections. When the queue is
/// full the connection is handled on the accepting thread with t_turn_away set: it gets a 503 and is
/// closed without reading, so the accept loop never blocks.
class WorkerPool final : public httplib::TaskQueue {
 public:
  WorkerPool(int workers, int queue) : cap_(static_cast<std::size_t>(queue)) {
    for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
  }
  ~WorkerPool() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!closed_ && jobs_.size() < cap_) {
        jobs_.push_back(std::move(fn));
        cv_.notify_one();
        return;
      }
    }
    t_turn_away = true;
    fn();
    t_turn_away = false;
  }

  void shutdown() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_)
      if (t.joinable()) t.join();
  }

 private:
  void work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return closed_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // closed and drained (queued connections are still closed by fn)
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      fn();
    }
  }

  std::size_t cap_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> threads_;
  bool closed_ = false;
};

void send_now(int fd, const char* text) {
  // Best effort, never blocks: the accepting thread must stay free.
  (void)::send(fd, text, std::strlen(text), MSG_NOSIGNAL | MSG_DONTWAIT);
}

constexpr char kBusy[] =
    "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain; charset=utf-8\r\nContent-Length: 38\r\n"
    "Retry-After: 1\r\nConnection: close\r\n\r\nbusy: too many connections, try again\n";
static_assert(sizeof("busy: too many connections, try again\n") - 1 == 38, "kBusy's Content-Length");

/// File contents streamed in pieces of this size (one buffer per response in flight).
constexpr std::size_t kChunkBytes = 64 * 1024;

/// An open file shared by the content provider of one response.
struct OpenFile {
  int fd = -1;
  std::vector<char> buf;
  explicit OpenFile(int f) : fd(f) {}
  ~OpenFile() {
    if (fd >= 0) ::close(fd);
  }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
};

std::string text_of(int status) {
  switch (status) {
    case 400: return "bad request";
    case 403: return "forbidden: outside the served folders";
    case 404: return "not found";
    case 405: return "only GET and HEAD";
    case 413: return "request too large";
    case 414: return "request target too long";
    case 503: return "busy: too many connections, try again";
    default: return "error " + std::to_string(status);
  }
}

/// cpp-httplib's server with our connection handling: one request per connection read through a
/// ConnectionStream, connections turned away when the pool's queue is full.
class HttpServer final : public httplib::Server {
 public:
  HttpServer(const ServeLimits& limits, const std::atomic<bool>& stopping, int wake_fd)
      : limits_(limits), stopping_(stopping), wake_fd_(wake_fd) {}
  ~HttpServer() override {
    const socket_t s = svr_sock_.exchange(INVALID_SOCKET);
    if (s != INVALID_SOCKET) ::close(s);  // bound but never served
  }
  socket_t listening_socket() const { return svr_sock_; }

 private:
  bool process_and_close_socket(socket_t sock) override {
    bool ok = false;
    if (t_turn_away || stopping_.load()) {
      if (t_turn_away) send_now(sock, kBusy);
    } else {
      ConnectionStream stream(sock, wake_fd_, limits_);
      bool closed = false;
      try {
        ok = process_request(stream, /*close_connection=*/true, closed, nullptr);
      } catch (const std::exception& e) {
        std::cerr << "unirelo view: " << e.what() << "\n";
      }
    }
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return ok;
  }

  ServeLimits limits_;
  const std::atomic<bool>& stopping_;
  int wake_fd_;
};

void answer(const ServeOptions& o, const httplib::Request& req, httplib::Response& res) {
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Content-Type-Options", "nosniff");
  const auto fail = [&](int status, const std::string& detail) {
    res.status = status;
    res.set_content(text_of(status) + detail + "\n", "text/plain; charset=utf-8");
  };
  if (req.method != "GET" && req.method != "HEAD") return fail(405, "");
  const Resolved r = resolve_target(o, req.target);
  if (r.listing) return res.set_content(list_data_dir(o.data_dir), "application/json");
  if (r.status != 200) return fail(r.status, r.status == 404 ? ": " + req.path : "");
  // The canonical path has no symlink left in it; O_NOFOLLOW refuses one swapped in since.
  const int fd = ::open(r.path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  struct stat st {};
  if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    if (fd >= 0) ::close(fd);
    return fail(404, ": " + req.path);
  }
  const auto file = std::make_shared<OpenFile>(fd);
  const std::size_t size = static_cast<std::size_t>(st.st_size);
  if (size == 0) return res.set_content("", content_type(r.path));
  res.set_content_provider(size, content_type(r.path),
                           [file](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             std::vector<char>& buf = file->buf;
                             buf.resize(std::min(length, kChunkBytes));
                             ssize_t k;
                             do k = ::pread(file->fd, buf.data(), buf.size(), static_cast<off_t>(offset));
                             while (k < 0 && errno == EINTR);
                             if (k <= 0) return false;  // the file shrank or cannot be read: end the response
                             return sink.write(buf.data(), static_cast<std::size_t>(k));
                           });
}

Server* g_active = nullptr;
extern "C" void on_signal(int) {
  if (g_active) g_active->stop();
}

}  // namespace

std::string default_site_dir() { return UNIRELO_VIEWER_SITE_DIR; }

std::string exposure_warning(const std::string& host, const std::string& data_dir) {
  in_addr a{};
  if (::inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127) return "";
  return "warning: --host " + host + " is not a loopback address, so other machines can connect; the viewer has " +
         "no authentication: anyone who can connect can read every file under \"" + data_dir +
         "\" and the viewer page. Use the default --host 127.0.0.1 and an SSH port forward instead.";
}

struct Server::Impl {
  std::atomic<bool> stopping{false};
  int wake_fd = -1;
  std::unique_ptr<HttpServer> http;
  ~Impl() {
    http.reset();
    if (wake_fd >= 0) ::close(wake_fd);
  }
};

Server::Server(ServeOptions options) : o_(std::move(options)), impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  if (o_.site_dir.empty() || !fs::is_regular_file(fs::path(o_.site_dir) / "index.html", ec))
    throw std::runtime_error("the viewer page is not built (no index.html in \"" + o_.site_dir +
                             "\"): build the target unirelo_viewer_site (it needs node and npm), or pass --site DIR");
  if (!fs::is_directory(o_.data_dir, ec))
    throw std::runtime_error("\"" + o_.data_dir + "\" is not a directory (give an evaluation directory written by "
                             "`unirelo eval --record`, a training run, or a folder of .rollout files)");
  if (o_.port < 0 || o_.port > 65535) throw std::runtime_error("port " + std::to_string(o_.port) + " is out of range [0, 65535]");
  const ServeLimits& l = o_.limits;
  if (l.workers < 1 || l.workers > 4096 || l.queue < 0 || l.queue > 65536 || !(l.request_timeout_s > 0) ||
      !(l.request_timeout_s <= 3600) || !(l.write_timeout_s > 0) || !(l.write_timeout_s <= 3600) ||
      l.max_request_bytes < 1024 || l.max_request_bytes > (1u << 24))
    throw std::runtime_error("viewer server limits out of range (workers in [1, 4096], queue in [0, 65536], timeouts "
                             "in (0, 3600] s, max_request_bytes in [1024, 16777216])");
  in_addr a{};
  if (::inet_pton(AF_INET, o_.host.c_str(), &a) != 1)
    throw std::runtime_error("\"" + o_.host + "\" is not an IPv4 address (use 127.0.0.1)");

  impl_->wake_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (impl_->wake_fd < 0) throw std::runtime_error(std::string("eventfd(): ") + std::strerror(errno));
  impl_->http = std::make_unique<HttpServer>(l, impl_->stopping, impl_->wake_fd);
  HttpServer& http = *impl_->http;
  const int workers = l.workers, queue = l.queue;
  http.new_task_queue = [workers, queue] { return new WorkerPool(workers, queue); };
  // SO_REUSEADDR only (restart after TIME_WAIT): httplib's default adds SO_REUSEPORT, with which a
  // second server on the same port would silently share it instead of failing.
  http.set_socket_options([](socket_t s) {
    const int one = 1;
    ::setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  });
  http.set_address_family(AF_INET);
  http.set_keep_alive_max_count(1);
  http.set_payload_max_length(0);
  const ServeOptions& o = o_;
  http.set_pre_routing_handler([&o](const httplib::Request& req, httplib::Response& res) {
    answer(o, req, res);
    return httplib::Server::HandlerResponse::Handled;
  });
  http.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    res.set_content(text_of(res.status) + "\n", "text/plain; charset=utf-8");
    return httplib::Server::HandlerResponse::Handled;
  }));
  if (o_.log_requests)
    http.set_logger([](const httplib::Request& req, const httplib::Response& res) {
      std::cerr << "[view] " << req.method << " " << req.target << " -> " << res.status << "\n";
    });

  errno = 0;
  const bool bound = o_.port == 0 ? (port_ = http.bind_to_any_port(o_.host)) > 0 : http.bind_to_port(o_.host, o_.port);
  const int err = errno;
  if (!bound) {
    if (err == EADDRINUSE)
      throw std::runtime_error("port " + std::to_string(o_.port) + " on " + o_.host +
                               " is already in use (another `unirelo view`?): choose another with --port N, or "
                               "--port 0 for any free port");
    throw std::runtime_error("cannot listen on " + o_.host + ":" + std::to_string(o_.port) +
                             (err ? std::string(": ") + std::strerror(err) : std::string()));
  }
  if (o_.port != 0) port_ = o_.port;
  // httplib listens with a backlog of 5; a page load opens more connections than that at once.
  ::listen(http.listening_socket(), 512);
}

Server::~Server() = default;

std::string Server::url() const { return "http://" + o_.host + ":" + std::to_string(port_) + "/"; }

std::string Server::bound_address() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  char text[INET_ADDRSTRLEN] = "";
  const socket_t s = impl_->http->listening_socket();
  if (s == INVALID_SOCKET || ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0 ||
      !::inet_ntop(AF_INET, &a.sin_addr, text, sizeof text))
    return "";
  return std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
}

void Server::stop() noexcept {
  impl_->stopping.store(true);
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t k = ::write(impl_->wake_fd, &one, sizeof one);  // async-signal-safe
}

void Server::serve() {
  HttpServer& http = *impl_->http;
  std::atomic<bool> returned{false};
  // stop() only wakes descriptors (it may run in a signal handler); this thread turns the wake-up
  // into httplib's stop(), which closes the listening socket, once the accept loop is running.
  std::thread stopper([&] {
    pollfd p{impl_->wake_fd, POLLIN, 0};
    while (!impl_->stopping.load()) (void)::poll(&p, 1, 1000);
    while (!returned.load()) {
      if (http.is_running()) {
        http.stop();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  if (!impl_->stopping.load()) http.listen_after_bind();
  returned.store(true);
  stop();  // wakes the stopper if the accept loop ended on its own
  stopper.join();
}

void serve_until_interrupted(Server& server) {
  struct sigaction sa {}, old_int {}, old_term {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // accept() must not fail with EINTR: httplib would end its loop as an error
  g_active = &server;
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);
  server.serve();
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  g_active = nullptr;
}

int run_view(const ServeOptions& options) {
  try {
    const std::string warning = exposure_warning(options.host, options.data_dir);
    if (!warning.empty()) std::cerr << "unirelo view: " << warning << std::endl;  // before binding, so always seen
    Server server(options);
    std::cout << "unirelo view: serving " << fs::absolute(options.data_dir).string() << "\n"
              << "open " << server.url() << "\n"
              << "(remote machine: ssh -L " << server.port() << ":localhost:" << server.port()
              << " <host>, then open the same URL locally; Ctrl-C stops)" << std::endl;
    serve_until_interrupted(server);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "unirelo view: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace unirelo::viewer
