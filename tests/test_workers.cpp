// Exception safety of the worker pools (docs/reliability.md): an exception in any worker of an
// evaluation, a dataset build or a flight batch stops the run and reaches the caller with its
// message, whatever the thread count; it never calls std::terminate.

#include <gtest/gtest.h>

#include <atomic>
#include <string>

#include <obspace/experiments/dataset.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/scenarios/evaluation.hpp>

#include "test_util.hpp"

namespace obspace {
namespace {

// A generator that refuses every third set it is given.
class Flaky : public Generator {
 public:
  ConvexPolygon generate(const Samples& s, double alpha) const override {
    if (++calls_ % 3 == 0)
      throw InvalidInput("flaky: refused task " + std::to_string(calls_.load()));
    return gauss_->generate(s, alpha);
  }
  std::string_view name() const override { return "test-flaky"; }
  Identity identity() const override { return Identity("test-flaky"); }

 private:
  GeneratorPtr gauss_ = makeGenerator("gauss");
  mutable std::atomic<int> calls_{0};
};

void expectThrowsWith(const std::function<void()>& run, const std::string& needle) {
  try {
    run();
    ADD_FAILURE() << "no exception; expected one with '" << needle << "'";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// Registers test-flaky for one test and removes it after, so the registry is as before (a repeated
// run, --gtest_repeat, registers it again).
struct FlakyRegistered {
  FlakyRegistered() {
    GeneratorRegistry::instance().add(
        "test-flaky", "refuses every third set", {},
        [](const MethodOptions&) { return std::make_shared<Flaky>(); });
  }
  ~FlakyRegistered() { GeneratorRegistry::instance().remove("test-flaky"); }
};

TEST(Workers, AnEvaluationWorkerThatThrowsFailsTheRun) {
  const FlakyRegistered registered;
  for (int threads : {1, 2, 4}) {
    scenarios::EvaluationConfig c;
    c.family = "sensor";
    c.protocol = scenarios::Protocol::kFamily;
    c.methods = {{"test-flaky", 50, {}}};
    c.alphas = {0.9};
    c.tasks = 12;
    c.instances = 3;
    c.truth = 2000;
    c.pool = 2000;
    c.threads = threads;
    expectThrowsWith([&] { scenarios::evaluate(c); }, "flaky: refused task");
  }
}

TEST(Workers, ATestGeneratorLeavesTheRegistryAsItFoundIt) {
  GeneratorRegistry& registry = GeneratorRegistry::instance();
  EXPECT_FALSE(registry.contains("test-flaky"));
  {
    const FlakyRegistered registered;
    EXPECT_TRUE(registry.contains("test-flaky"));
  }
  EXPECT_FALSE(registry.contains("test-flaky"));
  EXPECT_FALSE(registry.remove("test-flaky"));
  const FlakyRegistered again;  // the name is free again
  EXPECT_NO_THROW(registry.make("test-flaky"));
}

TEST(Workers, ADatasetWorkerThatThrowsFailsTheBuild) {
  for (int threads : {1, 2}) {
    scenarios::DatasetSpec spec;
    spec.family = "sensor";
    spec.protocol = scenarios::Protocol::kFamily;
    spec.instances = 40;
    spec.validation_instances = 2;
    spec.pool = 100;
    spec.validation_truth = 100;
    spec.labels = 0;
    spec.threads = threads;
    int reports = 0;
    // The progress callback runs inside the workers: its exception is a worker's exception.
    expectThrowsWith(
        [&] {
          scenarios::buildDataset(spec, [&](const std::string&) {
            if (++reports == 2)
              throw std::runtime_error("progress sink failed");
          });
        },
        "progress sink failed");
  }
}

TEST(Workers, AFlightWorkerThatThrowsFailsTheBatch) {
  const std::vector<planning::Waypoint> plan =
      planning::timeAtSpeed({Point2(0, 0), Point2(10, 0)}, 2.0);
  planning::ObstacleTrack ok;
  ok.dt = 0.5;
  ok.positions = {Point2(5, 5)};
  std::vector<std::vector<planning::ObstacleTrack>> episodes(16, {ok});
  episodes[11][0].positions.clear();  // a track with no positions: refused by its flight
  for (int threads : {1, 2, 4}) {
    expectThrowsWith([&] { planning::flyPlan(plan, episodes, planning::FlightConfig{}, threads); },
                     "obstacle track without positions");
  }
}

}  // namespace
}  // namespace obspace
