#pragma once
// Scenes for tests that link obspace::experiments, made with the tests' registry (classical
// generators and nn: learned_runtime.hpp), as the CLI loads them with its own.

#include <string>

#include <obspace/experiments/scene.hpp>

#include "learned_runtime.hpp"

namespace obspace::test {

inline experiments::Scene loadScene(const std::string& path) {
  return experiments::loadScene(path, learnedRuntime().generators);
}

inline experiments::Scene parseScene(const std::string& text, const std::string& path) {
  return experiments::parseScene(text, path, learnedRuntime().generators);
}

}  // namespace obspace::test
