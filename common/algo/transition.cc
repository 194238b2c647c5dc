#include "common/algo/transition.h"

#include <algorithm>

#include "common/check.h"

namespace ubsrl::algo {

TransitionLayout::TransitionLayout(const EnvDims& d) : dims(d) {
  int o = 0;
  auto take = [&o](int n) {
    const int at = o;
    o += n;
    return at;
  };
  state = take(d.state);
  next_state = take(d.state);
  obs = take(d.robots * d.obs);
  next_obs = take(d.robots * d.obs);
  action = take(d.robots * d.action);
  reward = take(d.robots);
  cost = take(d.robots);
  trigger = take(d.robots);
  next_trigger = take(d.robots);
  done = take(1);
  tier = take(d.robots);
  width = o;
}

void PackTransition(const TransitionLayout& layout, const TransitionParts& p,
                    std::span<float> row) {
  const EnvDims& d = layout.dims;
  UBSRL_CHECK(static_cast<int>(row.size()) == layout.width, "row width");
  UBSRL_CHECK(static_cast<int>(p.state.size()) == d.state &&
                  static_cast<int>(p.obs.size()) == d.robots * d.obs &&
                  static_cast<int>(p.actions.size()) == d.robots * d.action &&
                  static_cast<int>(p.rewards.size()) == d.robots,
              "transition parts do not match the layout");
  auto put = [&row](int at, std::span<const float> v) {
    std::copy(v.begin(), v.end(), row.begin() + at);
  };
  put(layout.state, p.state);
  put(layout.next_state, p.next_state);
  put(layout.obs, p.obs);
  put(layout.next_obs, p.next_obs);
  put(layout.action, p.actions);
  put(layout.reward, p.rewards);
  put(layout.cost, p.costs);
  put(layout.trigger, p.triggers);
  put(layout.next_trigger, p.next_triggers);
  row[layout.done] = p.done ? 1.0f : 0.0f;
  for (int i = 0; i < d.robots; ++i) {
    row[layout.tier + i] = p.tiers[i] == Tier::kRecovery ? 1.0f : 0.0f;
  }
}

void AbsorbingEpisodeCosts(std::span<const double> robot_costs, std::span<const float> last_costs,
                           int steps_left, std::span<double> out) {
  UBSRL_CHECK(robot_costs.size() == last_costs.size() && out.size() == robot_costs.size() &&
                  steps_left >= 0,
              "AbsorbingEpisodeCosts: sizes differ or steps_left < 0");
  for (size_t i = 0; i < out.size(); ++i) out[i] = robot_costs[i] + steps_left * last_costs[i];
}

}  // namespace ubsrl::algo
