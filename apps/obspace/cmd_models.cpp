// obspace models: where models are looked for, and which file each shipped model resolves to.

#include <iostream>
#include <memory>
#include <vector>

#include <obspace/learned/nn.hpp>
#include <obspace/scenarios/family.hpp>

#include "common.hpp"

namespace obspace::cli {

Subcommand addModels(CLI::App& parent, const Context& context) {
  auto json = std::make_shared<std::string>();
  CLI::App* sub = parent.add_subcommand(
      "models", "the model search path and the file each shipped model is found in");
  sub->add_option("--json", *json, "write the same as JSON to FILE ('-': stdout)");
  return {sub, [json, context] {
            nlohmann::json search = nlohmann::json::array();
            for (const auto& dir : modelSearchPath(modelDirs()))
              search.push_back(dir.string());
            nlohmann::json shipped = nlohmann::json::object();
            nlohmann::json identities = nlohmann::json::object();
            std::vector<Identity> found;
            int missing = 0;
            for (const ShippedModel& m : shippedModels(scenarios::familyNames(), modelDirs())) {
              if (!m.identity) {  // not found, or a file that does not load
                shipped[m.name] = nullptr;
                ++missing;
                continue;
              }
              shipped[m.name] = m.path.string();
              found.push_back(*m.identity);
              identities[m.name] = identityObject(found.back());
            }
            if (*json != "-") {
              std::cout << "model search path, in order:\n";
              for (const auto& dir : search)
                std::cout << "  " << dir.get<std::string>() << '\n';
              for (const auto& [name, path] : shipped.items())
                std::cout << name << ": "
                          << (path.is_null() ? "not found" : path.get<std::string>()) << '\n';
            }
            if (!json->empty())
              writeJson(*json,
                        {{"search_path", search},
                         {"shipped", shipped},
                         {"identities", identities},
                         {"provenance", provenance(context, nlohmann::json::object(), found)}});
            return missing == 0 ? 0 : 1;
          }};
}

}  // namespace obspace::cli
