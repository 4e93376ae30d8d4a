// comm_mpi.cpp — the MPI communicator (see trainer/comm.hpp): one duplicate of MPI_COMM_WORLD per
// channel, so the PPO thread and the discriminator thread never share a communicator; sums by
// MPI_Allreduce in place, byte gathers by MPI_Allgather (sizes) + MPI_Allgatherv. Errors stay
// MPI_ERRORS_ARE_FATAL: a failed collective (for instance a peer that died) ends the whole job
// instead of hanging. A third duplicate carries the hang watchdog's heartbeats (start_watchdog).
// Built only when CMake finds MPI.
// Only MPI's C API (no deprecated C++ bindings, whatever the build flags).
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>

#include <array>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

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
    MPI_Comm_dup(MPI_COMM_WORLD, &heartbeat_);
  }
  ~MpiComm() override {
    stop_watchdog();
    for (auto& c : comm_) MPI_Comm_free(&c);
    MPI_Comm_free(&heartbeat_);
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
    Inside inside(*this);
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
    Inside inside(*this);
    long long len = rank_ == 0 ? static_cast<long long>(mine.size()) : 0;
    MPI_Bcast(&len, 1, MPI_LONG_LONG, 0, comm_[channel]);
    std::string out = rank_ == 0 ? mine : std::string(static_cast<std::size_t>(len), '\0');
    MPI_Bcast(out.data(), checked_count(out.size()), MPI_CHAR, 0, comm_[channel]);
    account(channel, t0, sizeof(long long) + out.size());
    return out;
  }

  void start_watchdog(double timeout_s) override {
    if (timeout_s <= 0 || size_ < 2 || watchdog_.joinable()) return;
    if (!concurrent_) {
      if (rank_ == 0)
        std::fprintf(stderr, "[unirelo] note: no hang watchdog (this MPI does not provide MPI_THREAD_MULTIPLE)\n");
      return;
    }
    stop_ = false;
    watchdog_ = std::thread([this, timeout_s] { watch(timeout_s); });
  }

  void stop_watchdog() override {
    if (!watchdog_.joinable()) return;
    stop_ = true;
    watchdog_.join();
  }

  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);  // MPI_Abort does not return; this keeps [[noreturn]] honest
  }

 private:
  /// Marks the rank as waiting in a collective for its lifetime (the heartbeat says so).
  struct Inside {
    explicit Inside(MpiComm& c) : c_(c) { c_.in_collective_.fetch_add(1); }
    ~Inside() { c_.in_collective_.fetch_sub(1); }
    Inside(const Inside&) = delete;
    Inside& operator=(const Inside&) = delete;
    MpiComm& c_;
  };

  static constexpr int kHeartbeatTag = 7;
  static constexpr unsigned long long kDone = ~0ull;  ///< a heartbeat's progress field: "this rank is done"
  using Beat = std::array<unsigned long long, 2>;     ///< (progress, waiting in a collective)

  /// The watchdog thread: once a second a heartbeat to every other rank (skipped while the last
  /// one to that rank is still in flight), every heartbeat received noted, then the verdict.
  void watch(double timeout_s) {
    const auto K = static_cast<std::size_t>(size_);
    std::vector<Beat> in(K), out(K);
    std::vector<MPI_Request> recv(K, MPI_REQUEST_NULL), send(K, MPI_REQUEST_NULL);
    std::vector<Clock::time_point> heard(K, Clock::now()), moved(K, Clock::now());
    std::vector<unsigned long long> last(K, kDone - 1);
    std::vector<char> done(K, 0), waiting(K, 0);
    auto post = [&](std::size_t p) {
      MPI_Irecv(in[p].data(), 2, MPI_UNSIGNED_LONG_LONG, static_cast<int>(p), kHeartbeatTag, heartbeat_, &recv[p]);
    };
    for (std::size_t p = 0; p < K; ++p)
      if (static_cast<int>(p) != rank_) post(p);
    while (!stop_.load()) {
      for (int k = 0; k < 10 && !stop_.load(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (stop_.load()) break;
      const Beat mine = {progress(), in_collective_.load() > 0 ? 1ull : 0ull};
      const auto now = Clock::now();
      for (std::size_t p = 0; p < K; ++p) {
        if (static_cast<int>(p) == rank_) continue;
        int flag = 0;
        if (send[p] != MPI_REQUEST_NULL) MPI_Test(&send[p], &flag, MPI_STATUS_IGNORE);
        if (send[p] == MPI_REQUEST_NULL) {
          out[p] = mine;
          MPI_Isend(out[p].data(), 2, MPI_UNSIGNED_LONG_LONG, static_cast<int>(p), kHeartbeatTag, heartbeat_, &send[p]);
        }
        while (!done[p]) {
          flag = 0;
          MPI_Test(&recv[p], &flag, MPI_STATUS_IGNORE);
          if (!flag) break;
          heard[p] = now;
          if (in[p][0] == kDone) {
            done[p] = 1;
            break;
          }
          if (in[p][0] != last[p]) moved[p] = now;
          last[p] = in[p][0];
          waiting[p] = static_cast<char>(in[p][1] != 0);
          post(p);
        }
      }
      std::string verdict;
      for (std::size_t p = 0; p < K; ++p) {
        if (static_cast<int>(p) == rank_ || done[p]) continue;
        const double silent = std::chrono::duration<double>(now - heard[p]).count();
        const double still = std::chrono::duration<double>(now - moved[p]).count();
        char buf[200];
        if (silent > timeout_s)
          std::snprintf(buf, sizeof buf, "rank %zu sent no heartbeat for %.0f s (stopped, or its process or node is gone)",
                        p, silent);
        else if (still > timeout_s && !waiting[p])
          std::snprintf(buf, sizeof buf, "rank %zu made no progress for %.0f s outside any collective (hung)", p, still);
        else
          continue;
        verdict += (verdict.empty() ? "" : "; ") + std::string(buf);
      }
      if (!verdict.empty()) {
        std::fprintf(stderr, "\nunirelo: hang watchdog on rank %d of %d: %s (timeout %.0f s, UNIRELO_WATCHDOG_S); "
                             "ending the job\n", rank_, size_, verdict.c_str(), timeout_s);
        std::fflush(stderr);
        MPI_Abort(MPI_COMM_WORLD, 3);
      }
    }
    // Done: tell the others, then let go of the requests (a late heartbeat is dropped at finalize).
    static const Beat bye = {kDone, 0};
    for (std::size_t p = 0; p < K; ++p) {
      if (static_cast<int>(p) == rank_) continue;
      if (send[p] != MPI_REQUEST_NULL) MPI_Request_free(&send[p]);
      MPI_Request r = MPI_REQUEST_NULL;
      MPI_Isend(bye.data(), 2, MPI_UNSIGNED_LONG_LONG, static_cast<int>(p), kHeartbeatTag, heartbeat_, &r);
      MPI_Request_free(&r);
      if (recv[p] != MPI_REQUEST_NULL) {
        MPI_Cancel(&recv[p]);
        MPI_Wait(&recv[p], MPI_STATUS_IGNORE);
      }
    }
  }

  void reduce(void* data, std::size_t n, MPI_Datatype type, std::size_t elem, int channel) {
    const auto t0 = Clock::now();
    Inside inside(*this);
    MPI_Allreduce(MPI_IN_PLACE, data, checked_count(n), type, MPI_SUM, comm_[channel]);
    account(channel, t0, n * elem);
  }
  void account(int channel, Clock::time_point t0, std::size_t bytes) {
    auto& s = stats_[channel];
    s.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    s.bytes += bytes;
    s.calls += 1;
    mark_progress();
  }

  int rank_ = 0, size_ = 1;
  bool concurrent_ = false;
  MPI_Comm comm_[kChannels] = {MPI_COMM_NULL, MPI_COMM_NULL};
  MPI_Comm heartbeat_ = MPI_COMM_NULL;
  std::thread watchdog_;
  std::atomic<bool> stop_{false};
};

}  // namespace

bool mpi_available() noexcept { return true; }

std::unique_ptr<Comm> make_comm(int* argc, char*** argv) {
  if (!launched_by_mpi()) return std::make_unique<SerialComm>();
  return std::make_unique<MpiComm>(argc, argv);
}

}  // namespace trainer
