#include "plot.hpp"

#include "colours.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numbers>

#include <cairo-svg.h>
#include <cairo.h>

#include <obspace/collision/spacetime.hpp>
#include <obspace/obstacle_space/error.hpp>

namespace obspace::cli {
namespace {

constexpr int kWidth = 900, kHeight = 760;
constexpr double kMargin = 60.0;

struct View {
  double x0, y0, scale;  // world (x0, y0) maps to the plot's lower-left corner
  double px(double x) const { return kMargin + (x - x0) * scale; }
  double py(double y) const { return kHeight - kMargin - (y - y0) * scale; }
};

// One small grey line at the bottom-left of a picture of the given height (nothing if empty).
void footerLine(cairo_t* cr, const std::string& text, int height) {
  if (text.empty())
    return;
  cairo_save(cr);
  cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
  cairo_set_font_size(cr, 10.0);
  cairo_move_to(cr, 8.0, height - 6.0);
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
}

// The polygon's closed outline as the current Cairo path, through a view's px/py (View, PanelView).
template <class ViewT>
void polygonPath(cairo_t* cr, const ViewT& v, const ConvexPolygon& p) {
  const auto& vs = p.vertices();
  for (std::size_t i = 0; i < vs.size(); ++i)
    (i == 0 ? cairo_move_to : cairo_line_to)(cr, v.px(vs[i].x()), v.py(vs[i].y()));
  cairo_close_path(cr);
}

// A part of an obstacle far from every path in a dense scene: a light fill, and at least a dot of
// a pixel at its centroid.
template <class ViewT>
void fadedPart(cairo_t* cr, const ViewT& v, const ConvexPolygon& p) {
  polygonPath(cr, v, p);
  cairo_set_source_rgba(cr, 0.55, 0.55, 0.55, 0.35);
  cairo_fill(cr);
  const Point2 at = p.centroid();
  cairo_arc(cr, v.px(at.x()), v.py(at.y()), 0.7, 0, 2 * std::numbers::pi);
  cairo_fill(cr);
}

View fit(const Picture& pic) {
  double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
  auto add = [&](const Point2& p) {
    lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x());
    lo_y = std::min(lo_y, p.y()), hi_y = std::max(hi_y, p.y());
  };
  // Bounds from the 0.1%-99.9% range of the truth, so a few outliers do not shrink the picture.
  if (pic.truth.rows() > 0) {
    Point2 lo, hi;
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<double> v(pic.truth.col(axis).data(),
                            pic.truth.col(axis).data() + pic.truth.rows());
      std::sort(v.begin(), v.end());
      lo(axis) = v[static_cast<std::size_t>(0.001 * static_cast<double>(v.size() - 1))];
      hi(axis) = v[static_cast<std::size_t>(0.999 * static_cast<double>(v.size() - 1))];
    }
    add(lo);
    add(hi);
  }
  for (Eigen::Index i = 0; i < pic.visible.rows(); ++i)
    add(pic.visible.row(i).transpose());
  for (const auto& [name, space] : pic.polygons) {
    for (const ConvexPolygon& part : space.parts()) {
      for (const Point2& v : part.vertices())
        add(v);
    }
  }
  if (pic.fit_sketch || lo_x > hi_x) {
    for (const auto& path : pic.sketch.paths) {
      for (const Point2& p : path)
        add(p);
    }
    for (const auto& [c, r] : pic.sketch.circles) {
      add(c - Point2(r, r));
      add(c + Point2(r, r));
    }
    for (const Point2& m : pic.sketch.markers)
      add(m);
  }
  if (lo_x > hi_x)
    lo_x = lo_y = 0.0, hi_x = hi_y = 1.0;
  const double w = std::max(hi_x - lo_x, 1e-9), h = std::max(hi_y - lo_y, 1e-9);
  const double pad = 0.05 * std::max(w, h);
  const double scale =
      std::min((kWidth - 2 * kMargin) / (w + 2 * pad), (kHeight - 2 * kMargin) / (h + 2 * pad));
  // Centre the content in the plot area.
  const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
  return View{cx - 0.5 * (kWidth - 2 * kMargin) / scale, cy - 0.5 * (kHeight - 2 * kMargin) / scale,
              scale};
}

double niceStep(double span) {
  const double raw = span / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw)
      return m * mag;
  }
  return 10.0 * mag;
}

// Draws into a width x height surface and writes it to path: SVG by the extension, else PNG;
// throws InvalidInput if the file cannot be created or written.
void writeSurface(const std::string& path, int width, int height,
                  const std::function<void(cairo_t*)>& draw) {
  const bool svg = path.size() >= 4 && path.compare(path.size() - 4, 4, ".svg") == 0;
  cairo_surface_t* surface = svg ? cairo_svg_surface_create(path.c_str(), width, height)
                                 : cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw InvalidInput(path + ": cannot create the picture");
  }
  cairo_t* cr = cairo_create(surface);
  draw(cr);
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  if (!svg)
    status = cairo_surface_write_to_png(surface, path.c_str());
  cairo_surface_finish(surface);
  if (status == CAIRO_STATUS_SUCCESS)
    status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS)
    throw InvalidInput(path + ": cannot be written");
}

void axes(cairo_t* cr, const View& v) {
  const double w = (kWidth - 2 * kMargin) / v.scale, h = (kHeight - 2 * kMargin) / v.scale;
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, kMargin, kMargin, kWidth - 2 * kMargin, kHeight - 2 * kMargin);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 11.0);
  const double step = niceStep(std::max(w, h));
  char buf[64];
  for (double x = std::ceil(v.x0 / step) * step; x <= v.x0 + w; x += step) {
    cairo_move_to(cr, v.px(x), kHeight - kMargin);
    cairo_line_to(cr, v.px(x), kHeight - kMargin + 5);
    cairo_stroke(cr);
    std::snprintf(buf, sizeof buf, "%g", x);
    cairo_move_to(cr, v.px(x) - 12, kHeight - kMargin + 18);
    cairo_show_text(cr, buf);
  }
  for (double y = std::ceil(v.y0 / step) * step; y <= v.y0 + h; y += step) {
    cairo_move_to(cr, kMargin - 5, v.py(y));
    cairo_line_to(cr, kMargin, v.py(y));
    cairo_stroke(cr);
    std::snprintf(buf, sizeof buf, "%g", y);
    cairo_move_to(cr, 4, v.py(y) + 4);
    cairo_show_text(cr, buf);
  }
  cairo_move_to(cr, kWidth / 2.0 - 20, kHeight - 12);
  cairo_show_text(cr, "x [m]");
  cairo_move_to(cr, 4, kMargin - 12);
  cairo_show_text(cr, "y [m]");
}

// Sketch: paths dashed grey, circles filled light, markers as triangles.
void drawSketch(cairo_t* cr, const View& v, const scenarios::Sketch& sketch) {
  cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
  cairo_set_line_width(cr, 1.2);
  const double dash[] = {6.0, 4.0};
  cairo_set_dash(cr, dash, 2, 0.0);
  for (const auto& path : sketch.paths) {
    for (std::size_t k = 0; k < path.size(); ++k) {
      (k == 0 ? cairo_move_to : cairo_line_to)(cr, v.px(path[k].x()), v.py(path[k].y()));
    }
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0.0);
  for (const auto& [c, r] : sketch.circles) {
    cairo_arc(cr, v.px(c.x()), v.py(c.y()), r * v.scale, 0, 2 * std::numbers::pi);
    cairo_set_source_rgba(cr, 0.3, 0.3, 0.3, 0.25);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_stroke(cr);
  }
  for (const Point2& m : sketch.markers) {
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_move_to(cr, v.px(m.x()), v.py(m.y()) - 7);
    cairo_line_to(cr, v.px(m.x()) - 6, v.py(m.y()) + 5);
    cairo_line_to(cr, v.px(m.x()) + 6, v.py(m.y()) + 5);
    cairo_close_path(cr);
    cairo_fill(cr);
  }
}

// Truth: small black dots, subsampled; polygons, one colour each; visible samples enlarged
// yellow with a dark rim.
void drawSamplesAndSpaces(cairo_t* cr, const View& v, const Picture& pic) {
  cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, 0.35);
  const Eigen::Index stride = std::max<Eigen::Index>(1, pic.truth.rows() / 20000);
  for (Eigen::Index i = 0; i < pic.truth.rows(); i += stride) {
    cairo_rectangle(cr, v.px(pic.truth(i, 0)) - 0.6, v.py(pic.truth(i, 1)) - 0.6, 1.2, 1.2);
  }
  cairo_fill(cr);
  cairo_set_line_width(cr, 2.2);
  std::size_t k = 0;
  for (const auto& [name, space] : pic.polygons) {
    const Colour c = kPalette[k++ % std::size(kPalette)];
    for (const ConvexPolygon& part : space.parts()) {
      polygonPath(cr, v, part);
      cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.08);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_stroke(cr);
    }
  }
  for (Eigen::Index i = 0; i < pic.visible.rows(); ++i) {
    cairo_arc(cr, v.px(pic.visible(i, 0)), v.py(pic.visible(i, 1)), 3.2, 0, 2 * std::numbers::pi);
    cairo_set_source_rgb(cr, 1.0, 0.85, 0.0);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.3, 0.25, 0.0);
    cairo_set_line_width(cr, 0.6);
    cairo_stroke(cr);
  }
}

// Title and legend.
void drawLegend(cairo_t* cr, const Picture& pic) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 14.0);
  cairo_move_to(cr, kMargin, kMargin - 22);
  cairo_show_text(cr, pic.title.c_str());
  cairo_set_font_size(cr, 12.0);
  const double lx = kMargin + 10, ly = kMargin + 10;
  const int entries =
      static_cast<int>(pic.polygons.size()) + (pic.truth.rows() > 0) + (pic.visible.rows() > 0);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
  cairo_rectangle(cr, lx - 6, ly - 4, 250, 18.0 * entries + 8);
  cairo_fill(cr);
  double y = ly + 10;
  auto entry = [&](const std::string& text) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, lx + 24, y + 4);
    cairo_show_text(cr, text.c_str());
    y += 18.0;
  };
  if (pic.truth.rows() > 0) {
    cairo_set_source_rgba(cr, 0, 0, 0, 0.6);
    cairo_rectangle(cr, lx + 6, y - 2, 4, 4);
    cairo_fill(cr);
    entry("true distribution (" + std::to_string(pic.truth.rows()) + " samples)");
  }
  if (pic.visible.rows() > 0) {
    cairo_arc(cr, lx + 8, y, 3.2, 0, 2 * std::numbers::pi);
    cairo_set_source_rgb(cr, 1.0, 0.85, 0.0);
    cairo_fill(cr);
    entry("visible samples (" + std::to_string(pic.visible.rows()) + ")");
  }
  std::size_t k = 0;
  for (const auto& entry_space : pic.polygons) {
    const Colour c = kPalette[k++ % std::size(kPalette)];
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 2.5);
    cairo_move_to(cr, lx, y);
    cairo_line_to(cr, lx + 18, y);
    cairo_stroke(cr);
    entry(entry_space.first);
  }
}

void render(cairo_t* cr, const Picture& pic) {
  const View v = fit(pic);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_save(cr);
  cairo_rectangle(cr, kMargin, kMargin, kWidth - 2 * kMargin, kHeight - 2 * kMargin);
  cairo_clip(cr);
  drawSketch(cr, v, pic.sketch);
  drawSamplesAndSpaces(cr, v, pic);
  cairo_restore(cr);
  axes(cr, v);
  drawLegend(cr, pic);
  footerLine(cr, pic.footer, kHeight);
}

}  // namespace

void drawPicture(const std::string& path, const Picture& picture) {
  writeSurface(path, kWidth, kHeight, [&](cairo_t* cr) { render(cr, picture); });
}

}  // namespace obspace::cli

namespace obspace::cli {
namespace {

constexpr int kPanelW = 620, kPanelH = 560, kPanelMargin = 50, kHeader = 40, kFooter = 18;

// World -> panel pixels, the world box fitted into one panel.
struct PanelView {
  double ox, oy;  // panel's top-left corner in the picture [px]
  double x0, y0, scale;
  double px(double x) const { return ox + kPanelMargin + (x - x0) * scale; }
  double py(double y) const { return oy + kPanelH - kPanelMargin - (y - y0) * scale; }
};

// The scene's world box, light grey with its outline, as the clip region (inside a cairo_save).
template <class ViewT>
void worldBox(cairo_t* cr, const ViewT& v, const experiments::Scene& s) {
  cairo_rectangle(cr, v.px(s.x0), v.py(s.y1), (s.x1 - s.x0) * v.scale, (s.y1 - s.y0) * v.scale);
  cairo_set_source_rgb(cr, 0.97, 0.97, 0.97);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke_preserve(cr);
  cairo_clip(cr);
}

// A white page with the title line at the top.
void titlePage(cairo_t* cr, const char* title) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 16.0);
  cairo_move_to(cr, 20, 26);
  cairo_show_text(cr, title);
}

// Scenes with more obstacles than this draw, in full, only the spaces and true tracks near a
// row's planned paths; the rest are faded to a light density layer (docs/scale.md).
constexpr std::size_t kDenseObstacles = 300;

// Per obstacle of the row: whether any of its spaces comes within `reach` [m] of one of the row's
// planned paths (by its bounding box's distance to the path's segments).
std::vector<bool> nearPaths(const experiments::MethodResult& row, double reach) {
  std::vector<bool> near(row.spaces.size(), false);
  for (std::size_t i = 0; i < row.spaces.size(); ++i) {
    for (const ObstacleSpace& space : row.spaces[i].spaces) {
      for (const ConvexPolygon& part : space.parts()) {
        Point2 lo = part.vertices()[0], hi = lo;
        for (const Point2& q : part.vertices())
          lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
        const Point2 c = 0.5 * (lo + hi);
        const double grow = reach + 0.5 * (hi - lo).norm();
        for (const auto& path : row.paths) {
          for (std::size_t k = 0; k + 1 < path.size() && !near[i]; ++k) {
            const Point2 a = path[k].p, e = path[k + 1].p - a;
            const double t = e.squaredNorm() > 0.0
                                 ? std::clamp((c - a).dot(e) / e.squaredNorm(), 0.0, 1.0)
                                 : 0.0;
            near[i] = (a + t * e - c).norm() <= grow;
          }
        }
      }
    }
  }
  return near;
}

bool dense(const experiments::Scene& s) {
  return s.obstacles.size() > kDenseObstacles;
}

// Per obstacle of the row: whether its spaces and true tracks are drawn in full (a dense scene:
// those within 5% of the world's side of a planned path, nearPaths; else every one).
std::vector<bool> drawnInFull(const experiments::Scene& s, const experiments::MethodResult& row) {
  if (!dense(s))
    return std::vector<bool>(row.spaces.size(), true);
  return nearPaths(row, 0.05 * std::max(s.x1 - s.x0, s.y1 - s.y0));
}

// True tracks of a few episodes (in a dense scene only those near a path).
void drawExampleTracks(cairo_t* cr, const PanelView& v, const experiments::PlanReport& r,
                       const std::vector<bool>& near) {
  cairo_set_source_rgba(cr, 0.2, 0.2, 0.2, 0.35);
  cairo_set_line_width(cr, 0.8);
  for (const auto& episode : r.example_tracks) {
    for (std::size_t i = 0; i < episode.size(); ++i) {
      const experiments::ObstacleTrack& tr = episode[i];
      if (i < near.size() && !near[i])
        continue;
      if (tr.positions.size() == 1) {
        cairo_arc(cr, v.px(tr.positions[0].x()), v.py(tr.positions[0].y()), 1.5, 0,
                  2 * std::numbers::pi);
        cairo_fill(cr);
        continue;
      }
      for (std::size_t k = 0; k < tr.positions.size(); ++k)
        (k == 0 ? cairo_move_to : cairo_line_to)(cr, v.px(tr.positions[k].x()),
                                                 v.py(tr.positions[k].y()));
      cairo_stroke(cr);
    }
  }
}

// Obstacle spaces: every slice, later slices darker; in a dense scene those far from the paths
// only as a light fill.
void drawRowSpaces(cairo_t* cr, const PanelView& v, const experiments::MethodResult& row,
                   const std::vector<bool>& near, const Colour& c) {
  for (std::size_t i = 0; i < row.spaces.size(); ++i) {
    const experiments::MovingObstacle& o = row.spaces[i];
    const std::size_t n = o.spaces.size();
    const std::size_t stride = std::max<std::size_t>(1, (n + 7) / 8);  // at most 8 slices drawn
    for (std::size_t k = 0; k < n; k += stride) {
      const double shade = n == 1 ? 1.0 : 0.25 + 0.75 * static_cast<double>(k) / (n - 1);
      for (const ConvexPolygon& part : o.spaces[k].parts()) {
        if (!near[i]) {
          fadedPart(cr, v, part);
          continue;
        }
        polygonPath(cr, v, part);
        cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.03 + 0.07 * shade);
        cairo_fill_preserve(cr);
        cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.25 + 0.6 * shade);
        cairo_set_line_width(cr, 1.0);
        cairo_stroke(cr);
      }
    }
  }
}

// Planned paths, then the start (with the separation radius) and the goal.
void drawPathsAndEnds(cairo_t* cr, const PanelView& v, const experiments::Scene& s,
                      const experiments::MethodResult& row) {
  cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
  cairo_set_line_width(cr, 1.8);
  for (const auto& path : row.paths) {
    for (std::size_t k = 0; k < path.size(); ++k)
      (k == 0 ? cairo_move_to : cairo_line_to)(cr, v.px(path[k].p.x()), v.py(path[k].p.y()));
    cairo_stroke(cr);
  }
  for (const auto& [p, rgb] :
       {std::pair{s.start, Colour{0.1, 0.6, 0.1}}, std::pair{s.goal, Colour{0.8, 0.1, 0.1}}}) {
    cairo_set_source_rgb(cr, rgb.r, rgb.g, rgb.b);
    cairo_arc(cr, v.px(p.x()), v.py(p.y()), 5.0, 0, 2 * std::numbers::pi);
    cairo_fill(cr);
    cairo_arc(cr, v.px(p.x()), v.py(p.y()), std::max(2.0, s.separation * v.scale), 0,
              2 * std::numbers::pi);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
  }
}

// A panel's title (the row's numbers) and its scale bar.
void panelTitle(cairo_t* cr, const PanelView& v, const experiments::Scene& s,
                const experiments::MethodResult& row, const Colour& c) {
  char title[512];
  std::snprintf(
      title, sizeof title, "%s: solved %d/%d, length %.0f m, arrival %.1f s, LOS %llu/%llu",
      row.method.c_str(), row.solved, row.runs, row.path_length_mean, row.arrival_time_mean,
      static_cast<unsigned long long>(row.losses), static_cast<unsigned long long>(row.flights));
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
  cairo_set_font_size(cr, 14.0);
  cairo_move_to(cr, v.ox + kPanelMargin, v.oy + kPanelMargin - 14);
  cairo_show_text(cr, title);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo_set_font_size(cr, 11.0);
  const double bar = niceStep(s.x1 - s.x0);
  cairo_move_to(cr, v.px(s.x0), v.py(s.y0) + 18);
  cairo_line_to(cr, v.px(s.x0 + bar), v.py(s.y0) + 18);
  cairo_set_line_width(cr, 2.0);
  cairo_stroke(cr);
  char label[64];
  std::snprintf(label, sizeof label, "%g m", bar);
  cairo_move_to(cr, v.px(s.x0 + bar) + 6, v.py(s.y0) + 22);
  cairo_show_text(cr, label);
}

void renderPlan(cairo_t* cr, const experiments::PlanReport& r, int cols) {
  const experiments::Scene& s = r.scene;
  char head[512];
  std::snprintf(head, sizeof head,
                "%s: alpha %.2f, %s, %s %s; grey: true obstacle tracks of %zu flights%s",
                s.name.c_str(), s.alpha, r.moving ? "space-time" : "planar", s.planner.c_str(),
                experiments::budgetText(s).c_str(), r.example_tracks.size(),
                dense(s) ? " near a path; faded: far from every path" : "");
  titlePage(cr, head);
  const double w = s.x1 - s.x0, h = s.y1 - s.y0;
  const double scale =
      std::min((kPanelW - 2.0 * kPanelMargin) / w, (kPanelH - 2.0 * kPanelMargin) / h);
  for (std::size_t m = 0; m < r.rows.size(); ++m) {
    const experiments::MethodResult& row = r.rows[m];
    const Colour c = methodColour(m);
    PanelView v{static_cast<double>((m % cols) * kPanelW),
                static_cast<double>(kHeader + (m / cols) * kPanelH), s.x0, s.y0, scale};
    // Centre the world box in the panel.
    v.x0 -= 0.5 * ((kPanelW - 2.0 * kPanelMargin) / scale - w);
    v.y0 -= 0.5 * ((kPanelH - 2.0 * kPanelMargin) / scale - h);
    cairo_save(cr);
    worldBox(cr, v, s);
    const std::vector<bool> near = drawnInFull(s, row);
    drawExampleTracks(cr, v, r, near);
    drawRowSpaces(cr, v, row, near, c);
    drawPathsAndEnds(cr, v, s, row);
    cairo_restore(cr);
    panelTitle(cr, v, s, row, c);
  }
}

// Moving scenes as small multiples: one row per method, one column per snapshot time.
constexpr int kSnapshots = 4, kSmall = 330, kSmallMargin = 22, kLabelW = 150;

struct SmallView {
  double ox, oy, x0, y0, scale;
  double px(double x) const { return ox + kSmallMargin + (x - x0) * scale; }
  double py(double y) const { return oy + kSmall - kSmallMargin - (y - y0) * scale; }
};

// The last time any plan of the report arrives (the horizon when none was solved).
double lastArrival(const experiments::PlanReport& r) {
  double t = 0.0;
  for (const auto& row : r.rows) {
    for (const auto& plan : row.paths)
      t = std::max(t, plan.back().t);
  }
  return t > 0.0 ? t : r.scene.horizon;
}

// The snapshot times: kSnapshots evenly over (0, span); with obstacles that leave, the first half
// of them evenly over (0, the last leaving], so the pictures show them.
std::vector<double> snapshotTimes(const experiments::Scene& s, double span) {
  double last = 0.0;
  for (const experiments::SceneObstacle& o : s.obstacles)
    last = o.leavesEarly() ? std::max(last, o.leaves) : last;
  std::vector<double> out;
  const int early = last > 0.0 && last < span ? kSnapshots / 2 : 0;
  for (int k = 0; k < early; ++k)
    out.push_back(last * (k + 1) / early);
  for (int k = early; k < kSnapshots; ++k)
    out.push_back(last + (span - last) * (k - early + 1) / (kSnapshots - early + 1));
  return out;
}

// One snapshot: the method's obstacle spaces at time t (the tubes' cross-sections), the true
// obstacle positions of the example flights at t, every plan's trace up to t coloured by time and
// the ego's disc at t.
// In a dense scene (near: drawnInFull), the spaces and true positions of obstacles far from every
// path are a light fill only.
void drawSnapshot(cairo_t* cr, const SmallView& v, const experiments::PlanReport& r,
                  const experiments::MethodResult& row, const std::vector<bool>& near,
                  const Colour& c, double t, double span) {
  const experiments::Scene& s = r.scene;
  for (std::size_t i = 0; i < row.spaces.size(); ++i) {
    const experiments::MovingObstacle& o = row.spaces[i];
    if (!o.presentAt(t))
      continue;  // it left
    const ObstacleSpace now = experiments::crossSectionAt(o, t);
    for (const ConvexPolygon& part : now.parts()) {
      if (!near[i]) {
        fadedPart(cr, v, part);
        continue;
      }
      polygonPath(cr, v, part);
      cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.25);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_set_line_width(cr, 1.0);
      cairo_stroke(cr);
    }
  }
  cairo_set_source_rgba(cr, 0.1, 0.1, 0.1, 0.6);
  for (const auto& episode : r.example_tracks) {
    for (std::size_t i = 0; i < episode.size(); ++i) {
      const experiments::ObstacleTrack& tr = episode[i];
      if (t > tr.until || (i < near.size() && !near[i]))
        continue;  // it left, or far from every path in a dense scene
      const Point2 p = tr.at(t);
      cairo_arc(cr, v.px(p.x()), v.py(p.y()), 1.6, 0, 2 * std::numbers::pi);
      cairo_fill(cr);
    }
  }
  for (const auto& plan : row.paths) {
    const int steps = 48;
    for (int k = 0; k < steps; ++k) {
      const double t0 = t * k / steps, t1 = t * (k + 1) / steps;
      const Colour tc = timeColour(t1 / span);
      cairo_set_source_rgb(cr, tc.r, tc.g, tc.b);
      cairo_set_line_width(cr, 2.0);
      const Point2 a = experiments::planPosition(plan, t0), b = experiments::planPosition(plan, t1);
      cairo_move_to(cr, v.px(a.x()), v.py(a.y()));
      cairo_line_to(cr, v.px(b.x()), v.py(b.y()));
      cairo_stroke(cr);
    }
    const Point2 e = experiments::planPosition(plan, t);
    const Colour tc = timeColour(t / span);
    cairo_arc(cr, v.px(e.x()), v.py(e.y()), std::max(2.5, s.separation * v.scale), 0,
              2 * std::numbers::pi);
    cairo_set_source_rgb(cr, tc.r, tc.g, tc.b);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.2);
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0.8, 0.1, 0.1);  // the goal
  cairo_arc(cr, v.px(s.goal.x()), v.py(s.goal.y()), 4.0, 0, 2 * std::numbers::pi);
  cairo_fill(cr);
}

// The time legend: a colour bar from 0 to span seconds, at (x, y).
void timeLegend(cairo_t* cr, double x, double y, double span) {
  const double w = 240.0, h = 10.0;
  for (int k = 0; k < 60; ++k) {
    const Colour tc = timeColour((k + 0.5) / 60.0);
    cairo_set_source_rgb(cr, tc.r, tc.g, tc.b);
    cairo_rectangle(cr, x + w * k / 60.0, y, w / 60.0 + 0.5, h);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 11.0);
  char label[96];
  std::snprintf(label, sizeof label, "plan time: 0 s ... %.0f s", span);
  cairo_move_to(cr, x + w + 8, y + h);
  cairo_show_text(cr, label);
}

void renderPlanInTime(cairo_t* cr, const experiments::PlanReport& r) {
  const experiments::Scene& s = r.scene;
  char head[512];
  std::snprintf(head, sizeof head,
                "%s: alpha %.2f, space-time, %s %s; spaces, planned ego (disc) and true obstacle "
                "positions (%zu flights, dots) at each time",
                s.name.c_str(), s.alpha, s.planner.c_str(), experiments::budgetText(s).c_str(),
                r.example_tracks.size());
  titlePage(cr, head);
  std::string notes;  // a second line: what the panels leave out
  if (s.spaces.cull == experiments::Cull::reachable)
    notes += "culled: no space where no plan can come near";
  if (dense(s))
    notes += std::string(notes.empty() ? "" : "; ") +
             "grey: spaces far from every path (their true positions left out)";
  if (!notes.empty()) {
    cairo_set_font_size(cr, 12.0);
    cairo_move_to(cr, 20, 46);
    cairo_show_text(cr, notes.c_str());
  }
  const double span = lastArrival(r);
  timeLegend(cr, kLabelW + kSmall * (kSnapshots - 2), 34, span);
  const std::vector<double> when = snapshotTimes(s, span);
  const double w = s.x1 - s.x0, h = s.y1 - s.y0;
  const double scale =
      std::min((kSmall - 2.0 * kSmallMargin) / w, (kSmall - 2.0 * kSmallMargin) / h);
  for (std::size_t m = 0; m < r.rows.size(); ++m) {
    const experiments::MethodResult& row = r.rows[m];
    const Colour c = methodColour(m);
    const std::vector<bool> near = drawnInFull(s, row);
    const double oy = kHeader + 24 + m * kSmall;
    char label[160];
    std::snprintf(label, sizeof label, "%s: %d/%d solved", row.method.c_str(), row.solved,
                  row.runs);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_font_size(cr, 14.0);
    cairo_move_to(cr, 12, oy + kSmall / 2.0);
    cairo_show_text(cr, label);
    for (int k = 0; k < kSnapshots; ++k) {
      const double t = when[static_cast<std::size_t>(k)];
      SmallView v{kLabelW + static_cast<double>(k * kSmall), oy, s.x0, s.y0, scale};
      v.x0 -= 0.5 * ((kSmall - 2.0 * kSmallMargin) / scale - w);
      v.y0 -= 0.5 * ((kSmall - 2.0 * kSmallMargin) / scale - h);
      cairo_save(cr);
      worldBox(cr, v, s);
      drawSnapshot(cr, v, r, row, near, c, t, span);
      cairo_restore(cr);
      if (m == 0) {
        char when[32];
        std::snprintf(when, sizeof when, "t = %.1f s", t);
        const Colour tc = timeColour(t / span);
        cairo_set_source_rgb(cr, 0.5 * tc.r, 0.5 * tc.g, 0.5 * tc.b);
        cairo_set_font_size(cr, 14.0);
        cairo_move_to(cr, v.ox + kSmallMargin, oy + 8);
        cairo_show_text(cr, when);
      }
    }
  }
}

}  // namespace

void drawPlanPicture(const std::string& path, const experiments::PlanReport& report,
                     const std::string& footer) {
  const int n = std::max<int>(1, static_cast<int>(report.rows.size()));
  if (report.moving) {  // small multiples in time
    const int height = kHeader + 24 + n * kSmall + (footer.empty() ? 0 : kFooter);
    writeSurface(path, kLabelW + kSnapshots * kSmall, height, [&](cairo_t* cr) {
      renderPlanInTime(cr, report);
      footerLine(cr, footer, height);
    });
    return;
  }
  const int cols = std::min(n, 3), rows = (n + cols - 1) / cols;
  const int height = kHeader + rows * kPanelH + (footer.empty() ? 0 : kFooter);
  writeSurface(path, cols * kPanelW, height, [&](cairo_t* cr) {
    renderPlan(cr, report, cols);
    footerLine(cr, footer, height);
  });
}

}  // namespace obspace::cli
