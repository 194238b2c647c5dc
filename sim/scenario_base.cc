#include "sim/scenario_base.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "common/check.h"

namespace ubsrl::sim {

const char* OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kSuccess:
      return "success";
    case Outcome::kRisk:
      return "risk";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "unknown";
}

FormationError ScenarioBase::SpeedSpread() const {
  FormationError e;
  for (const PointRobot& r : robots_) e.mean_speed += r.speed();
  e.mean_speed /= static_cast<double>(robots_.size());
  for (const PointRobot& r : robots_) e.speed += std::abs(r.speed() - e.mean_speed);
  e.speed /= static_cast<double>(robots_.size());
  return e;
}

ScenarioBase::ScenarioBase(ScenarioSpec spec, World::Options options)
    : spec_(std::move(spec)), world_(options) {
  UBSRL_CHECK(
      spec_.num_robots >= 1 && spec_.obs_dim > 0 && spec_.state_dim > 0 && spec_.max_steps > 0,
      "incomplete ScenarioSpec");
  robots_.reserve(spec_.num_robots);
  for (int i = 0; i < spec_.num_robots; ++i) robots_.emplace_back(&world_, i);
  obs_.assign(static_cast<size_t>(spec_.num_robots) * spec_.obs_dim, 0.0f);
  state_.assign(spec_.state_dim, 0.0f);
  rewards_.assign(spec_.num_robots, 0.0f);
  costs_.assign(spec_.num_robots, 0.0f);
  triggers_.assign(spec_.num_robots, 0.0f);
}

void ScenarioBase::Reset(uint64_t seed) {
  if (!warmed_up_) {
    world_.WarmUp();  // before seeding: the warm-up draws from ODE's RNG
    warmed_up_ = true;
  }
  // QuickStep reorders constraints with ODE's process-global RNG (build notes, pitfall 2).
  dRandSetSeed(static_cast<unsigned long>(seed ^ (seed >> 32)));
  rng_.Seed(seed);
  step_ = 0;
  outcome_ = Outcome::kRunning;
  world_.ClearContacts();
  OnReset(rng_);
  ClearSignals();
  Evaluate(/*after_step=*/false);
  std::fill(rewards_.begin(), rewards_.end(), 0.0f);
  Observe();
}

void ScenarioBase::Step(std::span<const float> actions) {
  UBSRL_CHECK(outcome_ == Outcome::kRunning, "Step() after the episode ended; call Reset()");
  UBSRL_CHECK(actions.size() == static_cast<size_t>(spec_.num_robots * spec_.action_dim),
              "actions must hold num_robots * action_dim floats");
  for (int i = 0; i < spec_.num_robots; ++i) {
    robots_[i].ApplyAction(actions.subspan(static_cast<size_t>(i) * spec_.action_dim, 2));
  }
  BeforePhysics();
  world_.Step();
  for (PointRobot& r : robots_) r.AfterStep();
  ++step_;
  ClearSignals();
  Evaluate(/*after_step=*/true);
  if (outcome_ == Outcome::kRunning && step_ >= spec_.max_steps) outcome_ = Outcome::kTimeout;
  Observe();
}

RobotPose ScenarioBase::robot_pose(int robot) const {
  const PointRobot& r = robots_[robot];
  return {r.position(), r.yaw(), r.velocity(), r.omega()};
}

void ScenarioBase::TeleportRobot(int robot, Vec2 position, double yaw) {
  robots_[robot].Reset(position, yaw);
  Observe();
}

void ScenarioBase::WriteRobotState(int robot, double scale, std::span<float> out) const {
  const PointRobot& r = robots_[robot];
  const Vec2 p = r.position(), v = r.velocity();
  const double yaw = r.yaw();
  out[0] = static_cast<float>(p.x / scale);
  out[1] = static_cast<float>(p.y / scale);
  out[2] = static_cast<float>(std::cos(yaw));
  out[3] = static_cast<float>(std::sin(yaw));
  out[4] = static_cast<float>(v.x);
  out[5] = static_cast<float>(v.y);
  out[6] = static_cast<float>(r.omega());
}

void ScenarioBase::ClearSignals() {
  std::fill(rewards_.begin(), rewards_.end(), 0.0f);
  std::fill(costs_.begin(), costs_.end(), 0.0f);
  std::fill(triggers_.begin(), triggers_.end(), 0.0f);
}

absl::StatusOr<int> ResolveRobotCount(const char* scenario, const ScenarioOptions& options,
                                      int default_count, int min_count, int max_count) {
  if (options.num_robots == 0) return default_count;
  if (options.num_robots < min_count || options.num_robots > max_count) {
    if (min_count == max_count) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "scenario %s has exactly %d robot(s), not %d", scenario, min_count, options.num_robots));
    }
    return absl::InvalidArgumentError(absl::StrFormat("scenario %s takes %d to %d robots, not %d",
                                                      scenario, min_count, max_count,
                                                      options.num_robots));
  }
  return options.num_robots;
}

void FinishLayout(ScenarioSpec* spec) {
  int offset = 0;
  for (const ObsBlock& b : spec->obs_layout) {
    UBSRL_CHECK(b.offset == offset, "observation blocks must be contiguous");
    offset += b.size;
  }
  spec->obs_dim = offset;
}

}  // namespace ubsrl::sim
