// The joint transition as one flat float row (what the replay stores hold and what actors
// will stream), and a batch of them as the columns of one matrix.
//
// Row layout, for I robots with local observation size O, global state size S and action
// size A per robot:
//   state s (S) | next state s' (S) | obs o_1..o_I (I*O) | next obs (I*O) | joint action
//   a_1..a_I (I*A) | rewards r_i (I) | costs c_i (I) | triggers e_i at s (I) | triggers at
//   s' (I) | done (1: terminal, not a timeout) | tier used per robot (I: 0 evolution,
//   1 recovery)
//
// A terminal state is absorbing: its cost signal repeats at every later step. Every cost
// estimate counts it so: UBSRL's Lyapunov critic, the cost critics of TD3-Lag, SAC-Lag and
// CVPO, PPO-Lag's and CPO's cost GAE (AbsorbingValue, discounted forever, at every done row:
// the row does not tell success from risk, so a soft cost paid at a success step repeats
// there too), and the episode costs that the multipliers see (AbsorbingEpisodeCosts, to the
// horizon, for risk endings only: after a success nothing more is paid). Counted once, a
// collision that ends the episode would be the cheapest way to keep the episode cost under
// the limit (docs/algorithm.md).
#ifndef UBSRL_COMMON_ALGO_TRANSITION_H_
#define UBSRL_COMMON_ALGO_TRANSITION_H_

#include <span>

#include "common/nn/eigen_types.h"

namespace ubsrl::algo {

struct EnvDims {
  int robots = 1;
  int obs = 0;     // per robot
  int state = 0;   // global
  int action = 2;  // per robot
};

enum class Tier : uint8_t { kEvolution = 0, kRecovery = 1 };

struct TransitionLayout {
  explicit TransitionLayout(const EnvDims& d);

  EnvDims dims;
  int state, next_state, obs, next_obs, action, reward, cost, trigger, next_trigger, done, tier;
  int width;
};

// Views into a batch: `data` is width x B, one transition per column; `weights` holds the
// importance-sampling weight of each column (all 1 for uniform sampling).
struct Batch {
  const TransitionLayout* layout;
  nn::ConstMatrixMap data;
  nn::ConstVectorMap weights;

  int size() const { return static_cast<int>(data.cols()); }
  auto Rows(int offset, int n) const { return data.middleRows(offset, n); }
  auto state() const { return Rows(layout->state, layout->dims.state); }
  auto next_state() const { return Rows(layout->next_state, layout->dims.state); }
  auto obs(int i) const { return Rows(layout->obs + i * layout->dims.obs, layout->dims.obs); }
  auto next_obs(int i) const {
    return Rows(layout->next_obs + i * layout->dims.obs, layout->dims.obs);
  }
  auto actions() const { return Rows(layout->action, layout->dims.robots * layout->dims.action); }
  auto action(int i) const {
    return Rows(layout->action + i * layout->dims.action, layout->dims.action);
  }
  auto reward(int i) const { return data.row(layout->reward + i); }
  auto cost(int i) const { return data.row(layout->cost + i); }
  auto trigger(int i) const { return data.row(layout->trigger + i); }
  auto next_trigger(int i) const { return data.row(layout->next_trigger + i); }
  auto done() const { return data.row(layout->done); }
  auto tier(int i) const { return data.row(layout->tier + i); }
};

// Writes one transition into `row` (layout.width floats). Spans are the env's buffers.
struct TransitionParts {
  std::span<const float> state, next_state, obs, next_obs, actions, rewards, costs, triggers,
      next_triggers;
  bool done = false;
  std::span<const Tier> tiers;
};
void PackTransition(const TransitionLayout& layout, const TransitionParts& parts,
                    std::span<float> row);

// The discounted sum of `signal` repeated forever: signal / (1 - gamma), gamma in [0, 1).
inline float AbsorbingValue(float signal, float gamma) { return signal / (1.0f - gamma); }

// The episode costs the learners see: out[i] = robot_costs[i] + steps_left * last_costs[i],
// with `last_costs` the costs of the episode's last step and `steps_left` the steps of the
// horizon it left unused if it ended in risk (0 at a success or timeout). Sizes must
// match (CHECKed); `out` may alias `robot_costs`. No allocation.
void AbsorbingEpisodeCosts(std::span<const double> robot_costs, std::span<const float> last_costs,
                           int steps_left, std::span<double> out);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_TRANSITION_H_
