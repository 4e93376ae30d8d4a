// rollout.cpp — the rollout file format (eval/rollout.hpp): writer and validating reader.
#include "eval/rollout.hpp"

#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <limits>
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

namespace {

/// Checks the 24-byte prefix (`prefix` holds the file's first min(24, size) bytes) and returns the
/// JSON header's length H, known to fit in the file.
std::size_t header_length(const std::string& prefix, std::uint64_t size, const std::string& name) {
  if (prefix.size() < kPrefix || prefix.compare(0, kRolloutMagicSize, kRolloutMagic, kRolloutMagicSize) != 0)
    fail(name, "not a unirelo rollout file (it does not start with \"unirelo-rollout\")");
  const std::uint32_t version = get_u32(prefix, kRolloutMagicSize);
  if (version != kRolloutVersion)
    fail(name, "rollout format version " + std::to_string(version) + ", this reader knows version " +
                   std::to_string(kRolloutVersion));
  const std::uint64_t H = get_u32(prefix, kRolloutMagicSize + 4);
  if (H % 4 != 0 || H > size - kPrefix)
    fail(name, "truncated or corrupt header (header length " + std::to_string(H) + ", file " + std::to_string(size) +
                   " bytes)");
  return static_cast<std::size_t>(H);
}

/// body.<field> of the header as an int in [0, 2^31 - 1]; anything else (a float, a string, a
/// negative or larger number) is an error naming the field and its value.
int body_count(const nlohmann::json& j, const std::string& field, const std::string& name) {
  const std::int64_t kMax = std::numeric_limits<int>::max();
  if (!j.is_number_integer() || (j.is_number_unsigned() ? j.get<std::uint64_t>() > static_cast<std::uint64_t>(kMax)
                                                        : (j.get<std::int64_t>() < 0 || j.get<std::int64_t>() > kMax)))
    fail(name, "header field body." + field + " is " + j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                   ", expected an integer in [0, 2147483647]");
  return j.get<int>();
}

/// a · b + c, or false when it does not fit in 64 bits.
bool mul_add(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t& out) {
  return !__builtin_mul_overflow(a, b, &out) && !__builtin_add_overflow(out, c, &out);
}

/// Parses the JSON header and checks the body it describes against `body_bytes`, the bytes the file
/// holds after the header, before anything is allocated for the body.
Rollout parse_header(const char* json, std::size_t H, std::uint64_t body_bytes, const std::string& name) {
  Rollout r;
  try {
    r.header = nlohmann::json::parse(json, json + H);
    const auto& body = r.header.at("body");
    r.frames = body_count(body.at("frames"), "frames", name);
    r.channels = body.at("channels").get<std::vector<std::string>>();
    r.hf_nx = body_count(body.at("heightfield").at("nx"), "heightfield.nx", name);
    r.hf_ny = body_count(body.at("heightfield").at("ny"), "heightfield.ny", name);
  } catch (const nlohmann::json::exception& e) {
    fail(name, std::string("bad JSON header: ") + e.what());
  }
  if (r.channels.empty()) fail(name, "header field body.channels is empty, expected at least one channel name");
  const std::uint64_t N = static_cast<std::uint64_t>(r.frames), C = r.channels.size();
  // float32 values: C · N channel data, N contact words, nx · ny heights; 4 bytes each. Computed
  // with overflow checks: a wrapped size could otherwise match a small file.
  std::uint64_t words = 0, expected = 0;
  if (!mul_add(static_cast<std::uint64_t>(r.hf_nx), static_cast<std::uint64_t>(r.hf_ny), N, words) ||
      !mul_add(C, N, words, words) || !mul_add(4, words, 0, expected))
    fail(name, "the header describes a body larger than 2^64 bytes (body.frames " + std::to_string(N) + " × " +
                   std::to_string(C) + " body.channels, body.heightfield.nx " + std::to_string(r.hf_nx) +
                   " × body.heightfield.ny " + std::to_string(r.hf_ny) + "); the file holds " +
                   std::to_string(body_bytes) + " bytes after the header");
  if (body_bytes < expected)
    fail(name, "truncated: the header announces " + std::to_string(N) + " frames × " + std::to_string(C) +
                   " channels (" + std::to_string(expected) + " body bytes), the file holds " +
                   std::to_string(body_bytes));
  if (body_bytes > expected)
    fail(name, std::to_string(body_bytes - expected) + " unexpected bytes after the body (" +
                   std::to_string(expected) + " expected)");
  r.channel_major = true;
  return r;
}

}  // namespace

Rollout parse_rollout(const std::string& bytes, const std::string& name) {
  const std::size_t H = header_length(bytes.substr(0, kPrefix), bytes.size(), name);
  Rollout r = parse_header(bytes.data() + kPrefix, H, bytes.size() - kPrefix - H, name);
  std::size_t at = kPrefix + H;
  get_array(bytes, at, r.channels.size() * static_cast<std::size_t>(r.frames), r.data);
  get_array(bytes, at, static_cast<std::size_t>(r.frames), r.contacts);
  get_array(bytes, at, static_cast<std::size_t>(r.hf_nx) * static_cast<std::size_t>(r.hf_ny), r.heightfield);
  return r;
}

namespace {

template <typename T>
void read_array(std::ifstream& f, std::size_t count, std::vector<T>& v, const std::string& path) {
  v.resize(count);
  if (count && !f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(count * sizeof(T))))
    fail(path, "truncated while reading the body (the file changed while it was read?)");
}

}  // namespace

Rollout read_rollout(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error(path + ": cannot open rollout file");
  if (!S_ISREG(st.st_mode))
    fail(path, "not a regular file (a directory, FIFO or device cannot be a rollout file)");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open rollout file");
  const std::uint64_t size = static_cast<std::uint64_t>(st.st_size);
  // The prefix and the JSON header first; the body is sized from them and checked against the file
  // size before it is allocated, then read straight into its arrays (one copy in memory).
  std::string head(kPrefix, '\0');
  f.read(head.data(), static_cast<std::streamsize>(kPrefix));
  head.resize(static_cast<std::size_t>(f.gcount()));
  const std::size_t H = header_length(head, size, path);
  std::string json(H, '\0');
  if (H && !f.read(json.data(), static_cast<std::streamsize>(H)))
    fail(path, "truncated or corrupt header (the file changed while it was read?)");
  Rollout r = parse_header(json.data(), H, size - kPrefix - H, path);
  read_array(f, r.channels.size() * static_cast<std::size_t>(r.frames), r.data, path);
  read_array(f, static_cast<std::size_t>(r.frames), r.contacts, path);
  read_array(f, static_cast<std::size_t>(r.hf_nx) * static_cast<std::size_t>(r.hf_ny), r.heightfield, path);
  return r;
}

}  // namespace unirelo::eval
