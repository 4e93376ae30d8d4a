// server_test.cpp — `unirelo view`'s file server: what a URL maps to (path traversal refused, also
// percent-encoded and through symlinks), live requests over a socket, and the start-up errors
// (port in use, page not built, data folder missing).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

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

std::string http_get(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return "connect failed";
  }
  ::send(fd, request.data(), request.size(), 0);
  std::string out;
  char buf[4096];
  ssize_t k;
  while ((k = ::recv(fd, buf, sizeof buf, 0)) > 0) out.append(buf, static_cast<std::size_t>(k));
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
  EXPECT_EQ(r.rfind("HTTP/1.0 200 OK", 0), 0u) << r;
  EXPECT_NE(r.find("text/html"), std::string::npos);
  EXPECT_NE(r.find("<html>viewer</html>"), std::string::npos);
  r = http_get(port, "GET /data/run/train_log.csv HTTP/1.0\r\n\r\n");
  EXPECT_NE(r.find("iteration,reward"), std::string::npos) << r;
  r = http_get(port, "GET /../secret.txt HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.0 403", 0), 0u) << r;
  EXPECT_EQ(r.find("do not serve"), std::string::npos);
  r = http_get(port, "GET /data/link.txt HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.0 403", 0), 0u) << r;
  r = http_get(port, "GET /nothing HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.0 404", 0), 0u) << r;
  r = http_get(port, "POST / HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.0 405", 0), 0u) << r;
  r = http_get(port, "HEAD /app.js HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.0 200", 0), 0u) << r;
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

}  // namespace
