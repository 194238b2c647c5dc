#include "server/tool/status_table.h"

#include <chrono>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace ubsrl::tool {
namespace {

std::string Store(const char* name, const v1::StoreStatus& s) {
  return absl::StrFormat(
      "%-8s %lld / %lld transitions, %lld inserted (%.0f/s), %lld sampled (%.0f/s)\n", name,
      static_cast<long long>(s.size()), static_cast<long long>(s.capacity()),
      static_cast<long long>(s.inserted()), s.insert_rate(), static_cast<long long>(s.sampled()),
      s.sample_rate());
}

std::string Ago(double since_unix, double now_unix) {
  if (since_unix <= 0) return "-";
  const double s = now_unix - since_unix;
  if (s < 60) return absl::StrFormat("%.0fs", s);
  if (s < 3600) return absl::StrFormat("%.0fm", s / 60);
  return absl::StrFormat("%.1fh", s / 3600);
}

}  // namespace

std::string StatusTable(const v1::LearnerStatus& st) {
  std::string out;
  absl::StrAppendFormat(&out, "learner  %s: %s %s on %s (%d robot(s)), %s, up %.0f s\n",
                        st.experiment_id(), st.state(), st.algo(), st.scenario(), st.robots(),
                        st.build_version(), st.uptime_seconds());
  const std::string rounds =
      st.has_rollout()
          ? absl::StrFormat("%lld rollout updates", static_cast<long long>(st.safe_update_rounds()))
          : absl::StrFormat("update rounds %lld safe + %lld unsafe",
                            static_cast<long long>(st.safe_update_rounds()),
                            static_cast<long long>(st.unsafe_update_rounds()));
  absl::StrAppendFormat(
      &out, "progress env step %lld / %lld (%.1f%%), %lld episodes, %s, parameter version %llu\n",
      static_cast<long long>(st.env_steps()), static_cast<long long>(st.env_steps_budget()),
      st.env_steps_budget() > 0 ? 100.0 * st.env_steps() / st.env_steps_budget() : 0.0,
      static_cast<long long>(st.episodes()), rounds,
      static_cast<unsigned long long>(st.parameter_version()));
  if (!st.resumed_from().empty()) {
    absl::StrAppendFormat(&out, "resumed  from %s (%lld env steps lost)\n", st.resumed_from(),
                          static_cast<long long>(st.env_steps_lost()));
  }
  if (st.has_rollout()) {
    absl::StrAppendFormat(&out,
                          "rollout  %lld / %lld transitions of parameter version %llu (%lld stale "
                          "dropped)\n",
                          static_cast<long long>(st.rollout().size()),
                          static_cast<long long>(st.rollout().capacity()),
                          static_cast<unsigned long long>(st.rollout().version()),
                          static_cast<long long>(st.ingest().stale_transitions()));
  } else {
    out += Store("U_S", st.safe_store());
    if (st.has_unsafe_store()) out += Store("U_D", st.unsafe_store());
    const v1::RateLimiterStatus& r = st.rate_limiter();
    absl::StrAppendFormat(&out,
                          "limiter  %.1f samples per insert (tolerance %.0f rounds); waited: "
                          "learner %.1f s for data, actors %.1f s for the learner\n",
                          r.samples_per_insert(), r.tolerance_rounds(), r.learner_wait_seconds(),
                          r.actors_wait_seconds());
  }
  const v1::IngestStatus& in = st.ingest();
  std::string refused;
  for (const auto& [reason, n] : in.refused_transitions()) {
    absl::StrAppendFormat(&refused, " %s %lld", reason, static_cast<long long>(n));
  }
  absl::StrAppendFormat(&out,
                        "ingest   %lld batches, %lld transitions received, %lld stored, %lld "
                        "duplicates dropped, refused:%s, %lld batches queued\n",
                        static_cast<long long>(in.batches_received()),
                        static_cast<long long>(in.transitions_received()),
                        static_cast<long long>(in.transitions_stored()),
                        static_cast<long long>(in.duplicate_transitions()),
                        refused.empty() ? " none" : refused,
                        static_cast<long long>(in.queued_batches()));
  if (st.has_last_eval()) {
    const v1::EvalStatus& e = st.last_eval();
    absl::StrAppendFormat(&out,
                          "eval     at env step %lld (%d episodes): success %.0f%% risk %.0f%% "
                          "timeout %.0f%%, return %.3g, cost %.3g, recovery N mean %.3g p95 %.3g\n",
                          static_cast<long long>(e.env_steps()), e.episodes(),
                          100 * e.success_rate(), 100 * e.risk_rate(), 100 * e.timeout_rate(),
                          e.mean_return(), e.mean_cost(), e.recovery_mean(), e.recovery_p95());
  }
  if (st.metrics_size() > 0) {
    out += "metrics ";
    for (const v1::MetricValue& m : st.metrics()) {
      absl::StrAppendFormat(&out, " %s %.4g", m.name(), m.value());
    }
    out += "\n";
  }
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  absl::StrAppendFormat(&out, "actors   %d\n", st.actors_size());
  if (st.actors_size() > 0) {
    absl::StrAppendFormat(&out, "  %-20s %-16s %-9s %5s %12s %9s %8s %4s %8s\n", "id", "host",
                          "state", "envs", "env steps", "steps/s", "version", "lag", "resent");
    for (const v1::ActorStatus& a : st.actors()) {
      absl::StrAppendFormat(
          &out, "  %-20s %-16s %-9s %5d %12lld %9.0f %8llu %4lld %8lld\n", a.actor_id(), a.host(),
          a.connected() ? "up " + Ago(a.connected_since(), now) : "gone", a.envs(),
          static_cast<long long>(a.env_steps()), a.steps_per_second(),
          static_cast<unsigned long long>(a.policy_version()),
          static_cast<long long>(a.version_lag()), static_cast<long long>(a.resent_transitions()));
    }
  }
  return out;
}

}  // namespace ubsrl::tool
