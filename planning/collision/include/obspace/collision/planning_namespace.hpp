#pragma once
/// \file
/// obspace::planning, the namespace of the collision and experiments libraries before 0.4.0,
/// stays for one version (docs/embedding.md): it names what obspace::collision declares, and with
/// an experiments header what obspace::experiments declares. Deprecated; removed in 0.5.0.

namespace obspace::collision {}

namespace obspace::planning {
using namespace obspace::collision;
}  // namespace obspace::planning
