// End-to-end tests of the obspace binary: exit codes, stdout and one-line stderr errors.

#include <gtest/gtest.h>

#include <cmath>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"
#include "support/comparable.hpp"

namespace {

using obspace::test::Result;
using obspace::test::slurp;

Result run(const std::string& args) {
  return obspace::test::runShell(std::string(OBSPACE_BIN) + " " + args);
}

std::string file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("obspace_cli_" + std::to_string(getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

const std::string kExample =
    std::string(OBSPACE_SOURCE_DIR) + "/scenarios/examples/motion_arc_2000.csv";

// A clean failure: non-zero exit, nothing on stdout, exactly one line on stderr naming the cause.
void expectCleanError(const std::string& args, const std::string& needle) {
  const Result r = run(args);
  EXPECT_NE(r.code, 0) << args;
  EXPECT_LT(r.code, 64) << args << ": crashed? " << r.err;
  EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": " << r.err;
}

// Every subcommand answers --help with its own options (and the top level lists them all).
TEST(Cli, HelpOnEverySubcommand) {
  const std::vector<std::pair<std::string, std::string>> subs = {
      {"generate", "--method"}, {"compare", "--methods"},      {"example", "--n"},
      {"sample", "--family"},   {"evaluate", "--tasks"},       {"dataset", "--label-frames"},
      {"train", "--steps"},     {"calibrate", "--margin"},     {"plan", "--scene"},
      {"models", "--json"},     {"certify", "--delta"},        {"scene", "--traffic"},
      {"sweep", "--scenes"},    {"certify-track", "--offsets"}};
  const Result top = run("--help");
  EXPECT_EQ(top.code, 0);
  for (const auto& [sub, option] : subs) {
    EXPECT_NE(top.out.find(sub), std::string::npos) << sub;
    const Result r = run(sub + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find(option), std::string::npos) << sub << ": " << r.out;
    EXPECT_TRUE(r.err.empty()) << sub;
  }
  // Defaults shown are the library's: evaluate's tasks and alphas from EvaluationConfig.
  const Result ev = run("evaluate --help");
  EXPECT_NE(ev.out.find("0.8,0.85,0.9,0.95,0.99"), std::string::npos) << ev.out;
}

TEST(Cli, VersionIsTheProjectVersion) {
  const Result r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, std::string("obspace ") + OBSPACE_VERSION + "\n");
}

TEST(Cli, GenerateWritesJsonForEveryMethod) {
  for (const char* method : {"bb", "ilp", "expert", "optimal", "gauss"}) {
    const Result r = run(std::string("generate --method ") + method + " --alpha 0.9 --input " +
                         kExample + " --json -");
    ASSERT_EQ(r.code, 0) << method << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("method"), method);
    EXPECT_DOUBLE_EQ(j.at("alpha").get<double>(), 0.9);
    EXPECT_EQ(j.at("vertices").size(), 4u);
    EXPECT_GT(j.at("area").get<double>(), 0.0);
  }
}

// A multi-part space is written as "parts" (no "vertices"); a one-part space has both.
TEST(Cli, GenerateWritesPartsOfAMultiPartSpace) {
  std::string csv;
  for (int i = 0; i < 100; ++i) {
    const double a = std::sin(1.7 * i), b = std::cos(2.3 * i);  // two separated lobes
    csv += (i % 2 ? std::to_string(50.0 + a) : std::to_string(a)) + "," +
           std::to_string(b + (i % 2 ? 20.0 : 0.0) + 0.3 * a) + "\n";
  }
  const std::string input = file("lobes.csv", csv);
  const Result r = run("generate --method multi --alpha 0.9 --input " + input + " --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j.at("parts").size(), 2u);
  EXPECT_FALSE(j.contains("vertices"));
  const Result one =
      run("generate --method multi --multi-parts 1 --alpha 0.9 --input " + input + " --json -");
  ASSERT_EQ(one.code, 0) << one.err;
  const auto k = nlohmann::json::parse(one.out);
  EXPECT_EQ(k.at("parts").size(), 1u);
  EXPECT_EQ(k.at("vertices"), k.at("parts")[0]);
  expectCleanError("generate --method multi --multi-base nope --alpha 0.9 --input " + input,
                   "unknown method 'nope'");
}

TEST(Cli, GeneratePrintsPolygonAndWritesJsonFile) {
  const std::string out =
      (std::filesystem::temp_directory_path() / "obspace_cli_poly.json").string();
  const Result r = run("generate --method ilp --alpha 0.8 --input " + kExample + " --json " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ilp alpha=0.8"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(slurp(out)).at("vertices").size(), 4u);
}

TEST(Cli, CompareTable) {
  const Result r = run("compare --input " + kExample + " --alphas 0.9");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* m : {"| bb ", "| ilp ", "| expert ", "| optimal ", "| gauss "}) {
    EXPECT_NE(r.out.find(m), std::string::npos) << m;
  }
  EXPECT_NE(r.out.find("highest-density region"), std::string::npos);
}

TEST(Cli, ExampleIsSeeded) {
  const Result a = run("example --n 50 --seed 3"), b = run("example --n 50 --seed 3");
  const Result c = run("example --n 50 --seed 4");
  ASSERT_EQ(a.code, 0);
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
}

TEST(Cli, EvaluateWritesJsonMarkdownAndFigure) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string md = (dir / ("obspace_eval_" + std::to_string(getpid()) + ".md")).string();
  const std::string png = (dir / ("obspace_eval_" + std::to_string(getpid()) + ".png")).string();
  const Result r =
      run("evaluate --family sensor --methods bb:100,ilp:100 --alphas 0.8,0.9 "
          "--tasks 4 --truth 3000 --pool 3000 --json - --markdown " +
          md + " --figure " + png);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("family"), "sensor");
  EXPECT_EQ(j.at("protocol"), "paper");
  EXPECT_EQ(j.at("seed"), 1);
  ASSERT_EQ(j.at("rows").size(), 4u);
  for (const char* key : {"method", "samples", "alpha", "mae_pp", "rmse_pp", "min_coverage",
                          "max_coverage", "correctness", "mean_area", "mean_ms", "tasks"}) {
    EXPECT_TRUE(j["rows"][0].contains(key)) << key;
  }
  EXPECT_EQ(j["rows"][0]["tasks"], 4);
  EXPECT_NE(r.err.find("evaluate: 8/8 tasks"), std::string::npos) << r.err;  // progress on stderr
  EXPECT_NE(slurp(md).find("| 80% |"), std::string::npos);
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
}

TEST(Cli, SampleWritesCsvAndPicture) {
  const Result a = run("sample --family motion --n 30 --seed 4");
  const Result b = run("sample --family motion --n 30 --seed 4");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(std::count(a.out.begin(), a.out.end(), '\n'), 31);  // header + 30 rows
  const std::string png = (std::filesystem::temp_directory_path() /
                           ("obspace_sample_" + std::to_string(getpid()) + ".png"))
                              .string();
  const Result c = run("sample --family sensor --n 500 --png " + png);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(c.out).at("family"), "sensor");
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
}

TEST(Cli, EvaluateBadInputFailsCleanly) {
  const std::string ev = "evaluate --tasks 2 --truth 2000 --pool 2000 ";
  expectCleanError(ev + "--family weather", "unknown family");
  expectCleanError(ev + "--family sensor --methods bb100", "METHOD:SAMPLES");
  expectCleanError(ev + "--family sensor --methods bb:5", "below the minimum");
  expectCleanError(ev + "--family sensor --methods magic:100", "unknown method");
  expectCleanError(ev + "--family sensor --alphas 0.9,1.2", "alpha");
  expectCleanError("evaluate --family sensor --tasks 0", "--tasks");
  expectCleanError(ev + "--family sensor --protocol both", "unknown protocol");
  expectCleanError("sample --family weather", "unknown family");
}

// dataset -> train -> calibrate -> generate with nn, and a corrupt model refused.
TEST(Cli, LearnedGeneratorEndToEnd) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(getpid());
  const std::string data = (dir / ("obspace_e2e_" + tag + ".obsds")).string();
  const std::string model = (dir / ("obspace_e2e_" + tag + ".obsnn")).string();
  Result r =
      run("dataset --family sensor --protocol family --instances 2 --validation-instances 1 "
          "--pool 300 --label-truth 2000 --label-frames 4 --labels 3 --out " +
          data);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(
      "train --data " + data + " --out " + model +
      " --steps 6 --batch 4 --d-model 16 --heads 2 "
      "--layers 1 --ff 16 --head-hidden 16 --threads 1 --validate-every 3 --validation-tasks 5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("train: step 3 loss"), std::string::npos) << r.err;
  const auto manifest = nlohmann::json::parse(slurp(model + ".json"));
  EXPECT_EQ(manifest.at("family"), "sensor");
  EXPECT_TRUE(manifest.contains("train_command"));
  EXPECT_TRUE(manifest.contains("model_fnv1a64"));
  r = run("calibrate --model " + model + " --data " + data + " --validation-tasks 5");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("generate --method nn --model " + model + " --family sensor --alpha 0.9 --input " +
          kExample + " --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("method"), "nn");
  expectCleanError(
      "generate --method nn --model " + model + " --family motion --alpha 0.9 --input " + kExample,
      "trained for family 'sensor'");
  std::string bytes = slurp(model);
  bytes[bytes.size() / 2] ^= 0x5a;
  std::ofstream(model, std::ios::binary) << bytes;
  expectCleanError("generate --method nn --model " + model + " --alpha 0.9 --input " + kExample,
                   "checksum");
  expectCleanError(
      "generate --method nn --model /nonexistent.obsnn --alpha 0.9 --input " + kExample,
      "model file not found");
  expectCleanError(
      "generate --method nn --model no_such_model.obsnn --alpha 0.9 --input " + kExample,
      "looked in: ");
  expectCleanError("train --data /nonexistent.obsds --out " + model, "cannot open");
}

TEST(Cli, BadInputFailsCleanly) {
  const std::string gen = "generate --method bb --alpha 0.9 --input ";
  expectCleanError(gen + "/nonexistent.csv", "no such file");
  expectCleanError(gen + file("empty.csv", ""), "no samples");
  expectCleanError(gen + file("malformed.csv", "x,y\n1,2\n3,four\n"), ":3: malformed");
  expectCleanError(gen + file("nan.csv", "1,2\nNaN,3\n"), "NaN or infinite");
  expectCleanError(gen + file("inf.csv", "1,2\n3,-inf\n"), "NaN or infinite");
  expectCleanError(gen + file("few.csv", "1,2\n3,4\n5,7\n"), "at least 10 samples");
  std::string same, line;
  for (int i = 0; i < 30; ++i) {
    same += "2.5,-1\n";
    line += std::to_string(i) + "," + std::to_string(3 * i) + "\n";
  }
  expectCleanError(gen + file("same.csv", same), "identical");
  expectCleanError(gen + file("line.csv", line), "one line");
  for (const char* alpha : {"0", "1", "1.5", "-0.1", "nan"}) {
    expectCleanError("generate --method bb --alpha " + std::string(alpha) + " --input " + kExample,
                     "alpha");
  }
  expectCleanError("generate --method bb --alpha abc --input " + kExample, "alpha");
  expectCleanError("generate --method magic --alpha 0.9 --input " + kExample, "unknown method");
  expectCleanError("generate --method bb --alpha 0.9 --bogus --input " + kExample, "--bogus");
  expectCleanError("compare --input " + kExample + " --alphas 0.9,2", "alpha");
  expectCleanError("generate --alpha 0.9 --input " + kExample, "--method");
  expectCleanError("frobnicate", "frobnicate");
}

}  // namespace

// `obspace plan` on a small static scene: the JSON has the documented keys and one row per
// method, the picture and the OMPL log are written, nothing but the table goes to stdout, and the
// same seed gives the same plans.
TEST(Cli, PlanWritesJsonPictureAndOmplLog) {
  const std::string scene = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_small.yaml";
  const std::string json = file("plan.json", ""), png = file("plan.png", ""),
                    log = file("plan.log", ""), json2 = file("plan2.json", "");
  const Result r = run("plan --scene " + scene + " --methods nn,bb,gauss --json " + json +
                       " --png " + png + " --ompl-log " + log);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| method | solved | flown length [m] | vs bb | arrival [s] | vs bb"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.err.find("plan: nn run 1/2"), std::string::npos) << r.err;  // progress on stderr
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["scene"], "test_small");
  EXPECT_DOUBLE_EQ(j["alpha"].get<double>(), 0.9);
  ASSERT_EQ(j["rows"].size(), 3u);
  for (const auto& row : j["rows"]) {
    for (const char* key : {"method", "solved", "path_length_mean", "path_length_std",
                            "arrival_time_mean", "arrival_time_std", "not_flyable",
                            "max_tracking_error_m", "plan_ms_mean", "los_rate", "los_upper95"})
      EXPECT_TRUE(row.contains(key)) << key;
    EXPECT_DOUBLE_EQ(row["solved"].get<double>(), 1.0) << row["method"];
    EXPECT_EQ(row["flights"].get<int>(), 2 * 4);  // every plan flyable: stops at corners
    EXPECT_EQ(row["not_flyable"].get<int>(), 0);
    EXPECT_LE(row["max_tracking_error_m"].get<double>(), 0.1 * 0.4);
    EXPECT_GT(row["path_length_mean"].get<double>(), 18.0);  // the straight line is 18 m
    // The reported bound is the 95% Wilson upper bound of losses in flights.
    const double n = row["flights"].get<double>(), k = row["losses"].get<double>(),
                 z = 1.959963984540054;
    const double p = k / n;
    const double wilson =
        (p + z * z / (2 * n) + z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n))) /
        (1 + z * z / n);
    EXPECT_NEAR(row["los_upper95"].get<double>(), wilson, 1e-12) << row["method"];
    EXPECT_NEAR(row["los_rate"].get<double>(), p, 1e-15);
  }
  EXPECT_EQ(j["rows"][1]["method"], "bb");
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("RRTConnect_nn"), std::string::npos);
  EXPECT_NE(text.find("flown path length REAL"), std::string::npos);
  EXPECT_NE(text.find("arrival time REAL"), std::string::npos);
  // Same seed, same plans (RRTConnect stops at its first solution).
  ASSERT_EQ(run("plan --scene " + scene + " --methods nn,bb,gauss --json " + json2).code, 0);
  const auto k = nlohmann::json::parse(slurp(json2));
  for (std::size_t m = 0; m < 3; ++m)
    EXPECT_DOUBLE_EQ(j["rows"][m]["path_length_mean"].get<double>(),
                     k["rows"][m]["path_length_mean"].get<double>());
}

// A moving scene plans in (x, y, t) and flies the plans; its picture is small multiples in time
// (one row per method, four snapshot columns and a label column: 150 + 4 x 330 px wide).
TEST(Cli, PlanMovingScene) {
  const std::string scene = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_moving.yaml";
  const std::string png = file("moving.png", "");
  const Result r = run("plan --scene " + scene + " --methods nn,gauss --json - --png " + png);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string bytes = slurp(png);
  ASSERT_GT(bytes.size(), 24u);
  auto be32 = [&bytes](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) |
           (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) |
           static_cast<unsigned char>(bytes[at + 3]);
  };
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(be32(16), 150u + 4u * 330u);             // IHDR width
  EXPECT_EQ(be32(20), 40u + 24u + 2u * 330u + 18u);  // two methods' rows and the footer
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["space_time"].get<bool>());
  for (const auto& row : j["rows"]) {
    EXPECT_GT(row["solved"].get<double>(), 0.0) << row["method"];
    EXPECT_GE(row["path_length_mean"].get<double>(), 1800.0 - 50.0);
  }
}

TEST(Cli, PlanClosedLoopAddsARowPerMethodAndAViewerFlight) {
  const std::string scene = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_moving.yaml";
  const std::string html = file("closed.html", "");
  const Result r =
      run("plan --scene " + scene +
          " --methods gauss --closed-loop --repetitions 1 --episodes 2 --json - --html " + html);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["closed_loop"]["sensor"]["range_m"].get<double>(), 1500.0);
  EXPECT_EQ(j["closed_loop"]["replan"]["period_s"].get<double>(), 2.0);
  ASSERT_EQ(j["rows"].size(), 2u);
  const auto& open = j["rows"][0];
  const auto& closed = j["rows"][1];
  EXPECT_EQ(closed["method"], "gauss+cl");
  EXPECT_GT(open["flown_arrival_mean"].get<double>(), 0.0);
  EXPECT_GT(closed["flown_arrival_mean"].get<double>(), 0.0);
  EXPECT_EQ(closed["flights"].get<int>(), 2);
  EXPECT_GT(closed["replans_mean"].get<double>(), 0.0);
  EXPECT_EQ(closed["replan_ms"].size(),
            static_cast<std::size_t>(std::lround(closed["replans_mean"].get<double>() * 2)));
  EXPECT_LE(closed["replan_ms_p50"].get<double>(), closed["replan_ms_max"].get<double>());
  EXPECT_GT(closed["coverage_slices"].get<int>(), 0);
  EXPECT_NE(r.err.find("gauss: closed loop from run 1"), std::string::npos) << r.err;
  const std::string page = slurp(html);
  EXPECT_NE(page.find("plan in force (closed loop)"), std::string::npos);
  EXPECT_NE(page.find("\"observed\""), std::string::npos);  // the recorded flight's data
  // A scene without a moving obstacle cannot be flown closed loop.
  const Result still = run("plan --scene " + std::string(OBSPACE_SOURCE_DIR) +
                           "/tests/data/scene_small.yaml --methods gauss --closed-loop");
  EXPECT_NE(still.code, 0);
  EXPECT_NE(still.err.find("--closed-loop: closed loop replans in space-time"), std::string::npos)
      << still.err;
}

TEST(Cli, PlanCullingScenesReportTheirCulledSlicesAndRefuseAClosedLoop) {
  const std::string moving =
      slurp(std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_moving.yaml");
  const std::string scene = file("cull.yaml", moving + "spaces: {cull: reachable}\n");
  const std::string md = file("cull.md", "");
  const Result r = run("plan --scene " + scene +
                       " --methods gauss --repetitions 1 --episodes 2 --json - --markdown " + md);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["spaces"]["cull"], "reachable");
  const auto& row = j["rows"][0];
  EXPECT_GT(row["culled_slices"].get<int>(), 0);
  EXPECT_LT(row["culled_slices"].get<int>(), row["slices"].get<int>());
  EXPECT_GE(row["spaces_s"].get<double>(), 0.0);
  EXPECT_NE(r.err.find("culled)"), std::string::npos) << r.err;
  EXPECT_NE(slurp(md).find("culled by the reachable region"), std::string::npos);
  // A scene without the key writes none of it.
  const Result plain = run("plan --scene " + file("plain.yaml", moving) +
                           " --methods gauss --repetitions 1 --episodes 0 --json -");
  ASSERT_EQ(plain.code, 0) << plain.err;
  const auto p = nlohmann::json::parse(plain.out);
  EXPECT_FALSE(p.contains("spaces"));
  EXPECT_FALSE(p["rows"][0].contains("culled_slices"));
  expectCleanError("plan --scene " + scene + " --methods gauss --closed-loop",
                   "culling and a closed loop do not combine");
  expectCleanError("plan --scene " + scene + " --methods gauss --risk 0.1",
                   "culling and a risk budget do not combine");
}

TEST(Cli, PlanBadInputFailsCleanly) {
  const std::string scene = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_small.yaml";
  expectCleanError("plan --scene /nonexistent.yaml", "scene file not found");
  expectCleanError("plan --scene " + file("bad.yaml", "name: [x"), "not a valid YAML scene");
  expectCleanError("plan --scene " + file("typo.yaml", slurp(scene) + "\nepisodez: 3\n"),
                   "episodez: unknown key");
  expectCleanError("plan --scene " + scene + " --methods nn,magic", "magic");
  expectCleanError("plan --scene " + scene + " --repetitions -3", "--repetitions");
  expectCleanError("plan --scene " + scene + " --frobnicate", "frobnicate");
  expectCleanError("plan --scene " + scene + " --planner PRM", "--planner: unknown planner 'PRM'");
  expectCleanError("plan --scene " + scene + " --planner STRRTstar",
                   "--planner: STRRTstar plans in space-time");
  const std::string fixed_wing =
      std::string(OBSPACE_SOURCE_DIR) + "/scenarios/scenes/sensor_field_fw.yaml";
  expectCleanError("plan --scene " + fixed_wing + " --planner RRTstar",
                   "--planner: RRTstar needs a symmetric state space");
}

namespace {

// Determinism (docs/reliability.md): the same seed gives byte-identical JSON from generate,
// compare, evaluate and plan (a first-solution planner), and evaluate and plan do not depend on
// the thread count. Timing fields are the only ones allowed to differ, and `command` (the
// command line, which names the thread count).
// Outputs compared with the run-specific fields masked: the one shared list
// (scripts/run_specific_fields.json: timings, and the provenance's command line and revision).
std::string withoutTiming(const std::string& text) {
  return obspace::test::comparable(text);
}

}  // namespace

TEST(Cli, SameSeedSameJsonWhateverTheThreadCount) {
  const std::string gen = "generate --input " + kExample + " --alpha 0.9 --json - --method ";
  for (const char* m : {"ilp", "tolerance", "multi"}) {
    const Result a = run(gen + m), b = run(gen + m);
    ASSERT_EQ(a.code, 0) << m << ": " << a.err;
    EXPECT_EQ(a.out, b.out) << m;  // no timing field: byte-identical as written
  }
  const std::string cmp = "compare --input " + kExample + " --alphas 0.8,0.95 --json ";
  const std::string c1 = file("cmp1.json", ""), c2 = file("cmp2.json", "");
  ASSERT_EQ(run(cmp + c1).code, 0);
  ASSERT_EQ(run(cmp + c2).code, 0);
  EXPECT_EQ(withoutTiming(slurp(c1)), withoutTiming(slurp(c2)));

  const std::string ev =
      "evaluate --family sensor --protocol family --instances 3 --methods gauss:50,ilp:50,"
      "tolerance:50,multi:100,nn:100 --alphas 0.8,0.9 --tasks 6 --truth 2000 --pool 2000 "
      "--json - --threads ";
  const Result e1 = run(ev + "1"), e2 = run(ev + "2"), e2b = run(ev + "2");
  ASSERT_EQ(e1.code, 0) << e1.err;
  ASSERT_EQ(e2.code, 0) << e2.err;
  EXPECT_EQ(withoutTiming(e1.out), withoutTiming(e2.out));
  EXPECT_EQ(withoutTiming(e2.out), withoutTiming(e2b.out));

  const std::string scene = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_small.yaml";
  const std::string pl =
      "plan --scene " + scene + " --methods bb,gauss --planner RRTConnect --json - --threads ";
  const Result p1 = run(pl + "1"), p2 = run(pl + "2");
  ASSERT_EQ(p1.code, 0) << p1.err;
  ASSERT_EQ(p2.code, 0) << p2.err;
  const std::string j1 = withoutTiming(p1.out.substr(p1.out.find('{')));
  EXPECT_EQ(j1, withoutTiming(p2.out.substr(p2.out.find('{'))));
  EXPECT_NE(j1.find("path_length_mean"), std::string::npos);
}

// With an iteration budget an optimising planner (STRRTstar, which improves its arrival until the
// budget ends) gives the same plans for any flight-thread count and on a rerun; each run uses its
// whole budget; the JSON says which budget it used; --time switches back to the wall clock.
TEST(Cli, IterationBudgetPlansDoNotDependOnThreadsOrReruns) {
  const std::string scene = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_moving_fw.yaml";
  const std::string pl = "plan --scene " + scene +
                         " --methods bb,gauss --repetitions 2 --episodes 3 --iterations 3000 "
                         "--json - --threads ";
  const Result p1 = run(pl + "1"), p2 = run(pl + "2"), p2b = run(pl + "2");
  ASSERT_EQ(p1.code, 0) << p1.err;
  ASSERT_EQ(p2.code, 0) << p2.err;
  const std::string j1 = withoutTiming(p1.out);
  EXPECT_EQ(j1, withoutTiming(p2.out));
  EXPECT_EQ(j1, withoutTiming(p2b.out));
  const nlohmann::json j = nlohmann::json::parse(p1.out);
  EXPECT_EQ(j["budget"], nlohmann::json({{"iterations", 3000}}));
  for (const auto& row : j["rows"]) {
    EXPECT_EQ(row["iterations_mean"], 3000.0) << row["method"];
    EXPECT_EQ(row["time_limited_runs"], 0) << row["method"];
    EXPECT_GT(row["motion_checks_mean"].get<double>(), 0.0) << row["method"];
  }
  const Result timed = run("plan --scene " + scene +
                           " --methods gauss --repetitions 1 --episodes 1 --time 0.2 --json -");
  ASSERT_EQ(timed.code, 0) << timed.err;
  EXPECT_EQ(nlohmann::json::parse(timed.out)["budget"], nlohmann::json({{"seconds", 0.2}}));
  expectCleanError("plan --scene " + scene + " --iterations 10 --time 1",
                   "give one planner budget");
  expectCleanError("plan --scene " + scene + " --iterations 0", "--iterations");
}

// A worker that throws (here an nn task with more samples than the model serves, found only
// inside evaluate's pool) stops the run with that error and exit code 2, one line on stderr.
TEST(Cli, AWorkerErrorStopsTheRunCleanly) {
  const Result r =
      run("evaluate --family sensor --protocol family --instances 2 --methods nn:250 --alphas 0.9 "
          "--tasks 4 --truth 2000 --pool 2000 --threads 2 --json -");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // no partial result
  // Progress lines, then the worker's error as the last line.
  const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
  EXPECT_EQ(last.rfind("obspace: error: ", 0), 0u) << r.err;
  EXPECT_NE(last.find("trained for 30 to 200 samples, not 250"), std::string::npos) << r.err;
}

// Requests that cannot fit in memory are refused before anything is allocated, with the estimate
// (docs/reliability.md: memory and size bounds). Each returns at once.
TEST(Cli, HugeRequestsAreRefusedBeforeAllocating) {
  expectCleanError("evaluate --family sensor --protocol family --truth 100000000 --tasks 100",
                   "this evaluation (tasks, truth, pool, instances, grid) needs about");
  expectCleanError("evaluate --family sensor --grid 2048 --threads 256 --tasks 3",
                   "more than this machine's");
  expectCleanError(
      "dataset --family sensor --protocol family --pool 1000000000 --out " + file("huge.obsds", ""),
      "this dataset (instances, pool, truth, labels) needs about");
  // plan refuses once the scene's spaces are built (progress lines first, then the error).
  const Result p = run("plan --scene " + std::string(OBSPACE_SOURCE_DIR) +
                       "/tests/data/scene_moving.yaml --episodes 10000000");
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_TRUE(p.out.empty()) << p.out;
  EXPECT_NE(p.err.find("obspace: error: "), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("episodes x obstacle tracks needs about"), std::string::npos) << p.err;
  expectCleanError("evaluate --family sensor --tasks 100000000", "--tasks");
  expectCleanError(
      "certify --family sensor --method gauss:100 --truth 100000000 --threads 256 "
      "--out " +
          file("huge.cert.json", ""),
      "certify (truth, samples, grid, threads) needs about");
}

// Risk budgets end to end: track certificates from certify-track, a moving scene planned with
// --risk in both allocations, the levels and the budget spent in the JSON, and clean refusals.
TEST(Cli, RiskBudgetPlansWithTrackCertificates) {
  const std::string dir = file("tracks", "");
  std::filesystem::remove(dir);
  const Result c =
      run("certify-track --family motion --methods bb,gauss --samples 50 "
          "--calibration-instances 39 --slice 5 --horizon 70 --offsets 3:3 "
          "--out-dir " +
          dir);
  ASSERT_EQ(c.code, 0) << c.err;
  const std::string bb = dir + "/bb_motion.track.json", gauss = dir + "/gauss_motion.track.json";
  const nlohmann::json cert = nlohmann::json::parse(slurp(bb));
  EXPECT_EQ(cert.at("kind"), "obspace track certificate");
  EXPECT_EQ(cert.at("scores").size(), 39u);
  EXPECT_DOUBLE_EQ(cert.at("max_level").get<double>(), 0.975);
  const std::string scene = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_moving.yaml";
  const std::string out = file("risk.json", "");
  const std::string plan = "plan --scene " + scene + " --methods bb,gauss --iterations 20000 " +
                           "--repetitions 1 --episodes 5 --risk 0.05 --track-certificate " + bb +
                           " --track-certificate " + gauss;
  const Result r = run(plan + " --json " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(out));
  EXPECT_DOUBLE_EQ(j.at("risk").get<double>(), 0.05);
  ASSERT_EQ(j.at("rows").size(), 4u);
  const std::vector<std::string> names = {"bb", "bb+alloc", "gauss", "gauss+alloc"};
  for (std::size_t k = 0; k < 4; ++k) {
    const nlohmann::json& row = j.at("rows")[k];
    EXPECT_EQ(row.at("method"), names[k]);
    EXPECT_EQ(row.at("allocation"), k % 2 ? "allocated" : "uniform");
    ASSERT_EQ(row.at("levels").size(), 1u);
    EXPECT_LE(row.at("risk_spent").get<double>(), 0.05 + 1e-12);
    EXPECT_GE(row.at("levels")[0].get<double>(), 0.5);
  }
  EXPECT_DOUBLE_EQ(j.at("rows")[0].at("levels")[0].get<double>(), 0.95);  // uniform: 1 - D / 1
  EXPECT_GE(j.at("rows")[1].at("allocation_rounds").get<int>(), 1);
  // The same seed gives the same rows.
  const std::string again = file("risk2.json", "");
  ASSERT_EQ(run(plan + " --json " + again).code, 0);
  const nlohmann::json k = nlohmann::json::parse(slurp(again));
  for (std::size_t m = 0; m < 4; ++m) {
    EXPECT_EQ(k.at("rows")[m].at("levels"), j.at("rows")[m].at("levels"));
    EXPECT_EQ(k.at("rows")[m].at("arrival_time_mean"), j.at("rows")[m].at("arrival_time_mean"));
  }
  // Refusals: no track certificate, one for another schedule, a level above the certificate's
  // top, a corrupt file.
  expectCleanError("plan --scene " + scene + " --methods bb --risk 0.05 --repetitions 1",
                   "a risk budget needs a track certificate");
  const Result other =
      run("certify-track --family motion --methods bb --samples 50 "
          "--calibration-instances 19 --slice 5 --horizon 60 --offsets 3:3 "
          "--out-dir " +
          dir + "/other");
  ASSERT_EQ(other.code, 0) << other.err;
  expectCleanError("plan --scene " + scene + " --methods bb --risk 0.05 --track-certificate " +
                       dir + "/other/bb_motion.track.json",
                   "the track certificate covers slices every 5 s to 60 s");
  expectCleanError("plan --scene " + scene + " --methods bb --risk 0.001 --track-certificate " + bb,
                   "needs at least 999 calibration instances");
  expectCleanError("plan --scene " + scene + " --methods bb --risk 0.05 --track-certificate " +
                       file("bad.track.json", "{\"kind\": \"obspace track certificate\"}"),
                   "bad.track.json");
  std::filesystem::remove_all(dir);
}
