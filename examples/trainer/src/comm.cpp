// comm.cpp — the serial communicator, rank seeds and the config comparison (see trainer/comm.hpp).
// Builds without MPI also get make_comm here; with MPI, comm_mpi.cpp defines it.
#include "trainer/comm.hpp"

#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

#include "unirelo/random.hpp"

namespace trainer {

void SerialComm::abort(int code) { std::_Exit(code); }

std::uint64_t rank_seed(std::uint64_t seed, int rank) noexcept {
  if (rank == 0) return seed;
  // The (rank + 1)-th output of SplitMix64(seed).
  return unirelo::splitmix64_mix(seed + unirelo::kSplitMix64Gamma * (static_cast<std::uint64_t>(rank) + 1));
}

std::string config_difference(const std::string& mine, const std::string& root) {
  std::istringstream a(mine), b(root);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la)), gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) return "";
    if (ga && gb && la == lb) continue;
    const std::string& line = ga ? la : lb;
    const auto colon = line.find(": ");
    const std::string key = colon == std::string::npos ? line : line.substr(0, colon);
    auto value = [&key](bool got, const std::string& l) {
      if (!got) return std::string("<absent>");
      return l.rfind(key + ": ", 0) == 0 ? l.substr(key.size() + 2) : l;
    };
    return "key '" + key + "': '" + value(ga, la) + "' here but '" + value(gb, lb) + "' on rank 0";
  }
}

double watchdog_seconds() {
  const char* v = std::getenv("UNIRELO_WATCHDOG_S");
  if (v == nullptr || *v == '\0') return 60.0;
  char* end = nullptr;
  const double s = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(s >= 0)) throw std::runtime_error(std::string("UNIRELO_WATCHDOG_S='") + v + "' is not a number of seconds >= 0");
  return s;
}

#ifndef UNIRELO_TRAINER_HAS_MPI
bool mpi_available() noexcept { return false; }
std::unique_ptr<Comm> make_comm(int*, char***) { return std::make_unique<SerialComm>(); }
#endif

}  // namespace trainer
