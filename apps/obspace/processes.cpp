#include "processes.hpp"

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/version.hpp>

#ifdef OBSPACE_HAVE_MPI
#include <mpi.h>
#endif

namespace obspace::cli {
namespace {

std::shared_ptr<const Cluster> g_processes = std::make_shared<LocalCluster>();

// Ranks a launcher says this process is one of (1 when no launcher started it): mpirun
// (OMPI_COMM_WORLD_SIZE), srun --mpi=pmix (PMIX_RANK) or --mpi=pmi2 and MPICH (PMI_SIZE).
// Slurm's own SLURM_NTASKS is not used: a batch script's shell has it too.
int launchedRanks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    if (const char* v = std::getenv(name)) {
      const int n = std::atoi(v);
      if (n >= 1)
        return n;
    }
  }
  if (std::getenv("PMIX_RANK") || std::getenv("PMI_RANK"))
    return 2;  // a rank of a count PMIx does not put in the environment: several
  return 1;
}

#ifdef OBSPACE_HAVE_MPI
bool g_mpi = false;

int checkedCount(std::size_t n) {
  if (n > static_cast<std::size_t>(INT_MAX))
    throw std::runtime_error("MPI: a record of over 2 GiB from one rank (shard the run finer)");
  return static_cast<int>(n);
}

class MpiCluster final : public Cluster {
 public:
  MpiCluster() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<std::string> gather(const std::string& mine) const override {
    return exchange(mine, false);
  }
  std::vector<std::string> allgather(const std::string& mine) const override {
    return exchange(mine, true);
  }
  void allreduceSum(std::span<double> values) const override {
    for (std::size_t at = 0; at < values.size(); at += INT_MAX / 2) {
      const int n = static_cast<int>(std::min<std::size_t>(INT_MAX / 2, values.size() - at));
      MPI_Allreduce(MPI_IN_PLACE, values.data() + at, n, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    }
  }

 private:
  std::vector<std::string> exchange(const std::string& mine, bool everyone) const {
    const int n = checkedCount(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size_));
    if (everyone)
      MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    else
      MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    const bool receives = everyone || rank_ == 0;
    std::vector<int> offsets(counts.size(), 0);
    std::size_t total = 0;
    if (receives) {
      for (std::size_t r = 0; r < counts.size(); ++r) {
        offsets[r] = checkedCount(total);
        total += static_cast<std::size_t>(counts[r]);
      }
      checkedCount(total);
    }
    std::string all(total, '\0');
    char* send = const_cast<char*>(mine.data());
    if (everyone)
      MPI_Allgatherv(send, n, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR,
                     MPI_COMM_WORLD);
    else
      MPI_Gatherv(send, n, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR, 0,
                  MPI_COMM_WORLD);
    if (!receives)
      return {};
    std::vector<std::string> out;
    for (std::size_t r = 0; r < counts.size(); ++r)
      out.push_back(
          all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(counts[r])));
    return out;
  }

  int rank_ = 0, size_ = 1;
};
#endif

}  // namespace

void startProcesses(int& argc, char**& argv) {
  const int ranks = launchedRanks();
#ifdef OBSPACE_HAVE_MPI
  if (ranks > 1 || std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK")) {
    MPI_Init(&argc, &argv);
    g_mpi = true;
    g_processes = std::make_shared<MpiCluster>();
    if (ranks > 1 && g_processes->size() == 1) {
      // srun without an MPI plugin: every process would be rank 0 of 1 and run the whole job.
      g_processes = std::make_shared<LocalCluster>();
      MPI_Finalize();
      g_mpi = false;
      throw InvalidInput("launched as one of " + std::to_string(ranks) +
                         " ranks, but MPI sees this process alone (with Slurm: srun --mpi=pmix)");
    }
  }
#else
  (void)argc;
  (void)argv;
  if (ranks > 1) {
    throw InvalidInput("launched as one of " + std::to_string(ranks) +
                       " ranks, but this obspace was built without MPI (each rank would run "
                       "the whole job): install libopenmpi-dev and rebuild, or run one process");
  }
#endif
}

const std::shared_ptr<const Cluster>& processes() {
  return g_processes;
}

bool writesOutputs() {
  return g_processes->root();
}

int finishProcesses(int code) {
#ifdef OBSPACE_HAVE_MPI
  if (g_mpi) {
    if (code != 0 && g_processes->size() > 1)
      MPI_Abort(MPI_COMM_WORLD, code);
    MPI_Finalize();
  }
#endif
  return code;
}

std::string rankPrefix() {
  if (g_processes->size() <= 1)
    return "";
  return "[rank " + std::to_string(g_processes->rank()) + "/" +
         std::to_string(g_processes->size()) + "] ";
}

void progressLine(const std::string& line) {
  const std::string text = rankPrefix() + line + "\n";
  std::fwrite(text.data(), 1, text.size(), stderr);
}

void addCheckpointOption(CLI::App& app, Sharding& sharding) {
  app.add_option("--checkpoint", sharding.checkpoint,
                 "directory of per-shard checkpoints: finished tasks are recorded there and a "
                 "rerun of the same command (any rank count) skips them");
}

Sharding shardingOf(const CLI::App& app, Sharding sharding) {
  sharding.cluster = processes();
  // The fault drill (docs/scale.md): the app reads the environment, the library its config.
  if (const char* fail = std::getenv("OBSPACE_FAIL_JOB"); fail != nullptr && *fail != '\0') {
    char* end = nullptr;
    const long j = std::strtol(fail, &end, 10);
    if (*end != '\0' || j < 0 || j > 1000000000)
      throw InvalidInput(std::string("OBSPACE_FAIL_JOB: a job number, not '") + fail + "'");
    sharding.fail_job = static_cast<int>(j);
  }
  if (sharding.checkpoint.empty())
    return sharding;
  // Options that do not change results stay out of the key.
  static const std::set<std::string> ignored{"--threads",  "--checkpoint", "--json",
                                             "--markdown", "--figure",     "--out",
                                             "--png",      "--ompl-log",   "--figure-alpha"};
  std::string key = std::string("obspace ") + kVersion + " " + app.get_name();
  for (const CLI::Option* o : app.get_options()) {
    if (o->count() == 0 || ignored.count(o->get_name()) > 0)
      continue;
    key += " " + o->get_name();
    for (const std::string& v : o->results()) {
      key += "=" + v;
      std::error_code ec;
      if (std::filesystem::is_regular_file(v, ec)) {
        const auto size = std::filesystem::file_size(v, ec);
        const auto time = std::filesystem::last_write_time(v, ec).time_since_epoch().count();
        key += "[" + std::to_string(size) + "," + std::to_string(time) + "]";
      }
    }
  }
  sharding.key = key;
  return sharding;
}

}  // namespace obspace::cli
