#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <unistd.h>

#include <obspace/experiments/dataset.hpp>
#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/generators.hpp>

#include "learned_runtime.hpp"
#include "test_util.hpp"

namespace obspace {
namespace {

std::filesystem::path temp(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("obspace_nn_" + std::to_string(getpid()) + "_" + name);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

void spit(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

// nn options for a test model, which has no fit record: the fit check off.
NnOptions unchecked(const std::filesystem::path& model, const std::string& family) {
  NnOptions o;
  o.model = model.string();
  o.family = family;
  o.fit_check = false;
  return o;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

// A small dataset: 3 sensor instances for training, 2 held out.
const Dataset& smallDataset() {
  static const Dataset d = [] {
    scenarios::DatasetSpec spec;
    spec.family = "sensor";
    spec.protocol = scenarios::Protocol::kFamily;
    spec.instances = 3;
    spec.validation_instances = 2;
    spec.pool = 400;
    spec.label_truth = 3000;
    spec.validation_truth = 3000;
    spec.label_frames = 6;
    spec.labels = 4;
    spec.threads = 1;
    return scenarios::buildDataset(spec);
  }();
  return d;
}

// The program's LibTorch settings (one thread): trainModel seeds LibTorch through them.
const TorchProcess& torch() {
  static const TorchProcess process(1);
  return process;
}

TrainConfig tinyTraining(std::uint64_t seed) {
  TrainConfig c;
  c.net.d_model = 16;
  c.net.heads = 2;
  c.net.layers = 1;
  c.net.feedforward = 32;
  c.net.head_hidden = 32;
  c.steps = 12;
  c.batch = 8;
  c.targets = 3;
  c.threads = 1;
  c.validate_every = 4;
  c.validation_tasks = 10;
  c.seed = seed;
  return c;
}

std::vector<double> lossTrace(const TrainConfig& c) {
  std::vector<double> trace;
  trainModel(smallDataset(), c, torch(), [&](const TrainProgress& p) {
    trace.push_back(p.loss);
    trace.push_back(p.validation_mae_pp);
  });
  return trace;
}

TEST(Nn, CanonicalQuadStartsAtSmallestSumCounterClockwise) {
  const ConvexPolygon p({Point2(2, 0), Point2(3, 2), Point2(1, 3), Point2(0, 1)});
  const Quad q = canonicalQuad(p);
  EXPECT_EQ(q[0], 0.0);  // (0, 1) has the smallest x + y
  EXPECT_EQ(q[1], 1.0);
  EXPECT_EQ(q[2], 2.0);  // then counter-clockwise: (2, 0)
  EXPECT_EQ(q[3], 0.0);
}

TEST(Nn, DatasetHasLabelsReachingAlpha) {
  const Dataset& d = smallDataset();
  ASSERT_EQ(d.train.size(), 3u);
  ASSERT_EQ(d.validation.size(), 2u);
  for (const DatasetInstance& inst : d.train) {
    ASSERT_EQ(inst.labels.size(), d.alphas.size());
    for (const auto& labels : inst.labels)
      EXPECT_EQ(labels.size(), 4u);
    EXPECT_EQ(inst.pool.rows(), 400);
  }
  EXPECT_EQ(d.validation[0].truth.rows(), 3000);
  // Labels are sorted by area and reach alpha on the expert's samples: check the smallest label
  // of the first instance covers about alpha of fresh samples of the same instance.
  const Quad& q = d.train[0].labels[2][0];  // alpha 0.9
  const ConvexPolygon p(
      {Point2(q[0], q[1]), Point2(q[2], q[3]), Point2(q[4], q[5]), Point2(q[6], q[7])});
  EXPECT_NEAR(p.coverage(d.train[0].pool), 0.9, 0.05);
}

TEST(Nn, DatasetFileRoundTripsAndRefusesDamage) {
  const auto path = temp("data.obsds");
  saveDataset(path, smallDataset());
  const Dataset back = loadDataset(path);
  EXPECT_EQ(back.family, "sensor");
  EXPECT_EQ(back.train[1].labels[3][2], smallDataset().train[1].labels[3][2]);
  EXPECT_EQ((back.train[2].pool - smallDataset().train[2].pool).cwiseAbs().maxCoeff(), 0.0);

  const std::string bytes = slurp(path);
  spit(path, bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(errorOf([&] { loadDataset(path); }).find("truncated"), std::string::npos);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  spit(path, flipped);
  EXPECT_NE(errorOf([&] { loadDataset(path); }).find("checksum"), std::string::npos);
  spit(path, "not a dataset at all, just text");
  EXPECT_NE(errorOf([&] { loadDataset(path); }).find("not an obspace dataset"), std::string::npos);
  EXPECT_NE(errorOf([&] { loadDataset(temp("missing.obsds")); }).find("cannot open"),
            std::string::npos);
}

// With a fixed seed and one thread, two runs give the same loss trace.
TEST(Nn, TrainingIsDeterministic) {
  const std::vector<double> a = lossTrace(tinyTraining(5));
  const std::vector<double> b = lossTrace(tinyTraining(5));
  const std::vector<double> c = lossTrace(tinyTraining(6));
  ASSERT_EQ(a.size(), 6u);  // 3 reports: loss and held-out error
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Nn, ModelFileRoundTripsAndGeneratesConvexSpaces) {
  const NnModelPtr model = trainModel(smallDataset(), tinyTraining(2), torch());
  ASSERT_EQ(model->scales().size(), 5u);
  for (double s : model->scales())
    EXPECT_GT(s, 0.0);
  const auto path = temp("model.obsnn");
  model->save(path);
  const NnGenerator gen(unchecked(path, "sensor"));
  EXPECT_EQ(gen.model().family(), "sensor");
  const Samples s(smallDataset().validation[0].pool.topRows(100));
  const Samples s2(smallDataset().validation[1].pool.topRows(80));
  const ConvexPolygon direct = NnGenerator(model, false).generate(s, 0.9);
  const ConvexPolygon loaded = gen.generate(s, 0.9);
  ASSERT_EQ(direct.size(), loaded.size());
  for (std::size_t k = 0; k < direct.size(); ++k) {
    EXPECT_LT((direct.vertices()[k] - loaded.vertices()[k]).norm(), 1e-9);
  }
  // Batched (two set sizes) equals one at a time, and so does the count of outputs that needed
  // the convex-hull repair: it is counted per output.
  int repaired = 0, r1 = 0, r2 = 0, r3 = 0;
  const auto batch = model->generate({&s, &s2, &s}, {0.9, 0.8, 0.99}, true, &repaired);
  EXPECT_LT((batch[0].centroid() - direct.centroid()).norm(), 1e-6);
  EXPECT_LT((batch[1].centroid() - model->generate({&s2}, {0.8}, true, &r2)[0].centroid()).norm(),
            1e-6);
  model->generate({&s}, {0.9}, true, &r1);
  model->generate({&s}, {0.99}, true, &r3);
  EXPECT_EQ(repaired, r1 + r2 + r3);
  // The calibration scale is applied about the centroid.
  const ConvexPolygon raw = model->generate({&s}, {0.9}, false)[0];
  EXPECT_NEAR(direct.area() / raw.area(), model->scales()[2] * model->scales()[2], 1e-6);
}

TEST(Nn, RefusesMissingCorruptAndForeignModels) {
  const NnModelPtr model = trainModel(smallDataset(), tinyTraining(3), torch());
  const auto path = temp("m.obsnn");
  model->save(path);
  EXPECT_NE(errorOf([&] {
              NnGenerator g(unchecked(path, "motion"));
            }).find("trained for family 'sensor'"),
            std::string::npos);
  EXPECT_NE(
      errorOf([&] { NnGenerator g(unchecked(temp("none.obsnn").string(), "")); }).find("not found"),
      std::string::npos);
  // A model without a fit record is refused while the fit check is on (the default).
  EXPECT_NE(errorOf([&] { NnGenerator g(model); }).find("has no fit record"), std::string::npos);
  const std::string bytes = slurp(path);
  spit(path, bytes.substr(0, bytes.size() - 100));
  EXPECT_NE(errorOf([&] { NnModel::load(path); }).find("model file"), std::string::npos);
  std::string flipped = bytes;
  flipped[bytes.size() - 50] ^= 0x11;
  spit(path, flipped);
  EXPECT_NE(errorOf([&] { NnModel::load(path); }).find("checksum"), std::string::npos);
  MethodOptions c;  // no model file, no family: nothing to load
  EXPECT_NE(errorOf([&] { test::generators().make("nn", c); }).find("model file"),
            std::string::npos);
  c.set("model", "no_such_model.obsnn");  // not a path: looked for in the search path
  const std::string missing = errorOf([&] { test::generators().make("nn", c); });
  EXPECT_NE(missing.find("looked in: "), std::string::npos) << missing;
  for (const auto& dir : modelSearchPath())
    EXPECT_NE(missing.find(dir.string()), std::string::npos) << dir;
}

// The model folders are the program's (registerLearnedGenerators' model_dirs, searched first);
// the library reads no environment variable, and a registry holds nn only once it is added.
TEST(Nn, ModelFoldersComeFromTheProgram) {
  const std::filesystem::path dir = temp("program_models");
  std::filesystem::create_directories(dir);
  trainModel(smallDataset(), tinyTraining(2), torch())->save(dir / "mine.obsnn");
  EXPECT_EQ(modelSearchPath({dir}).front(), dir);
  EXPECT_EQ(findModel("mine.obsnn", {dir}), dir / "mine.obsnn");
  EXPECT_THROW(findModel("mine.obsnn"), MissingFile);
  GeneratorRegistry registry;
  EXPECT_FALSE(registry.contains("nn"));
  registerLearnedGenerators(registry, {dir});
  EXPECT_THROW(registerLearnedGenerators(registry), InvalidInput);  // nn is there already
  MethodOptions o;
  o.set("model", "mine.obsnn");
  o.set("fit_check", "off");
  EXPECT_EQ(registry.make("nn", o)->identity().method(), "nn");
  EXPECT_THROW(test::generators().make("nn", o), MissingFile);  // another program's folders
}

// Training interrupted after its checkpoint at step 4 and resumed from it ends with the same
// model as training straight through: same weights (outputs) and same calibration.
TEST(Nn, ResumedTrainingEqualsUninterruptedTraining) {
  const TrainConfig straight = tinyTraining(4);  // 12 steps, reports every 4
  const std::shared_ptr<NnModel> whole = trainModel(smallDataset(), straight, torch());

  TrainConfig first = straight;
  first.checkpoint = temp("ckpt");
  struct Interrupted {};
  EXPECT_THROW(trainModel(smallDataset(), first, torch(),
                          [](const TrainProgress& p) {
                            if (p.step == 8)
                              throw Interrupted{};  // before the checkpoint of step 8
                          }),
               Interrupted);
  TrainConfig resumed = straight;
  resumed.resume = first.checkpoint;
  std::vector<int> steps;
  const std::shared_ptr<NnModel> rest = trainModel(
      smallDataset(), resumed, torch(), [&](const TrainProgress& p) { steps.push_back(p.step); });
  EXPECT_EQ(steps, (std::vector<int>{8, 12}));  // continued at step 5
  EXPECT_EQ(rest->scales(), whole->scales());
  const Samples s(smallDataset().validation[0].pool.topRows(100));
  for (double alpha : {0.8, 0.9, 0.99}) {
    const ConvexPolygon a = whole->generate({&s}, {alpha}, false)[0];
    const ConvexPolygon b = rest->generate({&s}, {alpha}, false)[0];
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k)
      EXPECT_EQ(a.vertices()[k], b.vertices()[k]) << "alpha " << alpha << " vertex " << k;
  }
}

}  // namespace
}  // namespace obspace

namespace obspace {
namespace {

// Issue 12's network: whitened input, support-function output, coverage loss.
TrainConfig tinyCoverageTraining(std::uint64_t seed) {
  TrainConfig c = tinyTraining(seed);
  c.net.input = "whiten-scale";
  c.net.output = "support";
  c.net.directions = 12;
  c.visible_min = 40;
  c.visible_max = 150;
  c.coverage_truth = 200;
  return c;
}

// Trains on a dataset without expert labels (the coverage loss needs none); the spaces are
// convex by construction (never repaired), follow a rotation, reflection and translation of the
// samples exactly (the whitening factors them out), and sample counts outside the trained range
// are refused with the range in the message.
TEST(Nn, WhitenedSupportModelIsEquivariantAndRefusesUntrainedCounts) {
  Dataset unlabelled = smallDataset();
  for (DatasetInstance& inst : unlabelled.train)
    inst.labels.clear();
  EXPECT_NE(errorOf([&] { trainModel(unlabelled, tinyTraining(1), torch()); }).find("needs them"),
            std::string::npos);
  const NnModelPtr model = trainModel(unlabelled, tinyCoverageTraining(3), torch());
  EXPECT_EQ(model->acceptedCounts(), std::make_pair(40, 150));
  const auto path = temp("support.obsnn");
  model->save(path);
  const NnModelPtr loaded = NnModel::load(path);
  const PointMatrix pts = smallDataset().validation[0].pool.topRows(100);
  const Samples s(pts);
  const ConvexPolygon p = model->generate({&s}, {0.9})[0];
  EXPECT_LT((loaded->generate({&s}, {0.9})[0].centroid() - p.centroid()).norm(), 1e-9);
  const double th = 2.1;
  Eigen::Matrix2d rot;
  rot << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  const Eigen::Matrix2d flip = (Eigen::Matrix2d() << 1.0, 0.0, 0.0, -1.0).finished();
  for (const Eigen::Matrix2d& m : {Eigen::Matrix2d(rot), Eigen::Matrix2d(rot * flip)}) {
    const Point2 t(250.0, -40.0);
    const Samples moved(PointMatrix((pts * m.transpose()).rowwise() + t.transpose()));
    int repaired = 0;
    const ConvexPolygon q = model->generate({&moved}, {0.9}, true, &repaired)[0];
    EXPECT_EQ(repaired, 0);
    EXPECT_NEAR(q.area(), p.area(), 1e-5 * p.area());
    EXPECT_LT((q.centroid() - (m * p.centroid() + t)).norm(), 1e-5 * std::sqrt(p.area()));
  }
  const Samples few(pts.topRows(30)), many(smallDataset().validation[0].pool.topRows(151));
  EXPECT_NE(errorOf([&] { model->generate({&few}, {0.9}); }).find("trained for 40 to 150 samples"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { model->generate({&many}, {0.9}); }).find("not 151"), std::string::npos);
  // multi with this model as its base never splits off a part smaller than the model accepts.
  const auto nn = std::make_shared<NnGenerator>(model, false);
  const MultiPartGenerator multi(nn);
  EXPECT_EQ(multi.minSamples(), 40);
  PointMatrix two(100, 2);
  two.topRows(50) = pts.topRows(50);
  two.bottomRows(50) = pts.bottomRows(50).rowwise() + Eigen::RowVector2d(80.0, 0.0);
  EXPECT_NO_THROW(multi.generateSpace(Samples(two), 0.9));
  // The loss must match the output.
  TrainConfig wrong = tinyCoverageTraining(3);
  wrong.loss = "mse";
  EXPECT_NE(errorOf([&] { trainModel(smallDataset(), wrong, torch()); }).find("quad output"),
            std::string::npos);
}

// An ensemble's space is the Minkowski mean of its members' calibrated spaces, batched or one at
// a time; its identity names every member; members of another family are refused.
TEST(Nn, EnsembleAveragesItsMembersSpaces) {
  const NnModelPtr a = trainModel(smallDataset(), tinyTraining(4), torch());
  const NnModelPtr b = trainModel(smallDataset(), tinyTraining(5), torch());
  const Samples s(smallDataset().validation[0].pool.topRows(100));
  const Samples s2(smallDataset().validation[1].pool.topRows(80));
  const NnGenerator ensemble(std::vector<NnModelPtr>{a, b}, false);
  const std::vector<ConvexPolygon> members{NnGenerator(a, false).generate(s, 0.9),
                                           NnGenerator(b, false).generate(s, 0.9)};
  const ConvexPolygon expected = minkowskiMean(members);
  const ConvexPolygon got = ensemble.generate(s, 0.9);
  EXPECT_NEAR(got.area(), expected.area(), 1e-9 * expected.area());
  EXPECT_LT((got.centroid() - expected.centroid()).norm(), 1e-9);
  // Brunn-Minkowski: the mean of two convex sets has at least the area of the mean of their
  // square roots, squared.
  const double ra = std::sqrt(members[0].area()), rb = std::sqrt(members[1].area());
  EXPECT_GE(got.area(), 0.25 * (ra + rb) * (ra + rb) * (1.0 - 1e-9));
  EXPECT_GT(std::abs(members[0].area() - members[1].area()), 0.0);  // two different members
  const auto batched = ensemble.generateSpaces({&s2, &s}, 0.9);
  EXPECT_NEAR(batched[1].area(), got.area(), 1e-9 * got.area());
  const Identity id = ensemble.identity();
  EXPECT_EQ(id.value("member2.model_fnv1a64"),
            NnGenerator(b, false).identity().value("model_fnv1a64"));
  EXPECT_NE(id.difference(NnGenerator(a, false).identity()).find("member2.model_fnv1a64"),
            std::string::npos);
  // Through the registry: the option ensemble, an empty member and another family refused.
  const auto pa = temp("ens_a.obsnn"), pb = temp("ens_b.obsnn");
  a->save(pa);
  b->save(pb);
  MethodOptions o;
  o.set("model", pa.string());
  o.set("fit_check", "off");
  MethodOptions good = o;
  good.set("ensemble", pb.string());
  EXPECT_NEAR(test::generators().make("nn", good)->generate(s, 0.9).area(), got.area(),
              1e-9 * got.area());
  MethodOptions empty = o;
  empty.set("ensemble", pb.string() + ",");
  EXPECT_NE(errorOf([&] { test::generators().make("nn", empty); }).find("empty model name"),
            std::string::npos);
  Dataset motion = smallDataset();
  motion.family = "motion";
  const NnModelPtr other = trainModel(motion, tinyTraining(6), torch());
  EXPECT_NE(errorOf([&] {
              NnGenerator g(std::vector<NnModelPtr>{a, other}, false);
            }).find("does not match"),
            std::string::npos);
  std::filesystem::remove(pa);
  std::filesystem::remove(pb);
}

}  // namespace
}  // namespace obspace
