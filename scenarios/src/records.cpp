#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/version.hpp>
#include <obspace/scenarios/records.hpp>

#include <set>

#include <nlohmann/json.hpp>

namespace obspace::scenarios {

std::string identityJson(const Identity& identity) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  nlohmann::ordered_json noted = nlohmann::ordered_json::object();
  for (const Identity::Entry& e : identity.entries())
    (e.compared ? j : noted)[e.key] = e.value;
  if (!noted.empty())
    j["noted"] = noted;
  return j.dump();
}

Identity identityFromJson(const std::string& text, const std::string& where) {
  try {
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
    if (!j.is_object() || !j.contains("method") || !j.at("method").is_string())
      throw InvalidInput(where + ": an identity is an object with a method");
    Identity id;
    for (const auto& [k, v] : j.items()) {
      if (k == "noted")
        continue;
      if (!v.is_string())
        throw InvalidInput(where + ": identity entry '" + k + "' is not text");
      id.add(k, v.get<std::string>());
    }
    if (j.contains("noted")) {
      if (!j.at("noted").is_object())
        throw InvalidInput(where + ": identity 'noted' is not an object");
      for (const auto& [k, v] : j.at("noted").items()) {
        if (!v.is_string())
          throw InvalidInput(where + ": identity entry '" + k + "' is not text");
        id.note(k, v.get<std::string>());
      }
    }
    return id;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(where + ": corrupt identity (" + e.what() + ")");
  }
}

std::string provenanceJson(const std::string& command, const std::string& seeds,
                           const std::vector<Identity>& generators) {
  nlohmann::json gens = nlohmann::json::array(), models = nlohmann::json::array();
  std::set<std::string> seen_generators, seen_models;
  for (const Identity& id : generators) {
    if (seen_generators.insert(id.text()).second)
      gens.push_back(nlohmann::json::parse(identityJson(id)));
    // Every model an identity names (its own, or its base's): keys *model_fnv1a64.
    const std::string suffix = "model_fnv1a64";
    for (const Identity::Entry& e : id.entries()) {
      if (!e.key.ends_with(suffix) || !seen_models.insert(e.value).second)
        continue;
      const std::string prefix = e.key.substr(0, e.key.size() - suffix.size());
      models.push_back({{"name", id.value(prefix + "model")},
                        {"fnv1a64", e.value},
                        {"family", id.value(prefix + "family")},
                        {"protocol", id.value(prefix + "protocol")}});
    }
  }
  return nlohmann::json{
      {"obspace_version", kVersion},
      {"revision", buildRevision()},
      {"dirty", buildRevisionDirty()},
      {"command", command},
      {"seeds", seeds.empty() ? nlohmann::json::object() : nlohmann::json::parse(seeds)},
      {"generators", gens},
      {"models", models}}
      .dump();
}

}  // namespace obspace::scenarios
