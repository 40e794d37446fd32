// The job engine (jobs.hpp): records in job order whatever the process count, jobs on their
// owners only, checkpoints that resume on another process count, failures on every process,
// progress, and gathered records that must all be there. Processes are simulated by threads
// (ThreadCluster), so the collectives run for real without MPI.

#include <atomic>
#include <barrier>
#include <filesystem>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/jobs.hpp>

#include <unistd.h>

namespace obspace {
namespace {

// `size` processes as threads; every collective meets at a barrier.
class ThreadCluster final : public Cluster {
 public:
  struct Shared {
    explicit Shared(int n) : size(n), meet(n), slots(static_cast<std::size_t>(n)) {}
    int size;
    std::barrier<> meet;
    std::vector<std::string> slots;
  };
  ThreadCluster(std::shared_ptr<Shared> shared, int rank)
      : shared_(std::move(shared)), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return shared_->size; }
  std::vector<std::string> allgather(const std::string& mine) const override {
    shared_->slots[static_cast<std::size_t>(rank_)] = mine;
    shared_->meet.arrive_and_wait();
    std::vector<std::string> all = shared_->slots;
    shared_->meet.arrive_and_wait();
    return all;
  }
  std::vector<std::string> gather(const std::string& mine) const override {
    std::vector<std::string> all = allgather(mine);
    return rank_ == 0 ? all : std::vector<std::string>{};
  }
  void allreduceSum(std::span<double> values) const override {
    const std::vector<std::string> all =
        allgather(RecordWriter().f64s(std::vector<double>(values.begin(), values.end())).take());
    std::fill(values.begin(), values.end(), 0.0);
    for (const std::string& bytes : all) {
      RecordReader r(bytes);
      const std::vector<double> v = r.f64s();
      for (std::size_t k = 0; k < values.size(); ++k)
        values[k] += v[k];
    }
  }

 private:
  std::shared_ptr<Shared> shared_;
  int rank_;
};

// What one simulated process returned or threw.
template <class T>
struct Outcome {
  T value{};
  std::string error;  // empty: none
};

// Runs f(cluster) on `ranks` simulated processes at once.
template <class T, class F>
std::vector<Outcome<T>> onRanks(int ranks, F f) {
  auto shared = std::make_shared<ThreadCluster::Shared>(ranks);
  std::vector<Outcome<T>> out(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      try {
        out[static_cast<std::size_t>(r)].value = f(std::make_shared<ThreadCluster>(shared, r));
      } catch (const std::exception& e) {
        out[static_cast<std::size_t>(r)].error = e.what();
      }
    });
  }
  for (std::thread& t : threads)
    t.join();
  return out;
}

using Records = std::vector<std::vector<double>>;

JobTable table(const std::string& name, int jobs) {
  JobTable t;
  t.name = name;
  t.jobs = jobs;
  t.owner = {[](int job) { return job / 2; }};  // pairs of jobs share a process
  return t;
}

TEST(Jobs, RecordsComeBackInJobOrderWhateverTheProcessCount) {
  for (const bool everyone : {false, true}) {
    for (const int ranks : {1, 2, 3}) {
      const auto out = onRanks<Records>(ranks, [&](std::shared_ptr<const Cluster> cluster) {
        JobTable t = table("order", 7);
        t.everyone = everyone;
        Sharding sharding;
        sharding.cluster = std::move(cluster);
        return runJobs<std::vector<double>>(t, 2, sharding, {}, [](int j) {
          return std::vector<double>{static_cast<double>(j), 0.5 * j * j};
        });
      });
      for (int r = 0; r < ranks; ++r) {
        const auto& o = out[static_cast<std::size_t>(r)];
        ASSERT_EQ(o.error, "") << ranks << " ranks, rank " << r;
        if (r > 0 && !everyone) {
          EXPECT_TRUE(o.value.empty()) << "only process 0 gets the records";
          continue;
        }
        ASSERT_EQ(o.value.size(), 7u);
        for (int j = 0; j < 7; ++j)
          EXPECT_EQ(o.value[static_cast<std::size_t>(j)],
                    (std::vector<double>{static_cast<double>(j), 0.5 * j * j}));
      }
    }
  }
}

TEST(Jobs, EveryJobRunsOnceOnItsOwner) {
  const int ranks = 3;
  std::vector<std::atomic<int>> runs(9);
  const auto out = onRanks<Records>(ranks, [&](std::shared_ptr<const Cluster> cluster) {
    const int rank = cluster->rank();
    Sharding sharding;
    sharding.cluster = std::move(cluster);
    return runJobs<std::vector<double>>(table("owners", 9), 2, sharding, {}, [&](int j) {
      ++runs[static_cast<std::size_t>(j)];
      return std::vector<double>{static_cast<double>(rank)};
    });
  });
  ASSERT_EQ(out[0].error, "");
  for (int j = 0; j < 9; ++j) {
    EXPECT_EQ(runs[static_cast<std::size_t>(j)], 1) << "job " << j;
    EXPECT_EQ(out[0].value[static_cast<std::size_t>(j)].at(0), (j / 2) % ranks) << "job " << j;
  }
}

TEST(Jobs, ACheckpointResumesOnAnotherProcessCount) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("obspace_jobs_checkpoint_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::remove_all(dir);
  std::atomic<int> calls{0};
  auto run = [&](int ranks, const std::string& key, int fail_job) {
    return onRanks<Records>(ranks, [&](std::shared_ptr<const Cluster> cluster) {
      Sharding sharding;
      sharding.cluster = std::move(cluster);
      sharding.checkpoint = dir;
      sharding.key = key;
      sharding.fail_job = fail_job;
      return runJobs<std::vector<double>>(table("resume", 8), 1, sharding, {}, [&](int j) {
        ++calls;
        return std::vector<double>{3.0 * j};
      });
    });
  };
  // Job 5 fails on its owner; every process fails; the other jobs are in the checkpoint.
  const auto failed = run(2, "configuration A", 5);
  for (const auto& o : failed)
    EXPECT_NE(o.error, "");
  EXPECT_NE(failed[0].error.find("fail_job"), std::string::npos) << failed[0].error;
  const int first = calls.exchange(0);
  EXPECT_GE(first, 1);
  EXPECT_LE(first, 7);
  // On 3 processes the same run redoes only what is missing (job 5 at least) and gives every
  // record; the drill on job 0 does not fire, since the checkpoint holds job 0.
  const auto resumed = run(3, "configuration A", 0);
  ASSERT_EQ(resumed[0].error, "");
  EXPECT_EQ(calls.exchange(0), 8 - first);
  for (int j = 0; j < 8; ++j)
    EXPECT_EQ(resumed[0].value[static_cast<std::size_t>(j)].at(0), 3.0 * j);
  // Another configuration's key finds nothing of this one's.
  const auto other = run(1, "configuration B", -1);
  ASSERT_EQ(other[0].error, "");
  EXPECT_EQ(calls.load(), 8);
  std::filesystem::remove_all(dir);
}

TEST(Jobs, AFailingJobFailsEveryProcessNamingTheRank) {
  const auto out = onRanks<Records>(2, [&](std::shared_ptr<const Cluster> cluster) {
    Sharding sharding;
    sharding.cluster = std::move(cluster);
    return runJobs<std::vector<double>>(table("fails", 6), 1, sharding, {},
                                        [](int j) -> std::vector<double> {
                                          if (j == 3)  // owned by process (3 / 2) % 2 = 1
                                            throw InvalidInput("job three is bad");
                                          return {1.0};
                                        });
  });
  EXPECT_EQ(out[1].error, "job three is bad");
  EXPECT_NE(out[0].error.find("rank 1 of 2 failed: job three is bad"), std::string::npos)
      << out[0].error;
}

TEST(Jobs, ProgressCountsThisProcesssJobs) {
  std::vector<std::string> lines;
  JobTable t = table("counted", 40);
  t.unit = "tasks";
  t.reports = 4;
  const Records r = runJobs<std::vector<double>>(
      t, 1, Sharding{}, [&](const std::string& line) { lines.push_back(line); },
      [](int j) { return std::vector<double>{static_cast<double>(j)}; });
  ASSERT_EQ(r.size(), 40u);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines.back().rfind("counted: 40/40 tasks, ", 0), 0u) << lines.back();
  EXPECT_EQ(lines.front().rfind("counted: 10/40 tasks, ", 0), 0u) << lines.front();
}

TEST(Jobs, GatheredRecordsMustAllBeThere) {
  const LocalCluster local;
  JobTable t = table("gathered", 3);
  const std::vector<std::vector<double>> all = gatherJobs<std::vector<double>>(t, local, [] {
    return std::vector<std::pair<int, std::vector<double>>>{{2, {2.0}}, {0, {0.0}}, {1, {1.0}}};
  });
  EXPECT_EQ(all, (Records{{0.0}, {1.0}, {2.0}}));
  try {
    gatherJobs<std::vector<double>>(t, local, [] {
      return std::vector<std::pair<int, std::vector<double>>>{{0, {0.0}}, {2, {2.0}}};
    });
    FAIL() << "a missing job must be an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no process recorded job 1"), std::string::npos)
        << e.what();
  }
}

TEST(Jobs, ARecordMustHoldExactlyItsType) {
  const JobTable t = table("typed", 1);
  const std::string bytes = encodeRecord(std::vector<double>{1.0, 2.0});
  EXPECT_EQ(decodeRecord<std::vector<double>>(t, 0, bytes), (std::vector<double>{1.0, 2.0}));
  EXPECT_THROW(decodeRecord<std::vector<double>>(t, 0, bytes + "x"), std::runtime_error);
  EXPECT_THROW(decodeRecord<std::vector<double>>(t, 0, bytes.substr(0, 12)), std::runtime_error);
}

}  // namespace
}  // namespace obspace
