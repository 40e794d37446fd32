// Tests of obspace::obstacle_space linked alone (no LibTorch, FCL, OMPL or Box2D in this binary):
// the classical registry works, and `nn` is refused with the name of the library that provides it.

#include <gtest/gtest.h>

#include <algorithm>

#include <obspace/obstacle_space/obstacle_space.hpp>
#include <obspace/obstacle_space/version.hpp>

#include "test_util.hpp"

namespace obspace {
namespace {

TEST(Core, ClassicalMethodsAreRegisteredAndNnIsNot) {
  const std::vector<std::string> names = builtinGenerators().names();
  EXPECT_EQ(names, (std::vector<std::string>{"bb", "expert", "gauss", "hotelling", "ilp", "multi",
                                             "optimal", "tolerance"}));
  const Samples s(test::mixture(300, 3));
  for (const std::string& name : names) {
    const ConvexPolygon p = makeGenerator(name)->generate(s, 0.9);
    EXPECT_GE(p.coverage(s.points()), 0.85) << name;
  }
}

TEST(Core, AskingForNnNamesTheLearnedLibrary) {
  try {
    makeGenerator("nn");
    FAIL() << "nn was made without obspace::learned";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("obspace::learned"), std::string::npos) << what;
    EXPECT_NE(what.find("registerLearnedGenerators(registry)"), std::string::npos) << what;
  }
  try {
    makeGenerator("nope");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("unknown method 'nope' (known: bb, expert"),
              std::string::npos);
  }
}

TEST(Core, VersionComesFromTheBuild) {
  EXPECT_EQ(std::string(kVersion), std::to_string(kVersionMajor) + "." +
                                       std::to_string(kVersionMinor) + "." +
                                       std::to_string(kVersionPatch));
}

}  // namespace
}  // namespace obspace
