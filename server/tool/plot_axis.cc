#include "server/tool/plot_axis.h"

#include "absl/strings/str_format.h"

namespace ubsrl::tool {

double NiceStep(double span, int target, double slack) {
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0}) {
    if (raw <= m * magnitude * (1 + slack + 1e-9)) return m * magnitude;
  }
  return 10 * magnitude;
}

Axis NiceAxis(double lo, double hi, int target, double p_lo, double p_hi, double slack) {
  if (!(hi > lo)) {  // one value: a range around it
    const double pad = lo != 0 ? std::abs(lo) * 0.1 : 1.0;
    lo -= pad;
    hi += pad;
  }
  Axis a{.step = NiceStep(hi - lo, target, slack), .p_lo = p_lo, .p_hi = p_hi};
  a.lo = std::floor(lo / a.step + 1e-9) * a.step;
  a.hi = std::ceil(hi / a.step - slack - 1e-9) * a.step;
  if (a.hi <= a.lo) a.hi = a.lo + a.step;
  return a;
}

int Decimals(double step) {
  int d = 0;
  for (double scaled = step; d < 9 && std::abs(scaled - std::round(scaled)) > 1e-6 * scaled;
       scaled *= 10) {
    ++d;
  }
  return d;
}

std::string TickLabel(double v, const Axis& axis) {
  return absl::StrFormat("%.*f", Decimals(axis.step), v);
}

std::string StepLabel(double v, const Axis& axis) {
  const double unit = axis.hi >= 1e6 ? 1e6 : axis.hi >= 1e4 ? 1e3 : 1;
  const char* suffix = unit == 1e6 ? "M" : unit == 1e3 ? "k" : "";
  if (v == 0) return "0";
  return absl::StrFormat("%.*f%s", Decimals(axis.step / unit), v / unit, suffix);
}

}  // namespace ubsrl::tool
