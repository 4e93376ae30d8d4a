// server_test.cpp — `unirelo view`'s file server: what a URL maps to (path traversal refused, also
// percent-encoded and through symlinks), the listing (no symlink out), live requests over a socket,
// the start-up errors (port in use, page not built, data folder missing), and the limits: loopback
// by default, request size and total-time limits, a full queue answered with 503, 200 concurrent
// connections and 64 trickling clients and stalled ones at once, and SIGINT stopping it at once.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>
#include <vector>

#include "viewer/server.hpp"

namespace {

namespace fs = std::filesystem;
using unirelo::viewer::resolve_target;
using unirelo::viewer::ServeOptions;

struct Folders : testing::Test {
  fs::path root = fs::temp_directory_path() / ("viewer_server_test_" + std::to_string(::getpid()));
  ServeOptions o;
  void SetUp() override {
    fs::remove_all(root);
    fs::create_directories(root / "site" / "model");
    fs::create_directories(root / "data" / "run");
    write(root / "site" / "index.html", "<html>viewer</html>");
    write(root / "site" / "app.js", "console.log(1)");
    write(root / "data" / "run" / "train_log.csv", "iteration,reward\n1,2\n");
    write(root / "data" / "a b.rollout", "unirelo-rollout\n");
    write(root / "secret.txt", "do not serve");
    fs::create_symlink(root / "secret.txt", root / "data" / "link.txt");
    o.site_dir = (root / "site").string();
    o.data_dir = (root / "data").string();
    o.port = 0;
  }
  void TearDown() override { fs::remove_all(root); }
  static void write(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }
};

TEST_F(Folders, MapsTargetsToFilesInsideTheServedFolders) {
  auto r = resolve_target(o, "/");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(fs::path(r.path).filename(), "index.html");
  r = resolve_target(o, "/app.js?v=3");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(fs::path(r.path).filename(), "app.js");
  r = resolve_target(o, "/data/a%20b.rollout");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(fs::path(r.path).filename(), "a b.rollout");
  r = resolve_target(o, "/data/run/train_log.csv");
  EXPECT_EQ(r.status, 200);
  EXPECT_TRUE(resolve_target(o, "/api/files").listing);
  EXPECT_EQ(resolve_target(o, "/missing.js").status, 404);
  EXPECT_EQ(resolve_target(o, "/data/missing.rollout").status, 404);
}

TEST_F(Folders, RefusesPathTraversal) {
  for (const char* t : {"/../secret.txt", "/data/../../secret.txt", "/data/../secret.txt", "/%2e%2e/secret.txt",
                        "/data/%2E%2E%2Fsecret.txt", "/data/run/..", "/..", "//etc/passwd", "/data//etc/passwd",
                        "/data/..%5csecret.txt"})
    EXPECT_EQ(resolve_target(o, t).status, 403) << t;
  // A symlink inside the data folder that points outside it.
  EXPECT_EQ(resolve_target(o, "/data/link.txt").status, 403);
  // Malformed targets.
  EXPECT_EQ(resolve_target(o, "secret.txt").status, 400);
  EXPECT_EQ(resolve_target(o, "/%zz").status, 400);
  EXPECT_EQ(resolve_target(o, "/a%00b").status, 400);
  EXPECT_EQ(resolve_target(o, "/%4").status, 400);
}

TEST_F(Folders, ListsTheDataFolder) {
  const std::string list = unirelo::viewer::list_data_dir(o.data_dir);
  EXPECT_NE(list.find("\"a b.rollout\""), std::string::npos) << list;
  EXPECT_NE(list.find("\"run/train_log.csv\""), std::string::npos) << list;
  EXPECT_EQ(list.find("link.txt"), std::string::npos) << list;
}

TEST_F(Folders, ListingLeavesOutSymlinksThatPointOutside) {
  // A rollout outside the data folder, 12345 bytes long, reached by a symlink with a listed
  // extension: neither the link's name nor the size of what it points to may appear.
  write(root / "elsewhere.rollout", std::string(12345, 'x'));
  fs::create_symlink(root / "elsewhere.rollout", root / "data" / "outside.rollout");
  fs::create_symlink(root / "data" / "a b.rollout", root / "data" / "run" / "inside.rollout");
  const std::string list = unirelo::viewer::list_data_dir(o.data_dir);
  EXPECT_EQ(list.find("outside.rollout"), std::string::npos) << list;
  EXPECT_EQ(list.find("12345"), std::string::npos) << list;
  EXPECT_NE(list.find("\"run/inside.rollout\""), std::string::npos) << list;  // a link within the folder stays
  EXPECT_EQ(resolve_target(o, "/data/outside.rollout").status, 403);
  EXPECT_EQ(resolve_target(o, "/data/run/inside.rollout").status, 200);
}

int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Reads what the server sends on `fd` until it closes the connection or `limit` passes.
std::string read_until_closed(int fd, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  std::string out;
  char buf[65536];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    pollfd p{fd, POLLIN, 0};
    if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) return out + "<timed out>";
    const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
    if (k <= 0) return out;
    out.append(buf, static_cast<std::size_t>(k));
  }
}

std::string body_of(const std::string& response) {
  const std::size_t at = response.find("\r\n\r\n");
  return at == std::string::npos ? "" : response.substr(at + 4);
}

/// One request on a fresh connection; the whole answer, read until the server closes (at most 10 s).
std::string http_get(int port, const std::string& request) {
  const int fd = connect_to(port);
  if (fd < 0) return "connect failed";
  ::send(fd, request.data(), request.size(), 0);
  std::string out = read_until_closed(fd, std::chrono::seconds(10));
  ::close(fd);
  return out;
}

TEST_F(Folders, ServesOverHttpAndReportsAPortInUse) {
  unirelo::viewer::Server server(o);
  ASSERT_GT(server.port(), 0);
  EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/");
  std::thread t([&] { server.serve(); });
  const int port = server.port();
  std::string r = http_get(port, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK", 0), 0u) << r;
  EXPECT_NE(r.find("text/html"), std::string::npos);
  EXPECT_NE(r.find("<html>viewer</html>"), std::string::npos);
  r = http_get(port, "GET /data/run/train_log.csv HTTP/1.0\r\n\r\n");
  EXPECT_NE(r.find("iteration,reward"), std::string::npos) << r;
  r = http_get(port, "GET /../secret.txt HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 403", 0), 0u) << r;
  EXPECT_EQ(body_of(r), "forbidden: outside the served folders\n");
  r = http_get(port, "GET /data/link.txt HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 403", 0), 0u) << r;
  r = http_get(port, "GET /nothing HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 404", 0), 0u) << r;
  EXPECT_EQ(body_of(r), "not found: /nothing\n");
  r = http_get(port, "POST / HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 405", 0), 0u) << r;
  EXPECT_EQ(body_of(r), "only GET and HEAD\n");
  r = http_get(port, "HEAD /app.js HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200", 0), 0u) << r;
  EXPECT_EQ(r.find("console.log"), std::string::npos) << "HEAD must not send a body";
  r = http_get(port, "GET /api/files HTTP/1.0\r\n\r\n");
  EXPECT_NE(r.find("a b.rollout"), std::string::npos) << r;

  ServeOptions same = o;
  same.port = port;
  try {
    unirelo::viewer::Server second(same);
    ADD_FAILURE() << "a second server bound the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("already in use"), std::string::npos) << e.what();
  }
  server.stop();
  t.join();
}

TEST_F(Folders, StartupErrorsAreClear) {
  ServeOptions bad = o;
  bad.site_dir = (root / "nosite").string();
  try {
    unirelo::viewer::Server s(bad);
    ADD_FAILURE() << "started without a built page";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not built"), std::string::npos) << e.what();
  }
  bad = o;
  bad.data_dir = (root / "nodata").string();
  try {
    unirelo::viewer::Server s(bad);
    ADD_FAILURE() << "started without a data folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a directory"), std::string::npos) << e.what();
  }
  bad = o;
  bad.host = "localhost-ish";
  EXPECT_THROW(unirelo::viewer::Server s(bad), std::runtime_error);
}

TEST_F(Folders, BindsLoopbackByDefaultAndWarnsOtherwise) {
  EXPECT_EQ(ServeOptions{}.host, "127.0.0.1");
  ServeOptions d;  // every default but the folders and the port
  d.site_dir = o.site_dir;
  d.data_dir = o.data_dir;
  d.port = 0;
  unirelo::viewer::Server server(d);
  EXPECT_EQ(server.bound_address(), "127.0.0.1:" + std::to_string(server.port()));
  using unirelo::viewer::exposure_warning;
  EXPECT_EQ(exposure_warning("127.0.0.1", "rec"), "");
  EXPECT_EQ(exposure_warning("127.3.2.1", "rec"), "");
  EXPECT_EQ(exposure_warning("0.0.0.0", "rec"),
            "warning: --host 0.0.0.0 is not a loopback address, so other machines can connect; the viewer has no "
            "authentication: anyone who can connect can read every file under \"rec\" and the viewer page. Use the "
            "default --host 127.0.0.1 and an SSH port forward instead.");
  EXPECT_NE(exposure_warning("192.168.1.7", "rec").find("no authentication"), std::string::npos);
  ServeOptions bad = d;
  bad.limits.workers = 0;
  try {
    unirelo::viewer::Server s(bad);
    ADD_FAILURE() << "started with no worker";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("workers in [1, 4096]"), std::string::npos) << e.what();
  }
}

TEST_F(Folders, StreamsFilesAndEnforcesRequestLimits) {
  // A 3 MiB file comes back whole and exact (streamed in pieces); ranges work.
  std::string big(3 << 20, '\0');
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>('a' + (i * 7919) % 26);
  write(root / "data" / "big.rollout", big);
  unirelo::viewer::Server server(o);
  std::thread t([&] { server.serve(); });
  const int port = server.port();
  std::string r = http_get(port, "GET /data/big.rollout HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK", 0), 0u) << r.substr(0, 200);
  EXPECT_NE(r.find("Content-Length: 3145728"), std::string::npos) << r.substr(0, 300);
  EXPECT_TRUE(body_of(r) == big) << "body of " << body_of(r).size() << " bytes";
  r = http_get(port, "GET /data/big.rollout HTTP/1.1\r\nHost: x\r\nRange: bytes=10-19\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 206", 0), 0u) << r.substr(0, 200);
  EXPECT_EQ(body_of(r), big.substr(10, 10));
  // Request line + headers beyond 16 KiB: 400, and the server goes on.
  r = http_get(port, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'y') + "\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 400", 0), 0u) << r.substr(0, 200);
  EXPECT_EQ(body_of(r), "bad request\n");
  r = http_get(port, "GET /" + std::string(9000, 'a') + " HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 414", 0), 0u) << r.substr(0, 200);
  EXPECT_EQ(body_of(r), "request target too long\n");
  r = http_get(port, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK", 0), 0u) << r.substr(0, 200);
  server.stop();
  t.join();
}

TEST_F(Folders, AFullQueueIsAnsweredAtOnceWith503) {
  o.limits.workers = 1;
  o.limits.queue = 1;
  unirelo::viewer::Server server(o);
  std::thread t([&] { server.serve(); });
  const int busy = connect_to(server.port());  // holds the only worker (sends nothing)
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int queued = connect_to(server.port());  // waits in the queue
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto t0 = std::chrono::steady_clock::now();
  const int third = connect_to(server.port());
  ASSERT_GE(third, 0);
  const std::string r = read_until_closed(third, std::chrono::milliseconds(3000));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.rfind("HTTP/1.1 503 Service Unavailable", 0), 0u) << r;
  EXPECT_EQ(body_of(r), "busy: too many connections, try again\n");
  EXPECT_LT(s, 1.0);
  for (int fd : {busy, queued, third}) ::close(fd);
  server.stop();
  t.join();
}

// The "done when": 64 clients trickling one header byte every 4 s, one client that sends
// half a request and stalls, one that asks for a large file and reads none of it, and then 200
// concurrent connections: every one of the 200 is answered, each trickler is cut at the 10 s total
// deadline (not kept alive by its bytes), and SIGINT then stops the server at once while new
// tricklers hold connections.
TEST_F(Folders, KeepsServingThroughTricklersStalledClientsAnd200ConnectionsAndStopsOnSigint) {
  write(root / "data" / "large.rollout", std::string(8 << 20, 'z'));
  unirelo::viewer::Server server(o);  // the default limits: 128 workers, 10 s per request
  const int port = server.port();
  auto serving = std::async(std::launch::async, [&] { unirelo::viewer::serve_until_interrupted(server); });
  // Up (and the signal handlers installed) once it answers.
  ASSERT_EQ(http_get(port, "GET / HTTP/1.0\r\n\r\n").rfind("HTTP/1.1 200", 0), 0u);

  using Clock = std::chrono::steady_clock;
  const std::string request = "GET /app.js HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  struct Trickler {
    int fd;
    Clock::time_point opened;
    std::size_t sent = 0;
    double closed_after = -1;  // seconds from connect to the server closing the connection
  };
  auto start_tricklers = [&](int n) {
    std::vector<Trickler> v;
    for (int i = 0; i < n; ++i) {
      const int fd = connect_to(port);
      EXPECT_GE(fd, 0);
      if (fd >= 0) v.push_back({fd, Clock::now()});
    }
    return v;
  };
  // Sends every trickler its next byte every 4 s and notes when the server hangs up; bounded.
  auto trickle = [&](std::vector<Trickler>& v, double for_s) {
    const auto end = Clock::now() + std::chrono::milliseconds(static_cast<int>(for_s * 1000));
    while (Clock::now() < end) {
      bool open = false;
      for (auto& c : v) {
        if (c.closed_after >= 0) continue;
        const double age = std::chrono::duration<double>(Clock::now() - c.opened).count();
        char b;
        const ssize_t k = ::recv(c.fd, &b, 1, MSG_DONTWAIT);
        if (k == 0 || (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK) || k > 0) {
          c.closed_after = age;  // closed (or answered: it must not be before the request is complete)
          continue;
        }
        open = true;
        if (age >= 4.0 * static_cast<double>(c.sent) && c.sent < request.size()) {
          if (::send(c.fd, request.data() + c.sent, 1, MSG_NOSIGNAL) == 1) ++c.sent;
        }
      }
      if (!open) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  };

  std::vector<Trickler> tricklers = start_tricklers(64);
  const int half = connect_to(port);
  ASSERT_GE(half, 0);
  ASSERT_EQ(::send(half, "GET /app.js HTTP/1.1\r\nHo", 25, MSG_NOSIGNAL), 25);
  const int nonreader = connect_to(port);
  ASSERT_GE(nonreader, 0);
  int small = 4096;  // a small receive buffer, so the server's writes block on it
  ::setsockopt(nonreader, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  const std::string big_request = "GET /data/large.rollout HTTP/1.1\r\nHost: x\r\n\r\n";
  ASSERT_EQ(::send(nonreader, big_request.data(), big_request.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(big_request.size()));
  trickle(tricklers, 1.0);

  // 200 connections at once, each one request; all answered, all within a few seconds.
  const auto t200 = Clock::now();
  std::vector<int> fds;
  for (int i = 0; i < 200; ++i) {
    const int fd = connect_to(port);
    ASSERT_GE(fd, 0) << "connection " << i;
    ASSERT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL), static_cast<ssize_t>(request.size()));
    fds.push_back(fd);
  }
  int answered = 0;
  for (int fd : fds) {
    const std::string r = read_until_closed(fd, std::chrono::milliseconds(5000));
    if (r.rfind("HTTP/1.1 200 OK", 0) == 0 && body_of(r) == "console.log(1)") ++answered;
    ::close(fd);
  }
  const double s200 = std::chrono::duration<double>(Clock::now() - t200).count();
  EXPECT_EQ(answered, 200);
  EXPECT_LT(s200, 5.0);
  std::cout << "200 concurrent connections answered in " << s200 << " s while 64 clients trickle\n";

  // The tricklers have sent 1-3 bytes each; each byte does not extend the 10 s deadline.
  trickle(tricklers, 13.0);
  int cut = 0;
  for (const auto& c : tricklers) {
    if (c.closed_after >= 9.5 && c.closed_after <= 11.5) ++cut;
    else ADD_FAILURE() << "a trickler was closed after " << c.closed_after << " s (sent " << c.sent << " bytes)";
    ::close(c.fd);
  }
  EXPECT_EQ(cut, 64);
  const std::string half_answer = read_until_closed(half, std::chrono::milliseconds(100));
  EXPECT_EQ(half_answer.rfind("HTTP/1.1 400 Bad Request", 0), 0u) << "the half request is cut too: " << half_answer;
  ::close(half);
  ::close(nonreader);
  // Still serving.
  EXPECT_EQ(http_get(port, "GET / HTTP/1.0\r\n\r\n").rfind("HTTP/1.1 200", 0), 0u);

  // SIGINT while 64 new tricklers hold connections: serve returns at once.
  tricklers = start_tricklers(64);
  trickle(tricklers, 0.5);
  const auto t_int = Clock::now();
  ASSERT_EQ(::raise(SIGINT), 0);  // the handler installed by serve_until_interrupted stops the server
  const bool stopped = serving.wait_for(std::chrono::seconds(3)) == std::future_status::ready;
  const double s_int = std::chrono::duration<double>(Clock::now() - t_int).count();
  if (!stopped) server.stop();
  EXPECT_TRUE(stopped) << "still serving 3 s after SIGINT";
  EXPECT_LT(s_int, 1.0);
  std::cout << "stopped " << s_int * 1000 << " ms after SIGINT with 64 tricklers connected\n";
  for (const auto& c : tricklers) {
    EXPECT_EQ(read_until_closed(c.fd, std::chrono::milliseconds(500)), "") << "a trickler is still connected";
    ::close(c.fd);
  }
  EXPECT_EQ(connect_to(port), -1) << "the port still accepts connections after SIGINT";
}

}  // namespace
