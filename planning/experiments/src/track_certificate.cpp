#include <obspace/experiments/track_certificate.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/files.hpp>
#include <obspace/scenarios/records.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

namespace obspace::experiments {
namespace {

constexpr int kFormat = 1;
constexpr const char* kKind = "obspace track certificate";
constexpr double kTimeTolerance = 1e-6;  // [s]

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Outward edge normals of a counter-clockwise polygon and its support values about its centroid.
void addNormals(const ConvexPolygon& p, std::vector<Point2>& normals) {
  const std::vector<Point2>& v = p.vertices();
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Point2 e = v[(k + 1) % v.size()] - v[k];
    normals.emplace_back(e.y(), -e.x());
  }
}

double support(const ConvexPolygon& p, const Point2& centre, const Point2& d) {
  double h = -std::numeric_limits<double>::infinity();
  for (const Point2& v : p.vertices())
    h = std::max(h, d.dot(v - centre));
  return h;
}

}  // namespace

double trackStep(double slice) {
  return slice > 0.0 ? std::min(0.5, slice / 2.0) : 0.5;
}

std::vector<double> sliceTimes(double slice, double horizon) {
  std::vector<double> t;
  const int n = static_cast<int>(std::ceil(horizon / slice - 1e-9));
  for (int k = 0; k <= n; ++k)
    t.push_back(std::min(k * slice, horizon));
  return t;
}

std::vector<double> TrackSchedule::sliceTimes() const {
  return experiments::sliceTimes(slice, horizon);
}

double TrackCertificate::maxLevel() const {
  const double K = static_cast<double>(scores.size());
  return K / (K + 1.0);
}

double TrackCertificate::scaleAt(double level) const {
  if (!(level > 0.0 && level < 1.0))
    throw InvalidInput(where() + "a track level must be in (0, 1), not " + number(level));
  const double K = static_cast<double>(scores.size());
  const double k = std::ceil((K + 1.0) * level - 1e-9);
  if (k > K) {
    const double need = std::ceil(level / (1.0 - level) - 1e-9);
    throw InvalidInput(where() + "level " + number(level) + " needs at least " + number(need) +
                       " calibration instances (the certificate has " + number(K) +
                       "; its highest level is " + number(maxLevel()) + ")");
  }
  return scores[static_cast<std::size_t>(std::max(1.0, k)) - 1];
}

void TrackCertificate::requireFor(const Identity& generator, Eigen::Index n,
                                  const std::string& f) const {
  if (f != family)
    throw InvalidInput(where() + "the track certificate is for family " + family + ", not " + f);
  const std::string diff = identity.difference(generator, "in the certificate", "here");
  if (!diff.empty()) {
    throw InvalidInput(where() + "the track certificate is for another generator: " + diff +
                       " (certificate: " + identity.text() + "; here: " + generator.text() + ")");
  }
  if (n != samples) {
    throw InvalidInput(where() + "the track certificate is for " + std::to_string(samples) +
                       " visible samples, not " + std::to_string(n));
  }
}

std::string TrackCertificate::scheduleMismatch(double offset, double slice, double horizon) const {
  if (!family_moves)
    return "";
  std::ostringstream m;
  if (std::abs(slice - schedule.slice) > kTimeTolerance ||
      std::abs(horizon - schedule.horizon) > kTimeTolerance) {
    m << "the track certificate covers slices every " << schedule.slice << " s to "
      << schedule.horizon << " s, the scene has " << slice << " s to " << horizon << " s";
  } else if (offset < schedule.offset_lo - kTimeTolerance ||
             offset > schedule.offset_hi + kTimeTolerance) {
    m << "time_offset " << offset << " s is outside the certificate's offsets "
      << schedule.offset_lo << " to " << schedule.offset_hi << " s";
  }
  return m.str();
}

std::string TrackCertificate::guarantee() const {
  std::ostringstream s;
  s << "For a fresh obstacle of family '" << family << "'";
  if (family_moves)
    s << " with a time offset drawn uniformly in [" << schedule.offset_lo << ", "
      << schedule.offset_hi << "] s";
  s << " and " << samples << " fresh visible samples"
    << (family_moves ? " of its position at each slice time" : " of its position") << ", the "
    << method() << " space of the generator identified here at alpha " << base_alpha
    << (family_moves ? ", joined into tubes between slices every " + number(schedule.slice) +
                           " s up to " + number(schedule.horizon) + " s,"
                     : "")
    << " scaled about each part's centroid by scaleAt(a) holds the obstacle's true "
    << (family_moves ? "track (every " + number(trackStep(schedule.slice)) +
                           " s sample, so its piecewise-linear path)"
                     : "position")
    << " with probability at least a, over the obstacle, its samples and its track (split "
       "conformal over "
    << scores.size() << " calibration instances; a <= " << maxLevel() << ").";
  return s.str();
}

double tubeGauge(const ConvexPolygon& a, const ConvexPolygon& b, double f, const Point2& p) {
  const Point2 ca = a.centroid(), cb = b.centroid();
  const Point2 x = p - ((1.0 - f) * ca + f * cb);
  std::vector<Point2> normals;
  addNormals(a, normals);
  if (&a != &b)
    addNormals(b, normals);
  double g = 0.0;
  for (const Point2& d : normals) {
    const double h = (1.0 - f) * support(a, ca, d) + f * support(b, cb, d);
    const double dx = d.dot(x);
    if (h > 0.0)
      g = std::max(g, dx / h);
    else if (dx > 0.0)
      return std::numeric_limits<double>::infinity();
  }
  return g;
}

double trackScore(const MovingObstacle& o, const std::vector<double>& times,
                  const std::vector<Point2>& positions) {
  if (o.spaces.empty() || positions.empty() || times.size() != positions.size())
    throw InvalidInput("trackScore: no spaces or no track");
  if (o.spaces.size() == 1)
    return o.spaces.front().gauge(positions.front());
  const std::vector<double>& st = o.times;
  double score = 0.0;
  std::size_t k = 0;
  std::vector<std::pair<std::size_t, std::size_t>> pairs = matchParts(o.spaces[0], o.spaces[1]);
  for (std::size_t j = 0; j < times.size(); ++j) {
    const double t = times[j];
    if (t < st.front() - kTimeTolerance || t > st.back() + kTimeTolerance)
      continue;
    std::size_t interval = k;
    while (interval + 2 < st.size() && t > st[interval + 1])
      ++interval;
    if (interval != k) {
      k = interval;
      pairs = matchParts(o.spaces[k], o.spaces[k + 1]);
    }
    const double f = std::clamp((t - st[k]) / (st[k + 1] - st[k]), 0.0, 1.0);
    double g = std::numeric_limits<double>::infinity();
    for (const auto& [pa, pb] : pairs)
      g = std::min(
          g, tubeGauge(o.spaces[k].parts()[pa], o.spaces[k + 1].parts()[pb], f, positions[j]));
    score = std::max(score, g);
  }
  return score;
}

std::string trackCertificateJson(const TrackCertificate& c) {
  nlohmann::ordered_json j;
  j["kind"] = kKind;
  j["format"] = kFormat;
  j["identity"] = nlohmann::ordered_json::parse(scenarios::identityJson(c.identity));
  j["method"] = c.method();
  j["samples"] = c.samples;
  j["family"] = c.family;
  j["family_moves"] = c.family_moves;
  j["base_alpha"] = c.base_alpha;
  if (c.family_moves) {
    j["schedule"] = {{"slice", c.schedule.slice},
                     {"horizon", c.schedule.horizon},
                     {"offset_lo", c.schedule.offset_lo},
                     {"offset_hi", c.schedule.offset_hi},
                     {"track_step", trackStep(c.schedule.slice)}};
  }
  j["calibration_instances"] = c.scores.size();
  j["max_level"] = c.maxLevel();
  nlohmann::ordered_json levels = nlohmann::ordered_json::object();
  for (double a : {0.9, 0.95, 0.98, 0.99, 0.995, 0.998, 0.999}) {
    if (a <= c.maxLevel() + 1e-12)
      levels[number(a)] = c.scaleAt(a);
  }
  j["scales"] = levels;
  j["scores"] = c.scores;
  j["seed"] = c.seed;
  j["version"] = c.version;
  j["guarantee"] = c.guarantee();
  j["assumptions"] = {
      "exchangeability: the calibration obstacles (one fresh instance each, streams "
      "certify/track-*) and the new obstacle are independent draws of the family's generator, "
      "its time offset uniform in the schedule's range",
      "the visible samples are independent draws of the position distribution at each slice's "
      "lead time, and the generator is exactly the identified one",
      "the true track is one realisation of the obstacle (Instance::realise) sampled every "
      "track_step seconds and joined linearly, as the flights fly it",
      "spaces are calibrated in the instance's frame; a scene places an obstacle by a rotation "
      "and a shift, which the generators follow through the samples' principal axes",
      "the rank is fixed before the data: a level chosen after seeing the samples is not covered "
      "by this statement (docs/planning.md, \"Risk budgets\")"};
  j["rank_rule"] = "scale at level a = ceil((K + 1) a)-th smallest score of K calibration tasks";
  j["provenance"] = c.provenance.empty() ? nlohmann::ordered_json::object()
                                         : nlohmann::ordered_json::parse(c.provenance);
  return j.dump(2);
}

void saveTrackCertificate(const std::filesystem::path& path, const TrackCertificate& c) {
  writeFileAtomically(path.string(), trackCertificateJson(c) + "\n");
}

namespace {

// A moving family's schedule, checked.
TrackSchedule scheduleFrom(const nlohmann::json& s, const std::string& where) {
  const TrackSchedule t{s.at("slice").get<double>(), s.at("horizon").get<double>(),
                        s.at("offset_lo").get<double>(), s.at("offset_hi").get<double>()};
  if (!(t.slice > 0.0) || !(t.horizon >= t.slice) || !(t.offset_lo >= 0.0) ||
      !(t.offset_hi >= t.offset_lo) || !std::isfinite(t.horizon) || !std::isfinite(t.offset_hi))
    throw InvalidInput(where +
                       ": the schedule needs slice > 0, horizon >= slice and "
                       "0 <= offset_lo <= offset_hi, all finite");
  return t;
}

// One score per calibration instance, finite, >= 0 and increasing.
std::vector<double> scoresFrom(const nlohmann::json& j, const std::string& where) {
  std::vector<double> scores = j.at("scores").get<std::vector<double>>();
  if (scores.empty() || scores.size() != j.at("calibration_instances").get<std::size_t>())
    throw InvalidInput(where + ": one score per calibration instance is needed");
  for (std::size_t k = 0; k < scores.size(); ++k) {
    if (!std::isfinite(scores[k]) || scores[k] < 0.0 || (k > 0 && scores[k] < scores[k - 1]))
      throw InvalidInput(where + ": scores must be finite, >= 0 and increasing");
  }
  return scores;
}

}  // namespace

TrackCertificate loadTrackCertificate(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InvalidInput(where + ": cannot open the track certificate (not a file)");
  std::ifstream in(path);
  if (!in)
    throw InvalidInput(where + ": cannot open the track certificate");
  try {
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const nlohmann::json j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("kind", std::string()) != kKind)
      throw InvalidInput(where + ": not an obspace track certificate");
    if (j.value("format", 0) != kFormat)
      throw InvalidInput(where + ": track certificate format " +
                         std::to_string(j.value("format", 0)) + " is not supported (" +
                         std::to_string(kFormat) + " is)");
    TrackCertificate c;
    c.source = where;
    c.identity = scenarios::identityFromJson(
        nlohmann::ordered_json::parse(text).at("identity").dump(), where);
    c.samples = j.at("samples").get<Eigen::Index>();
    c.family = j.at("family").get<std::string>();
    c.family_moves = j.at("family_moves").get<bool>();
    c.base_alpha = j.at("base_alpha").get<double>();
    requireAlpha(c.base_alpha);
    if (c.family_moves)
      c.schedule = scheduleFrom(j.at("schedule"), where);
    c.scores = scoresFrom(j, where);
    if (c.samples < Samples::kMinCount)
      throw InvalidInput(where + ": the sample count is below " +
                         std::to_string(Samples::kMinCount));
    c.seed = j.at("seed").get<std::uint64_t>();
    c.version = j.at("version").get<std::string>();
    if (j.contains("provenance"))
      c.provenance = j.at("provenance").dump();
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(where + ": corrupt track certificate (" + e.what() + ")");
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    if (what.rfind(where, 0) == 0)
      throw;
    throw InvalidInput(where + ": " + what);
  }
}

}  // namespace obspace::experiments
