// obspace evaluate: the paper's evaluation protocol on one family, as JSON, Markdown and a picture.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <obspace/learned/nn.hpp>

#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/evaluation.hpp>

#include "common.hpp"
#include "plot.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

std::string pct(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f%%", 100.0 * x);
  return buf;
}

// The Markdown tables: one column per method, then the oracle references (rows: methods outer,
// alphas inner), one row per alpha.
class MarkdownTables {
 public:
  MarkdownTables(std::ostringstream& md, const scenarios::EvaluationConfig& c,
                 const scenarios::EvaluationResult& r)
      : md_(md), c_(c), r_(r), columns_(r.rows.size() / c.alphas.size()) {}

  template <class Cell>
  void table(const std::string& title, Cell cell) {
    md_ << title << "\n\n| CL |";
    for (std::size_t m = 0; m < columns_; ++m) {
      const scenarios::EvaluationRow& row = r_.rows[m * c_.alphas.size()];
      md_ << ' ' << row.method
          << (row.reference ? std::string(" (reference)") : '(' + std::to_string(row.samples) + ')')
          << " |";
    }
    md_ << "\n|---|";
    for (std::size_t k = 0; k < columns_; ++k)
      md_ << "---|";
    md_ << '\n';
    for (std::size_t a = 0; a < c_.alphas.size(); ++a) {
      md_ << "| " << static_cast<int>(100 * c_.alphas[a] + 0.5) << "% |";
      for (std::size_t m = 0; m < columns_; ++m)
        md_ << ' ' << cell(r_.rows[m * c_.alphas.size() + a]) << " |";
      md_ << '\n';
    }
    md_ << '\n';
  }

 private:
  std::ostringstream& md_;
  const scenarios::EvaluationConfig& c_;
  const scenarios::EvaluationResult& r_;
  std::size_t columns_;
};

template <class... Values>
std::string printed(const char* format, Values... values) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, values...);
  return buf;
}

// The certified rows' table and the sentence on their guarantee.
void certifiedTable(std::ostringstream& md, MarkdownTables& t, const scenarios::EvaluationConfig& c,
                    const scenarios::EvaluationResult& r) {
  bool flagged = false;
  t.table(
      "Certified rows: scale / correctness, 95% interval (by instance); ! marks a row whose "
      "interval stays below 1 - delta",
      [&](const scenarios::EvaluationRow& row) {
        if (!row.certified)
          return std::string("-");
        const bool by_instance = r.instances >= 2;
        char buf[96];
        std::snprintf(buf, sizeof buf, "%.3f / %s [%.1f, %.1f]%s", row.scale,
                      pct(row.correctness).c_str(),
                      100.0 * (by_instance ? row.correctness_instance_lo : row.correctness_lo),
                      100.0 * (by_instance ? row.correctness_instance_hi : row.correctness_hi),
                      row.consistent ? "" : " !");
        flagged |= !row.consistent;
        return std::string(buf);
      });
  md << "Certified at delta " << c.certify << " with the " << scenarios::ruleName(c.certify_rule)
     << " rule"
     << (c.certify_rule == scenarios::CertificateRule::kConditional
             ? " (confidence delta " + std::to_string(c.certify_confidence).substr(0, 4) + ")"
             : std::string())
     << (r.calibration_instances > 0
             ? " on " + std::to_string(r.calibration_instances) + " calibration instances"
             : std::string())
     << (flagged ? ". Rows marked ! measured a correctness whose 95% interval stays below "
                   "1 - delta; about 2.5% of rows whose guarantee holds are marked by chance "
                   "(one-sided at 95%), so a mark is a reason to look, not a proof."
                 : ". Every certified row is consistent with its guarantee.")
     << "\n\n";
}

std::string markdown(const scenarios::EvaluationConfig& c, const scenarios::EvaluationResult& r,
                     const nlohmann::json& prov) {
  std::ostringstream md;
  const bool paper = c.protocol == scenarios::Protocol::kPaper;
  md << "#### " << c.family << ", " << (paper ? "paper" : "family") << " protocol\n\n"
     << c.tasks << " tasks per alpha, " << c.truth << " truth samples per instance, seed " << c.seed
     << ", "
     << (paper ? "instance seed " + std::to_string(c.instance_seed)
               : std::to_string(r.instances) + " instances")
     << "; wall time " << static_cast<int>(r.wall_s + 0.5) << " s (sampling "
     << static_cast<int>(r.sampling_s + 0.5) << " s).\n\n";
  using Row = scenarios::EvaluationRow;
  MarkdownTables t(md, c, r);
  t.table("Mean absolute coverage error, pp (coverage range)", [&](const Row& row) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.2f (%s - %s)", row.mae_pp, pct(row.min_coverage).c_str(),
                  pct(row.max_coverage).c_str());
    return std::string(buf);
  });
  t.table("Correctness rate (share of tasks with coverage > alpha)",
          [&](const Row& row) { return pct(row.correctness); });
  t.table("Mean area [m^2]", [&](const Row& row) { return printed("%.4g", row.mean_area); });
  t.table("RMSE of coverage, pp / mean time per polygon, ms",
          [&](const Row& row) { return printed("%.2f / %.3g", row.rmse_pp, row.mean_ms); });
  if (c.oracle) {
    t.table(
        "Area over the oracle's, per task: mean / median (single part; multi-oracle: over the "
        "multi-part oracle's)",
        [&](const Row& row) {
          const bool multi = row.method.rfind("multi", 0) == 0;
          return printed("%.3f / %.3f", multi ? row.multi_oracle_ratio_mean : row.oracle_ratio_mean,
                         multi ? row.multi_oracle_ratio_median : row.oracle_ratio_median);
        });
  }
  if (std::any_of(r.rows.begin(), r.rows.end(), [](const auto& row) { return row.certified; }))
    certifiedTable(md, t, c, r);
  md << "_" << provenanceFooter(prov) << "_\n";
  return md.str();
}

struct EvaluateArgs {
  scenarios::EvaluationConfig config;
  GeneratorFlags flags;
  std::string protocol = scenarios::protocolName(scenarios::EvaluationConfig{}.protocol);
  std::string methods = "bb:100,bb:2000,ilp:100,ilp:2000,optimal:10000";
  std::string alphas = joinList(scenarios::EvaluationConfig{}.alphas);
  std::string rule = scenarios::ruleName(scenarios::EvaluationConfig{}.certify_rule);
  std::string json, markdown, figure;
  double figure_alpha = 0.0;
};

nlohmann::json rowJson(const scenarios::EvaluationRow& row) {
  nlohmann::json j{{"method", row.method},
                   {"samples", row.samples},
                   {"alpha", row.alpha},
                   {"mae_pp", row.mae_pp},
                   {"rmse_pp", row.rmse_pp},
                   {"mse", row.mse},
                   {"min_coverage", row.min_coverage},
                   {"max_coverage", row.max_coverage},
                   {"correctness", row.correctness},
                   {"mean_area", row.mean_area},
                   {"mean_ms", row.mean_ms},
                   {"tasks", row.tasks},
                   {"scale", row.scale},
                   {"identity", identityObject(row.identity)}};
  if (row.reference) {
    j["reference"] = true;
    j["kde_inflation"] = row.kde_inflation;
  }
  if (!std::isnan(row.oracle_ratio_mean)) {
    j["oracle_ratio_mean"] = row.oracle_ratio_mean;
    j["oracle_ratio_median"] = row.oracle_ratio_median;
    j["multi_oracle_ratio_mean"] = row.multi_oracle_ratio_mean;
    j["multi_oracle_ratio_median"] = row.multi_oracle_ratio_median;
  }
  if (row.certified) {
    j["certified"] = true;
    j["delta"] = row.delta;
    j["correctness_ci95"] = {row.correctness_lo, row.correctness_hi};
    j["correctness_ci95_instances"] = {row.correctness_instance_lo, row.correctness_instance_hi};
    j["consistent"] = row.consistent;
  }
  return j;
}

// The evaluation the command line asks for, checked.
scenarios::EvaluationConfig evaluationConfig(const EvaluateArgs& args, const CLI::App& app) {
  scenarios::EvaluationConfig c = args.config;
  c.sharding = shardingOf(app, c.sharding);
  c.runtime = appRuntime();
  requireFamily(c.family, "--family");
  c.protocol = scenarios::parseProtocol(args.protocol);
  // "oracle" in the list asks for the oracle references (fitted to the truth: no sample count).
  std::vector<std::string> entries = splitList(args.methods, "--methods");
  const auto oracle = std::remove(entries.begin(), entries.end(), std::string("oracle"));
  c.oracle = oracle != entries.end();
  entries.erase(oracle, entries.end());
  c.methods = scenarios::parseMethodList(joinList(entries), appRuntime().registry());
  std::vector<std::string> names;
  for (const scenarios::MethodSpec& m : c.methods)
    names.push_back(m.method);
  const std::vector<MethodOptions> options = routeOptions(args.flags, names);
  for (std::size_t k = 0; k < c.methods.size(); ++k)
    c.methods[k].options = options[k];
  c.alphas = parseAlphas(args.alphas);
  c.certify_rule = scenarios::parseRule(args.rule);
  if (app.count("--certify-rule") + app.count("--certify-confidence") > 0 && c.certify == 0.0)
    throw InvalidInput("--certify-rule and --certify-confidence apply with --certify D only");
  scenarios::validate(c);
  if (!args.figure.empty() && args.figure_alpha != 0.0)
    requireAlpha(args.figure_alpha);
  return c;
}

nlohmann::json evaluationJson(const scenarios::EvaluationConfig& c, const EvaluateArgs& args,
                              const scenarios::EvaluationResult& r, const nlohmann::json& rows) {
  nlohmann::json out{{"family", c.family},
                     {"protocol", args.protocol},
                     {"seed", c.seed},
                     {"instance_seed", c.instance_seed},
                     {"instances", r.instances},
                     {"truth", c.truth},
                     {"pool", scenarios::poolSize(c)},
                     {"wall_s", r.wall_s},
                     {"sampling_s", r.sampling_s},
                     {"calibrate", c.calibrate},
                     {"rows", rows}};
  if (c.calibrate > 0.0 || c.certify > 0.0)
    out["calibration_instances"] = r.calibration_instances;
  if (c.certify > 0.0) {
    out["certify_delta"] = c.certify;
    out["certify_rule"] = scenarios::ruleName(c.certify_rule);
    out["certify_confidence_delta"] =
        c.certify_rule == scenarios::CertificateRule::kConditional ? c.certify_confidence : 0.0;
  }
  if (!c.certificates.empty())
    out["certificates"] = c.certificates;
  if (c.oracle) {
    nlohmann::json refs = nlohmann::json::array();
    for (const scenarios::GaussianReference& g : r.gaussian_references)
      refs.push_back({{"samples", g.samples},
                      {"alpha", g.alpha},
                      {"certified_over_ellipse", g.certified},
                      {"uncertified_over_ellipse", g.uncertified},
                      {"repeats", g.repeats}});
    out["gaussian_references"] = refs;
  }
  return out;
}

// Task 0 drawn: its truth, the smallest visible set (the one the paper draws enlarged) and every
// method's space.
void evaluationFigure(const scenarios::EvaluationConfig& c, const EvaluateArgs& args,
                      const nlohmann::json& prov) {
  const double alpha = args.figure_alpha != 0.0 ? args.figure_alpha : c.alphas.front();
  const scenarios::TaskExample ex = scenarios::exampleTask(c, alpha);
  Picture pic;
  char title[160];
  std::snprintf(title, sizeof title, "%s, %s protocol, task 0, alpha = %.2f", c.family.c_str(),
                args.protocol.c_str(), alpha);
  pic.title = title;
  pic.footer = provenanceFooter(prov);
  pic.truth = ex.truth;
  std::size_t smallest = 0;
  for (std::size_t m = 0; m < c.methods.size(); ++m) {
    if (c.methods[m].samples < c.methods[smallest].samples)
      smallest = m;
  }
  pic.visible = ex.visible[smallest];
  for (std::size_t m = 0; m < c.methods.size(); ++m) {
    char name[96];
    std::snprintf(name, sizeof name, "%s (coverage %.1f%%)", c.methods[m].label().c_str(),
                  100.0 * ex.coverage[m]);
    pic.polygons.emplace_back(name, ex.polygons[m]);
  }
  pic.sketch = ex.instance->sketch();
  drawPicture(args.figure, pic);
}

int runEvaluate(const EvaluateArgs& args, const CLI::App& app, const Context& context) {
  configureTorch(1);  // one polygon at a time per worker: one LibTorch thread is fastest
  const scenarios::EvaluationConfig c = evaluationConfig(args, app);
  const scenarios::EvaluationResult r =
      scenarios::evaluate(c, [](const std::string& msg) { progressLine(msg); });
  if (!writesOutputs())
    return 0;  // rank 0 has every task's result and writes
  nlohmann::json rows = nlohmann::json::array();
  std::vector<Identity> identities;
  for (const auto& row : r.rows) {
    rows.push_back(rowJson(row));
    identities.push_back(row.identity);
  }
  const nlohmann::json prov =
      provenance(context, {{"seed", c.seed}, {"instance_seed", c.instance_seed}}, identities);
  nlohmann::json out = evaluationJson(c, args, r, rows);
  out["provenance"] = prov;
  const std::string md = markdown(c, r, prov);
  if (!args.json.empty())
    writeJson(args.json, out);
  if (!args.markdown.empty())
    writeText(args.markdown, md);
  if (args.json != "-" && args.markdown != "-")
    std::cout << md;
  if (!args.figure.empty())
    evaluationFigure(c, args, prov);
  return 0;
}

// evaluate's options of equal-correctness and certified comparisons.
void addCalibrationOptions(CLI::App& app, EvaluateArgs& args) {
  CLI::App* sub = &app;
  scenarios::EvaluationConfig& c = args.config;
  auto* a = &args;
  sub->add_option("--calibrate-to", c.calibrate,
                  "compare at equal correctness: scale every method to this share (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.999999));
  sub->add_option("--calibration-instances", c.calibration_instances,
                  "family protocol: calibration instances (0: 20 for --calibrate-to; for "
                  "--certify max(100, the rule's minimum))")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  sub->add_option("--calibration-tasks", c.calibration_tasks,
                  "tasks per alpha for --calibrate-to (and --certify under the paper protocol)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--certify", c.certify,
                  "compare at certified correctness: certify every method at this delta on "
                  "--calibration-instances fresh instances (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.999999));
  sub->add_option("--certify-rule", a->rule,
                  "with --certify: conditional (holds for this calibration with confidence "
                  "1 - --certify-confidence) or marginal (holds on average over calibrations, not "
                  "per certificate)")
      ->capture_default_str()
      ->check(CLI::IsMember({"conditional", "marginal"}));
  sub->add_option("--certify-confidence", c.certify_confidence,
                  "conditional rule: the confidence delta over the calibration draw")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.999999));
  sub->add_option("--certificate", c.certificates,
                  "apply this certificate (obspace certify) to the method whose generator it was "
                  "made for, instead of calibrating; repeatable");
}

}  // namespace

Subcommand addEvaluate(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<EvaluateArgs>();
  scenarios::EvaluationConfig& c = a->config;
  CLI::App* sub =
      parent.add_subcommand("evaluate", "the paper's evaluation protocol on one family");
  sub->add_option("--family", c.family, "motion, behavior or sensor")->required();
  sub->add_option("--protocol", a->protocol, "paper (one instance) or family (many)")
      ->capture_default_str();
  sub->add_option("--methods", a->methods,
                  "METHOD:SAMPLES list; the entry oracle adds the oracle references")
      ->capture_default_str();
  sub->add_option("--alphas", a->alphas, "comma-separated confidence levels")
      ->capture_default_str();
  sub->add_option("--tasks", c.tasks, "tasks per alpha")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--truth", c.truth, "truth samples per instance")
      ->capture_default_str()
      ->check(CLI::Range(1000, 100000000));
  sub->add_option("--seed", c.seed, "seed of the task draws")->capture_default_str();
  sub->add_option("--instance-seed", c.instance_seed, "paper protocol: the instance")
      ->capture_default_str();
  sub->add_option("--instances", c.instances, "family protocol: instances")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub->add_option("--pool", c.pool, "visible-sample pool per instance (0: automatic)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000000));
  addThreadsOption(*sub, c.threads, "worker threads");
  sub->add_option("--json", a->json, "write the rows as JSON to FILE ('-': stdout)");
  sub->add_option("--markdown", a->markdown, "write the tables as Markdown to FILE ('-': stdout)");
  sub->add_option("--figure", a->figure, "draw task 0 to FILE.png or FILE.svg");
  sub->add_option("--figure-alpha", a->figure_alpha, "alpha of the figure (default: first)");
  addCalibrationOptions(*sub, *a);
  addGeneratorFlags(*sub, a->flags, NnFlags::kPrefixed);
  addCheckpointOption(*sub, c.sharding);
  return {sub, [a, sub, context] { return runEvaluate(*a, *sub, context); }};
}

}  // namespace obspace::cli
