// Trust (docs/certificates.md, docs/architecture.md "Provenance"): a certificate is applied only
// to the generator it was made for, a space that does not fit its samples is refused, rows with
// nothing to measure say so, every output names what made it, and the command line behaves the
// same way in every subcommand. Each case of the issue's "Why" has a test here.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"

namespace {

namespace fs = std::filesystem;
using obspace::test::Result;
using obspace::test::slurp;

const std::string kSource = OBSPACE_SOURCE_DIR;
const std::string kModels = kSource + "/scenarios/models/";

Result run(const std::string& args) {
  return obspace::test::runShell(std::string(OBSPACE_BIN) + " " + args);
}

std::string path(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("obspace_trust_" + std::to_string(getpid()));
  fs::create_directories(d);
  return (d / name).string();
}

std::string file(const std::string& name, const std::string& text) {
  const std::string p = path(name);
  std::ofstream(p) << text;
  return p;
}

// A refusal: exit 2, nothing on stdout, one line on stderr holding every needle.
void expectRefused(const std::string& args, const std::vector<std::string>& needles) {
  const Result r = run(args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  for (const std::string& n : needles)
    EXPECT_NE(r.err.find(n), std::string::npos) << args << "\nmissing '" << n << "' in " << r.err;
}

// 100 samples of a sensor-family obstacle, and a small certificate of METHOD:100 on sensor
// (marginal rule, K = 19, 2,000 truth samples: seconds, not the bundled ones' minutes).
const std::string& sensorSamples() {
  static const std::string p = [] {
    const std::string out = path("sensor100.csv");
    EXPECT_EQ(run("sample --family sensor --instance-seed 11 --n 100 --out " + out).code, 0);
    return out;
  }();
  return p;
}

std::string smallCertificate(const std::string& method, const std::string& extra = "") {
  const std::string out = path(method + "_sensor.cert.json");
  const Result r = run("certify --method " + method +
                       ":100 --family sensor --alphas 0.9 --rule "
                       "marginal --calibration-instances 19 --truth 2000 " +
                       extra + " --out " + out);
  EXPECT_EQ(r.code, 0) << r.err;
  return out;
}

TEST(Trust, ACertificateIsRefusedForAnotherModelFamilyOrOption) {
  const std::string nn = smallCertificate("nn");
  const std::string in = " --alpha 0.9 --input " + sensorSamples() + " --certificate ";
  // Another family's model (with --nn-other-family the identity check names the checksum).
  expectRefused("generate --method nn --model motion_family.obsnn" + in + nn,
                {"trained for family 'motion', not 'sensor'"});
  expectRefused("generate --method nn --model behavior_family.obsnn --nn-other-family" + in + nn,
                {nn, "the certificate is for another generator: model_fnv1a64 is"});
  // The same family's other model.
  expectRefused("generate --method nn --model sensor_paper.obsnn --nn-fit-check off" + in + nn,
                {"model_fnv1a64 is", "in the certificate"});
  // Another family named for the samples.
  expectRefused("generate --method nn --family behavior" + in + nn, {"model_fnv1a64 is"});
  // evaluate with another model under the certificate.
  expectRefused(
      "evaluate --family sensor --protocol family --methods nn:100 --alphas 0.9 "
      "--tasks 4 --instances 2 --truth 2000 --nn-model motion_family.obsnn "
      "--nn-other-family --certificate " +
          nn,
      {nn, "model_fnv1a64 is"});
  // The generator it was made for passes and writes the scale it applied.
  const Result ok = run("generate --method nn --json -" + in + nn);
  ASSERT_EQ(ok.code, 0) << ok.err;
  const nlohmann::json space = nlohmann::json::parse(ok.out);
  const nlohmann::json cert = nlohmann::json::parse(slurp(nn));
  EXPECT_EQ(space.at("certified_scale"), cert.at("scales")[0][0]);
  EXPECT_EQ(space.at("identity"), cert.at("identity"));

  // Classical options and multi's base are part of the identity.
  const std::string ilp = smallCertificate("ilp");
  expectRefused("generate --method ilp --grid 16 --bandwidth-scale 3" + in + ilp,
                {"grid is 128 in the certificate, 16 here"});
  const std::string multi = smallCertificate("multi");
  expectRefused("generate --method multi --multi-base bb" + in + multi,
                {"base.method is ilp in the certificate, bb here"});
  EXPECT_EQ(run("generate --method ilp" + in + ilp).code, 0);
}

TEST(Trust, OldCertificatesAreRefusedWithTheCommandThatRemakesThem) {
  const std::string old = file("old.cert.json", R"({"kind": "obspace certificate",
    "method": "nn", "samples": 100, "family": "sensor", "alphas": [0.8, 0.9, 0.95],
    "scales": [0.99, 0.97, 0.98], "delta": 0.05, "confidence_delta": 0.05,
    "calibration_instances": 100, "truth": 20000, "seed": 1, "version": "0.2.0"})");
  expectRefused("generate --method nn --family sensor --alpha 0.9 --input " + sensorSamples() +
                    " --certificate " + old,
                {"names no generator identity",
                 "obspace certify --method nn:100 --family sensor --alphas 0.8,0.9,0.95"});
}

// Every bundled certificate has an identity, and it is the identity of the generator a user
// gets by default for its method on its family (so the bundled ones are today's).
TEST(Trust, BundledCertificatesNameTheShippedGenerators) {
  int seen = 0;
  for (const auto& e : fs::directory_iterator(kSource + "/scenarios/certificates")) {
    if (e.path().extension() != ".json")
      continue;
    ++seen;
    const nlohmann::json c = nlohmann::json::parse(slurp(e.path()));
    ASSERT_TRUE(c.contains("identity")) << e.path();
    ASSERT_TRUE(c.contains("provenance")) << e.path();
    const std::string method = c.at("identity").at("method");
    const std::string base =
        method == "multi" ? c.at("identity").at("base.method").get<std::string>() : "";
    const bool learned = method == "nn" || base == "nn";
    const Result g =
        run("generate --method " + (base.empty() || base == "ilp" ? method : "multi-" + base) +
            " --family " + c.at("family").get<std::string>() + " --alpha 0.9 --json - --input " +
            sensorSamples() + (learned ? " --nn-fit-check off" : ""));
    ASSERT_EQ(g.code, 0) << e.path() << ": " << g.err;
    nlohmann::json id = nlohmann::json::parse(g.out).at("identity");
    nlohmann::json want = c.at("identity");
    id.erase("noted");
    want.erase("noted");
    EXPECT_EQ(id, want) << e.path();
  }
  EXPECT_GT(seen, 0);
}

TEST(Trust, AModelThatDoesNotFitItsSamplesIsRefused) {
  // Two tight clusters 50 m apart: not the sensor paper model's one obstacle.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 3.0);
  std::string csv;
  for (int i = 0; i < 100; ++i)
    csv += std::to_string((i % 2 ? 0.0 : 50.0) + n(rng)) + "," + std::to_string(n(rng)) + "\n";
  const std::string two = file("two_clusters.csv", csv);
  expectRefused("generate --method nn --family sensor --protocol paper --alpha 0.9 --input " + two,
                {"this model does not fit these samples", "sensor_paper.obsnn",
                 "holds 0.0% of its 100 input samples"});
  // The behavior paper model on another behavior obstacle than its own.
  const std::string other = path("behavior5.csv");
  ASSERT_EQ(run("sample --family behavior --instance-seed 5 --n 100 --out " + other).code, 0);
  expectRefused(
      "generate --method nn --family behavior --protocol paper --alpha 0.9 --input " + other,
      {"does not fit", "behavior_paper.obsnn"});
  // The expert's override keeps the space (and says how much of its input it holds).
  const Result forced =
      run("generate --method nn --family sensor --protocol paper --alpha 0.9 "
          "--nn-fit-check off --json - --input " +
          two);
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_EQ(nlohmann::json::parse(forced.out).at("coverage_of_input"), 0.0);
  // The model's own family passes.
  EXPECT_EQ(run("generate --method nn --family sensor --alpha 0.9 --input " + sensorSamples()).code,
            0);
}

const std::string kScene = R"(name: trust
alpha: 0.9
world: {x: [-10, 10], y: [-6, 6]}
ego: {start: [-9, 0], goal: [9, 0], speed: 2, separation: 0.4, acceleration: 2, goal_tolerance: 0.3}
time: {horizon: 40, slice: 40}
planner: {name: RRTConnect, iterations: 20000, repetitions: 1}
episodes: 2
obstacles:
  - {family: sensor, instance: 3, position: POSITION, visible: VISIBLE MODEL}
)";

std::string scene(const std::string& name, const std::string& position, int visible,
                  const std::string& model = "") {
  std::string t = kScene;
  t.replace(t.find("POSITION"), 8, position);
  t.replace(t.find("VISIBLE"), 7, std::to_string(visible));
  t.replace(t.find(" MODEL"), 6, model.empty() ? "" : ", model: " + model);
  return file(name, t);
}

TEST(Trust, AScenesOwnModelIsCheckedAtLoad) {
  // The sensor paper model on another sensor obstacle than its own (its fixed normalisation
  // puts its spaces where the paper's instance is): refused at load, naming the obstacle.
  const std::string bad = scene("bad_model.yaml", "[2, 1]", 100, kModels + "sensor_paper.obsnn");
  expectRefused("plan --scene " + bad + " --methods nn",
                {bad, "obstacles[0].model", "does not fit"});
  // A visible count outside what the model accepts: file, key and range.
  const std::string many = scene("many.yaml", "[2, 1]", 500, kModels + "sensor_family.obsnn");
  expectRefused("plan --scene " + many + " --methods nn",
                {many, "obstacles[0].visible: 500 is outside the 30 to 200 samples"});
  // The shipped model (no model key) is checked before any work as well.
  const std::string shipped = scene("shipped.yaml", "[2, 1]", 500);
  expectRefused("plan --scene " + shipped + " --methods nn,bb",
                {shipped, "obstacles[0] (sensor): visible: 500 is outside the 30 to 200"});
  EXPECT_EQ(run("plan --scene " + shipped + " --methods bb --episodes 0").code, 0);
}

TEST(Trust, ASceneCertificateForAnotherModelIsRefused) {
  const std::string nn = smallCertificate("nn");
  // The paper model on its own obstacle (instance 2026 placed as the paper protocol draws it)
  // fits; the certificate made for the family model is still not for it.
  std::string t = kScene;
  t.replace(t.find("instance: 3"), 11, "instance: 2026");
  t.replace(t.find("POSITION"), 8, "[-0.06021893399888256, -34.6380685743406]");
  t.replace(t.find("VISIBLE"), 7, "100");
  t.replace(t.find(" MODEL"), 6, ", model: " + kModels + "sensor_paper.obsnn");
  t.replace(t.find("y: [-6, 6]"), 10, "y: [-40, 6]");
  const std::string paper = file("paper_scene.yaml", t);
  expectRefused("plan --scene " + paper + " --methods nn --certificate " + nn,
                {paper, "obstacles[0] (sensor, method nn)", "model_fnv1a64 is"});
}

TEST(Trust, RowsWithNothingToMeasureWriteNullAndNa) {
  const std::string s = scene("no_flights.yaml", "[2, 1]", 60);
  const Result r = run("plan --scene " + s + " --methods bb --episodes 0 --json - ");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json row = nlohmann::json::parse(r.out).at("rows")[0];
  EXPECT_EQ(row.at("flights"), 0);
  for (const char* k : {"min_distance_m", "max_tracking_error_m", "los_rate", "los_upper95"})
    EXPECT_TRUE(row.at(k).is_null()) << k << ": " << row.at(k);
  const Result md = run("plan --scene " + s + " --methods bb --episodes 0 --markdown -");
  ASSERT_EQ(md.code, 0) << md.err;
  EXPECT_NE(md.out.find("| n/a | n/a | n/a | n/a |"), std::string::npos) << md.out;
}

TEST(Trust, AStartInsideAMethodsSpaceIsTheRowsReason) {
  // bb's box of 10 samples reaches the start; expert's tuned space does not.
  const std::string s = scene("blocked.yaml", "[-4.6, 0]", 10);
  const Result r = run("plan --scene " + s + " --methods bb,expert --seed 1 --episodes 0 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rows = nlohmann::json::parse(r.out).at("rows");
  EXPECT_NE(rows[0].at("reason").get<std::string>().find("the start lies within"),
            std::string::npos);
  EXPECT_EQ(rows[0].at("solved_runs"), 0);
  EXPECT_TRUE(rows[1].at("reason").is_null());
  EXPECT_NE(r.err.find("plan: bb run 1/1: not solved (the start lies within"), std::string::npos)
      << r.err;
}

// The provenance every JSON carries, with the keys docs/architecture.md lists.
void expectProvenance(const nlohmann::json& j, const std::string& what) {
  ASSERT_TRUE(j.contains("provenance")) << what;
  const nlohmann::json& p = j.at("provenance");
  EXPECT_EQ(p.at("obspace_version"), OBSPACE_VERSION) << what;
  EXPECT_TRUE(p.at("revision").is_string()) << what;
  EXPECT_TRUE(p.at("dirty").is_boolean()) << what;
  EXPECT_EQ(p.at("command").get<std::string>().rfind("build/bin/obspace ", 0), 0u) << what;
  EXPECT_TRUE(p.at("seeds").is_object()) << what;
  EXPECT_TRUE(p.at("generators").is_array()) << what;
  for (const auto& g : p.at("generators"))
    EXPECT_TRUE(g.at("method").is_string()) << what;
  EXPECT_TRUE(p.at("models").is_array()) << what;
}

TEST(Trust, EveryOutputNamesWhatMadeIt) {
  const std::string in = " --input " + sensorSamples();
  const Result g = run("generate --method nn --family sensor --alpha 0.9 --json -" + in);
  ASSERT_EQ(g.code, 0) << g.err;
  const nlohmann::json gj = nlohmann::json::parse(g.out);
  expectProvenance(gj, "generate");
  ASSERT_EQ(gj.at("provenance").at("models").size(), 1u);
  EXPECT_EQ(gj.at("provenance").at("models")[0].at("name"), "sensor_family.obsnn");
  const nlohmann::json manifest =
      nlohmann::json::parse(slurp(kModels + "sensor_family.obsnn.json"));
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(manifest.at("model_fnv1a64").get<std::uint64_t>()));
  EXPECT_EQ(gj.at("provenance").at("models")[0].at("fnv1a64"), hex);
  const Result c = run("compare --methods gauss,nn --family sensor --alphas 0.9 --json -" + in);
  ASSERT_EQ(c.code, 0) << c.err;
  expectProvenance(nlohmann::json::parse(c.out), "compare");
  const Result e =
      run("evaluate --family sensor --protocol family --methods gauss:100 --alphas 0.9 "
          "--tasks 4 --instances 2 --truth 2000 --json -");
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json ej = nlohmann::json::parse(e.out);
  expectProvenance(ej, "evaluate");
  EXPECT_EQ(ej.at("rows")[0].at("identity").at("method"), "gauss");
  EXPECT_EQ(ej.at("provenance").at("seeds").at("seed"), 1);
  expectProvenance(nlohmann::json::parse(slurp(smallCertificate("gauss"))), "certify");
  const Result p = run("plan --scene " + scene("prov.yaml", "[2, 1]", 60) +
                       " --methods gauss --episodes 0 --json -");
  ASSERT_EQ(p.code, 0) << p.err;
  expectProvenance(nlohmann::json::parse(p.out), "plan");
  const Result m = run("models --json -");
  ASSERT_EQ(m.code, 0) << m.err;
  expectProvenance(nlohmann::json::parse(m.out), "models");
  // A dataset's header (a container: magic, version, header length, header JSON) and a trained
  // model's manifest.
  const std::string data = path("prov.obsds");
  ASSERT_EQ(run("dataset --family sensor --protocol family --instances 2 --validation-instances 1 "
                "--labels 0 --pool 300 --alphas 0.8,0.9 --out " +
                data)
                .code,
            0);
  const std::string bytes = slurp(data);
  std::uint64_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 8);
  expectProvenance(nlohmann::json::parse(bytes.substr(20, length)), "dataset");
  const std::string model = path("prov.obsnn");
  const Result t = run("train --data " + data + " --out " + model +
                       " --steps 2 --batch 4 --validate-every 0 --validation-tasks 5 --d-model 8 "
                       "--heads 2 --layers 1 --ff 8 --head-hidden 8 --input whiten --output "
                       "support --coverage-truth 50 --fit-tasks 0 --threads 1");
  ASSERT_EQ(t.code, 0) << t.err;
  expectProvenance(nlohmann::json::parse(slurp(model + ".json")), "train");
  // Markdown and pictures carry the one-line footer.
  const Result md =
      run("evaluate --family sensor --protocol family --methods gauss:100 "
          "--alphas 0.9 --tasks 4 --instances 2 --truth 2000 --markdown -");
  EXPECT_NE(md.out.find(std::string("_obspace ") + OBSPACE_VERSION + ", revision "),
            std::string::npos)
      << md.out;
}

TEST(Trust, TheCommandLineBehavesAlikeEverywhere) {
  // compare --json - writes JSON alone; compare takes nn.
  const Result c = run("compare --methods gauss,nn --family sensor --alphas 0.9 --json - --input " +
                       sensorSamples());
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_TRUE(nlohmann::json::accept(c.out)) << c.out;
  // --threads 0 (all cores) is accepted, a negative count refused, in every subcommand.
  for (const std::string& args :
       {std::string("evaluate --family sensor --protocol family --methods gauss:100 --alphas 0.9 "
                    "--tasks 2 --instances 1 --truth 2000"),
        "certify --method gauss:100 --family sensor --alphas 0.9 --rule marginal "
        "--calibration-instances 19 --truth 2000 --out " +
            path("t0.json"),
        "plan --scene " + scene("threads.yaml", "[2, 1]", 60) + " --methods gauss --episodes 2",
        "dataset --family sensor --protocol family --instances 1 --validation-instances 1 "
        "--labels 0 --pool 300 --alphas 0.9 --out " +
            path("t0.obsds")}) {
    EXPECT_EQ(run(args + " --threads 0").code, 0) << args;
    expectRefused(args + " --threads -1", {"--threads"});
  }
  // Negative or absurd counts never reach an internal error.
  const std::string ev = "evaluate --family sensor --protocol family --methods gauss:100 ";
  expectRefused(ev + "--calibration-instances -3 --calibrate-to 0.9", {"--calibration-instances"});
  expectRefused(ev + "--tasks -1", {"--tasks"});
  expectRefused(ev + "--pool -5", {"--pool"});
  expectRefused(ev + "--calibration-tasks 0 --calibrate-to 0.9", {"--calibration-tasks"});
  expectRefused("train --data x --out y --heads 0", {"--heads"});
  expectRefused("dataset --family sensor --pool -1 --out " + path("neg.obsds"), {"--pool"});
  // An unknown family is named as unknown, wherever it is given.
  for (const std::string& args :
       {std::string("evaluate --family sensr --methods gauss:100"),
        "certify --method gauss:100 --family sensr --out " + path("u.json"),
        "generate --method nn --family sensr --alpha 0.9 --input " + sensorSamples(),
        "dataset --family sensr --out " + path("u.obsds")})
    expectRefused(args, {"unknown family 'sensr'"});
  // Certified means the conditional rule unless asked otherwise, with K of at least its minimum.
  expectRefused(ev + "--alphas 0.9 --certify 0.05 --calibration-instances 20",
                {"the conditional rule at delta 0.05 and confidence delta 0.05 needs at least 59 "
                 "calibration instances (have 20)"});
  // An option no listed method reads, and one the method does not read.
  expectRefused("generate --method gauss --grid 64 --alpha 0.9 --input " + sensorSamples(),
                {"--grid: method gauss does not read it"});
  expectRefused(
      "generate --method ilp --option ilp.window=3 --alpha 0.9 --input " + sensorSamples(),
      {"method ilp does not read the option 'window'", "its options: "});
}

}  // namespace
