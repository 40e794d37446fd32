#include <obspace/obstacle_space/error.hpp>
#include <obspace/scenarios/family.hpp>

#include "families.hpp"

namespace obspace::scenarios {

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t streamSeed(std::string_view tag, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a of the tag, then SplitMix over the numbers
  for (char ch : tag)
    h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ULL;
  h = mix(h ^ mix(a));
  h = mix(h ^ mix(b + 0x51ed270b27f1ULL));
  return mix(h ^ mix(c + 0x2545f4914f6cdd1dULL));
}

PointMatrix Instance::sampleAt(double /*t*/, Eigen::Index n, Rng& rng) const {
  return sample(n, rng);
}

std::vector<PointMatrix> Instance::realise(const std::vector<double>& times, Eigen::Index n,
                                           Rng& rng) const {
  const PointMatrix held = sample(n, rng);
  return std::vector<PointMatrix>(times.size(), held);
}

FamilyPtr makeFamily(std::string_view name) {
  if (name == "motion")
    return detail::makeMotionFamily();
  if (name == "behavior")
    return detail::makeBehaviorFamily();
  if (name == "sensor")
    return detail::makeSensorFamily();
  throw InvalidInput("unknown family '" + std::string(name) +
                     "' (known: behavior, motion, sensor)");
}

std::vector<std::string> familyNames() {
  return {"behavior", "motion", "sensor"};
}

}  // namespace obspace::scenarios
