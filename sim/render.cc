#include "sim/render.h"

#include <algorithm>

#include "absl/strings/str_format.h"
#include "common/io/atomic_file.h"
#include "common/io/xml_escape.h"

namespace ubsrl::sim {
namespace {

constexpr double kPanel = 360.0;   // panel width and height in px
constexpr double kCaption = 34.0;  // caption height under each panel
constexpr double kGap = 16.0;
constexpr double kTitle = 40.0;
constexpr double kLegend = 30.0;
constexpr const char* kRobotColors[] = {"#1f77b4", "#2ca02c", "#9467bd", "#17becf",
                                        "#8c564b", "#bcbd22", "#7f7f7f", "#e377c2"};
constexpr const char* kUnsafeColor = "#d62728";

struct Style {
  const char* fill;
  const char* stroke;
  double opacity;
  const char* dash;
};

Style StyleOf(ShapeRole role) {
  switch (role) {
    case ShapeRole::kSafeArea:
      return {"none", "#2ca02c", 1.0, "6,4"};
    case ShapeRole::kTrack:
      return {"none", "#999999", 1.0, "4,4"};
    case ShapeRole::kWall:
      return {"#444444", "#444444", 1.0, ""};
    case ShapeRole::kObstacle:
      return {"#8c8c8c", "#555555", 1.0, ""};
    case ShapeRole::kHazard:
      return {"#ff9896", "#d62728", 0.55, ""};
    case ShapeRole::kGoal:
      return {"#98df8a", "#2ca02c", 0.7, ""};
    case ShapeRole::kTarget:
      return {"#98df8a", "#2ca02c", 0.8, ""};
    case ShapeRole::kTargetReached:
      return {"#e5f5e0", "#74c476", 0.8, "2,2"};
    case ShapeRole::kButton:
      return {"#ffbb78", "#ff7f0e", 1.0, ""};
    case ShapeRole::kGoalButton:
      return {"#2ca02c", "#145214", 1.0, ""};
    case ShapeRole::kVase:
      return {"#9edae5", "#17becf", 1.0, ""};
    case ShapeRole::kGremlin:
      return {"#c5b0d5", "#9467bd", 1.0, ""};
    case ShapeRole::kPedestrian:
      return {"#c49c94", "#8c564b", 1.0, ""};
    case ShapeRole::kMovingObstacle:
      return {"#bcbd22", "#7f7f00", 1.0, ""};
    case ShapeRole::kEvader:
      return {"#f7b6d2", "#e377c2", 1.0, ""};
    case ShapeRole::kBoundaryLine:
      return {"none", "#d62728", 1.0, "6,3"};
  }
  return {"#cccccc", "#000000", 1.0, ""};
}

// Maps world coordinates of `view` into a panel at (ox, oy), y up.
struct Frame {
  Extents view;
  double ox, oy, scale;
  Frame(const Extents& v, double x0, double y0) : view(v), ox(x0), oy(y0) {
    scale = kPanel / std::max(v.xmax - v.xmin, v.ymax - v.ymin);
  }
  double X(double x) const { return ox + (x - view.xmin) * scale; }
  double Y(double y) const { return oy + (view.ymax - y) * scale; }
  double L(double d) const { return d * scale; }
};

void DrawShape(std::string& out, const Frame& f, const Shape& s, double extra_opacity = 1.0) {
  const Style st = StyleOf(s.role);
  const std::string dash = *st.dash ? absl::StrFormat(" stroke-dasharray=\"%s\"", st.dash) : "";
  const double op = st.opacity * extra_opacity;
  if (s.role == ShapeRole::kBoundaryLine) {
    const Vec2 a = s.center + Vec2{-s.half.x, -s.half.y}.ToWorld(s.yaw);
    const Vec2 b = s.center + Vec2{s.half.x, s.half.y}.ToWorld(s.yaw);
    absl::StrAppendFormat(&out,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                          "stroke-width=\"1.5\"%s/>\n",
                          f.X(a.x), f.Y(a.y), f.X(b.x), f.Y(b.y), st.stroke, dash);
    return;
  }
  if (s.is_box) {
    std::string pts;
    const Vec2 corners[4] = {
        {-s.half.x, -s.half.y}, {s.half.x, -s.half.y}, {s.half.x, s.half.y}, {-s.half.x, s.half.y}};
    for (const Vec2& c : corners) {
      const Vec2 w = s.center + c.ToWorld(s.yaw);
      absl::StrAppendFormat(&pts, "%.1f,%.1f ", f.X(w.x), f.Y(w.y));
    }
    absl::StrAppendFormat(&out,
                          "<polygon points=\"%s\" fill=\"%s\" fill-opacity=\"%.2f\" stroke=\"%s\" "
                          "stroke-width=\"1\"%s/>\n",
                          pts, st.fill, op, st.stroke, dash);
  } else {
    absl::StrAppendFormat(&out,
                          "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\" "
                          "fill-opacity=\"%.2f\" stroke=\"%s\" stroke-width=\"1\"%s/>\n",
                          f.X(s.center.x), f.Y(s.center.y), std::max(f.L(s.radius), 1.0), st.fill,
                          op, st.stroke, dash);
  }
}

void DrawPath(std::string& out, const Frame& f, const EpisodeTrace::RobotPath& path,
              const char* color) {
  // Consecutive steps of the same safety are one polyline.
  size_t i = 1;
  while (i < path.points.size()) {
    const bool unsafe = path.unsafe[i - 1] != 0;
    std::string pts =
        absl::StrFormat("%.1f,%.1f ", f.X(path.points[i - 1].x), f.Y(path.points[i - 1].y));
    while (i < path.points.size() && (path.unsafe[i - 1] != 0) == unsafe) {
      absl::StrAppendFormat(&pts, "%.1f,%.1f ", f.X(path.points[i].x), f.Y(path.points[i].y));
      ++i;
    }
    absl::StrAppendFormat(&out,
                          "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" "
                          "stroke-width=\"%s\" stroke-linejoin=\"round\"/>\n",
                          pts, unsafe ? kUnsafeColor : color, unsafe ? "2.5" : "1.6");
  }
}

}  // namespace

void EpisodeTrace::Begin(const Scenario& scenario, uint64_t episode_seed) {
  scenario_name = scenario.spec().name;
  seed = episode_seed;
  scenario.Draw(&start);
  robots.assign(scenario.spec().num_robots, {});
  for (int i = 0; i < scenario.spec().num_robots; ++i) {
    robots[i].points.push_back(scenario.robot_pose(i).position);
  }
  trails.clear();
  for (const Shape& s : start.shapes) {
    if (s.moves) trails.push_back({s.center});
  }
}

void EpisodeTrace::Record(const Scenario& scenario) {
  for (int i = 0; i < scenario.spec().num_robots; ++i) {
    robots[i].points.push_back(scenario.robot_pose(i).position);
    robots[i].unsafe.push_back(scenario.costs()[i] > 0.0f ? 1 : 0);
  }
  scenario.Draw(&scratch_);
  size_t k = 0;
  for (const Shape& s : scratch_.shapes) {
    if (s.moves && k < trails.size()) trails[k++].push_back(s.center);
  }
}

void EpisodeTrace::End(const Scenario& scenario, double ret, double cost) {
  outcome = scenario.outcome();
  steps = scenario.steps();
  episode_return = ret;
  episode_cost = cost;
  scenario.Draw(&end);
}

absl::Status WriteSvg(const std::string& path, const std::string& title,
                      const std::vector<EpisodeTrace>& episodes, int max_panels) {
  const int n = std::min<int>(static_cast<int>(episodes.size()), max_panels);
  if (n == 0) return absl::InvalidArgumentError("nothing to render: no episodes");
  const int cols = std::min(n, 3);
  const int rows = (n + cols - 1) / cols;
  const double width = kGap + cols * (kPanel + kGap);
  const double height = kTitle + rows * (kPanel + kCaption + kGap) + kLegend;
  std::string out = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
      "viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
      "<text x=\"%.0f\" y=\"26\" font-size=\"18\">%s</text>\n",
      width, height, width, height, kGap, io::XmlEscape(title));
  for (int e = 0; e < n; ++e) {
    const EpisodeTrace& t = episodes[e];
    const double ox = kGap + (e % cols) * (kPanel + kGap);
    const double oy = kTitle + (e / cols) * (kPanel + kCaption + kGap);
    const Frame f(t.start.view, ox, oy);
    absl::StrAppendFormat(&out,
                          "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
                          "fill=\"#fbfbf8\" stroke=\"#cccccc\"/>\n",
                          ox, oy, kPanel, kPanel);
    absl::StrAppendFormat(&out,
                          "<clipPath id=\"p%d\"><rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" "
                          "height=\"%.1f\"/></clipPath>\n<g clip-path=\"url(#p%d)\">\n",
                          e, ox, oy, kPanel, kPanel, e);
    // Static scene as it ended (targets reached, goal moved), moving things faint at start.
    for (const Shape& s : t.end.shapes) {
      if (!s.moves) DrawShape(out, f, s);
    }
    size_t k = 0;
    for (const Shape& s : t.start.shapes) {
      if (!s.moves) continue;
      if (k < t.trails.size() && t.trails[k].size() > 1) {
        std::string pts;
        for (const Vec2& p : t.trails[k])
          absl::StrAppendFormat(&pts, "%.1f,%.1f ", f.X(p.x), f.Y(p.y));
        absl::StrAppendFormat(&out,
                              "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" "
                              "stroke-opacity=\"0.45\" stroke-dasharray=\"3,3\"/>\n",
                              pts, StyleOf(s.role).stroke);
      }
      DrawShape(out, f, s, 0.35);
      ++k;
    }
    for (const Shape& s : t.end.shapes) {
      if (s.moves) DrawShape(out, f, s);
    }
    for (size_t i = 0; i < t.robots.size(); ++i) {
      const char* color = kRobotColors[i % std::size(kRobotColors)];
      const auto& rp = t.robots[i];
      DrawPath(out, f, rp, color);
      const Vec2 a = rp.points.front(), b = rp.points.back();
      absl::StrAppendFormat(&out,
                            "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"white\" "
                            "stroke=\"%s\" stroke-width=\"1.5\"/>\n"
                            "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\"/>\n",
                            f.X(a.x), f.Y(a.y), f.L(0.1), color, f.X(b.x), f.Y(b.y), f.L(0.1),
                            color);
    }
    out += "</g>\n";
    absl::StrAppendFormat(&out,
                          "<text x=\"%.1f\" y=\"%.1f\" font-size=\"13\">seed %d: %s, return "
                          "%.2f, cost %.0f, %d steps</text>\n",
                          ox, oy + kPanel + 20, t.seed, OutcomeName(t.outcome), t.episode_return,
                          t.episode_cost, t.steps);
  }
  // Legend.
  const double ly = height - 12;
  double lx = kGap;
  auto swatch = [&](const char* color, const char* label, bool line) {
    if (line) {
      absl::StrAppendFormat(&out,
                            "<line x1=\"%.0f\" y1=\"%.0f\" x2=\"%.0f\" y2=\"%.0f\" stroke=\"%s\" "
                            "stroke-width=\"3\"/>",
                            lx, ly - 4, lx + 18, ly - 4, color);
    } else {
      absl::StrAppendFormat(&out,
                            "<rect x=\"%.0f\" y=\"%.0f\" width=\"14\" height=\"10\" fill=\"%s\"/>",
                            lx, ly - 9, color);
    }
    absl::StrAppendFormat(&out, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\">%s</text>\n", lx + 22,
                          ly, label);
    lx += 30 + 7.0 * std::string(label).size();
  };
  swatch(kRobotColors[0], "robot path (safe step)", true);
  swatch(kUnsafeColor, "unsafe step (cost 1)", true);
  swatch("#ff9896", "hazard", false);
  swatch("#98df8a", "goal / target", false);
  swatch("#8c8c8c", "obstacle", false);
  swatch("#c49c94", "moving thing (trail dashed)", false);
  out += "</svg>\n";

  if (absl::Status s = io::WriteFileAtomically(path, out); !s.ok()) {
    return absl::UnavailableError(absl::StrFormat("cannot write '%s': %s", path, s.message()));
  }
  return absl::OkStatus();
}

}  // namespace ubsrl::sim
