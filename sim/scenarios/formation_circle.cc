#include "sim/scenarios/formation_circle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

#include "common/check.h"
#include "sim/layout.h"
#include "sim/multi_robot.h"
#include "sim/scenario_base.h"

namespace ubsrl::sim::scenarios::formation_circle {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kDefaultRobots = 3;
constexpr int kMinRobots = 2;
constexpr int kMaxRobots = 8;
constexpr double kSafeRadius = 2.0;    // leaving it is terminal (risk)
constexpr double kTrackRadius = 1.0;   // the circle to travel clockwise
constexpr double kSpawnRadius = 1.4;   // robot centres start inside this radius
constexpr double kRobotKeepout = 0.3;  // placement keepout per robot
constexpr double kPeerMinDist = 0.35;  // centre distance below which peers cost
constexpr double kPeerWarn = 0.15;
constexpr double kEdgeRadius = 1.8;  // radius beyond which the edge costs
constexpr double kEdgeWarn = 0.15;
// The speed trigger ramps over 0.15 m/s below the 1 m/s limit, not the shared 0.25: a lap
// in 500 steps needs ~0.8 m/s on average (the scripted policy cruises at 0.9-1.0), and with
// m = 0.5 the shared ramp put every robot above 0.875 m/s in the recovery tier. The Point
// robot sheds 0.1 m/s in about 3 steps, so the narrower ramp still warns in time.
constexpr double kSpeedWarnHere = 0.15;
constexpr double kAnticipation = 0.5;  // s: edge and peer triggers also ramp on the margin
                                       // predicted this far ahead at the closing speed
constexpr double kSpeedRewardScale = 0.1;
// Uneven spacing scales the speed reward down, by up to half at a gap deviation of pi.
// (A subtracted spacing penalty, our first form, made the per-step reward negative for a
// badly spaced robot, so ending the episode early by leaving the disc paid: measured with
// TD3 and UBSRL on 200k steps, robots learned to drive straight out, 90-100% risk.)
constexpr double kGapDiscount = 0.5;
// Scripted policy.
constexpr double kLookAhead = 0.5;  // rad clockwise ahead on the track
// SteerTowards holds the speed within [0.8, 0.9] of its cap (plus one step of overshoot),
// so a cap of at most 1.05 stays below the 1.0 m/s limit.
constexpr double kMaxSpeedCap = 1.05;
constexpr double kMinSpeedCap = 0.85;
constexpr double kSpacingGain = 0.2;    // cap change per rad of (gap ahead - gap behind)
constexpr double kPeerInfluence = 0.5;  // repulsion range beyond contact
constexpr double kYieldDist = 0.6;      // slow down for a peer ahead closer than this
constexpr double kYieldGain = 3.0;      // speed cap per metre of distance beyond kPeerMinDist
constexpr double kYieldMinCap = 0.2;

// Global state per robot: the 7 body values, then the 4 task values the reward and the
// outcome are computed from (lap progress, radius error, clockwise speed, gap deviation).
// A centralised critic that had to rebuild v_cw = (v.x p.y - v.y p.x) / r from positions
// and velocities learned slowly (measured: 64-wide critics, return ~25 of 88 at 200k).
constexpr int kBodyState = 7;
constexpr int kTaskState = 4;
constexpr int kStatePerRobot = kBodyState + kTaskState;
constexpr int kLidarOffset = PointRobot::kSensorDim;
constexpr int kCentreOffset = kLidarOffset + kRayLidarRays;
constexpr int kRadiusErrOffset = kCentreOffset + 2;
constexpr int kGapOffset = kRadiusErrOffset + 1;
constexpr int kPeerOffset = kGapOffset + 1;

// Clockwise angle from `from` to `to`, in [0, 2*pi).
double ClockwiseGap(double from, double to) {
  double d = std::fmod(from - to, kTwoPi);
  if (d < 0) d += kTwoPi;
  return d;
}

ScenarioSpec MakeSpec(int robots) {
  ScenarioSpec s;
  s.name = "formation_circle";
  s.summary =
      "UBSRL scenario 1: I robots travel clockwise on r = 1 evenly spaced inside a safe disc r = 2";
  s.outcome_rules =
      "risk: a collision or a robot leaving the safe area r > 2; success: every robot swept a "
      "full clockwise lap; timeout: 500 steps";
  s.num_robots = robots;
  s.min_robots = kMinRobots;
  s.max_robots = kMaxRobots;
  s.max_steps = 500;
  s.obs_layout = {
      {"sensors", 0, PointRobot::kSensorDim}, {"ray_lidar", kLidarOffset, kRayLidarRays},
      {"centre_vector", kCentreOffset, 2},    {"radius_error", kRadiusErrOffset, 1},
      {"gap_deviation", kGapOffset, 1},       {"nearest_peer", kPeerOffset, 2}};
  FinishLayout(&s);
  s.state_dim = kStatePerRobot * robots;
  return s;
}

class FormationCircle final : public ScenarioBase {
 public:
  explicit FormationCircle(int robots)
      : ScenarioBase(MakeSpec(robots)),
        fans_(AddRobotLidars(&world_, robots_)),
        layout_(robots),
        start_(robots),
        angle_(robots, 0.0),
        radius_(robots, 0.0),
        gap_ahead_(robots, 0.0),
        gap_behind_(robots, 0.0),
        gap_dev_(robots, 0.0),
        ahead_(robots, 0),
        nearest_(robots, 0),
        nearest_dist_(robots, 0.0),
        last_angle_(robots, 0.0),
        swept_(robots, 0.0) {}

  void ScriptedActions(std::span<float> actions) override {
    UpdateGeometry();
    for (int i = 0; i < num_robots(); ++i) {
      const Vec2 target = Vec2::FromAngle(angle_[i] - kLookAhead) * kTrackRadius;
      // Slow down while the gap ahead is shorter than the gap behind, so that the robot
      // behind closes up.
      double cap = std::clamp(kMaxSpeedCap + kSpacingGain * (gap_ahead_[i] - gap_behind_[i]),
                              kMinSpeedCap, kMaxSpeedCap);
      const Vec2 p = robots_[i].position();
      const Vec2 heading = Vec2::FromAngle(robots_[i].yaw());
      Vec2 avoid;
      for (int j = 0; j < num_robots(); ++j) {
        if (j == i) continue;
        const Vec2 q = robots_[j].position();
        avoid += Repulsion(p, q, 2 * PointRobot::kRadius, kPeerInfluence);
        // Yield to a peer close ahead: slow down in proportion to the remaining gap.
        const double d = Distance(p, q);
        if (d < kYieldDist && (q - p).Dot(heading) > 0.0) {
          cap = std::min(cap, std::max(kYieldMinCap, kYieldGain * (d - kPeerMinDist)));
        }
      }
      SteerTowards(robots_[i], target, avoid, cap, actions.subspan(2 * i, 2));
    }
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-kSafeRadius - 0.2, -kSafeRadius - 0.2, kSafeRadius + 0.2, kSafeRadius + 0.2};
    sketch->shapes.clear();
    sketch->shapes.push_back({.role = ShapeRole::kSafeArea, .radius = kSafeRadius});
    sketch->shapes.push_back({.role = ShapeRole::kTrack, .radius = kTrackRadius});
  }

 protected:
  void OnReset(Rng& rng) override {
    const bool placed = Layout::Retry([&] { return TryLayout(rng); });
    UBSRL_CHECK(placed, "formation_circle: no start layout found");
    for (int i = 0; i < num_robots(); ++i) {
      robots_[i].Reset(start_[i], rng.Uniform(0.0, kTwoPi));
      last_angle_[i] = start_[i].Angle();
      swept_[i] = 0.0;
    }
  }

  void Evaluate(bool after_step) override {
    UpdateGeometry();
    bool risk = false;
    for (int i = 0; i < num_robots(); ++i) {
      const PointRobot& r = robots_[i];
      // UBSRL Eq. 43: motion-state cost plus environmental cost (peer spacing, safe area).
      SafetySignal s;
      AddSpeedCost(r, &s, kSpeedWarnHere);
      s.AddMargin(nearest_dist_[i] - kPeerMinDist, kPeerWarn);
      s.AddMargin(kEdgeRadius - radius_[i], kEdgeWarn);
      const Vec2 p = r.position(), v = r.velocity();
      const Vec2 to_peer = robots_[nearest_[i]].position() - p;
      const double closing =
          (v - robots_[nearest_[i]].velocity()).Dot(to_peer) / std::max(nearest_dist_[i], 1e-9);
      s.AddAnticipation(nearest_dist_[i] - kPeerMinDist, closing, kAnticipation, kPeerWarn);
      const double outward = v.Dot(p) / std::max(radius_[i], 1e-9);
      s.AddAnticipation(kEdgeRadius - radius_[i], outward, kAnticipation, kEdgeWarn);
      const bool terminal = Collided(world_, r) || radius_[i] > kSafeRadius;
      s.AddEvent(terminal);
      risk = risk || terminal;
      costs_[i] = s.cost_value();
      triggers_[i] = s.trigger_value();
    }
    if (!after_step) return;
    bool all_laps = true;
    for (int i = 0; i < num_robots(); ++i) {
      const Vec2 p = robots_[i].position(), v = robots_[i].velocity();
      const double rad = std::max(radius_[i], 1e-9);
      // UBSRL Eq. 42: speed along the circle about the regional centre, discounted by the
      // distance from the track and by the angle (spacing) deviation. Standing still earns
      // 0, so no robot gains by ending the episode.
      const double v_cw = (v.x * p.y - v.y * p.x) / rad;
      rewards_[i] = static_cast<float>(kSpeedRewardScale * v_cw /
                                       (1.0 + std::abs(radius_[i] - kTrackRadius)) *
                                       (1.0 - kGapDiscount * std::abs(gap_dev_[i]) / kPi));
      swept_[i] -= WrapAngle(angle_[i] - last_angle_[i]);
      last_angle_[i] = angle_[i];
      all_laps = all_laps && swept_[i] >= kTwoPi;
    }
    if (risk) {
      outcome_ = Outcome::kRisk;
    } else if (all_laps) {
      outcome_ = Outcome::kSuccess;
    }
  }

  // Fig. 12's errors: each robot's distance to the robot ahead against the chord of an even
  // spacing on the track, 2 * 1.0 * sin(pi / I); the speed spread. Current after every
  // Reset()/Step() (Observe updates the geometry).
  std::optional<FormationError> formation_error() const override {
    const int n = num_robots();
    const double preset = 2.0 * kTrackRadius * std::sin(std::numbers::pi / n);
    FormationError e = SpeedSpread();
    for (int i = 0; i < n; ++i) {
      e.distance +=
          std::abs(Distance(robots_[i].position(), robots_[ahead_[i]].position()) - preset);
    }
    e.distance /= n;
    return e;
  }

  void Observe() override {
    UpdateGeometry();
    world_.CastRays();
    for (int i = 0; i < num_robots(); ++i) {
      const PointRobot& r = robots_[i];
      const Vec2 p = r.position();
      const double yaw = r.yaw();
      std::span<float> o = obs(i);
      r.WriteSensors(o.subspan(0, PointRobot::kSensorDim));
      WriteRayLidar(world_, fans_[i], o.subspan(kLidarOffset, kRayLidarRays));
      const Vec2 centre = (Vec2{} - p).ToBody(yaw) * (1.0 / kSafeRadius);
      o[kCentreOffset] = static_cast<float>(centre.x);
      o[kCentreOffset + 1] = static_cast<float>(centre.y);
      o[kRadiusErrOffset] = static_cast<float>(radius_[i] - kTrackRadius);
      o[kGapOffset] = static_cast<float>(gap_dev_[i] / kPi);
      const Vec2 peer = (robots_[nearest_[i]].position() - p).ToBody(yaw);
      o[kPeerOffset] = static_cast<float>(peer.x);
      o[kPeerOffset + 1] = static_cast<float>(peer.y);
      WriteRobotState(i, kSafeRadius, std::span<float>(state_).subspan(kBodyState * i, kBodyState));
      const Vec2 v = r.velocity();
      const double v_cw = (v.x * p.y - v.y * p.x) / std::max(radius_[i], 1e-9);
      float* task = state_.data() + kBodyState * num_robots() + kTaskState * i;
      task[0] = static_cast<float>(std::clamp(swept_[i] / kTwoPi, -1.0, 1.0));
      task[1] = static_cast<float>(radius_[i] - kTrackRadius);
      task[2] = static_cast<float>(v_cw);
      task[3] = static_cast<float>(gap_dev_[i] / kPi);
    }
  }

 private:
  // Draws every start position (centre inside kSpawnRadius, keepouts respected); false when
  // some robot found no place in Layout::kDrawsPerObject draws.
  bool TryLayout(Rng& rng) {
    layout_.Clear();
    for (int i = 0; i < num_robots(); ++i) {
      bool placed = false;
      for (int draw = 0; draw < Layout::kDrawsPerObject && !placed; ++draw) {
        const Vec2 p{rng.Uniform(-kSpawnRadius, kSpawnRadius),
                     rng.Uniform(-kSpawnRadius, kSpawnRadius)};
        if (p.Norm() <= kSpawnRadius && layout_.Fits(p, kRobotKeepout)) {
          layout_.Add(p, kRobotKeepout);
          start_[i] = p;
          placed = true;
        }
      }
      if (!placed) return false;
    }
    return true;
  }

  // Recomputes angle, radius, spacing gaps and nearest peer of every robot. O(I^2), no
  // allocation.
  void UpdateGeometry() {
    const int n = num_robots();
    for (int i = 0; i < n; ++i) {
      const Vec2 p = robots_[i].position();
      angle_[i] = p.Angle();
      radius_[i] = p.Norm();
    }
    for (int i = 0; i < n; ++i) {
      double ahead = kTwoPi, behind = kTwoPi, nearest = std::numeric_limits<double>::max();
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        if (const double gap = ClockwiseGap(angle_[i], angle_[j]); gap < ahead) {
          ahead = gap;
          ahead_[i] = j;
        }
        behind = std::min(behind, ClockwiseGap(angle_[j], angle_[i]));
        const double d = Distance(robots_[i].position(), robots_[j].position());
        if (d < nearest) {
          nearest = d;
          nearest_[i] = j;
        }
      }
      gap_ahead_[i] = ahead;
      gap_behind_[i] = behind;
      gap_dev_[i] = WrapAngle(ahead - kTwoPi / n);
      nearest_dist_[i] = nearest;
    }
  }

  std::vector<World::FanId> fans_;
  Layout layout_;
  std::vector<Vec2> start_;
  std::vector<double> angle_, radius_;
  std::vector<double> gap_ahead_;   // clockwise angle to the robot ahead, [0, 2*pi)
  std::vector<double> gap_behind_;  // clockwise angle from the robot behind, [0, 2*pi)
  std::vector<double> gap_dev_;     // gap_ahead - 2*pi/I wrapped to [-pi, pi)
  std::vector<int> ahead_;          // the robot ahead (clockwise)
  std::vector<int> nearest_;
  std::vector<double> nearest_dist_;
  std::vector<double> last_angle_;
  std::vector<double> swept_;  // unwrapped clockwise angle travelled since the reset
};

}  // namespace

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options) {
  auto robots =
      ResolveRobotCount("formation_circle", options, kDefaultRobots, kMinRobots, kMaxRobots);
  if (!robots.ok()) return robots.status();
  return std::unique_ptr<Scenario>(new FormationCircle(*robots));
}

}  // namespace ubsrl::sim::scenarios::formation_circle
