// Uses the full installed package: registers the learned generator, builds an nn obstacle space
// from the shipped motion family model (found under the installed prefix), and runs a scene.
// Usage: consumer SCENE.yaml

#include <iostream>
#include <memory>

#include <obspace/experiments/runner.hpp>
#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/obstacle_space.hpp>
#include <obspace/scenarios/family.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer SCENE.yaml\n";
    return 2;
  }
  try {
    // The program's registry: the classical generators and nn (the installed models).
    auto registry = std::make_shared<obspace::GeneratorRegistry>();
    obspace::registerLearnedGenerators(*registry);
    const obspace::TorchProcess torch(1);
    const auto model = obspace::shippedModelPath("motion", "family");
    obspace::MethodOptions config;
    config.set("family", "motion");
    const auto instance = obspace::scenarios::makeFamily("motion")->instance(3);
    obspace::scenarios::Rng rng(obspace::scenarios::streamSeed("consumer", 1));
    const obspace::Samples visible(instance->sample(100, rng));
    const obspace::ConvexPolygon space = registry->make("nn", config)->generate(visible, 0.9);
    std::cout << "consumer: nn model " << model.string() << ", space of " << space.size()
              << " vertices, area " << space.area() << " m^2\n";

    const obspace::experiments::Scene scene = obspace::experiments::loadScene(argv[1], registry);
    obspace::experiments::PlanOptions options;
    options.methods = {"nn", "bb"};
    options.repetitions = 1;
    options.episodes = 2;
    const obspace::experiments::PlanReport report = obspace::experiments::runScene(scene, options);
    for (const auto& row : report.rows) {
      std::cout << "consumer: " << row.method << " solved " << row.solved << "/" << row.runs << ", "
                << row.flights << " flights\n";
      if (row.runs != 1)
        return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "consumer: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
