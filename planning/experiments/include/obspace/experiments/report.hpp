#pragma once
/// \file
/// A planning report as JSON: what `obspace plan --json` writes and the Python binding's
/// Scene.plan returns (docs/planning.md, "Results").

#include <cstdint>
#include <string>
#include <vector>

#include <obspace/experiments/runner.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// What the report states besides the runner's results.
struct ReportInputs {
  std::vector<std::string> methods;             ///< as run, in order (PlanOptions::methods)
  std::vector<std::string> certificates;        ///< certificate files applied
  std::vector<std::string> track_certificates;  ///< track certificate files applied
  std::uint64_t seed = 1;
};

/// The identity of each method's generator on the scene's first obstacle, in the order of
/// options.methods; *all (if given) receives every obstacle's (others may differ by model: the
/// provenance lists every one).
std::vector<Identity> methodIdentities(const Scene& scene, const PlanOptions& options,
                                       std::vector<Identity>* all = nullptr);

/// The report as a JSON object's text: scene, budget, seed, one row per method (the identity of
/// identities[k] for inputs.methods[k]) and `provenance` (a JSON object's text, as
/// scenarios::provenanceJson makes it). Values a row has nothing to measure on are null.
std::string planReportJson(const PlanReport& report, const ReportInputs& inputs,
                           const std::vector<Identity>& identities, const std::string& provenance);

}  // namespace obspace::experiments
