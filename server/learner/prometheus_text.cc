#include "server/learner/prometheus_text.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace ubsrl::learner {
namespace {

// One metric family: HELP, TYPE, then its samples.
class Family {
 public:
  Family(std::string* out, std::string name, std::string type, std::string help)
      : out_(out), name_(name) {
    absl::StrAppend(out_, "# HELP ", name_, " ", help, "\n# TYPE ", name_, " ", type, "\n");
  }
  // `labels`: pairs of name and (unescaped) value.
  Family& Sample(double value,
                 const std::vector<std::pair<std::string, std::string>>& labels = {}) {
    absl::StrAppend(out_, name_);
    if (!labels.empty()) {
      absl::StrAppend(out_, "{");
      for (size_t i = 0; i < labels.size(); ++i) {
        absl::StrAppend(out_, i > 0 ? "," : "", labels[i].first, "=\"",
                        EscapeLabelValue(labels[i].second), "\"");
      }
      absl::StrAppend(out_, "}");
    }
    absl::StrAppend(out_, " ", Number(value), "\n");
    return *this;
  }

 private:
  static std::string Number(double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
    if (v == std::floor(v) && std::fabs(v) < 1e15) return absl::StrFormat("%.0f", v);
    return absl::StrFormat("%.9g", v);
  }

  std::string* out_;
  std::string name_;
};

}  // namespace

std::string EscapeLabelValue(const std::string& value) {
  std::string out;
  out.reserve(value.size());
  for (char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string PrometheusText(const v1::LearnerStatus& s) {
  std::string out;
  Family(&out, "ubsrl_learner_info", "gauge", "The run's identity; the value is always 1.")
      .Sample(1, {{"experiment_id", s.experiment_id()},
                  {"scenario", s.scenario()},
                  {"algo", s.algo()},
                  {"state", s.state()},
                  {"version", s.build_version()}});
  Family(&out, "ubsrl_learner_uptime_seconds", "gauge", "Seconds since the learner started.")
      .Sample(s.uptime_seconds());
  Family(&out, "ubsrl_env_steps_total", "counter", "Env steps stored (the run's clock).")
      .Sample(static_cast<double>(s.env_steps()));
  Family(&out, "ubsrl_env_steps_budget", "gauge", "Env steps the run trains for.")
      .Sample(static_cast<double>(s.env_steps_budget()));
  Family(&out, "ubsrl_episodes_total", "counter", "Training episodes ended on the actors.")
      .Sample(static_cast<double>(s.episodes()));
  Family(&out, "ubsrl_update_rounds_total", "counter", "Update rounds per tier.")
      .Sample(static_cast<double>(s.safe_update_rounds()), {{"tier", "evolution"}})
      .Sample(static_cast<double>(s.unsafe_update_rounds()), {{"tier", "recovery"}});
  Family(&out, "ubsrl_parameter_version", "gauge", "The newest parameter snapshot's version.")
      .Sample(static_cast<double>(s.parameter_version()));
  if (s.has_rollout()) {
    Family(&out, "ubsrl_rollout_size_transitions", "gauge",
           "Transitions in the rollout being collected (on-policy algorithms).")
        .Sample(static_cast<double>(s.rollout().size()));
    Family(&out, "ubsrl_rollout_capacity_transitions", "gauge",
           "Transitions per rollout (algorithm.rollout_steps).")
        .Sample(static_cast<double>(s.rollout().capacity()));
  }

  std::vector<std::pair<std::string, const v1::StoreStatus*>> stores;
  if (s.has_safe_store()) stores.push_back({"safe", &s.safe_store()});
  if (s.has_unsafe_store()) stores.push_back({"unsafe", &s.unsafe_store()});
  {
    Family size(&out, "ubsrl_replay_size_transitions", "gauge",
                "Transitions held by each replay store.");
    for (const auto& [name, st] : stores)
      size.Sample(static_cast<double>(st->size()), {{"store", name}});
  }
  {
    Family capacity(&out, "ubsrl_replay_capacity_transitions", "gauge",
                    "Capacity of each replay store.");
    for (const auto& [name, st] : stores) {
      capacity.Sample(static_cast<double>(st->capacity()), {{"store", name}});
    }
  }
  {
    Family inserted(&out, "ubsrl_replay_inserted_transitions_total", "counter",
                    "Transitions inserted into each replay store.");
    for (const auto& [name, st] : stores) {
      inserted.Sample(static_cast<double>(st->inserted()), {{"store", name}});
    }
  }
  {
    Family sampled(&out, "ubsrl_replay_sampled_transitions_total", "counter",
                   "Transitions sampled from each replay store for updates.");
    for (const auto& [name, st] : stores) {
      sampled.Sample(static_cast<double>(st->sampled()), {{"store", name}});
    }
  }
  Family(&out, "ubsrl_rate_limiter_wait_seconds_total", "counter",
         "Time each side waited on the other: the learner for data, the actors for the learner.")
      .Sample(s.rate_limiter().learner_wait_seconds(), {{"side", "learner"}})
      .Sample(s.rate_limiter().actors_wait_seconds(), {{"side", "actors"}});
  Family(&out, "ubsrl_rate_limiter_samples_per_insert_ratio", "gauge",
         "Update-round samples per env step the rate limiter keeps.")
      .Sample(s.rate_limiter().samples_per_insert());

  const v1::IngestStatus& i = s.ingest();
  Family(&out, "ubsrl_ingest_batches_received_total", "counter", "Transition batches received.")
      .Sample(static_cast<double>(i.batches_received()));
  Family(&out, "ubsrl_ingest_transitions_total", "counter",
         "Transitions received, by what became of them (received = stored + duplicate + refused "
         "+ discarded + stale).")
      .Sample(static_cast<double>(i.transitions_received()), {{"outcome", "received"}})
      .Sample(static_cast<double>(i.transitions_stored()), {{"outcome", "stored"}})
      .Sample(static_cast<double>(i.duplicate_transitions()), {{"outcome", "duplicate"}})
      .Sample(static_cast<double>(i.discarded_transitions()), {{"outcome", "discarded"}})
      .Sample(static_cast<double>(i.stale_transitions()), {{"outcome", "stale"}});
  {
    Family refused(&out, "ubsrl_ingest_refused_transitions_total", "counter",
                   "Transitions refused, by reason.");
    const std::map<std::string, int64_t> sorted(i.refused_transitions().begin(),
                                                i.refused_transitions().end());
    for (const auto& [reason, n] : sorted) {
      refused.Sample(static_cast<double>(n), {{"reason", reason}});
    }
  }
  Family(&out, "ubsrl_ingest_queued_batches", "gauge",
         "Accepted batches waiting for the learner thread.")
      .Sample(static_cast<double>(i.queued_batches()));
  Family(&out, "ubsrl_unauthenticated_calls_total", "counter",
         "Calls refused for a missing or wrong token.")
      .Sample(static_cast<double>(i.unauthenticated_calls()));

  int connected = 0;
  for (const v1::ActorStatus& a : s.actors()) connected += a.connected() ? 1 : 0;
  Family(&out, "ubsrl_actors_connected", "gauge", "Actors with an open stream.").Sample(connected);
  {
    Family steps(&out, "ubsrl_actor_env_steps_total", "counter",
                 "Env steps stored from each actor.");
    for (const v1::ActorStatus& a : s.actors()) {
      steps.Sample(static_cast<double>(a.env_steps()), {{"actor", a.actor_id()}});
    }
  }
  {
    Family rate(&out, "ubsrl_actor_env_steps_per_second", "gauge",
                "Each actor's recent env steps per second.");
    for (const v1::ActorStatus& a : s.actors()) {
      rate.Sample(a.steps_per_second(), {{"actor", a.actor_id()}});
    }
  }
  {
    Family lag(&out, "ubsrl_actor_parameter_version_lag", "gauge",
               "The learner's parameter version minus the one each actor acts with.");
    for (const v1::ActorStatus& a : s.actors()) {
      lag.Sample(static_cast<double>(a.version_lag()), {{"actor", a.actor_id()}});
    }
  }
  {
    Family resent(&out, "ubsrl_actor_resent_transitions_total", "counter",
                  "Transitions each actor sent again after a reconnect (dropped as duplicates).");
    for (const v1::ActorStatus& a : s.actors()) {
      resent.Sample(static_cast<double>(a.resent_transitions()), {{"actor", a.actor_id()}});
    }
  }
  {
    Family dropped(&out, "ubsrl_actor_dropped_batches_total", "counter",
                   "Batches each actor dropped while it could not reach the learner.");
    for (const v1::ActorStatus& a : s.actors()) {
      dropped.Sample(static_cast<double>(a.dropped_batches()), {{"actor", a.actor_id()}});
    }
  }

  if (s.has_last_eval()) {
    const v1::EvalStatus& e = s.last_eval();
    Family(&out, "ubsrl_eval_env_steps", "gauge", "Env step of the latest evaluation.")
        .Sample(static_cast<double>(e.env_steps()));
    Family(&out, "ubsrl_eval_return", "gauge", "Mean return of the latest evaluation.")
        .Sample(e.mean_return());
    Family(&out, "ubsrl_eval_cost", "gauge", "Mean cost of the latest evaluation.")
        .Sample(e.mean_cost());
    Family(&out, "ubsrl_eval_outcome_ratio", "gauge",
           "Share of the latest evaluation's episodes by outcome.")
        .Sample(e.success_rate(), {{"outcome", "success"}})
        .Sample(e.risk_rate(), {{"outcome", "risk"}})
        .Sample(e.timeout_rate(), {{"outcome", "timeout"}});
    Family(&out, "ubsrl_eval_recovery_steps", "gauge",
           "Steps from a trigger crossing back to safety in the latest evaluation.")
        .Sample(e.recovery_mean(), {{"statistic", "mean"}})
        .Sample(e.recovery_p95(), {{"statistic", "p95"}});
  }
  if (s.metrics_size() > 0) {
    Family m(&out, "ubsrl_training_metric", "gauge",
             "The algorithm's latest training metrics (losses, multipliers), by name.");
    for (const v1::MetricValue& v : s.metrics()) m.Sample(v.value(), {{"name", v.name()}});
  }
  if (!s.resumed_from().empty()) {
    Family(&out, "ubsrl_resumed_env_steps_lost", "gauge",
           "Env steps ingested before the crash this run resumed from and not in its checkpoint.")
        .Sample(static_cast<double>(s.env_steps_lost()));
  }
  return out;
}

}  // namespace ubsrl::learner
