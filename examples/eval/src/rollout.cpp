// rollout.cpp — the rollout file format (eval/rollout.hpp): writer and validating reader.
#include "eval/rollout.hpp"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace unirelo::eval {
namespace {

static_assert(sizeof(float) == 4, "rollout files store IEEE float32");
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "rollout files are little-endian; this writer assumes a little-endian host"
#endif

constexpr std::size_t kPrefix = kRolloutMagicSize + 8;  // magic, version, header length

void put_u32(std::string& out, std::uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  out.append(b, 4);
}

std::uint32_t get_u32(const std::string& in, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, in.data() + at, 4);
  return v;
}

template <typename T>
void put_array(std::string& out, const std::vector<T>& v) {
  if (v.empty()) return;
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

template <typename T>
void get_array(const std::string& in, std::size_t& at, std::size_t count, std::vector<T>& v) {
  v.resize(count);
  if (count) std::memcpy(v.data(), in.data() + at, count * sizeof(T));
  at += count * sizeof(T);
}

[[noreturn]] void fail(const std::string& name, const std::string& why) {
  throw std::runtime_error(name + ": " + why);
}

}  // namespace

int Rollout::channel(const std::string& name) const {
  for (std::size_t c = 0; c < channels.size(); ++c)
    if (channels[c] == name) return static_cast<int>(c);
  throw std::out_of_range("rollout has no channel \"" + name + "\"");
}

void Rollout::push_frame(const std::vector<float>& values, std::uint32_t contact_bits) {
  if (values.size() != channels.size())
    throw std::invalid_argument("rollout frame has " + std::to_string(values.size()) + " values for " +
                                std::to_string(channels.size()) + " channels");
  if (channel_major && frames > 0) throw std::logic_error("rollout: push_frame after finish()");
  channel_major = false;
  data.insert(data.end(), values.begin(), values.end());
  contacts.push_back(contact_bits);
  ++frames;
}

void Rollout::finish() {
  if (channel_major) return;
  const std::size_t C = channels.size(), N = static_cast<std::size_t>(frames);
  std::vector<float> cm(C * N);
  for (std::size_t k = 0; k < N; ++k)
    for (std::size_t c = 0; c < C; ++c) cm[c * N + k] = data[k * C + c];
  data.swap(cm);
  channel_major = true;
}

std::string rollout_bytes(Rollout r) {
  r.finish();
  const std::size_t C = r.channels.size(), N = static_cast<std::size_t>(r.frames);
  if (r.data.size() != C * N || r.contacts.size() != N)
    throw std::runtime_error("rollout: " + std::to_string(r.data.size()) + " values and " +
                             std::to_string(r.contacts.size()) + " contact words for " + std::to_string(C) +
                             " channels × " + std::to_string(N) + " frames");
  if (r.heightfield.size() != static_cast<std::size_t>(r.hf_nx) * static_cast<std::size_t>(r.hf_ny))
    throw std::runtime_error("rollout: heightfield has " + std::to_string(r.heightfield.size()) + " values for " +
                             std::to_string(r.hf_nx) + " × " + std::to_string(r.hf_ny));
  nlohmann::json& h = r.header;
  h["format"] = "unirelo-rollout";
  h["version"] = kRolloutVersion;
  h["body"] = {{"frames", r.frames},
               {"channels", r.channels},
               {"contacts", "uint32 per frame"},
               {"heightfield", {{"nx", r.hf_nx}, {"ny", r.hf_ny}}}};
  // NaN / inf are not JSON: the header carries them as null (dump would throw otherwise).
  std::string json = h.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  while (json.size() % 4 != 0) json.push_back(' ');

  std::string out;
  out.reserve(kPrefix + json.size() + 4 * (r.data.size() + r.contacts.size() + r.heightfield.size()));
  out.append(kRolloutMagic, kRolloutMagicSize);
  put_u32(out, kRolloutVersion);
  put_u32(out, static_cast<std::uint32_t>(json.size()));
  out += json;
  put_array(out, r.data);
  put_array(out, r.contacts);
  put_array(out, r.heightfield);
  return out;
}

void write_rollout(const std::string& path, Rollout r) {
  const std::string bytes = rollout_bytes(std::move(r));
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot write rollout file " + path);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw std::runtime_error("error writing rollout file " + path);
}

Rollout parse_rollout(const std::string& bytes, const std::string& name) {
  if (bytes.size() < kPrefix || bytes.compare(0, kRolloutMagicSize, kRolloutMagic, kRolloutMagicSize) != 0)
    fail(name, "not a unirelo rollout file (it does not start with \"unirelo-rollout\")");
  const std::uint32_t version = get_u32(bytes, kRolloutMagicSize);
  if (version != kRolloutVersion)
    fail(name, "rollout format version " + std::to_string(version) + ", this reader knows version " +
                   std::to_string(kRolloutVersion));
  const std::size_t H = get_u32(bytes, kRolloutMagicSize + 4);
  if (H % 4 != 0 || kPrefix + H > bytes.size())
    fail(name, "truncated or corrupt header (header length " + std::to_string(H) + ", file " +
                   std::to_string(bytes.size()) + " bytes)");
  Rollout r;
  try {
    r.header = nlohmann::json::parse(bytes.begin() + static_cast<std::ptrdiff_t>(kPrefix),
                                     bytes.begin() + static_cast<std::ptrdiff_t>(kPrefix + H));
    const auto& body = r.header.at("body");
    r.frames = body.at("frames").get<int>();
    r.channels = body.at("channels").get<std::vector<std::string>>();
    r.hf_nx = body.at("heightfield").at("nx").get<int>();
    r.hf_ny = body.at("heightfield").at("ny").get<int>();
  } catch (const nlohmann::json::exception& e) {
    fail(name, std::string("bad JSON header: ") + e.what());
  }
  if (r.frames < 0 || r.hf_nx < 0 || r.hf_ny < 0 || r.channels.empty())
    fail(name, "bad body description (frames " + std::to_string(r.frames) + ", " +
                   std::to_string(r.channels.size()) + " channels, heightfield " + std::to_string(r.hf_nx) + " × " +
                   std::to_string(r.hf_ny) + ")");
  const std::size_t N = static_cast<std::size_t>(r.frames), C = r.channels.size();
  const std::size_t hf = static_cast<std::size_t>(r.hf_nx) * static_cast<std::size_t>(r.hf_ny);
  const std::size_t expected = 4 * (C * N + N + hf);
  const std::size_t have = bytes.size() - kPrefix - H;
  if (have < expected)
    fail(name, "truncated: the header announces " + std::to_string(N) + " frames × " + std::to_string(C) +
                   " channels (" + std::to_string(expected) + " body bytes), the file holds " + std::to_string(have));
  if (have > expected)
    fail(name, std::to_string(have - expected) + " unexpected bytes after the body (" + std::to_string(expected) +
                   " expected)");
  std::size_t at = kPrefix + H;
  get_array(bytes, at, C * N, r.data);
  get_array(bytes, at, N, r.contacts);
  get_array(bytes, at, hf, r.heightfield);
  r.channel_major = true;
  return r;
}

Rollout read_rollout(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open rollout file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_rollout(ss.str(), path);
}

}  // namespace unirelo::eval
