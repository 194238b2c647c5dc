// The actor's side of the Connect handshake (learner_service.proto): what it says in its
// Hello and what it requires of the learner's Experiment before it runs a single step
// (docs/design.md §2: actors learn the scenario and shapes from the handshake and refuse to run on
// a mismatch). Pure functions; thread-safe.
#ifndef UBSRL_ACTORS_HANDSHAKE_H_
#define UBSRL_ACTORS_HANDSHAKE_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "sim/scenario.h"
#include "ubsrl/policy.pb.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::actor {

// The shapes of the scenario the actor made from Experiment.config.
struct LocalDims {
  int robots = 0;
  int obs_dim = 0;
  int state_dim = 0;
  int action_dim = 0;
  int transition_width = 0;  // common/algo/transition.h TransitionLayout.width
};
LocalDims LocalDimsOf(const sim::ScenarioSpec& spec);

// OK, or FailedPrecondition with one line naming every difference: the learner's
// build_version is not `build_version` (cli::VersionText("ubsrl")), or robots, obs_dim,
// state_dim, action_dim or transition_width differ from `local`.
absl::Status CheckExperiment(const v1::Experiment& experiment, std::string_view build_version,
                             const LocalDims& local);

// OK, or FailedPrecondition when the snapshot's robots, obs_dim or action_dim are not those of
// the local scenario (the learner pushed a policy for another problem).
absl::Status CheckSnapshot(const proto::PolicySnapshot& snapshot, const LocalDims& local);

// After a reconnect: OK, or FailedPrecondition when the learner now runs another experiment
// than the one this actor's buffered rows and episode seeds belong to.
absl::Status CheckSameExperiment(const v1::Experiment& first, const v1::Experiment& now);

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_HANDSHAKE_H_
