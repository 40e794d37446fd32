#pragma once
/// \file
/// Runs spread over processes (docs/scale.md). A Cluster is the set of processes one run spans:
/// this process alone by default, MPI ranks when the app is launched by mpirun or srun. The
/// library never starts MPI itself: the app supplies the Cluster, so obspace's libraries do not
/// link MPI and a one-process run takes the same code path with a cluster of one.
///
/// Sharded work runs through the job engine (jobs.hpp): job j (a task, an instance, a planning
/// run) belongs to process owner(j) % size(), never to whichever process is free, and every
/// random stream is keyed by the job index, so results do not depend on the process count.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace obspace {

/// The processes of one run. Every member function is collective (called by all processes in
/// the same order) except rank() and size().
class Cluster {
 public:
  virtual ~Cluster() = default;
  virtual int rank() const = 0;  ///< this process, in [0, size())
  virtual int size() const = 0;  ///< processes in the run (>= 1)
  bool root() const { return rank() == 0; }
  /// Every process passes its bytes; process 0 gets every process's bytes in rank order, the
  /// others an empty vector.
  virtual std::vector<std::string> gather(const std::string& mine) const = 0;
  /// Every process gets every process's bytes in rank order.
  virtual std::vector<std::string> allgather(const std::string& mine) const = 0;
  /// Element-wise sum over processes, in place; every process gets the same values.
  virtual void allreduceSum(std::span<double> values) const = 0;
};

/// This process alone (rank 0 of 1).
class LocalCluster final : public Cluster {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<std::string> gather(const std::string& mine) const override { return {mine}; }
  std::vector<std::string> allgather(const std::string& mine) const override { return {mine}; }
  void allreduceSum(std::span<double>) const override {}
};

/// The cluster a configuration names, or this process alone when it names none.
const Cluster& orLocal(const std::shared_ptr<const Cluster>& cluster);

/// How a configuration's jobs spread over processes; part of each command's config struct.
struct Sharding {
  std::shared_ptr<const Cluster> cluster;  ///< null: this process alone
  /// A directory for per-shard checkpoints (empty: none). Each process appends the record of
  /// every job it finishes to its own file there, named by a hash of the run's key; a rerun of
  /// the same run (any process count) reads every file of that key and skips the jobs already
  /// done. Other runs' files in the directory are left alone; the files stay after the run.
  std::string checkpoint;
  /// What identifies the run's results (the app passes every option that changes them and the
  /// input files' sizes and times); required with a checkpoint.
  std::string key;
  /// A fault drill (docs/scale.md): job fail_job throws instead of running, unless a checkpoint
  /// holds it; -1: none. The app sets it from OBSPACE_FAIL_JOB; the library reads no environment.
  int fail_job = -1;
};

/// Collective: runs `work` on every process, then gathers what each returned (to process 0, or
/// to all with `everyone`). When `work` threw on any process, every process throws: the
/// exception itself where it was raised, elsewhere an error naming the failing rank and its
/// message (InvalidInput stays InvalidInput), so no process waits forever and none goes on
/// with results that are not all there.
std::vector<std::string> gatherWork(const Cluster& cluster,
                                    const std::function<std::string()>& work, bool everyone);

/// Little-endian packing of the records sharded jobs exchange.
class RecordWriter {
 public:
  RecordWriter& f64(double v);
  RecordWriter& u64(std::uint64_t v);
  RecordWriter& str(const std::string& s);
  RecordWriter& f64s(std::span<const double> v);
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads what a RecordWriter wrote, in the same order; throws std::runtime_error when the
/// record is shorter than asked.
class RecordReader {
 public:
  explicit RecordReader(const std::string& bytes) : bytes_(bytes) {}
  double f64();
  std::uint64_t u64();
  std::string str();
  std::vector<double> f64s();
  bool done() const { return at_ == bytes_.size(); }
  std::size_t position() const { return at_; }
  std::size_t remaining() const { return bytes_.size() - at_; }

 private:
  void need(std::uint64_t n) const;
  const std::string& bytes_;
  std::size_t at_ = 0;
};

}  // namespace obspace
