#include "html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include <obspace/collision/spacetime.hpp>

#include "colours.hpp"
#include "common.hpp"

namespace obspace::cli {
namespace {

constexpr double kPanelPx = 460.0, kMarginPx = 12.0;
constexpr int kMaxFrames = 241;    // frames of the slider at most
constexpr double kFrameDt = 0.25;  // [s] between frames when that fits in kMaxFrames
constexpr int kPathSegments = 64;  // time-coloured segments per planned path

std::string hex(const Colour& c) {
  char out[8];
  auto byte = [](double v) {
    return static_cast<int>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
  };
  std::snprintf(out, sizeof out, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return out;
}

std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A pixel coordinate as SVG text (0.1 px).
std::string px1(double v) {
  char out[32];
  std::snprintf(out, sizeof out, "%.1f", v);
  return out;
}

// World [m] to the panel's SVG pixels (y up in the world, down in SVG), 0.1 px resolution.
struct PixelMap {
  double x0, y1, scale;
  double width, height;
  double px(double x) const { return std::round(10.0 * (kMarginPx + (x - x0) * scale)) / 10.0; }
  double py(double y) const { return std::round(10.0 * (kMarginPx + (y1 - y) * scale)) / 10.0; }
};

PixelMap pixelMap(const experiments::Scene& s) {
  const double w = s.x1 - s.x0, h = s.y1 - s.y0;
  const double scale = (kPanelPx - 2.0 * kMarginPx) / std::max(w, h);
  return {s.x0, s.y1, scale, w * scale + 2.0 * kMarginPx, h * scale + 2.0 * kMarginPx};
}

// Every part of the spaces as one SVG path ("M x y L ... Z ...").
std::string spacePath(const std::vector<ObstacleSpace>& spaces, const PixelMap& map) {
  std::string d;
  char buf[64];
  for (const ObstacleSpace& space : spaces) {
    for (const ConvexPolygon& part : space.parts()) {
      const auto& vs = part.vertices();
      for (std::size_t i = 0; i < vs.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s%.1f %.1f", i == 0 ? "M" : "L", map.px(vs[i].x()),
                      map.py(vs[i].y()));
        d += buf;
      }
      d += "Z";
    }
  }
  return d;
}

// The time the viewer spans: the last planned or flown arrival (the horizon when none).
double viewSpan(const experiments::PlanReport& r) {
  double t = 0.0;
  for (const auto& row : r.rows) {
    for (const auto& plan : row.paths)
      t = std::max(t, plan.back().t);
    for (const auto& track : row.flown)
      t = std::max(t, track.back().t);
  }
  return t > 0.0 ? t : (r.moving ? r.scene.horizon : 0.0);
}

std::vector<double> frameTimes(double span) {
  if (!(span > 0.0))
    return {0.0};
  const int n = std::min(kMaxFrames, static_cast<int>(std::ceil(span / kFrameDt)) + 1);
  std::vector<double> times;
  for (int k = 0; k < n; ++k)
    times.push_back(span * k / std::max(1, n - 1));
  return times;
}

// Positions [px] of every timed path at each frame, flattened x, y per path.
nlohmann::json positionsAt(const std::vector<std::vector<experiments::Waypoint>>& paths,
                           const std::vector<double>& times, const PixelMap& map) {
  nlohmann::json frames = nlohmann::json::array();
  for (double t : times) {
    nlohmann::json xy = nlohmann::json::array();
    for (const auto& path : paths) {
      const Point2 p = experiments::planPosition(path, t);
      xy.push_back(map.px(p.x()));
      xy.push_back(map.py(p.y()));
    }
    frames.push_back(std::move(xy));
  }
  return frames;
}

// The spaces of a tick at time t (local time from the tick, within the horizon): now and the
// predicted slices still to come, as SVG paths.
std::pair<std::string, std::string> tickSpaces(const experiments::ClosedLoopTick& tick, double t,
                                               double horizon, const PixelMap& map) {
  const double local = std::clamp(t - tick.t, 0.0, horizon - tick.t);
  std::vector<ObstacleSpace> now;
  for (const experiments::MovingObstacle& o : tick.spaces)
    now.push_back(experiments::crossSectionAt(o, local));
  std::vector<ObstacleSpace> ahead;
  for (const experiments::MovingObstacle& o : tick.spaces) {
    for (std::size_t j = 0; j < o.times.size(); ++j) {
      if (o.times[j] > local && o.spaces.size() > 1)
        ahead.push_back(o.spaces[j]);
    }
  }
  return {spacePath(now, map), spacePath(ahead, map)};
}

// The rest of a plan after t as SVG polyline points (empty once it is flown).
std::string planRest(const std::vector<experiments::Waypoint>& plan, double t,
                     const PixelMap& map) {
  std::string points;
  if (plan.empty() || t >= plan.back().t)
    return points;
  const std::size_t stride = std::max<std::size_t>(1, plan.size() / 200);
  const Point2 here = experiments::planPosition(plan, t);
  points += px1(map.px(here.x())) + "," + px1(map.py(here.y())) + " ";
  for (std::size_t w = 0; w < plan.size(); w += stride) {
    if (plan[w].t > t)
      points += px1(map.px(plan[w].p.x())) + "," + px1(map.py(plan[w].p.y())) + " ";
  }
  return points + px1(map.px(plan.back().p.x())) + "," + px1(map.py(plan.back().p.y()));
}

// A closed-loop row's recorded flight at each frame: the spaces of the latest tick (regenerated
// then), the rest of the plan in force, and the latest tick's observations.
void closedLoopFrames(const experiments::PlanReport& r, const experiments::MethodResult& row,
                      const std::vector<double>& times, const PixelMap& map, nlohmann::json& out) {
  const std::string open_method = row.method.substr(0, row.method.size() - 3);
  std::vector<experiments::Waypoint> plan;  // the open-loop plan the flight started from
  for (const experiments::MethodResult& o : r.rows) {
    if (o.method == open_method && !o.paths.empty())
      plan = o.paths.front();
  }
  nlohmann::json spaces = nlohmann::json::array(), plans = nlohmann::json::array(),
                 observed = nlohmann::json::array(), future = nlohmann::json::array();
  std::size_t k = 0, with_spaces = 0;
  for (const double t : times) {
    for (; k < row.closed_record.size() && row.closed_record[k].t <= t + 1e-9; ++k) {
      const experiments::ClosedLoopTick& tick = row.closed_record[k];
      if (!tick.spaces.empty())
        with_spaces = k + 1;
      if (!tick.adopted.empty())
        plan = tick.adopted;
    }
    const auto [now, ahead] =
        with_spaces > 0 ? tickSpaces(row.closed_record[with_spaces - 1], t, r.scene.horizon, map)
                        : std::pair<std::string, std::string>{};
    spaces.push_back(now);
    future.push_back(ahead);
    plans.push_back(planRest(plan, t, map));
    nlohmann::json xy = nlohmann::json::array();
    if (k > 0) {
      for (const auto& [i, z] : row.closed_record[k - 1].observations) {
        xy.push_back(map.px(z.x()));
        xy.push_back(map.py(z.y()));
      }
    }
    observed.push_back(std::move(xy));
  }
  out["spaces"] = std::move(spaces);
  out["plan"] = std::move(plans);
  out["observed"] = std::move(observed);
  out["ahead"] = std::move(future);
}

// The viewer's data: frame times, true obstacle positions and each method's spaces and egos.
nlohmann::json viewerData(const experiments::PlanReport& r, const std::vector<double>& times,
                          const PixelMap& map) {
  const experiments::Scene& s = r.scene;
  nlohmann::json truth = nlohmann::json::array();
  for (double t : times) {
    nlohmann::json xy = nlohmann::json::array();
    for (const auto& episode : r.example_tracks) {
      for (const experiments::ObstacleTrack& tr : episode) {
        if (t > tr.until)
          continue;  // it left
        const Point2 p = tr.at(t);
        xy.push_back(map.px(p.x()));
        xy.push_back(map.py(p.y()));
      }
    }
    truth.push_back(std::move(xy));
  }
  nlohmann::json methods = nlohmann::json::array();
  for (const experiments::MethodResult& row : r.rows) {
    nlohmann::json spaces = nullptr;  // static scenes: drawn once in the SVG
    if (r.moving && row.closed_record.empty() && !row.spaces.empty()) {
      const experiments::SpaceTimeField field(row.spaces, s.separation, s.speed, s.horizon);
      spaces = nlohmann::json::array();
      for (double t : times)
        spaces.push_back(spacePath(field.crossSections(std::min(t, s.horizon)), map));
    }
    nlohmann::json m = {{"spaces", spaces},
                        {"ego", positionsAt(row.paths, times, map)},
                        {"flown", positionsAt(row.flown, times, map)}};
    if (!row.closed_record.empty())
      closedLoopFrames(r, row, times, map, m);
    methods.push_back(std::move(m));
  }
  return {{"times", times},
          {"radius", std::max(4.0, std::round(10.0 * s.separation * map.scale) / 10.0)},
          {"truth", truth},
          {"methods", methods}};
}

// A timed path as kPathSegments lines coloured by time (span: the colour key's end).
void timedPathSvg(std::ostringstream& o, const std::vector<experiments::Waypoint>& path,
                  const PixelMap& map, double span) {
  const double t0 = path.front().t, t1 = path.back().t;
  for (int k = 0; k < kPathSegments; ++k) {
    const double a = t0 + (t1 - t0) * k / kPathSegments,
                 b = t0 + (t1 - t0) * (k + 1) / kPathSegments;
    const Point2 p = experiments::planPosition(path, a), q = experiments::planPosition(path, b);
    o << "<line x1=\"" << map.px(p.x()) << "\" y1=\"" << map.py(p.y()) << "\" x2=\""
      << map.px(q.x()) << "\" y2=\"" << map.py(q.y()) << "\" stroke=\""
      << hex(timeColour(span > 0.0 ? b / span : 0.0)) << "\"/>";
  }
}

void polylineSvg(std::ostringstream& o, const std::vector<experiments::Waypoint>& track,
                 const PixelMap& map) {
  o << "<polyline points=\"";
  const std::size_t stride = std::max<std::size_t>(1, track.size() / 400);
  for (std::size_t k = 0; k < track.size(); k += stride)
    o << map.px(track[k].p.x()) << "," << map.py(track[k].p.y()) << " ";
  o << map.px(track.back().p.x()) << "," << map.py(track.back().p.y()) << "\"/>";
}

std::string panelCaption(const experiments::MethodResult& row) {
  char buf[256];
  if (row.solved == 0) {
    std::snprintf(buf, sizeof buf, "%s: solved 0/%d%s%s", row.method.c_str(), row.runs,
                  row.reason.empty() ? "" : " (", row.reason.empty() ? "" : row.reason.c_str());
    return std::string(buf) + (row.reason.empty() ? "" : ")");
  }
  std::snprintf(buf, sizeof buf, "%s: solved %d/%d, arrival %.1f s, flown %.0f m, LOS %llu/%llu",
                row.method.c_str(), row.solved, row.runs, row.arrival_time_mean,
                row.path_length_mean, static_cast<unsigned long long>(row.losses),
                static_cast<unsigned long long>(row.flights));
  return buf;
}

// One method's panel: the static layers in SVG; the script fills the dynamic ones.
void panelSvg(std::ostringstream& o, const experiments::PlanReport& r, std::size_t m,
              const PixelMap& map, double span) {
  const experiments::Scene& s = r.scene;
  const experiments::MethodResult& row = r.rows[m];
  const std::string c = hex(methodColour(m));
  o << "<figure class=\"panel\"><figcaption style=\"color:" << c << "\">"
    << escaped(panelCaption(row)) << "</figcaption>\n<svg class=\"scene\" data-method=\"" << m
    << "\" width=\"" << map.width << "\" height=\"" << map.height << "\" viewBox=\"0 0 "
    << map.width << " " << map.height << "\" xmlns=\"http://www.w3.org/2000/svg\">";
  // The world box; everything in it is clipped to it, the endpoints drawn on top.
  const std::string box = "x=\"" + px1(map.px(s.x0)) + "\" y=\"" + px1(map.py(s.y1)) +
                          "\" width=\"" + px1((s.x1 - s.x0) * map.scale) + "\" height=\"" +
                          px1((s.y1 - s.y0) * map.scale) + "\"";
  o << "<clipPath id=\"world" << m << "\"><rect " << box << "/></clipPath><rect " << box
    << " fill=\"#f7f7f7\" stroke=\"#999\"/><g clip-path=\"url(#world" << m << ")\">";
  const std::string spaces = r.moving ? std::string() : [&] {
    std::vector<ObstacleSpace> all;
    for (const experiments::MovingObstacle& mo : row.spaces)
      all.insert(all.end(), mo.spaces.begin(), mo.spaces.end());
    return spacePath(all, map);
  }();
  o << "<path class=\"ahead\" d=\"\" fill=\"" << c << "\" fill-opacity=\"0.06\" stroke=\"" << c
    << "\" stroke-opacity=\"0.3\" stroke-width=\"0.5\"/>";
  o << "<path class=\"spaces\" d=\"" << spaces << "\" fill=\"" << c
    << "\" fill-opacity=\"0.25\" stroke=\"" << c << "\" stroke-width=\"1\"/>";
  o << "<g class=\"paths\" stroke-width=\"2\" stroke-linecap=\"round\">";
  for (const auto& path : row.paths)
    timedPathSvg(o, path, map, span);
  o << "</g><g class=\"flown\" fill=\"none\" stroke=\"#000\" stroke-opacity=\"0.55\" "
       "stroke-width=\"0.8\" stroke-dasharray=\"3 4\">";
  for (const auto& track : row.flown)
    polylineSvg(o, track, map);
  o << "</g><g class=\"truth\" fill=\"#1a1a1a\" fill-opacity=\"0.6\"></g>"
       "<g class=\"ego\" fill=\"#ff00ff\" stroke=\"#000\" stroke-width=\"1.2\"></g>"
       "<g class=\"flown-ego\" fill=\"none\" stroke=\"#000\" stroke-width=\"2\"></g>"
       "<polyline class=\"plan-now\" fill=\"none\" stroke=\"#ff00ff\" stroke-width=\"1.5\" "
       "stroke-dasharray=\"6 3\" points=\"\"/><g class=\"observed\" fill=\"#ff8c00\" "
       "stroke=\"#000\" stroke-width=\"0.6\"></g></g>";
  for (const auto& [p, colour] : {std::pair{s.start, "#1a991a"}, std::pair{s.goal, "#cc1a1a"}})
    o << "<circle cx=\"" << map.px(p.x()) << "\" cy=\"" << map.py(p.y()) << "\" r=\"5\" fill=\""
      << colour << "\"/>";
  o << "</svg></figure>\n";
}

// The slider's track as the time key: the colours of timeColour from 0 to the span.
std::string timeGradient() {
  std::string g = "linear-gradient(to right";
  for (int k = 0; k <= 10; ++k)
    g += ", " + hex(timeColour(k / 10.0));
  return g + ")";
}

constexpr const char* kScript = R"JS(
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('obspace-data').textContent);
  var svgNS = 'http://www.w3.org/2000/svg';
  var slider = document.getElementById('time'), clock = document.getElementById('clock');
  var play = document.getElementById('play');
  var panels = Array.prototype.slice.call(document.querySelectorAll('svg.scene'));
  var current = 0, timer = null;
  function circles(group, count, r) {
    while (group.childNodes.length < count) {
      var c = document.createElementNS(svgNS, 'circle');
      c.setAttribute('r', r);
      group.appendChild(c);
    }
    return group.childNodes;
  }
  function place(group, xy, r) {
    var cs = circles(group, xy.length / 2, r);
    for (var k = 0; k < xy.length / 2; ++k) {
      cs[k].setAttribute('cx', xy[2 * k]);
      cs[k].setAttribute('cy', xy[2 * k + 1]);
    }
  }
  function show(frame) {
    frame = Math.max(0, Math.min(D.times.length - 1, Math.round(frame)));
    current = frame;
    slider.value = frame;
    clock.textContent = 't = ' + D.times[frame].toFixed(1) + ' s';
    panels.forEach(function (svg) {
      var m = D.methods[Number(svg.getAttribute('data-method'))];
      if (m.spaces) svg.querySelector('.spaces').setAttribute('d', m.spaces[frame]);
      place(svg.querySelector('.truth'), D.truth[frame], 1.8);
      place(svg.querySelector('.ego'), m.ego[frame], D.radius);
      place(svg.querySelector('.flown-ego'), m.flown[frame], Math.max(3, D.radius * 0.6));
      if (m.plan) svg.querySelector('.plan-now').setAttribute('points', m.plan[frame]);
      if (m.ahead) svg.querySelector('.ahead').setAttribute('d', m.ahead[frame]);
      if (m.observed) place(svg.querySelector('.observed'), m.observed[frame], 3.5);
    });
  }
  function stop() {
    if (timer !== null) clearInterval(timer);
    timer = null;
    play.textContent = 'Play';
  }
  function start() {
    if (current >= D.times.length - 1) show(0);
    play.textContent = 'Pause';
    timer = setInterval(function () {
      if (current >= D.times.length - 1) { stop(); return; }
      show(current + 1);
    }, 80);
  }
  slider.addEventListener('input', function () { stop(); show(Number(slider.value)); });
  play.addEventListener('click', function () { if (timer === null) start(); else stop(); });
  function frameAt(seconds) {
    var best = 0;
    for (var k = 0; k < D.times.length; ++k)
      if (Math.abs(D.times[k] - seconds) < Math.abs(D.times[best] - seconds)) best = k;
    return best;
  }
  var hash = /t=([0-9.]+)/.exec(window.location.hash);
  show(hash ? frameAt(Number(hash[1])) : 0);
  window.obspaceViewer = { times: D.times, show: show, frame: function () { return current; },
                           playing: function () { return timer !== null; } };
})();
)JS";

}  // namespace

void writePlanHtml(const std::string& path, const experiments::PlanReport& report,
                   const std::string& footer) {
  const experiments::Scene& s = report.scene;
  const PixelMap map = pixelMap(s);
  const double span = viewSpan(report);
  const std::vector<double> times = frameTimes(span);
  std::ostringstream o;
  char head[512];
  std::snprintf(head, sizeof head, "alpha %.2f, %s, %s %s, %s ego; %zu example flights", s.alpha,
                report.moving ? "space-time" : "planar", s.planner.c_str(),
                experiments::budgetText(s).c_str(), s.fixedWing() ? "fixed-wing" : "holonomic",
                report.example_tracks.size());
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>obspace plan: "
    << escaped(s.name) << "</title>\n<style>\n"
    << "body{font-family:sans-serif;margin:16px;color:#222}h1{font-size:20px;margin:0}"
       ".sub{margin:4px 0 10px;color:#444}#controls{display:flex;gap:12px;align-items:center;"
       "margin:8px 0}#time{width:480px;height:14px;appearance:none;-webkit-appearance:none;"
       "border-radius:7px;background:"
    << timeGradient()
    << "}#clock{font-variant-numeric:tabular-nums;min-width:90px}#panels{display:flex;"
       "flex-wrap:wrap;gap:10px}.panel{margin:0}figcaption{font-size:14px;margin-bottom:2px}"
       ".legend{font-size:12px;color:#333}.legend span{margin-right:14px}"
       ".foot{font-size:11px;color:#666;margin-top:10px}\n</style></head><body>\n";
  o << "<h1>" << escaped(s.name) << "</h1>\n<p class=\"sub\">" << escaped(head) << "</p>\n";
  o << "<div id=\"controls\"><button id=\"play\" type=\"button\">Play</button><input id=\"time\" "
       "type=\"range\" min=\"0\" max=\""
    << times.size() - 1
    << "\" step=\"1\" value=\"0\" aria-label=\"time\"><output id=\"clock\">t = "
       "0.0 s</output><span class=\"legend\">slider colours: plan time 0 s ... "
    << std::lround(span) << " s</span></div>\n";
  o << "<p class=\"legend\"><span>lines: planned paths coloured by time</span><span>dashed: "
       "flown in episode 1</span><span style=\"color:#c0c\">&#9679; planned ego (separation "
       "radius)</span><span>&#9675; flown ego</span><span>&#8226; true obstacle positions</span>"
       "<span style=\"color:#ff8c00\">&#9679; observed (closed loop)</span><span "
       "style=\"color:#c0c\">- - plan in force (closed loop)</span><span>faint: the spaces "
       "of the latest prediction still to come (closed loop)</span>"
       "<span>filled: the method's obstacle spaces"
    << (report.moving ? " at this time" : "")
    << "</span><span style=\"color:#1a991a\">&#9679; "
       "start</span><span style=\"color:#cc1a1a\">&#9679;"
       " goal</span></p>\n<div id=\"panels\">\n";
  for (std::size_t m = 0; m < report.rows.size(); ++m)
    panelSvg(o, report, m, map, span);
  o << "</div>\n<p class=\"foot\">" << escaped(footer) << "</p>\n";
  std::string data = viewerData(report, times, map).dump();
  for (std::size_t k = data.find("</"); k != std::string::npos; k = data.find("</", k + 2))
    data.replace(k, 2, "<\\/");
  o << "<script id=\"obspace-data\" type=\"application/json\">" << data << "</script>\n<script>"
    << kScript << "</script>\n</body></html>\n";
  writeText(path, o.str());
}

}  // namespace obspace::cli
