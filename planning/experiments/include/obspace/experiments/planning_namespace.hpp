#pragma once
/// \file
/// The experiments library sees the collision layer below it unqualified, and obspace::planning
/// (before 0.4.0) names obspace::experiments too (planning_namespace.hpp of the collision
/// library; deprecated, removed in 0.5.0).

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::experiments {
using namespace obspace::collision;
}  // namespace obspace::experiments

namespace obspace::planning {
using namespace obspace::experiments;
}  // namespace obspace::planning
