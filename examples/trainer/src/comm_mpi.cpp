// comm_mpi.cpp — the MPI communicator (see trainer/comm.hpp): one duplicate of MPI_COMM_WORLD per
// channel, so the PPO thread and the discriminator thread never share a communicator; sums by
// MPI_Allreduce in place, byte gathers by MPI_Allgather (sizes) + MPI_Allgatherv. Errors stay
// MPI_ERRORS_ARE_FATAL: a failed collective (for instance a peer that died) ends the whole job
// instead of hanging. Built only when CMake finds MPI.
// Only MPI's C API (no deprecated C++ bindings, whatever the build flags).
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>

#include <chrono>
#include <climits>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "trainer/comm.hpp"

namespace trainer {
namespace {

using Clock = std::chrono::steady_clock;

/// Started by an MPI launcher? mpirun/mpiexec (Open MPI), PMIx or PMI (srun, MPICH's hydra).
/// UNIRELO_MPI=0 forces a serial run, UNIRELO_MPI=1 initializes MPI regardless (singleton).
bool launched_by_mpi() {
  if (const char* f = std::getenv("UNIRELO_MPI")) return std::string(f) != "0";
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

int checked_count(std::size_t n) {
  if (n > static_cast<std::size_t>(INT_MAX)) throw std::runtime_error("MPI message of " + std::to_string(n) + " elements");
  return static_cast<int>(n);
}

class MpiComm final : public Comm {
 public:
  MpiComm(int* argc, char*** argv) {
    int provided = MPI_THREAD_SINGLE;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_MULTIPLE, &provided) != MPI_SUCCESS)
      throw std::runtime_error("MPI_Init_thread failed");
    concurrent_ = provided >= MPI_THREAD_MULTIPLE;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    for (auto& c : comm_) MPI_Comm_dup(MPI_COMM_WORLD, &c);
  }
  ~MpiComm() override {
    for (auto& c : comm_) MPI_Comm_free(&c);
    MPI_Finalize();
  }
  MpiComm(const MpiComm&) = delete;
  MpiComm& operator=(const MpiComm&) = delete;

  [[nodiscard]] int rank() const noexcept override { return rank_; }
  [[nodiscard]] int size() const noexcept override { return size_; }
  [[nodiscard]] const char* name() const noexcept override { return "mpi"; }
  [[nodiscard]] bool concurrent_channels() const noexcept override { return concurrent_; }

  void sum(double* data, std::size_t n, int channel) override { reduce(data, n, MPI_DOUBLE, sizeof(double), channel); }
  void sum(float* data, std::size_t n, int channel) override { reduce(data, n, MPI_FLOAT, sizeof(float), channel); }

  [[nodiscard]] std::vector<std::string> gather_all(const std::string& mine, int channel) override {
    const auto t0 = Clock::now();
    long long len = static_cast<long long>(mine.size());
    std::vector<long long> lens(static_cast<std::size_t>(size_));
    MPI_Allgather(&len, 1, MPI_LONG_LONG, lens.data(), 1, MPI_LONG_LONG, comm_[channel]);
    std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
    std::size_t total = 0;
    for (int r = 0; r < size_; ++r) {
      displs[static_cast<std::size_t>(r)] = checked_count(total);
      counts[static_cast<std::size_t>(r)] = checked_count(static_cast<std::size_t>(lens[static_cast<std::size_t>(r)]));
      total += static_cast<std::size_t>(lens[static_cast<std::size_t>(r)]);
    }
    std::string all(total, '\0');
    MPI_Allgatherv(mine.data(), checked_count(mine.size()), MPI_CHAR, all.data(), counts.data(), displs.data(), MPI_CHAR,
                   comm_[channel]);
    std::vector<std::string> out;
    for (int r = 0; r < size_; ++r)
      out.push_back(all.substr(static_cast<std::size_t>(displs[static_cast<std::size_t>(r)]),
                               static_cast<std::size_t>(counts[static_cast<std::size_t>(r)])));
    account(channel, t0, sizeof(long long) + mine.size());
    return out;
  }

  [[nodiscard]] std::string broadcast(const std::string& mine, int channel) override {
    const auto t0 = Clock::now();
    long long len = rank_ == 0 ? static_cast<long long>(mine.size()) : 0;
    MPI_Bcast(&len, 1, MPI_LONG_LONG, 0, comm_[channel]);
    std::string out = rank_ == 0 ? mine : std::string(static_cast<std::size_t>(len), '\0');
    MPI_Bcast(out.data(), checked_count(out.size()), MPI_CHAR, 0, comm_[channel]);
    account(channel, t0, sizeof(long long) + out.size());
    return out;
  }

  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);  // MPI_Abort does not return; this keeps [[noreturn]] honest
  }

 private:
  void reduce(void* data, std::size_t n, MPI_Datatype type, std::size_t elem, int channel) {
    const auto t0 = Clock::now();
    MPI_Allreduce(MPI_IN_PLACE, data, checked_count(n), type, MPI_SUM, comm_[channel]);
    account(channel, t0, n * elem);
  }
  void account(int channel, Clock::time_point t0, std::size_t bytes) {
    auto& s = stats_[channel];
    s.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    s.bytes += bytes;
    s.calls += 1;
  }

  int rank_ = 0, size_ = 1;
  bool concurrent_ = false;
  MPI_Comm comm_[kChannels] = {MPI_COMM_NULL, MPI_COMM_NULL};
};

}  // namespace

bool mpi_available() noexcept { return true; }

std::unique_ptr<Comm> make_comm(int* argc, char*** argv) {
  if (!launched_by_mpi()) return std::make_unique<SerialComm>();
  return std::make_unique<MpiComm>(argc, argv);
}

}  // namespace trainer
