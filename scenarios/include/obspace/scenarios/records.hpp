#pragma once
/// \file
/// Identities as JSON (how certificates, evaluation rows and every output record them).

#include <string>
#include <vector>

#include <obspace/obstacle_space/options.hpp>

namespace obspace::scenarios {

/// The identity as a JSON object (text): its compared entries by key, in order, and its noted
/// (descriptive) entries under "noted", e.g. {"method": "nn", "model_fnv1a64": "...",
/// "family": "sensor", "protocol": "family", "noted": {"model": "sensor_family.obsnn"}}.
std::string identityJson(const Identity& identity);

/// Parses identityJson's text (or an object already in that form); throws InvalidInput naming
/// `where` for anything else.
Identity identityFromJson(const std::string& json, const std::string& where);

/// What made an output (JSON object text), as every recorded result states it: obspace_version,
/// revision and dirty (of the build), the command, the seeds (a JSON object's text; "" for none),
/// every distinct generator identity, and every model those identities name (keys
/// *model_fnv1a64: name, checksum, family, protocol).
std::string provenanceJson(const std::string& command, const std::string& seeds,
                           const std::vector<Identity>& generators);

}  // namespace obspace::scenarios
