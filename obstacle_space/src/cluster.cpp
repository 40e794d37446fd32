#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/files.hpp>
#include <obspace/obstacle_space/parallel.hpp>

#include <bit>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace obspace {
namespace {

namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little, "records are little-endian");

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

std::string pack(const std::vector<std::pair<int, std::string>>& records) {
  RecordWriter w;
  w.u64(records.size());
  for (const auto& [job, record] : records)
    w.u64(static_cast<std::uint64_t>(job)).str(record);
  return w.take();
}

}  // namespace

const Cluster& orLocal(const std::shared_ptr<const Cluster>& cluster) {
  static const LocalCluster local;
  return cluster ? *cluster : local;
}

std::vector<std::string> gatherWork(const Cluster& cluster,
                                    const std::function<std::string()>& work, bool everyone) {
  std::string mine;
  std::exception_ptr error;
  std::uint64_t kind = 0;  // 0: fine, 1: InvalidInput, 2: any other error
  std::string message;
  try {
    mine = work();
  } catch (const InvalidInput& e) {
    error = std::current_exception();
    kind = 1;
    message = e.what();
  } catch (const std::exception& e) {
    error = std::current_exception();
    kind = 2;
    message = e.what();
  } catch (...) {
    error = std::current_exception();
    kind = 2;
    message = "unknown error";
  }
  // Everyone learns whether anyone failed before results are exchanged.
  RecordWriter status;
  status.u64(kind).str(message);
  const std::vector<std::string> all = cluster.allgather(status.take());
  for (std::size_t r = 0; r < all.size(); ++r) {
    RecordReader s(all[r]);
    const std::uint64_t k = s.u64();
    if (k == 0)
      continue;
    if (error)
      std::rethrow_exception(error);
    const std::string what =
        "rank " + std::to_string(r) + " of " + std::to_string(all.size()) + " failed: " + s.str();
    if (k == 1)
      throw InvalidInput(what);
    throw std::runtime_error(what);
  }
  return everyone ? cluster.allgather(mine) : cluster.gather(mine);
}

std::vector<std::string> runSharded(int jobs, const Workers& workers,
                                    const std::function<std::string(int)>& fn,
                                    const Sharding& sharding, const std::string& key, bool everyone,
                                    const std::function<int(int)>& group) {
  const Cluster& cluster = orLocal(sharding.cluster);
  const int size = cluster.size();
  const int fault = sharding.fail_job;  // a drill: docs/scale.md
  auto work = [&]() {
    std::vector<int> mine;
    for (int j = 0; j < jobs; ++j) {
      if ((group ? group(j) : j) % size == cluster.rank())
        mine.push_back(j);
    }
    std::unique_ptr<Checkpoint> checkpoint;
    std::map<int, std::string> done;
    if (!sharding.checkpoint.empty()) {
      if (sharding.key.empty())
        throw InvalidInput("a checkpointed run needs a key naming its configuration");
      checkpoint = std::make_unique<Checkpoint>(sharding.checkpoint, key, cluster.rank());
      done = checkpoint->load();
    }
    std::vector<std::pair<int, std::string>> records(mine.size());
    parallelFor(static_cast<int>(mine.size()), workers, [&](int k) {
      const int j = mine[static_cast<std::size_t>(k)];
      records[static_cast<std::size_t>(k)].first = j;
      if (const auto it = done.find(j); it != done.end()) {
        records[static_cast<std::size_t>(k)].second = it->second;
        return;
      }
      if (j == fault)
        throw std::runtime_error("job " + std::to_string(j) + " failed (fault drill, fail_job)");
      std::string record = fn(j);
      if (checkpoint)
        checkpoint->append(j, record);
      records[static_cast<std::size_t>(k)].second = std::move(record);
    });
    return pack(records);
  };
  const std::vector<std::string> parts = gatherWork(cluster, work, everyone);
  if (parts.empty())
    return {};
  std::vector<std::string> out(static_cast<std::size_t>(jobs));
  for (const std::string& part : parts) {
    RecordReader r(part);
    const std::uint64_t n = r.u64();
    for (std::uint64_t k = 0; k < n; ++k) {
      const std::uint64_t j = r.u64();
      if (j >= out.size())
        throw std::runtime_error("runSharded: a record of job " + std::to_string(j) +
                                 " outside the run");
      out[j] = r.str();
    }
  }
  return out;
}

RecordWriter& RecordWriter::f64(double v) {
  char b[8];
  std::memcpy(b, &v, 8);
  bytes_.append(b, 8);
  return *this;
}

RecordWriter& RecordWriter::u64(std::uint64_t v) {
  char b[8];
  std::memcpy(b, &v, 8);
  bytes_.append(b, 8);
  return *this;
}

RecordWriter& RecordWriter::str(const std::string& s) {
  u64(s.size());
  bytes_ += s;
  return *this;
}

RecordWriter& RecordWriter::f64s(std::span<const double> v) {
  u64(v.size());
  if (!v.empty())
    bytes_.append(reinterpret_cast<const char*>(v.data()), 8 * v.size());
  return *this;
}

double RecordReader::f64() {
  need(8);
  double v;
  std::memcpy(&v, bytes_.data() + at_, 8);
  at_ += 8;
  return v;
}

std::uint64_t RecordReader::u64() {
  need(8);
  std::uint64_t v;
  std::memcpy(&v, bytes_.data() + at_, 8);
  at_ += 8;
  return v;
}

std::string RecordReader::str() {
  const std::uint64_t n = u64();
  need(n);
  std::string s = bytes_.substr(at_, n);
  at_ += n;
  return s;
}

std::vector<double> RecordReader::f64s() {
  const std::uint64_t n = u64();
  if (n > remaining() / 8)
    throw std::runtime_error("record: shorter than its length says");
  std::vector<double> v(n);
  if (n > 0)
    std::memcpy(v.data(), bytes_.data() + at_, 8 * n);
  at_ += 8 * n;
  return v;
}

void RecordReader::need(std::uint64_t n) const {
  if (n > remaining())
    throw std::runtime_error("record: shorter than its length says");
}

}  // namespace obspace
