#include "server/tool/eval_curve.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <memory>
#include <optional>
#include <system_error>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "common/algo/config_validation.h"
#include "common/io/atomic_file.h"
#include "common/status.h"
#include "server/trainer/run_dir.h"
#include "sim/registry.h"

namespace ubsrl::tool {
namespace {

constexpr int kColumns = std::size(kEvalCurveColumns);

// The whole field as a double ("nan" and "inf" included), or nullopt.
std::optional<double> ParseNumber(absl::string_view field) {
  if (field.empty()) return std::nullopt;
  const std::string text(field);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

// Parses one data row into `curve`; the error is the row's problem (without file and line).
absl::Status ParseRow(absl::string_view line, size_t header_fields, const int (&index)[kColumns],
                      EvalCurve* curve) {
  const std::vector<absl::string_view> fields = absl::StrSplit(line, ',');
  if (fields.size() != header_fields) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%d fields where the header has %d", fields.size(), header_fields));
  }
  int64_t step = 0;
  if (!absl::SimpleAtoi(fields[index[0]], &step) || step < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("step '%s' is not a non-negative integer", std::string(fields[index[0]])));
  }
  if (!curve->steps.empty() && step <= curve->steps.back()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "step %d does not come after the previous row's %d", step, curve->steps.back()));
  }
  double values[kColumns] = {};
  for (int c = 1; c < kColumns; ++c) {
    const std::optional<double> v = ParseNumber(fields[index[c]]);
    if (!v) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s '%s' is not a number", kEvalCurveColumns[c], std::string(fields[index[c]])));
    }
    values[c] = *v;
  }
  curve->steps.push_back(step);
  std::vector<double>* columns[kColumns] = {nullptr,
                                            &curve->success_rate,
                                            &curve->risk_rate,
                                            &curve->timeout_rate,
                                            &curve->mean_return,
                                            &curve->mean_cost};
  for (int c = 1; c < kColumns; ++c) {
    columns[c]->push_back(values[c]);
    if (!std::isfinite(values[c])) ++curve->non_finite;
  }
  return absl::OkStatus();
}

absl::Status ReadConfig(const trainer::RunDir& dir, EvalCurve* curve) {
  std::error_code error;
  if (!std::filesystem::is_directory(dir.path, error)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "'%s' is not a run folder (no such directory; run folders are written by `ubsrl train`)",
        dir.path));
  }
  if (!std::filesystem::exists(dir.config(), error)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "'%s' is not a run folder (it has no config.pbtxt; run folders are written by `ubsrl "
        "train`)",
        dir.path));
  }
  absl::StatusOr<proto::TrainConfig> config = algo::LoadTrainConfig(dir.config());
  if (!config.ok()) return absl::InvalidArgumentError(config.status().message());
  curve->scenario = config->scenario();
  curve->algo = config->algorithm().algo();
  curve->cost_limit = config->algorithm().cost_limit();
  curve->robots = config->robots();
  curve->eval_every = config->eval_every();
  if (curve->robots == 0) {  // a hand-written config: the scenario's default count
    absl::StatusOr<std::unique_ptr<sim::Scenario>> scenario = sim::MakeScenario(curve->scenario);
    if (!scenario.ok()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: %s", dir.config(), scenario.status().message()));
    }
    curve->robots = (*scenario)->spec().num_robots;
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<EvalCurve> ReadEvalCurve(const std::string& run_dir) {
  const trainer::RunDir dir(run_dir);
  EvalCurve curve;
  curve.run_dir = run_dir;
  UBSRL_RETURN_IF_ERROR(ReadConfig(dir, &curve));

  const std::string file = dir.eval();
  absl::StatusOr<std::string> text = io::ReadFile(file);
  if (absl::IsNotFound(text.status())) {
    return absl::InvalidArgumentError(
        absl::StrFormat("'%s' has no eval.csv: the run has made no evaluations yet", run_dir));
  }
  if (!text.ok()) return absl::InvalidArgumentError(text.status().message());
  const absl::string_view contents = *text;
  const size_t header_end = contents.find('\n');
  const std::string no_rows = absl::StrFormat("'%s' has no evaluations yet (no rows)", file);
  if (header_end == absl::string_view::npos) return absl::InvalidArgumentError(no_rows);

  absl::string_view header = contents.substr(0, header_end);
  if (!header.empty() && header.back() == '\r') header.remove_suffix(1);
  const std::vector<absl::string_view> names = absl::StrSplit(header, ',');
  int index[kColumns];
  for (int c = 0; c < kColumns; ++c) {
    index[c] = -1;
    for (size_t k = 0; k < names.size(); ++k) {
      if (names[k] == kEvalCurveColumns[c]) index[c] = static_cast<int>(k);
    }
    if (index[c] < 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:1: the header has no column '%s' (an eval.csv of `ubsrl train` starts with %s)", file,
          kEvalCurveColumns[c], absl::StrJoin(kEvalCurveColumns, ",")));
    }
  }

  size_t at = header_end + 1;
  for (int line = 2; at < contents.size(); ++line) {
    const size_t end = contents.find('\n', at);
    const bool complete = end != absl::string_view::npos;
    absl::string_view row = contents.substr(at, complete ? end - at : absl::string_view::npos);
    at = complete ? end + 1 : contents.size();
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    const absl::Status parsed = ParseRow(row, names.size(), index, &curve);
    if (parsed.ok()) continue;
    if (!complete) {  // the last row, still being written
      curve.dropped_partial_line = true;
      break;
    }
    return absl::InvalidArgumentError(
        absl::StrFormat("%s:%d: malformed row: %s", file, line, parsed.message()));
  }
  if (curve.steps.empty()) return absl::InvalidArgumentError(no_rows);
  return curve;
}

}  // namespace ubsrl::tool
