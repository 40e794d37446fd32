#pragma once
// Internal: the built-in families' factories.

#include <obspace/scenarios/family.hpp>

namespace obspace::scenarios::detail {

FamilyPtr makeMotionFamily();
FamilyPtr makeBehaviorFamily();
FamilyPtr makeSensorFamily();

}  // namespace obspace::scenarios::detail
