#include "server/tool/scenario_info.h"

namespace ubsrl::tool {

proto::ScenarioInfo ToProto(const sim::ScenarioSpec& spec) {
  proto::ScenarioInfo info;
  info.set_name(spec.name);
  info.set_summary(spec.summary);
  info.set_outcome_rules(spec.outcome_rules);
  info.set_robots(spec.num_robots);
  info.set_min_robots(spec.min_robots);
  info.set_max_robots(spec.max_robots);
  info.set_obs_dim(spec.obs_dim);
  info.set_state_dim(spec.state_dim);
  info.set_action_dim(spec.action_dim);
  info.set_max_steps(spec.max_steps);
  info.set_dt(spec.dt);
  info.set_cost_limit(spec.cost_limit);
  for (const sim::ObsBlock& b : spec.obs_layout) {
    proto::ObsBlock* block = info.add_obs_layout();
    block->set_name(b.name);
    block->set_offset(b.offset);
    block->set_size(b.size);
  }
  return info;
}

proto::EpisodeResult ToProto(const sim::EpisodeStats& stats, int episode, int num_robots) {
  proto::EpisodeResult r;
  r.set_episode(episode);
  r.set_seed(stats.seed);
  r.set_episode_return(stats.episode_return);
  r.set_episode_cost(stats.episode_cost);
  r.set_steps(stats.steps);
  r.set_outcome(sim::OutcomeName(stats.outcome));
  r.set_unsafe_step_fraction(stats.steps > 0 ? static_cast<double>(stats.unsafe_robot_steps) /
                                                   (static_cast<double>(stats.steps) * num_robots)
                                             : 0.0);
  if (stats.formation) {
    r.mutable_formation()->set_distance_error(stats.formation->distance);
    r.mutable_formation()->set_speed_error(stats.formation->speed);
    r.mutable_formation()->set_speed(stats.formation->mean_speed);
  }
  return r;
}

}  // namespace ubsrl::tool
