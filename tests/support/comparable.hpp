#pragma once
// Comparing outputs for sameness (threads, ranks, refactors): every run-specific field named in
// scripts/run_specific_fields.json (timings anywhere in the tree, and the provenance's command
// line, revision and dirty flag) is set to null; everything else must be equal.

#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace obspace::test {

struct RunSpecificFields {
  std::set<std::string> timing, provenance;
};

/// The shared list, read once from the source tree.
inline const RunSpecificFields& runSpecificFields() {
  static const RunSpecificFields fields = [] {
    std::ifstream in(std::string(OBSPACE_SOURCE_DIR) + "/scripts/run_specific_fields.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    return RunSpecificFields{j.at("timing").get<std::set<std::string>>(),
                             j.at("provenance").get<std::set<std::string>>()};
  }();
  return fields;
}

inline void maskRunSpecific(nlohmann::json& node, bool in_provenance = false) {
  const RunSpecificFields& f = runSpecificFields();
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (f.timing.count(it.key()) || (in_provenance && f.provenance.count(it.key())))
        it.value() = nullptr;
      else
        maskRunSpecific(it.value(), in_provenance || it.key() == "provenance");
    }
  } else if (node.is_array()) {
    for (auto& v : node)
      maskRunSpecific(v, in_provenance);
  }
}

/// The JSON text with its run-specific fields masked, dumped for comparison.
inline std::string comparable(const std::string& json_text) {
  nlohmann::json j = nlohmann::json::parse(json_text);
  maskRunSpecific(j);
  return j.dump(1);
}

}  // namespace obspace::test
