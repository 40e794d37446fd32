// Dataset files and the canonical vertex order (no LibTorch here).

#include <algorithm>
#include <cstring>

#include <nlohmann/json.hpp>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "dataset_file.hpp"

namespace obspace {
namespace {

std::string bytesOf(const double* p, std::size_t n) {
  return std::string(reinterpret_cast<const char*>(p), n * sizeof(double));
}

PointMatrix pointsFrom(const std::string& bytes, const std::string& where) {
  if (bytes.size() % (2 * sizeof(double)) != 0)
    throw InvalidInput(where + ": corrupt point block");
  PointMatrix p(static_cast<Eigen::Index>(bytes.size() / (2 * sizeof(double))), 2);
  if (!bytes.empty())
    std::memcpy(p.data(), bytes.data(), bytes.size());
  if (!p.allFinite())
    throw InvalidInput(where + ": non-finite values in dataset");
  return p;
}

}  // namespace

Quad canonicalQuad(const ConvexPolygon& polygon) {
  if (polygon.size() != 4)
    throw InvalidInput("canonicalQuad needs a quadrilateral");
  const auto& v = polygon.vertices();
  std::size_t first = 0;
  for (std::size_t k = 1; k < 4; ++k) {
    const double a = v[k].x() + v[k].y(), b = v[first].x() + v[first].y();
    if (a < b || (a == b && v[k].x() < v[first].x()))
      first = k;
  }
  Quad q;
  for (std::size_t k = 0; k < 4; ++k) {
    q[2 * k] = v[(first + k) % 4].x();
    q[2 * k + 1] = v[(first + k) % 4].y();
  }
  return q;
}

void saveDataset(const std::filesystem::path& path, const Dataset& d) {
  detail::Container c;
  nlohmann::json h{{"family", d.family}, {"protocol", d.protocol},
                   {"seed", d.seed},     {"instance_seed", d.instance_seed},
                   {"alphas", d.alphas}, {"command", d.command}};
  if (!d.provenance.empty())
    h["provenance"] = nlohmann::json::parse(d.provenance);
  for (const auto* set : {&d.train, &d.validation}) {
    nlohmann::json list = nlohmann::json::array();
    for (const DatasetInstance& inst : *set) {
      std::vector<std::size_t> counts;
      std::vector<double> flat;
      for (const auto& per_alpha : inst.labels) {
        counts.push_back(per_alpha.size());
        for (const Quad& q : per_alpha)
          flat.insert(flat.end(), q.begin(), q.end());
      }
      if (!inst.labels.empty() && inst.labels.size() != d.alphas.size()) {
        throw InvalidInput("dataset instance has labels for a different number of alphas");
      }
      list.push_back({{"pool", inst.pool.rows()},
                      {"truth", inst.truth.rows()},
                      {"labels", counts},
                      {"description", inst.description}});
      c.sections.push_back(bytesOf(inst.pool.data(), static_cast<std::size_t>(inst.pool.size())));
      c.sections.push_back(bytesOf(inst.truth.data(), static_cast<std::size_t>(inst.truth.size())));
      c.sections.push_back(bytesOf(flat.data(), flat.size()));
    }
    h[set == &d.train ? "train" : "validation"] = list;
  }
  c.header = h.dump();
  detail::writeContainer(path, detail::kDatasetMagic, detail::kDatasetVersion, c);
}

Dataset loadDataset(const std::filesystem::path& path) {
  return detail::datasetFrom(
      detail::readContainer(path, detail::kDatasetMagic, detail::kDatasetVersion, "dataset"),
      path.string());
}

namespace {

// A dataset's header fields (everything but the instances), checked.
void readHeader(const nlohmann::json& h, const std::string& where, Dataset& d) {
  d.family = h.at("family").get<std::string>();
  d.protocol = h.at("protocol").get<std::string>();
  d.seed = h.at("seed").get<std::uint64_t>();
  d.alphas = h.at("alphas").get<std::vector<double>>();
  d.command = h.value("command", "");
  d.instance_seed = h.value("instance_seed", std::uint64_t{0});
  if (h.contains("provenance")) {
    if (!h["provenance"].is_object())
      throw InvalidInput(where + ": corrupt dataset header (provenance is not an object)");
    d.provenance = h["provenance"].dump();
  }
  for (std::size_t k = 0; k < d.alphas.size(); ++k) {
    if (!(d.alphas[k] > 0.0 && d.alphas[k] < 1.0) || (k > 0 && !(d.alphas[k] > d.alphas[k - 1])))
      throw InvalidInput(where + ": corrupt dataset header (alphas must increase within (0, 1))");
  }
  if (d.alphas.empty())
    throw InvalidInput(where + ": corrupt dataset header (no alphas)");
}

// One instance from its header entry e and its three sections from `section` on (pool, truth,
// labels); validation instances need a truth.
DatasetInstance readInstance(const nlohmann::json& e, const detail::Container& c,
                             std::size_t& section, bool validation, std::size_t alphas,
                             const std::string& where) {
  if (section + 3 > c.sections.size())
    throw InvalidInput(where + ": missing sections");
  DatasetInstance inst;
  inst.description = e.value("description", "");
  inst.pool = pointsFrom(c.sections[section++], where);
  inst.truth = pointsFrom(c.sections[section++], where);
  const std::string& lb = c.sections[section++];
  const auto counts = e.at("labels").get<std::vector<std::size_t>>();
  std::size_t total = 0;
  for (std::size_t n : counts) {
    if (n > lb.size() / sizeof(Quad) - total)
      throw InvalidInput(where + ": dataset header does not match its data");
    total += n;
  }
  if (inst.pool.rows() != e.at("pool").get<Eigen::Index>() ||
      inst.truth.rows() != e.at("truth").get<Eigen::Index>() || lb.size() != total * sizeof(Quad) ||
      inst.pool.rows() == 0 || (validation && inst.truth.rows() == 0) ||
      (!counts.empty() && counts.size() != alphas)) {
    throw InvalidInput(where + ": dataset header does not match its data");
  }
  const double* q = reinterpret_cast<const double*>(lb.data());
  for (std::size_t n : counts) {
    std::vector<Quad> per_alpha(n);
    for (Quad& quad : per_alpha) {
      std::copy_n(q, 8, quad.begin());
      q += 8;
    }
    inst.labels.push_back(std::move(per_alpha));
  }
  return inst;
}

}  // namespace

Dataset detail::datasetFrom(const detail::Container& c, const std::string& where) {
  Dataset d;
  try {
    const auto h = nlohmann::json::parse(c.header);
    readHeader(h, where, d);
    std::size_t section = 0;
    for (const auto& e : h.at("train"))
      d.train.push_back(readInstance(e, c, section, false, d.alphas.size(), where));
    for (const auto& e : h.at("validation"))
      d.validation.push_back(readInstance(e, c, section, true, d.alphas.size(), where));
    if (section != c.sections.size())
      throw InvalidInput(where + ": extra sections in dataset");
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(where + ": corrupt dataset header (" + e.what() + ")");
  }
  if (d.train.empty())
    throw InvalidInput(where + ": dataset has no training instances");
  return d;
}

}  // namespace obspace
