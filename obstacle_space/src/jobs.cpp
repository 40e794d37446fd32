#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/files.hpp>
#include <obspace/obstacle_space/jobs.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

namespace obspace {
namespace {

namespace fs = std::filesystem;

constexpr char kCheckpointMagic[8] = {'O', 'B', 'S', 'S', 'H', 'R', 'D', '1'};

std::string hex(std::uint64_t v) {
  std::ostringstream s;
  s << std::hex << v;
  return s.str();
}

// Per-shard checkpoint files of one run: <dir>/<hash of key>.<rank>.shard, each a magic, the
// key, then (job, record, checksum) entries appended as jobs finish. A torn last entry (a
// process killed mid-write) is ignored on reading.
class Checkpoint {
 public:
  Checkpoint(const std::string& dir, const std::string& key, int rank)
      : dir_(dir), key_(key), stem_(hex(fnv1a(key))) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (!fs::is_directory(dir_))
      throw InvalidInput(dir + ": the checkpoint directory cannot be created");
    path_ = (fs::path(dir_) / (stem_ + "." + std::to_string(rank) + ".shard")).string();
  }

  // Every finished job recorded by any process of any earlier attempt of this run.
  std::map<int, std::string> load() const {
    std::map<int, std::string> done;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (!e.is_regular_file() || name.rfind(stem_ + ".", 0) != 0 || !name.ends_with(".shard"))
        continue;
      std::ifstream in(e.path(), std::ios::binary);
      std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      readInto(bytes, e.path().string(), done);
    }
    return done;
  }

  void append(int job, const std::string& record) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!out_.is_open()) {
      const bool fresh = !fs::exists(path_);
      out_.open(path_, std::ios::binary | std::ios::app);
      if (!out_)
        throw InvalidInput(path_ + ": the checkpoint cannot be written");
      if (fresh)
        out_ << std::string(kCheckpointMagic, 8) << RecordWriter().str(key_).take();
    }
    RecordWriter w;
    w.u64(static_cast<std::uint64_t>(job)).str(record);
    std::string entry = w.take();
    entry += RecordWriter().u64(fnv1a(entry)).take();
    if (!(out_ << entry) || !out_.flush())
      throw InvalidInput(path_ + ": the checkpoint cannot be written");
  }

 private:
  void readInto(const std::string& bytes, const std::string& where,
                std::map<int, std::string>& done) const {
    if (bytes.size() < 8 || std::memcmp(bytes.data(), kCheckpointMagic, 8) != 0)
      throw InvalidInput(where + ": not an obspace shard checkpoint");
    const std::string body = bytes.substr(8);
    RecordReader r(body);
    try {
      if (r.str() != key_)
        throw InvalidInput(where + ": a checkpoint of another run (its key differs)");
    } catch (const std::runtime_error&) {
      return;  // torn while the key was written: nothing recorded yet
    }
    while (!r.done()) {
      const std::size_t start = r.position();
      try {
        const auto job = static_cast<int>(r.u64());
        std::string record = r.str();
        const std::uint64_t sum = r.u64();
        if (sum != fnv1a(std::string_view(body).substr(start, r.position() - start - 8)))
          return;  // damaged: the entries from here on are redone
        done.emplace(job, std::move(record));
      } catch (const std::runtime_error&) {
        return;  // a torn last entry
      }
    }
  }

  std::string dir_, key_, stem_, path_;
  std::mutex mutex_;
  std::ofstream out_;
};

// This process's records, with their jobs, as gatherWork carries them.
std::string pack(const std::vector<std::pair<int, std::string>>& records) {
  RecordWriter w;
  w.u64(records.size());
  for (const auto& [job, record] : records)
    w.u64(static_cast<std::uint64_t>(job)).str(record);
  return w.take();
}

// Every process's packed records in job order; a job no process recorded is an error.
std::vector<std::string> unpack(const JobTable& table, const std::vector<std::string>& parts) {
  std::vector<std::string> out(static_cast<std::size_t>(table.jobs));
  std::vector<char> seen(out.size(), 0);
  for (const std::string& part : parts) {
    RecordReader r(part);
    for (std::uint64_t n = r.u64(); n > 0; --n) {
      const std::uint64_t j = r.u64();
      if (j >= out.size())
        throw std::runtime_error(table.name + ": a record of job " + std::to_string(j) +
                                 " outside the table");
      out[j] = r.str();
      seen[j] = 1;
    }
  }
  if (const auto it = std::find(seen.begin(), seen.end(), 0); it != seen.end())
    throw std::runtime_error(table.name + ": no process recorded job " +
                             std::to_string(it - seen.begin()));
  return out;
}

// Says "<name>: <done>/<owned> <unit>, <s> s" every owned / table.reports jobs and at the last.
class JobProgress {
 public:
  JobProgress(const JobTable& table, int owned, const ProgressLine& say)
      : table_(table),
        owned_(owned),
        say_(say),
        every_(table.reports > 0 ? std::max(1, owned / table.reports) : 0),
        start_(std::chrono::steady_clock::now()) {}

  void finished() {
    const int n = ++done_;
    if (!say_ || every_ == 0 || (n % every_ != 0 && n != owned_))
      return;
    const auto s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_);
    const std::lock_guard<std::mutex> lock(mutex_);
    say_(table_.name + ": " + std::to_string(n) + "/" + std::to_string(owned_) + " " + table_.unit +
         ", " + std::to_string(static_cast<int>(s.count())) + " s");
  }

 private:
  const JobTable& table_;
  const int owned_;
  const ProgressLine& say_;
  const int every_;
  const std::chrono::steady_clock::time_point start_;
  std::atomic<int> done_{0};
  std::mutex mutex_;
};

// This process's checkpoint of the table (null without sharding.checkpoint) and what it holds.
std::unique_ptr<Checkpoint> openCheckpoint(const JobTable& table, const Sharding& sharding,
                                           int rank, std::map<int, std::string>& done) {
  if (sharding.checkpoint.empty())
    return nullptr;
  if (sharding.key.empty())
    throw InvalidInput("a checkpointed run needs a key naming its configuration");
  auto checkpoint =
      std::make_unique<Checkpoint>(sharding.checkpoint, table.checkpointKey(sharding.key), rank);
  done = checkpoint->load();
  return checkpoint;
}

}  // namespace

std::vector<int> JobTable::owned(const Cluster& cluster) const {
  std::vector<int> mine;
  for (int j = 0; j < jobs; ++j) {
    if (owner.owns(cluster, j))
      mine.push_back(j);
  }
  return mine;
}

std::string JobTable::checkpointKey(const std::string& key) const {
  return name + " " + key;
}

std::vector<std::string> runJobBytes(const JobTable& table, const Workers& workers,
                                     const Sharding& sharding, const ProgressLine& progress,
                                     const std::function<std::string(int)>& fn) {
  const Cluster& cluster = orLocal(sharding.cluster);
  return gatherJobBytes(table, cluster, [&] {
    const std::vector<int> mine = table.owned(cluster);
    std::map<int, std::string> done;
    const std::unique_ptr<Checkpoint> checkpoint =
        openCheckpoint(table, sharding, cluster.rank(), done);
    JobProgress report(table, static_cast<int>(mine.size()), progress);
    std::vector<std::pair<int, std::string>> records(mine.size());
    parallelFor(static_cast<int>(mine.size()), workers, [&](int k) {
      auto& [j, record] = records[static_cast<std::size_t>(k)];
      j = mine[static_cast<std::size_t>(k)];
      if (const auto it = done.find(j); it != done.end()) {
        record = it->second;
      } else {
        if (j == sharding.fail_job)  // a drill: docs/scale.md
          throw std::runtime_error("job " + std::to_string(j) + " failed (fault drill, fail_job)");
        record = fn(j);
        if (checkpoint)
          checkpoint->append(j, record);
      }
      report.finished();
    });
    return records;
  });
}

std::vector<std::string> gatherJobBytes(
    const JobTable& table, const Cluster& cluster,
    const std::function<std::vector<std::pair<int, std::string>>()>& work) {
  const std::vector<std::string> parts = gatherWork(
      cluster, [&] { return pack(work()); }, table.everyone);
  return parts.empty() ? std::vector<std::string>{} : unpack(table, parts);
}

}  // namespace obspace
