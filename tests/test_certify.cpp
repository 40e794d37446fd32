// Split-conformal certificates: the order-statistic rule against known answers, and a
// certificate's guarantee holding on fresh instances in a short run.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <numeric>
#include <random>
#include <tuple>

#include <fstream>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/scenarios/certify.hpp>

#include "learned_runtime.hpp"
#include "test_util.hpp"

namespace obspace::scenarios {
namespace {

TEST(Certify, ConformalRankIsCeilOfKPlusOneTimesOneMinusDelta) {
  EXPECT_EQ(conformalRank(19, 0.05), 19u);              // ceil(20 * 0.95) = 19: the largest of 19
  EXPECT_EQ(conformalRank(99, 0.1), 90u);               // ceil(100 * 0.9) = 90
  EXPECT_EQ(conformalRank(100, 0.05), 96u);             // ceil(101 * 0.95) = ceil(95.95) = 96
  EXPECT_EQ(conformalRank(39, 0.05), 38u);              // ceil(40 * 0.95) = 38
  EXPECT_THROW(conformalRank(18, 0.05), InvalidInput);  // ceil(19 * 0.95) = 19 > 18
  try {
    conformalRank(10, 0.05);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("needs at least 19 calibration instances"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(conformalRank(100, 0.0), InvalidInput);
  EXPECT_THROW(conformalRank(100, 1.0), InvalidInput);
  // The quantile is that order statistic of the scores, whatever their order.
  std::vector<double> scores(99);
  std::iota(scores.begin(), scores.end(), 1.0);  // 1..99
  std::reverse(scores.begin(), scores.end());
  EXPECT_EQ(certifiedQuantile(scores, CertificateRule::kMarginal, 0.1, 0.0), 90.0);
  // Exchangeable scores: a new score exceeds the quantile with probability <= delta. Checked on
  // uniform scores: P(U > U_(k)) = 1 - k / (K + 1) exactly.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int above = 0;
  const int trials = 20000;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> s(39);
    for (double& x : s)
      x = u(rng);
    above += u(rng) > certifiedQuantile(s, CertificateRule::kMarginal, 0.05, 0.0);
  }
  EXPECT_NEAR(static_cast<double>(above) / trials, 1.0 - 38.0 / 40.0, 0.006);  // 0.05, sd 0.0015
}

TEST(Certify, ConditionalRankIsTheBinomialOrderStatistic) {
  EXPECT_EQ(conditionalRank(100, 0.05, 0.05), 99u);  // P(Bin(100, 0.95) <= 98) >= 0.95 first at 99
  EXPECT_EQ(conditionalRank(200, 0.05, 0.05), 196u);
  EXPECT_GT(conditionalRank(100, 0.05, 0.05), conformalRank(100, 0.05));  // stricter: 99 > 96
  EXPECT_THROW(conditionalRank(50, 0.05, 0.05), InvalidInput);            // needs K >= 59
  std::vector<double> scores(100);
  std::iota(scores.begin(), scores.end(), 1.0);
  EXPECT_EQ(certifiedQuantile(scores, CertificateRule::kConditional, 0.05, 0.05), 99.0);
  EXPECT_EQ(certifiedQuantile(scores, CertificateRule::kMarginal, 0.05, 0.0), 96.0);
}

// The fewest calibration instances each rule needs, and the default K = max(100, that minimum);
// a K below the minimum is refused with the minimum in the message.
TEST(Certify, MinimumCalibrationAndTheDefault) {
  using R = CertificateRule;
  EXPECT_EQ(minimumCalibration(R::kMarginal, 0.05, 0.0), 19u);
  EXPECT_EQ(minimumCalibration(R::kConditional, 0.05, 0.05), 59u);  // 0.95^59 = 0.048 <= 0.05
  EXPECT_EQ(minimumCalibration(R::kConditional, 0.01, 0.05), 299u);
  for (const auto& [rule, delta, cd] :
       {std::tuple{R::kMarginal, 0.05, 0.0}, std::tuple{R::kConditional, 0.05, 0.05},
        std::tuple{R::kConditional, 0.01, 0.05}, std::tuple{R::kConditional, 0.1, 0.01}}) {
    const std::size_t k = minimumCalibration(rule, delta, cd);
    EXPECT_NO_THROW(certificateRank(k, rule, delta, cd)) << k;  // exactly the smallest K
    EXPECT_THROW(certificateRank(k - 1, rule, delta, cd), InvalidInput) << k;
  }
  EXPECT_EQ(defaultCalibration(R::kConditional, 0.05, 0.05), 100);
  EXPECT_EQ(defaultCalibration(R::kConditional, 0.01, 0.05), 299);
  try {
    certificateRank(20, R::kConditional, 0.05, 0.05);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("needs at least 59 calibration instances (have 20)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(parseRule("marginal"), R::kMarginal);
  EXPECT_THROW(parseRule("pac"), InvalidInput);
}

TEST(Certify, WilsonIntervalKnownValues) {
  const Interval a = wilson95(0, 100);
  EXPECT_NEAR(a.lo, 0.0, 1e-12);
  EXPECT_NEAR(a.hi, 0.0370, 1e-4);
  const Interval b = wilson95(50, 100);
  EXPECT_NEAR(b.lo, 0.4038, 1e-4);
  EXPECT_NEAR(b.hi, 0.5962, 1e-4);
}

// A short certification on sensor at alpha 0.9, delta 0.1, 5000 truth samples, 2 threads.
CertifyConfig shortSensorRun(const std::string& method, int calibration_instances) {
  CertifyConfig c;
  c.family = "sensor";
  c.method = {method, 100, {}};
  c.alphas = {0.9};
  c.delta = 0.1;
  c.calibration_instances = calibration_instances;
  c.truth = 5000;
  c.threads = 2;
  return c;
}

// A short run of the whole rule: certify gauss:100 on sensor with K = 39 fresh instances at
// delta 0.1, then evaluate at certified correctness on 200 tasks over 20 other instances. The
// measured correctness must reach 1 - delta up to sampling error (the Wilson interval's upper end
// above 0.9), and the certificate written to a file reads back the same.
TEST(Certify, CertificateHoldsOnFreshInstances) {
  const CertifyConfig c = shortSensorRun("gauss", 39);
  const Certificate cert = certify(c);
  ASSERT_EQ(cert.scales.size(), 1u);
  ASSERT_EQ(cert.scales[0].size(), 1u);
  EXPECT_GT(cert.scales[0][0], 0.5);
  EXPECT_EQ(cert.rule, CertificateRule::kConditional);  // the default rule
  EXPECT_EQ(cert.identity, makeGenerator("gauss")->identity());
  EXPECT_EQ(certify(c).scales, cert.scales);  // deterministic
  const auto path = std::filesystem::temp_directory_path() /
                    ("obspace_cert_" + std::to_string(::getpid()) + ".json");
  saveCertificate(path, cert);
  const Certificate back = loadCertificate(path);
  EXPECT_EQ(back.scales, cert.scales);
  EXPECT_EQ(back.method(), "gauss");
  EXPECT_EQ(back.identity, cert.identity);
  EXPECT_EQ(back.scaleAt(0.9), cert.scales[0][0]);
  EXPECT_EQ(back.scaleAt(0.9, 123.0), cert.scales[0][0]);  // static family: any lead time
  EXPECT_THROW(back.scaleAt(0.8), InvalidInput);
  EXPECT_THROW(back.requireFor(makeGenerator("gauss")->identity(), 50), InvalidInput);
  EXPECT_THROW(back.requireFor(makeGenerator("hotelling")->identity(), 100), InvalidInput);
  EXPECT_NO_THROW(back.requireFor(makeGenerator("gauss")->identity(), 100));
  CertifyConfig marginal = c;  // the training-conditional rule: never a smaller scale
  marginal.rule = CertificateRule::kMarginal;
  const Certificate m = certify(marginal);
  EXPECT_EQ(m.confidence_delta, 0.0);
  EXPECT_GE(cert.scales[0][0], m.scales[0][0]);

  EvaluationConfig e;
  e.family = "sensor";
  e.protocol = Protocol::kFamily;
  e.methods = parseMethodList("gauss:100", test::generators());
  e.runtime = test::learnedRuntime();
  e.alphas = {0.9};
  e.tasks = 200;
  e.instances = 20;
  e.truth = 5000;
  e.pool = 2000;
  e.certify = 0.1;
  e.calibration_instances = 39;
  e.threads = 2;
  const EvaluationResult r = evaluate(e);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_TRUE(r.rows[0].certified);
  EXPECT_GE(r.rows[0].correctness_hi, 0.9) << "correctness " << r.rows[0].correctness;
  EXPECT_LE(r.rows[0].correctness_lo, r.rows[0].correctness);
  EXPECT_LE(r.rows[0].correctness_instance_lo, r.rows[0].correctness);
  EXPECT_GE(r.rows[0].correctness_instance_hi, r.rows[0].correctness);
  // The saved certificate applied instead of calibrating: its scale, its delta, certified rows.
  EvaluationConfig applied = e;
  applied.certify = 0.0;
  applied.certificates = {path.string()};
  const EvaluationResult with_cert = evaluate(applied);
  EXPECT_TRUE(with_cert.rows[0].certified);
  EXPECT_EQ(with_cert.rows[0].scale, cert.scales[0][0]);
  EXPECT_EQ(with_cert.rows[0].delta, 0.1);
  applied.family = "motion";  // a certificate of another family is refused
  EXPECT_THROW(evaluate(applied), InvalidInput);
  applied.family = "sensor";
  applied.alphas = {0.8};  // an alpha it does not certify
  EXPECT_THROW(evaluate(applied), InvalidInput);
  // The certified spaces are the uncertified ones scaled about their centroids: area x scale^2.
  e.certify = 0.0;
  const EvaluationResult plain = evaluate(e);
  EXPECT_FALSE(plain.rows[0].certified);
  EXPECT_NEAR(r.rows[0].mean_area, plain.rows[0].mean_area * r.rows[0].scale * r.rows[0].scale,
              1e-9 * plain.rows[0].mean_area);
  EvaluationConfig bad = e;
  bad.certify = 0.05;
  bad.calibration_instances = 10;  // too few for delta 0.05
  EXPECT_THROW(evaluate(bad), InvalidInput);
}

// A multi-part method certifies like any other: every part scaled about its own centroid.
TEST(Certify, MultiPartSpacesCertify) {
  CertifyConfig c = shortSensorRun("multi", 19);
  c.rule = CertificateRule::kMarginal;
  const Certificate cert = certify(c);
  ASSERT_EQ(cert.scales.size(), 1u);
  EXPECT_TRUE(std::isfinite(cert.scales[0][0]));
  EXPECT_GT(cert.scales[0][0], 0.5);
  EXPECT_EQ(cert.identity.value("base.method"), "ilp");
  // neededScale of a two-part space: the smallest scale whose union holds more than alpha.
  const ObstacleSpace two({ConvexPolygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}}),
                           ConvexPolygon({{5, 0}, {6, 0}, {6, 1}, {5, 1}})});
  PointMatrix truth(4, 2);
  truth << 0.5, 0.5, 5.5, 0.5, 0.5, 0.9, 5.5, 1.4;  // the last needs scale 1.8 about (5.5, 0.5)
  EXPECT_NEAR(neededScale(two, truth, 0.8), 1.8, 1e-6);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

// A certificate is applied only to the generator it was made for: another option (the KDE grid),
// another base of multi, or an older file without an identity is refused with one line naming
// what differs or how to remake it.
TEST(Certify, CertificatesMatchTheirGeneratorsIdentity) {
  CertifyConfig c = shortSensorRun("ilp", 29);
  const Certificate cert = certify(c);
  MethodOptions coarse;
  coarse.set("grid", "16");
  const std::string grid =
      errorOf([&] { cert.requireFor(makeGenerator("ilp", coarse)->identity(), 100); });
  EXPECT_NE(grid.find("grid is 128 in the certificate, 16 here"), std::string::npos) << grid;
  EXPECT_EQ(grid.find('\n'), std::string::npos);  // one line
  MethodOptions bb;
  bb.set("base", "bb");
  const Certificate multi = certify(shortSensorRun("multi", 29));
  EXPECT_NE(errorOf([&] {
              multi.requireFor(makeGenerator("multi", bb)->identity(), 100);
            }).find("base.method is ilp in the certificate, bb here"),
            std::string::npos);
  // Another generator's certificate in evaluate: refused, naming the file and the key.
  const auto path = std::filesystem::temp_directory_path() /
                    ("obspace_cert_id_" + std::to_string(::getpid()) + ".json");
  saveCertificate(path, cert);
  EvaluationConfig e;
  e.family = "sensor";
  e.protocol = Protocol::kFamily;
  e.methods = parseMethodList("ilp:100", test::generators());
  e.runtime = test::learnedRuntime();
  e.methods[0].options = coarse;
  e.alphas = {0.9};
  e.tasks = 10;
  e.instances = 2;
  e.truth = 2000;
  e.pool = 1000;
  e.certificates = {path.string()};
  const std::string applied = errorOf([&] { validate(e); });
  EXPECT_NE(applied.find(path.string()), std::string::npos) << applied;
  EXPECT_NE(applied.find("grid is 128 in the certificate, 16 here"), std::string::npos) << applied;
  // A file of the old format (no identity) is refused with the command that remakes it.
  {
    std::ofstream old(path);
    old << R"({"kind": "obspace certificate", "method": "nn", "samples": 100, "family": "sensor",
              "alphas": [0.8, 0.9], "scales": [1.0, 1.0], "delta": 0.05,
              "calibration_instances": 100, "truth": 20000, "seed": 1, "version": "0.2.0"})";
  }
  const std::string old = errorOf([&] { loadCertificate(path); });
  EXPECT_NE(old.find("names no generator identity"), std::string::npos) << old;
  EXPECT_NE(old.find("obspace certify --method nn:100 --family sensor --alphas 0.8,0.9"),
            std::string::npos)
      << old;
  std::filesystem::remove(path);
}

// A moving family's certificate covers the lead times it was calibrated at, each with its own
// scales, and refuses others and the family's sampling time; a static family refuses lead times.
TEST(Certify, LeadTimesOfAMovingFamily) {
  CertifyConfig c;
  c.family = "motion";
  c.method = {"gauss", 100, {}};
  c.alphas = {0.9};
  c.delta = 0.1;
  c.rule = CertificateRule::kMarginal;
  c.calibration_instances = 9;
  c.truth = 2000;
  c.threads = 2;
  c.lead_times = {10.0, 30.0};
  const Certificate cert = certify(c);
  ASSERT_EQ(cert.scales.size(), 2u);
  EXPECT_TRUE(cert.family_moves);
  EXPECT_TRUE(cert.coversLeadTime(30.0));
  EXPECT_FALSE(cert.coversLeadTime(20.0));
  EXPECT_EQ(cert.scaleAt(0.9, 10.0), cert.scales[0][0]);
  EXPECT_EQ(cert.scaleAt(0.9, 30.0), cert.scales[1][0]);
  EXPECT_NE(errorOf([&] { cert.scaleAt(0.9, 20.0); }).find("lead times 10, 30 s, not 20 s"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { cert.scaleAt(0.9); }).find("not the family's sampling time"),
            std::string::npos);
  EXPECT_NE(guaranteeSentence(cert).find("at one of the certified lead times"), std::string::npos);
  CertifyConfig still = c;
  still.family = "sensor";
  EXPECT_NE(errorOf([&] { certify(still); }).find("do not move"), std::string::npos);
}

}  // namespace
}  // namespace obspace::scenarios
