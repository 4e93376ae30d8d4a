// trainer/comm.hpp — the data-parallel communicator (DD-PPO scheme): K ranks each step their own
// envs and the trainer merges, through this interface, what must be identical on every rank
// (gradients, observation-normalizer moments, finished-episode outcomes, log figures). A serial
// implementation (one rank, every call the identity) and an MPI one (comm_mpi.cpp, built when CMake
// finds MPI). Torch-free and MPI-free: MPI's headers stay in comm_mpi.cpp.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace trainer {

/// Cost counters of one channel: wall seconds inside collectives, payload bytes sent, calls.
struct CommStats {
  double seconds = 0;
  std::uint64_t bytes = 0;
  std::uint64_t calls = 0;
};

/// An error every rank raises together (same inputs, same decision), so the job may end with a
/// plain non-zero exit instead of an abort. Only rank 0 prints it.
class CollectiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Collectives over the ranks of one training job. Every rank calls the same collectives in the same
/// order with the same sizes (the trainer guarantees it: no collective sits behind a rank-local
/// branch). Channel 0 belongs to the thread that runs the rollout and the PPO update, channel 1 to
/// the discriminator thread; the two may be used concurrently when concurrent_channels() is true.
class Comm {
 public:
  static constexpr int kChannels = 2;
  virtual ~Comm() = default;

  [[nodiscard]] virtual int rank() const noexcept = 0;
  [[nodiscard]] virtual int size() const noexcept = 0;
  /// "serial" or "mpi".
  [[nodiscard]] virtual const char* name() const noexcept = 0;
  /// True when channels 0 and 1 may run collectives at the same time (MPI_THREAD_MULTIPLE).
  [[nodiscard]] virtual bool concurrent_channels() const noexcept { return true; }

  /// Element-wise sum over ranks, in place; every rank receives the same bits.
  virtual void sum(double* data, std::size_t n, int channel = 0) = 0;
  virtual void sum(float* data, std::size_t n, int channel = 0) = 0;
  /// Every rank's bytes, in rank order (sizes may differ).
  [[nodiscard]] virtual std::vector<std::string> gather_all(const std::string& mine, int channel = 0) = 0;
  /// Rank 0's bytes on every rank (`mine` is ignored elsewhere).
  [[nodiscard]] virtual std::string broadcast(const std::string& mine, int channel = 0) = 0;
  /// Ends every rank of the job with `code` (MPI_Abort); never returns.
  [[noreturn]] virtual void abort(int code) = 0;

  [[nodiscard]] const CommStats& stats(int channel) const { return stats_[static_cast<std::size_t>(channel)]; }

  /// Marks that this rank is working (the trainer calls it every control step; every collective
  /// marks it too). Cheap: one relaxed atomic increment. The hang watchdog's evidence of progress.
  void mark_progress() noexcept { progress_.fetch_add(1, std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t progress() const noexcept { return progress_.load(std::memory_order_relaxed); }

  /// Starts the hang watchdog (MPI: a thread that exchanges heartbeats with every other rank once
  /// a second on a communicator of its own). A rank that sends no heartbeat for `timeout_s` seconds
  /// (stopped, or its process or node gone), or whose progress() stands still for `timeout_s`
  /// while it is not waiting in a collective (hung), is named on stderr by every rank that notices:
  ///   "unirelo: hang watchdog on rank 0 of 2: rank 1 sent no heartbeat for 61 s (...)"
  /// and the job ends through abort(3). `timeout_s` <= 0, one rank, or an MPI without
  /// MPI_THREAD_MULTIPLE: no watchdog. Serial: no-op.
  virtual void start_watchdog(double timeout_s) { (void)timeout_s; }
  /// Stops the watchdog and tells the other ranks this one is done (no-op when none runs). Call
  /// before a rank's work ends while others still run (rank 0's final evaluation, say).
  virtual void stop_watchdog() {}

 protected:
  CommStats stats_[kChannels];
  std::atomic<std::uint64_t> progress_{0};
  std::atomic<int> in_collective_{0};  ///< collectives this rank is inside now (both channels)
};

/// The hang watchdog's timeout: UNIRELO_WATCHDOG_S when set (0 turns it off), else 60 s.
[[nodiscard]] double watchdog_seconds();

/// One process: rank 0 of 1, every collective the identity.
class SerialComm final : public Comm {
 public:
  [[nodiscard]] int rank() const noexcept override { return 0; }
  [[nodiscard]] int size() const noexcept override { return 1; }
  [[nodiscard]] const char* name() const noexcept override { return "serial"; }
  void sum(double*, std::size_t, int) override {}
  void sum(float*, std::size_t, int) override {}
  [[nodiscard]] std::vector<std::string> gather_all(const std::string& mine, int) override { return {mine}; }
  [[nodiscard]] std::string broadcast(const std::string& mine, int) override { return mine; }
  [[noreturn]] void abort(int code) override;
};

/// True when this build has the MPI communicator (CMake found MPI and UNIRELO_WITH_MPI is ON).
[[nodiscard]] bool mpi_available() noexcept;

/// The process's communicator: MPI when this build has it and the process was started by an MPI
/// launcher (mpirun/mpiexec, or srun with PMI/PMIx: detected from their environment variables),
/// otherwise serial — an MPI build run without mpirun is a plain single process. Call once, before
/// any other thread starts; the MPI one finalizes MPI when destroyed.
/// @throws std::runtime_error if MPI initialization fails.
[[nodiscard]] std::unique_ptr<Comm> make_comm(int* argc, char*** argv);

/// The seed of rank `rank`'s envs and streams: `seed` itself for rank 0 (so rank 0 of K, and a
/// single process, use the serial run's seeds), a SplitMix64 mix of (seed, rank) otherwise.
[[nodiscard]] std::uint64_t rank_seed(std::uint64_t seed, int rank) noexcept;

/// First line (a "key: value" of to_yaml) where two config texts differ, as "key 'k': 'a' vs 'b'";
/// empty when equal.
[[nodiscard]] std::string config_difference(const std::string& mine, const std::string& root);

}  // namespace trainer
