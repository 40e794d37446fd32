// The app under mpirun (docs/scale.md): sharded commands give the outputs of one process for 1,
// 2 and 3 ranks, a failing rank fails the run without output, checkpoints resume with another
// rank count, and data-parallel training matches one-rank training.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"
#include "support/comparable.hpp"

namespace {

namespace fs = std::filesystem;
using obspace::test::Result;
using obspace::test::slurp;

// OpenMPI refuses to start as root without these (set for the test's own mpirun only).
const std::string kMpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                            std::string(OBSPACE_MPIEXEC) + " --oversubscribe -n ";

// A fresh directory per test and rank count.
fs::path dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("obspace_mpi_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs `obspace args` in `where`: alone (ranks 0) or under mpirun -n ranks.
Result obspace(const fs::path& where, int ranks, const std::string& args,
               const std::string& env = "") {
  const std::string launcher = ranks == 0 ? "" : kMpirun + std::to_string(ranks) + " ";
  return obspace::test::runShell("cd " + where.string() + " && " + env + " " + launcher +
                                 OBSPACE_BIN + " " + args);
}

const std::string kScene = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_small.yaml";

TEST(Mpi, ShardedCommandsWriteTheOutputsOfOneProcessForOneTwoAndThreeRanks) {
  struct Command {
    std::string name, args, out;
    bool json;  // compared with the run-specific fields masked (comparable), else as bytes
  };
  const std::vector<Command> commands{
      {"evaluate",
       "evaluate --family motion --protocol family --methods bb:100,gauss:100,nn:100 --tasks 12 "
       "--instances 4 --truth 5000 --pool 2000 --alphas 0.8,0.9 --calibrate-to 0.9 "
       "--calibration-instances 3 --calibration-tasks 5 --threads 1 --json out.json",
       "out.json", true},
      {"dataset",
       "dataset --family sensor --protocol family --instances 5 --validation-instances 3 "
       "--labels 2 --label-frames 4 --label-truth 2000 --pool 400 --alphas 0.8,0.9 --threads 1 "
       "--out out.bin",
       "out.bin", false},
      {"certify",
       "certify --method gauss:100 --family motion --calibration-instances 20 --rule marginal "
       "--truth 5000 "
       "--threads 1 --out out.json",
       "out.json", true},
      {"plan",
       "plan --scene " + kScene + " --methods nn,gauss --repetitions 5 --threads 1 --json out.json",
       "out.json", true},
      // An optimising planner on an iteration budget: the same plans on any number of ranks.
      {"plan-strrtstar",
       "plan --scene " + std::string(OBSPACE_SOURCE_DIR) +
           "/tests/data/scene_moving_fw.yaml --methods bb,gauss --repetitions 3 --episodes 2 "
           "--iterations 2000 --threads 1 --json out.json",
       "out.json", true},
  };
  for (const Command& c : commands) {
    std::string alone;
    for (const int ranks : {0, 1, 2, 3}) {
      const fs::path d = dir(c.name + std::to_string(ranks));
      const Result r = obspace(d, ranks, c.args);
      ASSERT_EQ(r.code, 0) << c.name << " on " << ranks << " ranks: " << r.err;
      const std::string bytes = slurp(d / c.out);
      ASSERT_FALSE(bytes.empty()) << c.name;
      const std::string compared = c.json ? obspace::test::comparable(bytes) : bytes;
      if (ranks == 0) {
        alone = compared;
      } else {
        EXPECT_EQ(compared, alone) << c.name << ": " << ranks << " ranks differ from one process";
      }
      if (ranks == 3) {
        EXPECT_NE(r.err.find("[rank 2/3]"), std::string::npos) << c.name << ": " << r.err;
      }
    }
  }
}

TEST(Mpi, AFailingRankFailsTheRunWithoutOutputAndACheckpointResumesOnOtherRanks) {
  const std::string args =
      "certify --method gauss:100 --family motion --calibration-instances 20 --rule marginal "
      "--truth 5000 "
      "--threads 1 --out cert.json";
  const fs::path base = dir("fault-base");
  ASSERT_EQ(obspace(base, 0, args).code, 0);

  // Job 1 (rank 1 of 2) fails: the run fails on every rank with its message, no file appears.
  const fs::path d = dir("fault");
  const Result failed = obspace(d, 2, args + " --checkpoint ck", "OBSPACE_FAIL_JOB=1");
  EXPECT_NE(failed.code, 0);
  EXPECT_NE(failed.err.find("rank 1 of 2 failed: job 1 failed"), std::string::npos) << failed.err;
  for (const fs::directory_entry& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename(), "ck") << "left behind: " << e.path();

  // The rerun on 3 ranks takes rank 0's finished jobs from the checkpoint: job 0 would fail if
  // it ran again. The certificate is the one of a single process.
  const Result resumed = obspace(d, 3, args + " --checkpoint ck", "OBSPACE_FAIL_JOB=0");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(obspace::test::comparable(slurp(d / "cert.json")),
            obspace::test::comparable(slurp(base / "cert.json")));
  // Without the checkpoint, the same drill fails: the fault is real.
  EXPECT_NE(obspace(d, 3, args, "OBSPACE_FAIL_JOB=0").code, 0);
  // A checkpoint directory cannot be where a file is.
  EXPECT_EQ(obspace(d, 0, args + " --checkpoint cert.json").code, 2);
}

TEST(Mpi, DataParallelTrainingMatchesOneRankTraining) {
  const fs::path d = dir("train");
  ASSERT_EQ(obspace(d, 0,
                    "dataset --family sensor --protocol family --instances 5 "
                    "--validation-instances 3 --labels 2 --label-frames 4 --label-truth 2000 "
                    "--pool 400 --alphas 0.8,0.9 --out data.bin")
                .code,
            0);
  ASSERT_EQ(obspace(d, 0, "sample --family sensor --instance-seed 7 --n 100 --out s.csv").code, 0);
  // The multi-label loss (quad output) and the coverage loss (support output, whose spread term
  // couples the examples of a batch).
  for (const std::string& net : {std::string(""), std::string("--input whiten --output support "
                                                              "--coverage-truth 200")}) {
    const std::string train =
        "train --data data.bin --steps 30 --batch 12 --validate-every 30 "
        "--threads 1 --fit-tasks 0 " +
        net;
    ASSERT_EQ(obspace(d, 0, train + " --out one.bin").code, 0);
    const Result two = obspace(d, 2, train + " --out two.bin");
    ASSERT_EQ(two.code, 0) << two.err;
    std::vector<nlohmann::json> spaces, manifests;
    for (const std::string m : {"one.bin", "two.bin"}) {
      const Result g = obspace(d, 0,
                               "generate --method nn --model " + m +
                                   " --nn-fit-check off --input s.csv --alpha 0.9 --json -");
      ASSERT_EQ(g.code, 0) << g.err;
      spaces.push_back(nlohmann::json::parse(g.out));
      manifests.push_back(nlohmann::json::parse(slurp(d / (m + ".json"))));
    }
    EXPECT_EQ(manifests[1].at("ranks"), 2);
    EXPECT_FALSE(manifests[0].contains("ranks"));
    // The stated tolerance (docs/scale.md): vertices within 1e-4 m, scales within 1e-5.
    const auto& a = spaces[0].at("vertices");
    const auto& b = spaces[1].at("vertices");
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a[k][0].get<double>(), b[k][0].get<double>(), 1e-4) << net;
      EXPECT_NEAR(a[k][1].get<double>(), b[k][1].get<double>(), 1e-4) << net;
    }
    const auto& sa = manifests[0].at("scales");
    const auto& sb = manifests[1].at("scales");
    for (std::size_t k = 0; k < sa.size(); ++k)
      EXPECT_NEAR(sa[k].get<double>(), sb[k].get<double>(), 1e-5) << net;
    EXPECT_NEAR(manifests[0].at("last_losses").back().get<double>(),
                manifests[1].at("last_losses").back().get<double>(), 1e-5)
        << net;
  }
}

}  // namespace
