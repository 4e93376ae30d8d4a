// fuzz_view_target.cpp — libFuzzer harness: `unirelo view`'s request target → file mapping
// (viewer::resolve_target, examples/viewer/src/paths.cpp; the HTTP parsing before it is
// cpp-httplib's). On a small tree with a secret next to the served folders and symlinks pointing
// in and out, whatever it serves must lie inside the page or data folder and never be the secret.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "viewer/server.hpp"

namespace {

namespace fs = std::filesystem;

struct Tree {
  fs::path root, site, data, secret;
  unirelo::viewer::ServeOptions o;
  Tree() {
    root = fs::temp_directory_path() / ("fuzz_view_target_" + std::to_string(::getpid()));
    fs::remove_all(root);
    site = root / "site";
    data = root / "data";
    fs::create_directories(site / "model");
    fs::create_directories(data / "run");
    secret = root / "secret.txt";
    for (const fs::path& p : {site / "index.html", site / "app.js", site / "model" / "g1.urdf", data / "run" / "a.rollout",
                              data / "index.json", secret})
      std::ofstream(p) << p.filename().string();
    fs::create_symlink(secret, data / "out.rollout");
    fs::create_symlink(root, data / "up");
    fs::create_symlink(data / "run" / "a.rollout", data / "in.rollout");
    o.site_dir = site.string();
    o.data_dir = data.string();
    site = fs::canonical(site);
    data = fs::canonical(data);
    secret = fs::canonical(secret);
  }
  ~Tree() { fs::remove_all(root); }
  static bool inside(const fs::path& dir, const fs::path& p) {
    const std::string d = dir.string() + "/", s = p.string();
    return s.compare(0, d.size(), d) == 0;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Tree tree;
  if (size > 8192) return 0;  // httplib refuses a longer URI (414) before it gets here
  const std::string target(reinterpret_cast<const char*>(data), size);
  const unirelo::viewer::Resolved r = unirelo::viewer::resolve_target(tree.o, target);
  if (r.status != 200 && r.status != 400 && r.status != 403 && r.status != 404) __builtin_trap();
  if (r.status == 200 && !r.listing) {
    std::error_code ec;
    const fs::path real = fs::canonical(r.path, ec);
    if (ec || real != fs::path(r.path) || real == tree.secret ||
        !(Tree::inside(tree.site, real) || Tree::inside(tree.data, real)))
      __builtin_trap();
  }
  return 0;
}
