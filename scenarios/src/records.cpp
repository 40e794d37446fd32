#include <obspace/obstacle_space/error.hpp>
#include <obspace/scenarios/records.hpp>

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

}  // namespace obspace::scenarios
