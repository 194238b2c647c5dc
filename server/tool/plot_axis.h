// The axes of `ubsrl plot`'s figure (curve_plot.cc): linear value-to-pixel maps whose ticks
// fall on "nice" numbers (1, 2, 2.5 or 5 times a power of ten), and the tick labels.
// Pure arithmetic, no I/O.
#ifndef UBSRL_SERVER_TOOL_PLOT_AXIS_H_
#define UBSRL_SERVER_TOOL_PLOT_AXIS_H_

#include <cmath>
#include <string>

namespace ubsrl::tool {

// A linear axis from `lo` to `hi` (values) drawn from pixel `p_lo` to `p_hi`, with a tick
// every `step` from `lo` on; lo and hi are multiples of step.
struct Axis {
  double lo = 0, hi = 1, step = 1;
  double p_lo = 0, p_hi = 1;
  double Map(double v) const { return p_lo + (v - lo) / (hi - lo) * (p_hi - p_lo); }
  int ticks() const { return static_cast<int>(std::lround((hi - lo) / step)) + 1; }
  double tick(int k) const {
    const double v = lo + k * step;
    return std::abs(v) < step * 1e-9 ? 0.0 : v;  // no "-0"
  }
};

// The smallest of 1, 2, 2.5, 5 (x 10^k) at least span / target, less a share `slack`.
double NiceStep(double span, int target, double slack);

// An axis whose ends are the multiples of a nice step around [lo, hi] (about `target` steps);
// hi may lie up to `slack` steps past the upper end. A single value (hi <= lo) gets a range
// of 10% of it (or 1 around 0) on each side.
Axis NiceAxis(double lo, double hi, int target, double p_lo, double p_hi, double slack = 0);

// Decimals that print every multiple of `step` exactly (at most 9).
int Decimals(double step);

// `v` with the axis's decimals: "0.25", "40".
std::string TickLabel(double v, const Axis& axis);
// Env steps as "250", "20k", "1.5M" (the unit from the axis's end).
std::string StepLabel(double v, const Axis& axis);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_PLOT_AXIS_H_
