// `ubsrl eval`: deterministic episodes (no exploration noise) of the policy checkpointed by a
// training run, with the same per-episode lines, summary and pictures as `ubsrl sim`, plus
// the share of robot-steps each tier acted, and on request a per-step CSV trace.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_format.h"
#include "common/algo/algorithm.h"
#include "server/tool/commands.h"
#include "server/tool/episode_report.h"
#include "server/tool/heldout_eval.h"
#include "server/trainer/csv_log.h"
#include "sim/rollout.h"
#include "ubsrl/scenario.pb.h"

namespace ubsrl::tool {
namespace {

// Value bias of the reward critic (`--critic`): per robot, Q_i^1(s_t, a_t) (in reward
// units) against the discounted return G_t = sum_k gamma^k r_{i,t+k} that followed,
// over the episodes `eval` plays. An episode cut at the horizon truncates G_t, so there only
// steps with at least `tail` steps left count (gamma^tail of the value is missing there at
// most: 0.99^200 = 13%).
class CriticCalibration {
 public:
  CriticCalibration(const algo::Algorithm& algorithm, int max_steps)
      : gamma_(algorithm.config().gamma()),
        max_steps_(max_steps),
        tail_(std::min(200, max_steps / 2)),
        steps_(algorithm.dims().robots) {}

  // Robot i's critic value (in reward units) at the step about to be taken.
  void RecordValue(int robot, double q) { steps_[robot].q.push_back(q); }

  void AfterStep(const sim::Scenario& scenario) {
    for (size_t i = 0; i < steps_.size(); ++i) steps_[i].r.push_back(scenario.rewards()[i]);
    if (scenario.done()) EndEpisode(scenario.steps() >= max_steps_);
  }

  void Fill(proto::EvalDetails* details) const {
    details->set_critic_gamma(gamma_);
    for (size_t i = 0; i < steps_.size(); ++i) {
      const Robot& r = steps_[i];
      const double n = static_cast<double>(std::max<int64_t>(r.count, 1));
      proto::CriticBias* b = details->add_critic();
      b->set_robot(static_cast<int>(i));
      b->set_mean_q(r.q_sum / n);
      b->set_mean_return(r.g_sum / n);
      b->set_bias((r.q_sum - r.g_sum) / n);
      b->set_mean_abs_error(r.abs_sum / n);
      b->set_steps(r.count);
    }
  }

  void Print() const {
    std::printf(
        "reward critic Q_i^1(s, a) against the discounted return that followed "
        "(gamma %g):\n",
        gamma_);
    for (size_t i = 0; i < steps_.size(); ++i) {
      const Robot& r = steps_[i];
      const double n = static_cast<double>(std::max<int64_t>(r.count, 1));
      std::printf(
          "  robot %d: mean Q %.3f, mean return %.3f, bias %+.3f, mean |error| %.3f "
          "(%lld steps)\n",
          static_cast<int>(i), r.q_sum / n, r.g_sum / n, (r.q_sum - r.g_sum) / n, r.abs_sum / n,
          static_cast<long long>(r.count));
    }
  }

 private:
  struct Robot {
    std::vector<double> q, r;  // this episode, per step
    double q_sum = 0, g_sum = 0, abs_sum = 0;
    int64_t count = 0;
  };

  // A risk or success end is terminal (G is exact); a horizon end truncates it.
  void EndEpisode(bool truncated) {
    for (Robot& r : steps_) {
      double g = 0;
      for (int t = static_cast<int>(r.r.size()) - 1; t >= 0; --t) {
        g = r.r[t] + gamma_ * g;
        if (truncated && t > max_steps_ - tail_) continue;
        r.q_sum += r.q[t];
        r.g_sum += g;
        r.abs_sum += std::abs(r.q[t] - g);
        ++r.count;
      }
      r.q.clear();
      r.r.clear();
    }
  }

  double gamma_;
  int max_steps_, tail_;
  std::vector<Robot> steps_;  // per robot
};

// `--trace FILE.csv`: one row per robot and step, written once the step is taken:
//   step, seed, robot, x, y, yaw, vx, vy, trigger, tier, a0..a{A-1}, q, lyapunov, reward, cost
// with the pose, trigger, tier and action of the state the robot acted in, Q_i^1 and L_i of
// that joint action (lyapunov is nan without a recovery tier; q in reward units), and the reward
// and cost the step gave. For reading a policy's failure state by state (where it stops, which tier
// acts, what each critic says there).
class StepTrace {
 public:
  static absl::StatusOr<std::unique_ptr<StepTrace>> Open(const std::string& path,
                                                         const algo::EnvDims& dims) {
    std::vector<std::string> columns = {"step", "seed", "robot", "x",       "y",
                                        "yaw",  "vx",   "vy",    "trigger", "tier"};
    for (int k = 0; k < dims.action; ++k) columns.push_back(absl::StrFormat("a%d", k));
    for (const char* c : {"q", "lyapunov", "reward", "cost"}) columns.push_back(c);
    auto log = trainer::CsvLog::Open(path, columns, /*resume=*/false, 0);
    if (!log.ok()) return log.status();
    return std::unique_ptr<StepTrace>(new StepTrace(std::move(*log), dims));
  }

  void BeginEpisode(uint64_t seed) { seed_ = seed; }

  // Before the step: robot i's state, tier and action, and the critics' values of the joint
  // action (q in reward units).
  void Record(int robot, const sim::Scenario& scenario, algo::Tier tier,
              std::span<const float> actions, double q, std::optional<float> lyapunov) {
    Pending& p = pending_[robot];
    p.step = scenario.steps();
    p.pose = scenario.robot_pose(robot);
    p.trigger = scenario.triggers()[robot];
    p.tier = tier;
    p.action.assign(actions.begin() + robot * dims_.action,
                    actions.begin() + (robot + 1) * dims_.action);
    p.q = static_cast<float>(q);
    p.lyapunov = lyapunov.value_or(std::numeric_limits<float>::quiet_NaN());
  }

  // After the step: one row per robot with the step's reward and cost.
  absl::Status AfterStep(const sim::Scenario& scenario) {
    for (int i = 0; i < dims_.robots; ++i) {
      const Pending& p = pending_[i];
      log_->Int(p.step).Int(static_cast<int64_t>(seed_)).Int(i);
      log_->Num(p.pose.position.x).Num(p.pose.position.y).Num(p.pose.yaw);
      log_->Num(p.pose.velocity.x).Num(p.pose.velocity.y).Num(p.trigger);
      log_->Str(p.tier == algo::Tier::kRecovery ? "recovery" : "evolution");
      for (float a : p.action) log_->Num(a);
      log_->Num(p.q).Num(p.lyapunov).Num(scenario.rewards()[i]).Num(scenario.costs()[i]);
      if (absl::Status s = log_->End(); !s.ok()) return s;
    }
    return absl::OkStatus();
  }

 private:
  struct Pending {
    int64_t step = 0;
    sim::RobotPose pose;
    float trigger = 0;
    algo::Tier tier = algo::Tier::kEvolution;
    std::vector<float> action;
    float q = 0, lyapunov = 0;
  };
  StepTrace(std::unique_ptr<trainer::CsvLog> log, const algo::EnvDims& dims)
      : log_(std::move(log)), dims_(dims), pending_(dims.robots) {}

  std::unique_ptr<trainer::CsvLog> log_;
  algo::EnvDims dims_;
  uint64_t seed_ = 0;
  std::vector<Pending> pending_;  // per robot
};

// The critic calibration and the trace of `ubsrl eval --critic/--trace` as one observer of
// the learned policy's steps: before each step, the algorithm's critic value of the joint
// action (divided by reward_scale: in reward units) for the calibration, and with a trace
// every robot's state, tier, action, Q and L. Without `critics` (another robot count than
// training's: the critics' global state does not fit) the trace's Q and L are NaN.
class CriticAndTrace final : public StepObserver {
 public:
  CriticAndTrace(algo::Algorithm& algorithm, bool critics, CriticCalibration* calibration,
                 StepTrace* trace)
      : algorithm_(algorithm),
        critics_(critics),
        reward_scale_(algorithm.config().reward_scale()),
        calibration_(calibration),
        trace_(trace) {}
  void BeginEpisode(uint64_t seed) override {
    if (trace_ != nullptr) trace_->BeginEpisode(seed);
  }
  void BeforeStep(const sim::Scenario& scenario, std::span<const float> actions,
                  std::span<const algo::Tier> tiers) override {
    for (int i = 0; i < static_cast<int>(tiers.size()); ++i) {
      if (!critics_) {
        if (trace_ != nullptr)
          trace_->Record(i, scenario, tiers[i], actions, std::numeric_limits<double>::quiet_NaN(),
                         std::nullopt);
        continue;
      }
      const double q = algorithm_.CriticValue(i, scenario.state(), actions) / reward_scale_;
      if (calibration_ != nullptr) calibration_->RecordValue(i, q);
      if (trace_ != nullptr) {
        trace_->Record(i, scenario, tiers[i], actions, q,
                       algorithm_.LyapunovValue(i, scenario.state(), actions));
      }
    }
  }
  void AfterStep(const sim::Scenario& scenario) override {
    if (calibration_ != nullptr) calibration_->AfterStep(scenario);
    if (trace_ != nullptr && trace_status_.ok()) trace_status_ = trace_->AfterStep(scenario);
  }
  // The first write error of the trace, if any.
  const absl::Status& trace_status() const { return trace_status_; }

 private:
  algo::Algorithm& algorithm_;
  bool critics_;
  double reward_scale_;
  CriticCalibration* calibration_;
  StepTrace* trace_;
  absl::Status trace_status_;
};

struct EvalOptions {
  std::string run;
  int episodes = 10;
  uint64_t seed = 1;
  int robots = 0;  // 0: the training's
  std::string render, trace;
  bool json = false, best = false, critic = false;
};

int RunEval(const EvalOptions& o) {
  if (!o.render.empty() && !CanWriteFile(o.render)) {
    PrintError("--render: cannot write '" + o.render + "'");
    return kExitUsage;
  }
  if (!o.trace.empty() && !CanWriteFile(o.trace)) {
    PrintError("--trace: cannot write '" + o.trace + "'");
    return kExitUsage;
  }
  auto run = LoadRunPolicy(o.run, o.best, o.robots);
  if (!run.ok()) {
    PrintError(std::string(run.status().message()));
    return kExitUsage;
  }
  if (o.critic && !run->critics_fit()) {
    PrintError(absl::StrFormat(
        "--critic needs the %d robots the run trained with: its critics take their global state",
        run->trained_robots()));
    return kExitUsage;
  }
  const proto::Checkpoint& checkpoint = run->checkpoint;
  const proto::TrainConfig& config = checkpoint.config();
  algo::Algorithm& algorithm = *run->loaded.algorithm;
  sim::Scenario& scenario = run->scenario();
  const sim::ScenarioSpec& spec = scenario.spec();
  std::optional<CriticCalibration> calibration;
  if (o.critic) calibration.emplace(algorithm, spec.max_steps);
  std::unique_ptr<StepTrace> trace;
  if (!o.trace.empty()) {
    auto opened = StepTrace::Open(o.trace, run->acting->dims());
    if (!opened.ok()) {
      PrintError("--trace: " + std::string(opened.status().message()));
      return kExitUsage;
    }
    trace = std::move(*opened);
  }
  std::optional<CriticAndTrace> observer;
  if (calibration || trace)
    observer.emplace(algorithm, run->critics_fit(), calibration ? &*calibration : nullptr,
                     trace.get());
  LearnedPolicy policy(algorithm, run->acting.get(), observer ? &*observer : nullptr);
  const bool has_recovery_tier = algorithm.uses_unsafe_store();
  proto::SimSummary summary = RunSummaryHeader(*run, o.seed);
  if (!o.json) {
    const std::string robots =
        run->critics_fit()
            ? absl::StrFormat("%d robot(s)", spec.num_robots)
            : absl::StrFormat("%d robots (trained with %d: robot i acts as trained robot i mod %d)",
                              spec.num_robots, run->trained_robots(), run->trained_robots());
    std::printf(
        "%s on %s, %s, %s at env step %lld, seeds %llu..%llu\n", config.algorithm().algo().c_str(),
        spec.name.c_str(), robots.c_str(), o.best ? "best safe policy" : "checkpoint",
        static_cast<long long>(checkpoint.env_steps()), static_cast<unsigned long long>(o.seed),
        static_cast<unsigned long long>(o.seed + o.episodes - 1));
  }
  const std::string title =
      absl::StrFormat("%s, %s after %lld env steps (deterministic)", spec.name,
                      config.algorithm().algo(), static_cast<long long>(checkpoint.env_steps()));
  if (absl::Status s =
          RunEpisodes(scenario, policy, o.seed, o.episodes, o.render, title, o.json, &summary);
      !s.ok()) {
    PrintError("--render: " + std::string(s.message()));
    return kExitFailure;
  }
  if (observer && !observer->trace_status().ok()) {
    PrintError("--trace: " + std::string(observer->trace_status().message()));
    return kExitFailure;
  }
  if (o.json) {
    FillEvalDetails(*run, policy, &summary);
    if (calibration) calibration->Fill(summary.mutable_eval());
    PrintJson(summary);
    return kExitOk;
  }
  PrintRunReport(summary, o.render);
  if (has_recovery_tier) {
    std::printf("recovery tier acted in %.1f%% of robot-steps\n", 100 * policy.recovery_share());
  }
  if (calibration) calibration->Print();
  return kExitOk;
}

}  // namespace

void AddEvalCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* c = app.add_subcommand(
      "eval", "deterministic episodes (no exploration noise) of a trained run's policy");
  c->add_option("--run", o->run, "a run directory written by `ubsrl train`")->required();
  c->add_option("--episodes", o->episodes, "number of episodes")->check(CLI::Range(1, 100000));
  c->add_option("--seed", o->seed, "seed of the first episode (episode k uses seed + k)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--robots", o->robots,
                "robots in the scenario (default: the training's; robot i then acts with "
                "trained robot i mod the training's count)")
      ->check(CLI::Range(1, 64));
  c->add_flag("--best", o->best, "the best safe evaluation's policy (best.pb), not the last");
  c->add_option("--render", o->render, "draw the first episodes into this SVG file");
  c->add_flag("--json", o->json, "print the results as JSON instead of text");
  c->add_flag("--critic", o->critic,
              "per robot, critic Q_i^1(s, a) against the return that followed");
  c->add_option("--trace", o->trace,
                "write every robot-step (pose, tier, action, Q, L, ...) as CSV");
  c->callback([o, exit_code] { *exit_code = RunEval(*o); });
}

}  // namespace ubsrl::tool
