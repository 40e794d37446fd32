#pragma once
/// \file
/// The one engine for sharded jobs (docs/scale.md). A pipeline (evaluate, certify, certify-track,
/// the dataset builder, training's validation, the scene runner) describes its work as a JobTable:
/// how many jobs, which process owns each, what a job's record is and how it travels, what its
/// checkpoint is called and what its progress lines say. runJobs runs the table; the pipeline
/// keeps only its stage functions: what one job computes and how the records fold into a result.
///
/// Ownership is by index alone (JobOwner), every random stream is keyed by the job, and records
/// come back in job order, so results do not depend on the number of processes or threads.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/parallel.hpp>

namespace obspace {

/// What long work says on stderr, a line at a time (the app prints; the library never does).
using ProgressLine = std::function<void(const std::string&)>;

/// How a record type travels between processes and into checkpoints. By default through the
/// type's own `void write(RecordWriter&) const` and `static T read(RecordReader&)`; specialise
/// for a type that has neither.
template <class T>
struct RecordCodec {
  static void write(RecordWriter& w, const T& v) { v.write(w); }
  static T read(RecordReader& r) { return T::read(r); }
};

/// A vector of doubles: the records of evaluate, certify and certify-track.
template <>
struct RecordCodec<std::vector<double>> {
  static void write(RecordWriter& w, const std::vector<double>& v) { w.f64s(v); }
  static std::vector<double> read(RecordReader& r) { return r.f64s(); }
};

/// Which process owns job j: owner(j) % processes == rank. `group` maps a job to its owner
/// group (jobs of one group share a process, e.g. the tasks of one instance); empty: the job
/// itself. The rule is written here once; no pipeline tests ownership itself.
struct JobOwner {
  std::function<int(int)> group;
  int groupOf(int job) const { return group ? group(job) : job; }
  bool owns(const Cluster& cluster, int job) const {
    return groupOf(job) % cluster.size() == cluster.rank();
  }
};

/// One pipeline's jobs.
struct JobTable {
  /// Names the work: the checkpoint key is name + " " + Sharding::key, and progress lines start
  /// with it ("evaluate/tasks: 40/200 tasks, 12 s").
  std::string name;
  int jobs = 0;    ///< jobs 0 .. jobs-1
  JobOwner owner;  ///< default: job j on process j % processes
  /// Every process gets every record (default: process 0 alone; the others get none).
  bool everyone = false;
  std::string unit = "jobs";  ///< what a job is, in progress lines
  int reports = 20;           ///< progress lines over the run (0: none); the last job always says

  /// The jobs this process owns, in increasing order.
  std::vector<int> owned(const Cluster& cluster) const;
  /// The checkpoint key of a run with sharding `key`.
  std::string checkpointKey(const std::string& key) const;
};

/// Collective, on bytes: runs fn(j) for every job this process owns on `workers` and returns
/// the records in job order (all of them on every process with table.everyone, else on process 0
/// alone; the others get an empty vector). A failing job fails the call on every process as
/// gatherWork says. With sharding.checkpoint, finished jobs are appended to this process's
/// checkpoint file under table.checkpointKey(sharding.key) and a rerun (any process count) takes
/// them from there; sharding.fail_job makes that job throw (a fault drill). Progress lines count
/// this process's finished jobs.
std::vector<std::string> runJobBytes(const JobTable& table, const Workers& workers,
                                     const Sharding& sharding, const ProgressLine& progress,
                                     const std::function<std::string(int)>& fn);

/// Collective, on bytes, for jobs run by code the engine does not drive (OMPL's benchmark runs the
/// scene runner's plans): `work` runs this process's jobs and returns their (job, record) pairs;
/// the records come back in job order as runJobBytes says. A job's record missing on every
/// process is an error.
std::vector<std::string> gatherJobBytes(
    const JobTable& table, const Cluster& cluster,
    const std::function<std::vector<std::pair<int, std::string>>()>& work);

/// The record of job `job` decoded; throws naming the table when the bytes do not hold exactly one.
template <class Record>
Record decodeRecord(const JobTable& table, int job, const std::string& bytes) {
  RecordReader r(bytes);
  Record out = RecordCodec<Record>::read(r);
  if (!r.done())
    throw std::runtime_error(table.name + ": the record of job " + std::to_string(job) +
                             " is longer than its type");
  return out;
}

template <class Record>
std::string encodeRecord(const Record& record) {
  RecordWriter w;
  RecordCodec<Record>::write(w, record);
  return w.take();
}

/// Every job's record decoded, in job order.
template <class Record>
std::vector<Record> decodeRecords(const JobTable& table, const std::vector<std::string>& bytes) {
  std::vector<Record> out;
  out.reserve(bytes.size());
  for (std::size_t j = 0; j < bytes.size(); ++j)
    out.push_back(decodeRecord<Record>(table, static_cast<int>(j), bytes[j]));
  return out;
}

/// runJobBytes with typed records.
template <class Record>
std::vector<Record> runJobs(const JobTable& table, const Workers& workers, const Sharding& sharding,
                            const ProgressLine& progress, const std::function<Record(int)>& fn) {
  const std::vector<std::string> bytes =
      runJobBytes(table, workers, sharding, progress, [&](int j) { return encodeRecord(fn(j)); });
  return decodeRecords<Record>(table, bytes);
}

/// gatherJobBytes with typed records.
template <class Record>
std::vector<Record> gatherJobs(const JobTable& table, const Cluster& cluster,
                               const std::function<std::vector<std::pair<int, Record>>()>& work) {
  const std::vector<std::string> bytes = gatherJobBytes(table, cluster, [&] {
    std::vector<std::pair<int, std::string>> mine;
    for (const auto& [job, record] : work())
      mine.emplace_back(job, encodeRecord(record));
    return mine;
  });
  return decodeRecords<Record>(table, bytes);
}

}  // namespace obspace
