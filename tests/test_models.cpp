// Every shipped model, found the way an installed program finds it (the model search path, here
// the build tree's share/obspace/models), still has the quality its manifest records: a short
// evaluation on its own family and protocol (100 tasks per alpha instead of 1000, 20,000 truth
// samples instead of 100,000, 10 instances instead of 50 under the family protocol).
//
// Tolerance, from the sampling error of the short run: the mean over alphas of the coverage
// error may differ from the recorded one by 0.3 pp plus 35% of it (family models' errors vary
// between instances: 10 instances give a spread of about 20% in a mean of 5 pp), and the mean
// correctness may be at most 4 points below the recorded one (100 tasks: sd 1-2 points). A model
// trained for another obstacle, an uncalibrated or a damaged one misses these by far (a wrong
// family's model is refused outright).

#include <gtest/gtest.h>

#include <fstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include <obspace/learned/nn.hpp>
#include <obspace/scenarios/evaluation.hpp>

#include "learned_runtime.hpp"
#include "test_util.hpp"

namespace obspace {
namespace {

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v)
    s += x;
  return s / static_cast<double>(v.size());
}

class ShippedModel : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(ShippedModel, ReproducesItsRecordedQuality) {
  const auto [family, protocol] = GetParam();
  // Under the sanitizers the behavior family model's run (10 instances, each fitting its GMM)
  // took over 300 s; its code paths run there in the behavior paper model's and the motion family
  // model's cases, and this one in the release stage (docs/reliability.md).
  if (test::kSanitized && std::string_view(family) == "behavior" &&
      std::string_view(protocol) == "family")
    GTEST_SKIP() << "behavior_family runs in the release build (over 300 s under the sanitizers)";
  test::learnedRuntime();
  const std::filesystem::path model = shippedModelPath(family, protocol);
  std::ifstream in(model.string() + ".json");
  ASSERT_TRUE(in) << model << ".json";
  const nlohmann::json manifest = nlohmann::json::parse(in);
  ASSERT_TRUE(manifest.contains("evaluation"))
      << model << ".json records no evaluation (calibrate and qualify rewrite the manifest): run "
      << "scripts/regenerate_results.sh evaluation";
  const nlohmann::json& recorded = manifest.at("evaluation");

  scenarios::EvaluationConfig c;
  c.family = family;
  c.protocol = scenarios::parseProtocol(protocol);
  c.methods = scenarios::parseMethodList("nn:100", test::generators());
  c.runtime = test::learnedRuntime();
  c.alphas = recorded.at("alphas").get<std::vector<double>>();
  c.tasks = 100;
  c.truth = 20000;
  c.instances = 10;
  c.seed = 1;
  c.threads = 2;
  const scenarios::EvaluationResult r = scenarios::evaluate(c);
  std::vector<double> mae, correct;
  for (const auto& row : r.rows) {
    mae.push_back(row.mae_pp);
    correct.push_back(row.correctness);
  }
  const double rec_mae = mean(recorded.at("mae_pp").get<std::vector<double>>());
  const double rec_correct = mean(recorded.at("correctness").get<std::vector<double>>());
  EXPECT_NEAR(mean(mae), rec_mae, 0.3 + 0.35 * rec_mae) << family << "_" << protocol;
  EXPECT_GE(mean(correct), rec_correct - 0.04) << family << "_" << protocol;
  std::printf("[ %s_%s ] mean error %.3f pp (recorded %.3f), correctness %.3f (recorded %.3f)\n",
              family, protocol, mean(mae), rec_mae, mean(correct), rec_correct);
}

INSTANTIATE_TEST_SUITE_P(
    All, ShippedModel,
    ::testing::Values(std::pair{"motion", "paper"}, std::pair{"motion", "family"},
                      std::pair{"behavior", "paper"}, std::pair{"behavior", "family"},
                      std::pair{"sensor", "paper"}, std::pair{"sensor", "family"}),
    [](const auto& info) { return std::string(info.param.first) + "_" + info.param.second; });

// Inputs far from the training range (issue 12, item 3). Each shipped family model whitens its
// input by the samples' mean and covariance, so it gives the same space moved by an offset of
// 1e6 m (position is not an input: area within 1%, centroid moved by the offset), and for
// spreads of 1e-3 and 1e4 (the spread is an input, far outside the trained range there) still a
// valid polygon holding the samples' mean whose area is within 0.2-5x the base space's scaled by
// the square. Sample counts inside the trained range give spaces of comparable size; others are
// refused with the range in the message.
TEST(ShippedModel, FamilyModelsHandleOtherCountsOffsetsAndSpreads) {
  test::learnedRuntime();
  const Eigen::Matrix2d cov = (Eigen::Matrix2d() << 9.0, 2.0, 2.0, 4.0).finished();
  for (const char* family : {"motion", "behavior", "sensor"}) {
    MethodOptions config;
    config.set("family", family);
    const GeneratorPtr nn = test::generators().make("nn", config);
    const auto& model = dynamic_cast<const NnGenerator&>(*nn).model();
    const auto [lo, hi] = model.acceptedCounts();
    ASSERT_GT(hi, 100) << family;
    ASSERT_LT(lo, 100) << family;
    const PointMatrix base = test::gaussian(100, Point2(3.0, -2.0), cov, 7);
    const ConvexPolygon p = nn->generate(Samples(base), 0.9);
    ASSERT_GT(p.area(), 0.0) << family;
    for (const int n : {30, 50, 200, 1000}) {
      const Samples s(test::gaussian(n, Point2(3.0, -2.0), cov, 8));
      if (n < lo || n > hi) {
        try {
          nn->generate(s, 0.9);
          ADD_FAILURE() << family << " n=" << n << " accepted outside " << lo << "-" << hi;
        } catch (const InvalidInput& e) {
          EXPECT_NE(std::string(e.what()).find("trained for " + std::to_string(lo) + " to " +
                                               std::to_string(hi) + " samples"),
                    std::string::npos)
              << e.what();
        }
        continue;
      }
      const ConvexPolygon q = nn->generate(s, 0.9);
      EXPECT_GT(q.area(), 0.3 * p.area()) << family << " n=" << n;
      EXPECT_LT(q.area(), 3.0 * p.area()) << family << " n=" << n;
    }
    const PointMatrix shifted = base.rowwise() + Eigen::RowVector2d(1e6, -1e6);
    const ConvexPolygon far = nn->generate(Samples(shifted), 0.9);
    EXPECT_NEAR(far.area(), p.area(), 0.01 * p.area()) << family;
    EXPECT_LT((far.centroid() - p.centroid() - Point2(1e6, -1e6)).norm(),
              1e-3 * std::sqrt(p.area()))
        << family;
    // Far outside the trained spreads the fit check may refuse (it never returns a space that
    // holds far less of its samples than on the family); without it the space stays valid.
    MethodOptions unchecked = config;
    unchecked.set("fit_check", "off");
    const GeneratorPtr raw = test::generators().make("nn", unchecked);
    for (const double spread : {1e-3, 1e4}) {
      const PointMatrix pts = base * spread;
      try {
        const ConvexPolygon checked = nn->generate(Samples(pts), 0.9);
        EXPECT_GE(checked.coverage(pts), model.fitThreshold(0.9)) << family << " " << spread;
      } catch (const ModelMismatch&) {
        std::printf("[ %s ] spread %g: refused by the fit check\n", family, spread);
      }
      const ConvexPolygon scaled = raw->generate(Samples(pts), 0.9);
      const double ratio = scaled.area() / (p.area() * spread * spread);
      EXPECT_GT(ratio, 0.2) << family << " spread " << spread;
      EXPECT_LT(ratio, 5.0) << family << " spread " << spread;
      EXPECT_TRUE(scaled.contains(Point2(pts.colwise().mean().transpose())))
          << family << " spread " << spread;
      std::printf("[ %s ] spread %g: area / (base area x spread^2) = %.3f\n", family, spread,
                  ratio);
    }
  }
}

// Batched spaces (NnGenerator::generateSpaces, what `spaces: {batch: true}` uses) equal one set at
// a time up to LibTorch's rounding, and a set the fit check refuses alone is refused in a batch.
TEST(ShippedModel, BatchedSpacesMatchOneAtATimeAndRefuseAsItDoes) {
  test::learnedRuntime();
  const Eigen::Matrix2d cov = (Eigen::Matrix2d() << 9.0, 2.0, 2.0, 4.0).finished();
  for (const char* family : {"motion", "behavior", "sensor"}) {
    MethodOptions config;
    config.set("family", family);
    const GeneratorPtr nn = test::generators().make("nn", config);
    ASSERT_TRUE(nn->batches());
    std::vector<Samples> sets;
    for (int k = 0; k < 20; ++k)
      sets.emplace_back(test::gaussian(100, Point2(10.0 * k, -3.0 * k), (1.0 + 0.2 * k) * cov,
                                       static_cast<std::uint64_t>(100 + k)));
    std::vector<const Samples*> pointers;
    for (const Samples& s : sets)
      pointers.push_back(&s);
    const std::vector<ObstacleSpace> batched = nn->generateSpaces(pointers, 0.9);
    ASSERT_EQ(batched.size(), sets.size());
    for (std::size_t k = 0; k < sets.size(); ++k) {
      const ConvexPolygon one = nn->generate(sets[k], 0.9);
      const ConvexPolygon& many = batched[k].parts().front();
      ASSERT_EQ(many.size(), one.size()) << family << " " << k;
      for (std::size_t v = 0; v < one.size(); ++v)
        EXPECT_LT((many.vertices()[v] - one.vertices()[v]).norm(), 1e-6 * std::sqrt(one.area()))
            << family << " " << k;
    }
    for (const double spread : {1e-3, 1e4}) {
      const Samples odd(test::gaussian(100, Point2(0.0, 0.0), spread * cov, 5));
      bool alone = false, in_batch = false;
      try {
        nn->generate(odd, 0.9);
      } catch (const ModelMismatch&) {
        alone = true;
      }
      std::vector<const Samples*> with = pointers;
      with.insert(with.begin() + 3, &odd);
      try {
        nn->generateSpaces(with, 0.9);
      } catch (const ModelMismatch&) {
        in_batch = true;
      }
      EXPECT_EQ(alone, in_batch) << family << " spread " << spread;
    }
  }
}

// Issue 12: each shipped family model, certified (split conformal, delta 0.05) on the fewest
// calibration instances the rule allows (19), keeps its correctness on fresh instances: 200
// test tasks on 20 instances the calibration never saw. With K = 19 the covered share of new
// tasks is Beta(19, 1) distributed (mean 95%, below 80% with probability 1.4%), so 80% is the
// bound a sound certificate meets; an uncalibratable model (needed scales beyond 50x) or one
// whose spaces do not vary with the obstacle fails it.
TEST(ShippedModel, FamilyModelsCertifiedOnFewInstancesKeepCorrectnessOnFreshOnes) {
  test::learnedRuntime();
  // Under the sanitizers the behavior family (39 GMM fits) is left out: over 5 minutes at -O1.
  const std::vector<const char*> families =
      test::kSanitized ? std::vector<const char*>{"motion", "sensor"}
                       : std::vector<const char*>{"motion", "behavior", "sensor"};
  for (const char* family : families) {
    scenarios::EvaluationConfig c;
    c.family = family;
    c.protocol = scenarios::Protocol::kFamily;
    c.methods = scenarios::parseMethodList("nn:100", test::generators());
    c.runtime = test::learnedRuntime();
    c.alphas = {0.8, 0.95};
    c.tasks = 100;
    c.truth = 5000;
    c.instances = 20;
    c.certify = 0.05;
    c.certify_rule = scenarios::CertificateRule::kMarginal;
    c.calibration_instances = 19;
    c.seed = 3;
    c.threads = 2;
    const scenarios::EvaluationResult r = scenarios::evaluate(c);
    ASSERT_EQ(r.rows.size(), 2u);
    for (const auto& row : r.rows) {
      EXPECT_TRUE(row.certified) << family;
      EXPECT_GT(row.scale, 0.5) << family;
      EXPECT_LT(row.scale, 2.0) << family;
      EXPECT_GE(row.correctness, 0.80) << family << " alpha " << row.alpha;
      std::printf("[ %s ] alpha %.2f: certified scale %.3f, correctness %.2f on fresh instances\n",
                  family, row.alpha, row.scale, row.correctness);
    }
  }
}

}  // namespace
}  // namespace obspace
