#include "server/learner/batch_validation.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_format.h"

namespace ubsrl::learner {
namespace {

// Each message starts with "<reason>: ", which RefusalReason() reads back.
absl::Status Refuse(absl::StatusCode code, const char* reason, const std::string& what) {
  return absl::Status(code, absl::StrFormat("%s: %s", reason, what));
}

bool IdChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-';
}

// A float read from `rows` at flat index k (rows may be unaligned).
float At(const std::string& rows, size_t k) {
  float v;
  std::memcpy(&v, rows.data() + k * sizeof(float), sizeof(float));
  return v;
}

// Whether every float of `rows` is finite (exponent bits not all ones). Branch-free, so it
// vectorizes: the per-value search below, which names the first bad value, runs only for a
// batch that fails this (it cost ~0.2 us per 292-float row, a fifth of the learner's ingest
// CPU in ubsrl-bench-ingest).
bool AllFinite(const std::string& rows) {
  const size_t n = rows.size() / sizeof(float);
  uint32_t non_finite = 0;
  for (size_t k = 0; k < n; ++k) {
    uint32_t bits;
    std::memcpy(&bits, rows.data() + k * sizeof(float), sizeof(bits));
    non_finite |= static_cast<uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
  }
  return non_finite == 0;
}

}  // namespace

absl::Status ValidateHello(const v1::Hello& hello) {
  const std::string& id = hello.actor_id();
  if (id.empty() || id.size() > 64) {
    return Refuse(absl::StatusCode::kInvalidArgument, "handshake",
                  absl::StrFormat("actor_id must be 1 to 64 characters, got %d", id.size()));
  }
  for (char c : id) {
    if (!IdChar(c)) {
      return Refuse(absl::StatusCode::kInvalidArgument, "handshake",
                    absl::StrFormat("actor_id '%s' has a character outside [A-Za-z0-9._-]",
                                    absl::CHexEscape(id)));
    }
  }
  if (hello.envs() < 1 || hello.envs() > 4096) {
    return Refuse(absl::StatusCode::kInvalidArgument, "handshake",
                  absl::StrFormat("envs must be in [1, 4096], got %d", hello.envs()));
  }
  if (hello.stream_epoch() == 0) {
    return Refuse(absl::StatusCode::kInvalidArgument, "handshake", "stream_epoch must be nonzero");
  }
  return absl::OkStatus();
}

absl::Status ValidateBatch(const v1::TransitionBatch& b, const std::string& experiment_id,
                           uint64_t stream_epoch, const algo::TransitionLayout& layout,
                           const BatchLimits& limits) {
  using absl::StatusCode;
  if (b.experiment_id() != experiment_id) {
    return Refuse(
        StatusCode::kFailedPrecondition, "experiment",
        absl::StrFormat("batch %d is for experiment '%s', this learner runs '%s'", b.sequence(),
                        absl::CHexEscape(b.experiment_id()), experiment_id));
  }
  if (b.stream_epoch() != stream_epoch) {
    return Refuse(StatusCode::kFailedPrecondition, "epoch",
                  absl::StrFormat("batch %d has stream_epoch %d, the stream's hello said %d",
                                  b.sequence(), b.stream_epoch(), stream_epoch));
  }
  if (b.width() != layout.width) {
    return Refuse(StatusCode::kInvalidArgument, "shape",
                  absl::StrFormat("batch %d has width %d; this experiment's transitions are %d "
                                  "floats",
                                  b.sequence(), b.width(), layout.width));
  }
  if (b.count() < 1 || b.count() > limits.max_transitions) {
    return Refuse(StatusCode::kInvalidArgument, "shape",
                  absl::StrFormat("batch %d has count %d; must be in [1, %d]", b.sequence(),
                                  b.count(), limits.max_transitions));
  }
  const size_t values = static_cast<size_t>(b.count()) * static_cast<size_t>(layout.width);
  if (b.rows().size() != values * sizeof(float)) {
    return Refuse(
        StatusCode::kInvalidArgument, "shape",
        absl::StrFormat("batch %d has %d bytes of rows; %d x %d floats are %d bytes", b.sequence(),
                        b.rows().size(), b.count(), layout.width, values * sizeof(float)));
  }
  if (b.priorities_size() != 0 && b.priorities_size() != b.count()) {
    return Refuse(StatusCode::kInvalidArgument, "shape",
                  absl::StrFormat("batch %d has %d priorities for %d transitions", b.sequence(),
                                  b.priorities_size(), b.count()));
  }
  const algo::EnvDims& d = layout.dims;
  const std::string& rows = b.rows();
  const bool all_finite = AllFinite(rows);
  for (int r = 0; r < b.count(); ++r) {
    const size_t base = static_cast<size_t>(r) * layout.width;
    for (int c = 0; c < layout.width && !all_finite; ++c) {
      if (!std::isfinite(At(rows, base + c))) {
        return Refuse(StatusCode::kInvalidArgument, "non_finite",
                      absl::StrFormat("batch %d row %d column %d is %g", b.sequence(), r, c,
                                      At(rows, base + c)));
      }
    }
    const auto domain = [&](int first, int n, float lo, float hi, const char* what) {
      for (int c = first; c < first + n; ++c) {
        const float v = At(rows, base + c);
        if (v < lo || v > hi) {
          return Refuse(StatusCode::kInvalidArgument, "domain",
                        absl::StrFormat("batch %d row %d: %s %g at column %d is outside [%g, %g]",
                                        b.sequence(), r, what, v, c, lo, hi));
        }
      }
      return absl::OkStatus();
    };
    const float inf = INFINITY;
    for (absl::Status s :
         {domain(layout.action, d.robots * d.action, -1, 1, "action"),
          domain(layout.cost, d.robots, 0, inf, "cost"),
          domain(layout.trigger, d.robots, 0, 1, "trigger"),
          domain(layout.next_trigger, d.robots, 0, 1, "next trigger"),
          domain(layout.done, 1, 0, 1, "done"), domain(layout.tier, d.robots, 0, 1, "tier")}) {
      if (!s.ok()) return s;
    }
    const float done = At(rows, base + layout.done);
    if (done != 0.0f && done != 1.0f) {
      return Refuse(
          StatusCode::kInvalidArgument, "domain",
          absl::StrFormat("batch %d row %d: done is %g, not 0 or 1", b.sequence(), r, done));
    }
    for (int i = 0; i < d.robots; ++i) {
      const float tier = At(rows, base + layout.tier + i);
      if (tier != 0.0f && tier != 1.0f) {
        return Refuse(StatusCode::kInvalidArgument, "domain",
                      absl::StrFormat("batch %d row %d: tier of robot %d is %g, not 0 or 1",
                                      b.sequence(), r, i, tier));
      }
    }
  }
  for (int k = 0; k < b.priorities_size(); ++k) {
    const float p = b.priorities(k);
    if (!std::isfinite(p) || p < 0) {
      return Refuse(StatusCode::kInvalidArgument, std::isfinite(p) ? "domain" : "non_finite",
                    absl::StrFormat("batch %d priority %d is %g; must be finite and >= 0",
                                    b.sequence(), k, p));
    }
  }
  for (int e = 0; e < b.episodes_size(); ++e) {
    const v1::EpisodeEnd& ep = b.episodes(e);
    const std::string& o = ep.outcome();
    if (ep.robot_costs_size() != d.robots || !std::isfinite(ep.episode_return()) ||
        !std::isfinite(ep.episode_cost()) || ep.steps() < 1 ||
        (o != "success" && o != "risk" && o != "timeout")) {
      return Refuse(
          StatusCode::kInvalidArgument, "episode",
          absl::StrFormat("batch %d episode %d: needs %d robot costs, a finite return "
                          "and cost, steps >= 1 and an outcome of success, risk or "
                          "timeout; got %d costs, return %g, cost %g, %d steps, '%s'",
                          b.sequence(), e, d.robots, ep.robot_costs_size(), ep.episode_return(),
                          ep.episode_cost(), ep.steps(), absl::CHexEscape(o)));
    }
    const int first_row = e > 0 ? b.episodes(e - 1).row() : 0;
    if (ep.row() < first_row || ep.row() >= b.count()) {
      return Refuse(StatusCode::kInvalidArgument, "episode",
                    absl::StrFormat("batch %d episode %d ends at row %d; must be in [%d, %d) "
                                    "(the batch's rows, not before the previous episode's end)",
                                    b.sequence(), e, ep.row(), first_row, b.count()));
    }
    for (double c : ep.robot_costs()) {
      if (!std::isfinite(c) || c < 0) {
        return Refuse(StatusCode::kInvalidArgument, "episode",
                      absl::StrFormat("batch %d episode %d: robot cost %g", b.sequence(), e, c));
      }
    }
  }
  return absl::OkStatus();
}

std::string RefusalReason(const absl::Status& status) {
  const absl::string_view m = status.message();
  const size_t colon = m.find(':');
  if (colon == absl::string_view::npos) return "other";
  return std::string(m.substr(0, colon));
}

}  // namespace ubsrl::learner
