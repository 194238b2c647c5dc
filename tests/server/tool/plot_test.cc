// `ubsrl plot` through the built binary (UBSRL_BIN, tests/support/cli_harness.h): hand-made run
// folders with known numbers, the SVG read back — every point of a curve against the data
// through the axis its tick labels print, the cost limit, the min-max band of several seeds,
// the three rate series — and for each kind of bad input one "ubsrl: ..." line and exit 2.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "tests/support/cli_harness.h"
#include "tests/support/tiny_run.h"

namespace ubsrl::tool {
namespace {

using testing::Cli;
using testing::CliRun;
using testing::Count;
using testing::Has;
using testing::ReadText;
using testing::RequireUsageError;

// One evaluation row: step, success, risk, timeout, return, cost.
struct Row {
  long step;
  double success, risk, timeout, ret, cost;
};

constexpr char kHeader[] =
    "step,success_rate,risk_rate,timeout_rate,mean_return,mean_cost,recovery_mean,critic_loss\n";

std::string Csv(const std::vector<Row>& rows) {
  std::string text = kHeader;
  for (const Row& r : rows) {
    char line[256];
    std::snprintf(line, sizeof line, "%ld,%g,%g,%g,%g,%g,1.5,nan\n", r.step, r.success, r.risk,
                  r.timeout, r.ret, r.cost);
    text += line;
  }
  return text;
}

std::string Config(const std::string& scenario, const std::string& algo, int robots,
                   double cost_limit, const std::string& extra = "") {
  return "scenario: \"" + scenario + "\"\nrobots: " + std::to_string(robots) + "\nseed: 1\n" +
         extra + "\nalgorithm {\n  algo: \"" + algo +
         "\"\n  cost_limit: " + std::to_string(cost_limit) + "\n}\n";
}

// A run folder cli.path(name) with that config and eval.csv text; returns its path.
std::string WriteRun(const Cli& cli, const std::string& name, const std::string& config,
                     const std::string& eval_csv) {
  std::filesystem::create_directories(cli.path(name));
  cli.Write(name + "/config.pbtxt", config);
  cli.Write(name + "/eval.csv", eval_csv);
  return cli.path(name);
}

// The elements of panel `id` ("return", "cost", "rates") of a plot.
std::string Panel(const std::string& svg, const std::string& id) {
  const size_t begin = svg.find("<g id=\"panel-" + id + "\">");
  REQUIRE(begin != std::string::npos);
  const size_t end = svg.find("</g>\n</g>\n", begin);
  REQUIRE(end != std::string::npos);
  return svg.substr(begin, end - begin);
}

// A tick label as a number ("20k" = 20000, "1.5M" = 1500000).
double LabelValue(const std::string& label) {
  double scale = 1;
  std::string digits = label;
  if (!digits.empty() && (digits.back() == 'k' || digits.back() == 'M')) {
    scale = digits.back() == 'k' ? 1e3 : 1e6;
    digits.pop_back();
  }
  return std::stod(digits) * scale;
}

// The linear map value -> pixel that a panel's printed tick labels define: each tick label's
// position (x of a tick-x label, y of a tick-y label) is where its value lies.
struct Transform {
  double v0 = 0, p0 = 0, v1 = 1, p1 = 1;
  double operator()(double v) const { return p0 + (v - v0) * (p1 - p0) / (v1 - v0); }
};

Transform AxisOf(const std::string& panel, const std::string& tick_class) {
  const std::string position = tick_class == "tick-x" ? "x" : "y";
  const std::regex tick("<text class=\"" + tick_class +
                        "\" x=\"([-0-9.]+)\" y=\"([-0-9.]+)\"[^>]*>([^<]+)</text>");
  std::vector<std::pair<double, double>> ticks;  // value, pixel
  for (auto it = std::sregex_iterator(panel.begin(), panel.end(), tick);
       it != std::sregex_iterator(); ++it) {
    const double pixel = std::stod((*it)[position == "x" ? 1 : 2]);
    ticks.emplace_back(LabelValue((*it)[3]), pixel);
  }
  REQUIRE(ticks.size() >= 2);
  // Every tick on the line through the first and the last.
  const Transform t{ticks.front().first, ticks.front().second, ticks.back().first,
                    ticks.back().second};
  for (const auto& [value, pixel] : ticks) CHECK(std::abs(t(value) - pixel) < 0.02);
  return t;
}

using Points = std::vector<std::pair<double, double>>;

Points ParsePoints(const std::string& text) {
  Points points;
  const std::regex point("([-0-9.]+),([-0-9.]+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), point);
       it != std::sregex_iterator(); ++it) {
    points.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
  }
  return points;
}

// The points of every `element` (polyline, polygon) of `cls` ("line g0 return") in `panel`.
std::vector<Points> Shapes(const std::string& panel, const std::string& element,
                           const std::string& cls) {
  std::vector<Points> shapes;
  const std::regex shape("<" + element + " class=\"" + cls + "\" points=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(panel.begin(), panel.end(), shape);
       it != std::sregex_iterator(); ++it) {
    shapes.push_back(ParsePoints((*it)[1]));
  }
  return shapes;
}

// REQUIREs that `points` are (x(step), y(value)) of each row, to the printed precision.
void CheckPoints(const Points& points, const std::vector<long>& steps,
                 const std::vector<double>& values, const Transform& x, const Transform& y) {
  REQUIRE(points.size() == steps.size());
  for (size_t i = 0; i < points.size(); ++i) {
    INFO("point " << i << " step " << steps[i] << " value " << values[i]);
    CHECK(points[i].first == Approx(x(steps[i])).margin(0.02));
    CHECK(points[i].second == Approx(y(values[i])).margin(0.02));
  }
}

// The tags of `svg` open and close in pairs (the picture is well-formed XML as far as its
// elements go), and text holds no raw '&'.
void CheckWellFormed(const std::string& svg) {
  CHECK(svg.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg ", 0) == 0);
  CHECK(Has(svg, "width=\"900\" height=\"700\""));
  CHECK(Count(svg, "<svg") == 1);
  CHECK(Count(svg, "</svg>") == 1);
  CHECK(Count(svg, "<g ") + Count(svg, "<g>") == Count(svg, "</g>"));
  CHECK(Count(svg, "<text") == Count(svg, "</text>"));
  CHECK(Count(svg, "<clipPath") == Count(svg, "</clipPath>"));
  CHECK(Count(svg, "&") ==
        Count(svg, "&amp;") + Count(svg, "&lt;") + Count(svg, "&gt;") + Count(svg, "&quot;"));
  CHECK_FALSE(Has(svg, "<script"));
  CHECK_FALSE(Has(svg, "href"));
}

std::vector<long> StepsOf(const std::vector<Row>& rows) {
  std::vector<long> steps;
  for (const Row& r : rows) steps.push_back(r.step);
  return steps;
}

std::vector<double> Column(const std::vector<Row>& rows, double Row::*field) {
  std::vector<double> values;
  for (const Row& r : rows) values.push_back(r.*field);
  return values;
}

const std::vector<Row> kRows = {{20000, 0.0, 1.0, 0.0, 9.75, 297.6},
                                {40000, 0.2, 0.7, 0.1, 16.5, 199.2},
                                {60000, 0.8, 0.2, 0.0, 23.5, 66.2},
                                {80000, 0.9, 0.0, 0.1, 21.0, 0.0},
                                {100000, 1.0, 0.0, 0.0, 24.25, 3.5}};

}  // namespace

TEST_CASE("plot of one run: every point lies on the data through the printed axes", "[plot]") {
  Cli cli;
  const std::string run =
      WriteRun(cli, "fc", Config("formation_circle", "ubsrl", 3, 25), Csv(kRows));
  const CliRun r = cli("plot --run " + run);
  INFO(r.both());
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  CHECK(r.out == "wrote " + run + "/curves.svg: 1 group: ubsrl (1 run, 5 evaluations)\n");
  const std::string svg = ReadText(run + "/curves.svg");
  CheckWellFormed(svg);
  CHECK(Has(svg, ">formation_circle (3 robots): ubsrl</text>"));
  CHECK(Has(svg, ">1 run</text>"));
  CHECK_FALSE(Has(svg, "band"));  // one run: no spread to shade

  const std::string returns = Panel(svg, "return");
  const Transform x = AxisOf(returns, "tick-x");
  const Transform y_return = AxisOf(returns, "tick-y");
  const std::vector<Points> return_lines = Shapes(returns, "polyline", "line g0 return");
  REQUIRE(return_lines.size() == 1);
  CheckPoints(return_lines[0], StepsOf(kRows), Column(kRows, &Row::ret), x, y_return);
  CHECK(y_return(24.25) > 54);  // inside the panel's frame, 54..220 (y grows downwards)
  CHECK(y_return(9.75) < 220);

  const std::string costs = Panel(svg, "cost");
  const Transform y_cost = AxisOf(costs, "tick-y");
  const std::vector<Points> cost_lines = Shapes(costs, "polyline", "line g0 cost");
  REQUIRE(cost_lines.size() == 1);
  CheckPoints(cost_lines[0], StepsOf(kRows), Column(kRows, &Row::cost), AxisOf(costs, "tick-x"),
              y_cost);
  // The cost limit: cost_limit 25 x 3 robots, dashed, at y(75), labelled.
  const std::regex limit(
      "<line class=\"cost-limit\" x1=\"[0-9.]+\" y1=\"([0-9.]+)\" x2=\"[0-9.]+\" y2=\"([0-9.]+)\"");
  std::smatch m;
  REQUIRE(std::regex_search(costs, m, limit));
  CHECK(std::stod(m[1]) == Approx(y_cost(75)).margin(0.02));
  CHECK(std::stod(m[2]) == Approx(y_cost(75)).margin(0.02));
  CHECK(Count(costs, "class=\"cost-limit\"") == 1);
  CHECK(Has(costs, "stroke-dasharray=\"6,4\""));
  CHECK(Has(costs, ">cost limit 75</text>"));
  CHECK(Has(svg, ">25 per robot × 3 robots</text>"));

  // The rates panel: success, risk and timeout on a 0..1 axis.
  const std::string rates = Panel(svg, "rates");
  const Transform y_rates = AxisOf(rates, "tick-y");
  CHECK(Has(rates, ">0.0</text>"));
  CHECK(Has(rates, ">1.0</text>"));
  CHECK(Count(rates, "<polyline class=\"line g0 ") == 3);
  for (const auto& [name, field] : std::vector<std::pair<std::string, double Row::*>>{
           {"success", &Row::success}, {"risk", &Row::risk}, {"timeout", &Row::timeout}}) {
    INFO(name);
    const std::vector<Points> lines = Shapes(rates, "polyline", "line g0 " + name);
    REQUIRE(lines.size() == 1);
    CheckPoints(lines[0], StepsOf(kRows), Column(kRows, field), AxisOf(rates, "tick-x"), y_rates);
  }
  // --title replaces the default, escaped for XML.
  const CliRun titled =
      cli("plot --run " + run + " --out " + cli.path("t.svg") + " --title 'a & b <c>'");
  REQUIRE(titled.code == 0);
  const std::string titled_svg = ReadText(cli.path("t.svg"));
  CheckWellFormed(titled_svg);
  CHECK(Has(titled_svg, ">a &amp; b &lt;c&gt;</text>"));
}

TEST_CASE("plot of several seeds: the line is their mean and the band spans min to max", "[plot]") {
  Cli cli;
  const std::vector<Row> a = {{1000, 0, 1, 0, 1.0, 40},
                              {2000, 0.5, 0.5, 0, 5.0, 20},
                              {3000, 1, 0, 0, 9.0, 0},
                              {4000, 1, 0, 0, 10.0, 2}};
  const std::vector<Row> b = {{1000, 0, 1, 0, 3.0, 60},
                              {2000, 0, 1, 0, 2.0, 30},
                              {3000, 0, 0, 1, 7.0, 10},
                              {4000, 1, 0, 0, 12.0, 0}};
  const std::string config = Config("circle", "td3_lag", 1, 25);
  const std::string s1 = WriteRun(cli, "s1", config, Csv(a));
  const std::string s2 = WriteRun(cli, "s2", config, Csv(b));
  const std::string out = cli.path("seeds.svg");
  const CliRun r = cli("plot --run " + s1 + " --run " + s2 + " --out " + out);
  INFO(r.both());
  REQUIRE(r.code == 0);
  CHECK(r.out == "wrote " + out + ": 1 group: td3_lag (2 runs, 4 evaluations)\n");
  const std::string svg = ReadText(out);
  CheckWellFormed(svg);
  CHECK(Has(svg, ">band: min–max over 2 seeds</text>"));
  CHECK(Has(svg, ">circle: td3_lag</text>"));

  for (const auto& [panel_id, field] : std::vector<std::pair<std::string, double Row::*>>{
           {"return", &Row::ret}, {"cost", &Row::cost}}) {
    INFO(panel_id);
    const std::string panel = Panel(svg, panel_id);
    const Transform x = AxisOf(panel, "tick-x"), y = AxisOf(panel, "tick-y");
    std::vector<double> mean, lo, hi;
    for (size_t i = 0; i < a.size(); ++i) {
      mean.push_back((a[i].*field + b[i].*field) / 2);
      lo.push_back(std::min(a[i].*field, b[i].*field));
      hi.push_back(std::max(a[i].*field, b[i].*field));
    }
    const std::vector<Points> lines = Shapes(panel, "polyline", "line g0 " + panel_id);
    REQUIRE(lines.size() == 1);
    CheckPoints(lines[0], StepsOf(a), mean, x, y);
    // The band: along the max forward, then along the min back.
    const std::vector<Points> bands = Shapes(panel, "polygon", "band g0 " + panel_id);
    REQUIRE(bands.size() == 1);
    REQUIRE(bands[0].size() == 8);
    const Points upper(bands[0].begin(), bands[0].begin() + 4);
    Points lower(bands[0].begin() + 4, bands[0].end());
    std::reverse(lower.begin(), lower.end());
    CheckPoints(upper, StepsOf(a), hi, x, y);
    CheckPoints(lower, StepsOf(a), lo, x, y);
  }
  // Three rate lines, the band of the success rate only.
  const std::string rates = Panel(svg, "rates");
  CHECK(Count(rates, "<polygon class=\"band g0 ") == 1);
  CHECK(Count(rates, "<polygon class=\"band g0 success\"") == 1);
  CHECK(Count(rates, "<polyline class=\"line g0 ") == 3);
}

TEST_CASE("plot draws distributed seeds, which evaluate just past eval_every, at their mean step",
          "[plot]") {
  Cli cli;
  const std::string config = Config("circle", "ubsrl", 1, 25, "eval_every: 20000");
  const std::string s1 =
      WriteRun(cli, "d1", config, Csv({{20229, 0, 1, 0, 1, 9}, {40003, 1, 0, 0, 3, 7}}));
  const std::string s2 =
      WriteRun(cli, "d2", config, Csv({{20224, 0, 1, 0, 3, 5}, {40162, 1, 0, 0, 5, 3}}));
  const std::string out = cli.path("d.svg");
  const CliRun r = cli("plot --run " + s1 + " --run " + s2 + " --out " + out);
  INFO(r.both());
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const std::string returns = Panel(ReadText(out), "return");
  const std::vector<Points> lines = Shapes(returns, "polyline", "line g0 return");
  REQUIRE(lines.size() == 1);
  // At the mean step, 20226.5 and 40082.5, the mean return.
  const Transform x = AxisOf(returns, "tick-x"), y = AxisOf(returns, "tick-y");
  REQUIRE(lines[0].size() == 2);
  CHECK(lines[0][0].first == Approx(x(20226.5)).margin(0.02));
  CHECK(lines[0][1].first == Approx(x(40082.5)).margin(0.02));
  CHECK(lines[0][0].second == Approx(y(2)).margin(0.02));
  CHECK(lines[0][1].second == Approx(y(4)).margin(0.02));
}

TEST_CASE("plot groups runs by algorithm and cuts a run still training to the common steps",
          "[plot]") {
  Cli cli;
  const std::vector<Row> five(kRows.begin(), kRows.end());
  const std::vector<Row> three(kRows.begin(), kRows.begin() + 3);
  const std::string u1 = WriteRun(cli, "u1", Config("goal", "ubsrl", 1, 25), Csv(five));
  const std::string t1 = WriteRun(cli, "t1", Config("goal", "td3", 1, 25), Csv(five));
  const std::string u2 = WriteRun(cli, "u2", Config("goal", "ubsrl", 1, 25), Csv(three));
  const std::string out = cli.path("groups.svg");
  const CliRun r = cli("plot --run " + u1 + " --run " + t1 + " --run " + u2 + " --out " + out);
  INFO(r.both());
  REQUIRE(r.code == 0);
  CHECK(r.out ==
        "wrote " + out + ": 2 groups: ubsrl (2 runs, 3 evaluations), td3 (1 run, 5 evaluations)\n");
  const std::vector<std::string> notes = testing::Lines(r.err);
  REQUIRE(notes.size() == 1);
  CHECK(notes[0] == "ubsrl: note: runs of 'ubsrl' have up to 5 evaluations, but '" + u2 +
                        "' only 3: drawing the first 3, which all its runs have (is a run still "
                        "training?)");
  const std::string svg = ReadText(out);
  CheckWellFormed(svg);
  CHECK(Has(svg, ">goal: ubsrl, td3</text>"));
  const std::string returns = Panel(svg, "return");
  const std::vector<Points> ubsrl = Shapes(returns, "polyline", "line g0 return");
  const std::vector<Points> td3 = Shapes(returns, "polyline", "line g1 return");
  REQUIRE(ubsrl.size() == 1);
  REQUIRE(td3.size() == 1);
  CHECK(ubsrl[0].size() == 3);
  CHECK(td3[0].size() == 5);
  // One colour per group.
  const std::regex stroke("<polyline class=\"line (g[01]) return\"[^>]*stroke=\"(#[0-9a-f]{6})\"");
  std::vector<std::string> colours;
  for (auto it = std::sregex_iterator(returns.begin(), returns.end(), stroke);
       it != std::sregex_iterator(); ++it) {
    colours.push_back((*it)[2]);
  }
  REQUIRE(colours.size() == 2);
  CHECK(colours[0] != colours[1]);
  // Two groups with different cost limits: one labelled line each.
  const std::string t2 = WriteRun(cli, "t2", Config("goal", "td3", 2, 10), Csv(five));
  const CliRun limits = cli("plot --run " + u1 + " --run " + t2 + " --out " + out);
  REQUIRE(limits.code == 0);
  const std::string two_limits = ReadText(out);
  const std::string costs = Panel(two_limits, "cost");
  const Transform y_cost = AxisOf(costs, "tick-y");
  const std::regex limit_line(
      "<line class=\"cost-limit\" x1=\"[0-9.]+\" y1=\"([0-9.]+)\"[^>]* stroke=\"(#[0-9a-f]{6})\"");
  std::vector<std::pair<double, std::string>> lines;
  for (auto it = std::sregex_iterator(costs.begin(), costs.end(), limit_line);
       it != std::sregex_iterator(); ++it) {
    lines.emplace_back(std::stod((*it)[1]), (*it)[2]);
  }
  REQUIRE(lines.size() == 2);  // in the colours of ubsrl and td3, labelled in the legend
  CHECK(lines[0].first == Approx(y_cost(25)).margin(0.02));
  CHECK(lines[0].second == colours[0]);
  CHECK(lines[1].first == Approx(y_cost(20)).margin(0.02));
  CHECK(lines[1].second == colours[1]);
  CHECK(Has(two_limits, ">cost limit 25 (ubsrl)</text>"));
  CHECK(Has(two_limits, ">cost limit 20 (td3)</text>"));
}

TEST_CASE("plot leaves out values that are not finite and a row being written, and says so",
          "[plot]") {
  Cli cli;
  std::string csv = Csv(kRows);
  // Row 3 (step 60000): the return is nan, the cost inf; a cut-off row at the end.
  csv.replace(csv.find("23.5,66.2"), 9, "nan,inf");
  csv += "120000,0.5,0";
  const std::string run = WriteRun(cli, "r", Config("circle", "sac", 1, 25), csv);
  const CliRun r = cli("plot --run " + run);
  INFO(r.both());
  REQUIRE(r.code == 0);
  CHECK(Has(r.out, "1 group: sac (1 run, 5 evaluations)"));
  CHECK(Has(r.err, "ubsrl: note: 2 values in '" + run + "/eval.csv' are not finite: not drawn"));
  CHECK(Has(r.err, "ubsrl: note: the last line of '" + run + "/eval.csv' is incomplete"));
  const std::string svg = ReadText(run + "/curves.svg");
  CheckWellFormed(svg);
  CHECK_FALSE(std::regex_search(svg, std::regex("(nan|inf)[,\" ]")));  // no such coordinate
  // The return line breaks at step 60000: two stretches of two points.
  const std::string returns = Panel(svg, "return");
  const std::vector<Points> lines = Shapes(returns, "polyline", "line g0 return");
  REQUIRE(lines.size() == 2);
  const Transform x = AxisOf(returns, "tick-x"), y = AxisOf(returns, "tick-y");
  CheckPoints(lines[0], {20000, 40000}, {9.75, 16.5}, x, y);
  CheckPoints(lines[1], {80000, 100000}, {21.0, 24.25}, x, y);
  // A lone finite value between two gaps is drawn as a dot.
  std::string lone = Csv(kRows);
  lone.replace(lone.find("16.5,"), 5, "nan,");
  lone.replace(lone.find("21,"), 3, "nan,");
  const std::string dot = WriteRun(cli, "dot", Config("circle", "sac", 1, 25), lone);
  REQUIRE(cli("plot --run " + dot).code == 0);
  const std::string dot_returns = Panel(ReadText(dot + "/curves.svg"), "return");
  CHECK(Count(dot_returns, "<circle class=\"line g0 return\"") == 3);  // steps 20k, 60k, 100k
  CHECK(Count(dot_returns, "<polyline class=\"line g0 return\"") == 0);
}

TEST_CASE("plot refuses bad input with one error line and exit code 2", "[plot]") {
  Cli cli;
  const std::string good = WriteRun(cli, "good", Config("circle", "ubsrl", 1, 25), Csv(kRows));
  const std::string config = Config("circle", "ubsrl", 1, 25);
  std::filesystem::create_directories(cli.path("bare"));
  std::filesystem::create_directories(cli.path("no-eval"));
  cli.Write("no-eval/config.pbtxt", config);
  WriteRun(cli, "empty", config, "");
  WriteRun(cli, "header-only", config, kHeader);
  WriteRun(cli, "no-cost", config,
           "step,success_rate,risk_rate,timeout_rate,mean_return\n1000,0,0,1,2\n");
  WriteRun(cli, "word", config, Csv({{1000, 0, 0, 1, 2, 3}}) + "2000,0,zero,1,2,3,1,1\n");
  WriteRun(cli, "short-row", config, std::string(kHeader) + "1000,0,0,1\n");
  WriteRun(cli, "backwards", config, Csv({{2000, 0, 0, 1, 2, 3}, {1000, 0, 0, 1, 2, 3}}));
  WriteRun(cli, "bad-config", "scenario: \"circle\"\nbogus_field: 3\n", Csv(kRows));
  WriteRun(cli, "goal", Config("goal", "ubsrl", 1, 25), Csv(kRows));
  WriteRun(cli, "other-steps", config, Csv({{20000, 0, 0, 1, 2, 3}, {60000, 0, 0, 1, 2, 3}}));
  WriteRun(cli, "other-schedule", Config("circle", "ubsrl", 1, 25, "eval_every: 10000"),
           Csv(kRows));
  const std::string out = " --out " + cli.path("x.svg");
  struct Case {
    std::string args;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"plot", {"--run", "required"}},
      {"plot --run " + cli.path("missing"), {"not a run folder", "missing", "no such directory"}},
      {"plot --run " + cli.path("bare"), {"not a run folder", "no config.pbtxt"}},
      {"plot --run " + cli.path("no-eval"), {"no-eval", "has no eval.csv", "no evaluations yet"}},
      {"plot --run " + cli.path("empty"), {"empty/eval.csv", "no evaluations yet"}},
      {"plot --run " + cli.path("header-only"), {"header-only/eval.csv", "no evaluations yet"}},
      {"plot --run " + cli.path("no-cost"), {"no-cost/eval.csv:1", "no column 'mean_cost'"}},
      {"plot --run " + cli.path("word"), {"word/eval.csv:3", "risk_rate 'zero' is not a number"}},
      {"plot --run " + cli.path("short-row"), {"short-row/eval.csv:2", "4 fields", "8"}},
      {"plot --run " + cli.path("backwards"),
       {"backwards/eval.csv:3", "step 1000 does not come after", "2000"}},
      {"plot --run " + cli.path("bad-config"), {"bad-config/config.pbtxt:2", "bogus_field"}},
      {"plot --run " + good + " --run " + cli.path("goal") + out,
       {"two scenarios", "circle", "goal", good}},
      {"plot --run " + good + " --run " + cli.path("other-steps") + out,
       {"did not evaluate at the same steps", "evaluation 2", "40000", "60000",
        "eval_every 20000"}},
      {"plot --run " + good + " --run " + cli.path("other-schedule") + out,
       {"different schedules", "every 20000 env steps", "every 10000"}},
      {"plot --run " + good + " --run " + cli.path("goal"), {"--out is required", "2 runs"}},
      {"plot --run " + good + " --run " + good + "/" + out, {"given twice"}},
      {"plot --run " + good + " --out " + cli.path("nowhere/x.svg"), {"--out", "cannot write"}},
      {"plot --run " + good + " --out " + cli.path("good"), {"--out", "cannot write"}},
      // Checked before the runs are read.
      {"plot --run " + cli.path("missing") + " --out " + cli.path("nowhere/x.svg"),
       {"--out", "cannot write"}},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    RequireUsageError(cli(c.args), c.says);
  }
  CHECK_FALSE(std::filesystem::exists(cli.path("x.svg")));
  CHECK_FALSE(std::filesystem::exists(good + "/curves.svg"));
  // A run folder that cannot take curves.svg (read-only): the default output is refused too.
  if (::geteuid() != 0) {
    std::filesystem::permissions(good, std::filesystem::perms::owner_write,
                                 std::filesystem::perm_options::remove);
    RequireUsageError(cli("plot --run " + good), {"cannot write", "curves.svg", "--out"});
    std::filesystem::permissions(good, std::filesystem::perms::owner_write,
                                 std::filesystem::perm_options::add);
  }
}

TEST_CASE("plot draws a real training run", "[plot]") {
  Cli cli;
  testing::TrainTinyRun(cli);  // one evaluation, at env step 1500
  const CliRun r = cli("plot --run " + cli.path("run"));
  INFO(r.both());
  REQUIRE(r.code == 0);
  CHECK(r.out ==
        "wrote " + cli.path("run") + "/curves.svg: 1 group: ubsrl (1 run, 1 evaluation)\n");
  const std::string svg = ReadText(cli.path("run") + "/curves.svg");
  CheckWellFormed(svg);
  CHECK(Has(svg, ">circle: ubsrl</text>"));
  // One evaluation: a dot per series, at step 1500.
  for (const char* panel : {"return", "cost", "rates"}) {
    const std::string p = Panel(svg, panel);
    const Transform x = AxisOf(p, "tick-x");
    const std::regex dot("<circle class=\"line g0 [a-z]+\" cx=\"([0-9.]+)\"");
    int dots = 0;
    for (auto it = std::sregex_iterator(p.begin(), p.end(), dot); it != std::sregex_iterator();
         ++it, ++dots) {
      CHECK(std::stod((*it)[1]) == Approx(x(1500)).margin(0.02));
    }
    CHECK(dots == (std::string(panel) == "rates" ? 3 : 1));
  }
  CHECK(Has(Panel(svg, "cost"), ">cost limit 25</text>"));  // 25 per robot x 1 robot
}

// docs/cli.md holds `ubsrl plot --help` verbatim, as tool_cli_test checks the other commands'.
TEST_CASE("docs/cli.md matches ubsrl plot --help", "[plot]") {
  Cli cli;
  const CliRun help = cli("plot --help");
  REQUIRE(help.code == 0);
  CHECK(Has(help.out, "Usage: ubsrl plot [OPTIONS]"));
  CHECK(Has(help.out, "--run TEXT ... REQUIRED"));
  const std::string doc = ReadText(std::string(UBSRL_TEST_SOURCE_DIR) + "/docs/cli.md");
  INFO("ubsrl plot --help printed:\n" << help.out);
  CHECK(Has(doc, "$ ubsrl plot --help\n" + help.out));
}

}  // namespace ubsrl::tool
