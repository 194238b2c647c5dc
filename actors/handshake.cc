#include "actors/handshake.h"

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/algo/transition.h"

namespace ubsrl::actor {
namespace {

// Appends "name N (learner) vs M (here)" to `diffs` when the two differ.
void Compare(const char* name, int learner, int local, std::vector<std::string>* diffs) {
  if (learner != local) diffs->push_back(absl::StrFormat("%s %d vs %d", name, learner, local));
}

absl::Status Mismatch(const std::string& what, const std::vector<std::string>& diffs) {
  return absl::FailedPreconditionError(
      absl::StrCat(what, " (learner vs this actor): ", absl::StrJoin(diffs, ", ")));
}

}  // namespace

LocalDims LocalDimsOf(const sim::ScenarioSpec& spec) {
  const algo::TransitionLayout layout({.robots = spec.num_robots,
                                       .obs = spec.obs_dim,
                                       .state = spec.state_dim,
                                       .action = spec.action_dim});
  return {.robots = spec.num_robots,
          .obs_dim = spec.obs_dim,
          .state_dim = spec.state_dim,
          .action_dim = spec.action_dim,
          .transition_width = layout.width};
}

absl::Status CheckExperiment(const v1::Experiment& e, std::string_view build_version,
                             const LocalDims& local) {
  if (e.build_version() != build_version) {
    return absl::FailedPreconditionError(
        absl::StrFormat("the learner runs '%s', this actor is '%s'; run the same build on both",
                        e.build_version(), build_version));
  }
  std::vector<std::string> diffs;
  Compare("robots", e.robots(), local.robots, &diffs);
  Compare("obs_dim", e.obs_dim(), local.obs_dim, &diffs);
  Compare("state_dim", e.state_dim(), local.state_dim, &diffs);
  Compare("action_dim", e.action_dim(), local.action_dim, &diffs);
  Compare("transition_width", e.transition_width(), local.transition_width, &diffs);
  if (diffs.empty()) return absl::OkStatus();
  return Mismatch(absl::StrFormat("scenario '%s' with %d robot(s) has other shapes here",
                                  e.config().scenario(), e.config().robots()),
                  diffs);
}

absl::Status CheckSnapshot(const proto::PolicySnapshot& s, const LocalDims& local) {
  std::vector<std::string> diffs;
  Compare("robots", s.robots(), local.robots, &diffs);
  Compare("obs_dim", s.obs_dim(), local.obs_dim, &diffs);
  Compare("action_dim", s.action_dim(), local.action_dim, &diffs);
  if (diffs.empty()) return absl::OkStatus();
  return Mismatch(absl::StrFormat("policy snapshot version %d is for other shapes", s.version()),
                  diffs);
}

absl::Status CheckSameExperiment(const v1::Experiment& first, const v1::Experiment& now) {
  if (first.experiment_id() == now.experiment_id()) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrFormat(
      "the learner now runs experiment '%s', not '%s' that this actor's batches belong to; "
      "restart the actor",
      now.experiment_id(), first.experiment_id()));
}

}  // namespace ubsrl::actor
