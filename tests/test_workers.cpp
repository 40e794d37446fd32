// Exception safety of the worker pools (docs/reliability.md): an exception in any worker of an
// evaluation, a dataset build or a flight batch stops the run and reaches the caller with its
// message, whatever the thread count; it never calls std::terminate.

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <string>
#include <thread>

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

// A registry of the test's own with test-flaky: no other test sees it.
std::shared_ptr<GeneratorRegistry> withFlaky() {
  auto registry = std::make_shared<GeneratorRegistry>();
  registry->add("test-flaky", "refuses every third set", {},
                [](const MethodOptions&) { return std::make_shared<Flaky>(); });
  return registry;
}

TEST(Workers, AnEvaluationWorkerThatThrowsFailsTheRun) {
  const std::shared_ptr<GeneratorRegistry> registry = withFlaky();
  for (int threads : {1, 2, 4}) {
    scenarios::EvaluationConfig c;
    c.runtime.generators = registry;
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

TEST(Workers, AGeneratorAddedToOneRegistryIsInNoOther) {
  const std::shared_ptr<GeneratorRegistry> registry = withFlaky();
  EXPECT_TRUE(registry->contains("test-flaky"));
  EXPECT_NO_THROW(registry->make("test-flaky"));
  EXPECT_FALSE(builtinGenerators().contains("test-flaky"));
  EXPECT_FALSE(GeneratorRegistry().contains("test-flaky"));
  EXPECT_TRUE(registry->remove("test-flaky"));
  EXPECT_FALSE(registry->remove("test-flaky"));
  // An evaluation without the registry does not know it.
  scenarios::EvaluationConfig c;
  c.family = "sensor";
  c.methods = {{"test-flaky", 50, {}}};
  c.tasks = 1;
  c.truth = 2000;
  c.pool = 2000;
  expectThrowsWith([&] { scenarios::evaluate(c); }, "unknown method 'test-flaky'");
}

// The runtime's worker start runs on every thread parallelFor starts, before its first job, and
// not on the calling thread; a start that throws fails the call.
TEST(Workers, TheWorkerStartRunsOnEveryStartedThread) {
  const std::thread::id caller = std::this_thread::get_id();
  for (int threads : {1, 2, 4}) {
    std::mutex mutex;
    std::set<std::thread::id> started, ran;
    thread_local bool ready = false;
    ready = false;
    const Workers workers(threads, [&] {
      ready = true;
      const std::lock_guard<std::mutex> lock(mutex);
      started.insert(std::this_thread::get_id());
    });
    bool unready_worker = false;
    parallelFor(64, workers, [&](int) {
      const std::lock_guard<std::mutex> lock(mutex);
      ran.insert(std::this_thread::get_id());
      if (std::this_thread::get_id() != caller && !ready)
        unready_worker = true;
    });
    EXPECT_FALSE(unready_worker) << threads;
    EXPECT_EQ(started.count(caller), 0u) << threads;
    EXPECT_EQ(started.size(), static_cast<std::size_t>(threads - 1)) << threads;
  }
  const Workers failing(2, [] { throw std::runtime_error("no thread settings"); });
  expectThrowsWith([&] { parallelFor(10, failing, [](int) {}); }, "no thread settings");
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
  const std::vector<experiments::Waypoint> plan =
      experiments::timeAtSpeed({Point2(0, 0), Point2(10, 0)}, 2.0);
  experiments::ObstacleTrack ok;
  ok.dt = 0.5;
  ok.positions = {Point2(5, 5)};
  std::vector<std::vector<experiments::ObstacleTrack>> episodes(16, {ok});
  episodes[11][0].positions.clear();  // a track with no positions: refused by its flight
  for (int threads : {1, 2, 4}) {
    expectThrowsWith(
        [&] { experiments::flyPlan(plan, episodes, experiments::FlightConfig{}, threads); },
        "obstacle track without positions");
  }
}

}  // namespace
}  // namespace obspace
