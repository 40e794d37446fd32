#pragma once
// Scenes for tests that link obspace::experiments, made with the tests' registry (classical
// generators and nn: learned_runtime.hpp), as the CLI loads them with its own.

#include <string>

#include <obspace/experiments/scene.hpp>

#include "learned_runtime.hpp"

namespace obspace::test {

inline planning::Scene loadScene(const std::string& path) {
  return planning::loadScene(path, learnedRuntime().generators);
}

inline planning::Scene parseScene(const std::string& text, const std::string& path) {
  return planning::parseScene(text, path, learnedRuntime().generators);
}

}  // namespace obspace::test
