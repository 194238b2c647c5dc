// The empirical UUB figures of an evaluation (docs/design.md §4), from env signals only.
//
// Per robot, a danger spell starts at the first state whose trigger e_i >= m and ends at the
// first later state with e_i < m; its recovery time N is the number of env steps in between
// (paper Def. 1/2: the steps the recovery actor is in charge). A spell still open when the
// episode ends is "never recovered". Alongside, the share of in-danger robot-steps after which
// the trigger went down: the env-side counterpart of the Lyapunov decrease condition (the
// learned L itself is internal to the algorithm).
// Not thread-safe. Allocation only when more spells end than were reserved.
#ifndef UBSRL_SERVER_TRAINER_RECOVERY_STATS_H_
#define UBSRL_SERVER_TRAINER_RECOVERY_STATS_H_

#include <cstdint>
#include <span>
#include <vector>

namespace ubsrl::trainer {

struct RecoverySummary {
  int64_t spells = 0;     // danger spells begun
  int64_t recovered = 0;  // of which ended before their episode did
  // Over the recovered spells' N; NaN when none recovered. p95 is the nearest-rank quantile.
  double mean = 0.0, p95 = 0.0, max = 0.0;
  double never_recovered_share = 0.0;  // (spells - recovered) / spells; NaN without spells
  int64_t danger_steps = 0;            // robot-steps taken from a state with e_i >= m
  double decrease_share = 0.0;         // of those, the share with e_i(t+1) < e_i(t); NaN if 0
};

class RecoveryStats {
 public:
  // `threshold` is m of the trigger rule; `reserve_spells` pre-sizes the duration list.
  RecoveryStats(int robots, double threshold, size_t reserve_spells = 1024);

  // The triggers of the state after Reset(); ends any episode still open first.
  void BeginEpisode(std::span<const float> triggers);
  // The triggers of the state after each Step().
  void Observe(std::span<const float> triggers);
  // Closes the episode: its open spells count as never recovered.
  void EndEpisode();

  RecoverySummary Summarize() const;  // O(n log n) in the recovered spells
  void Clear();

 private:
  double threshold_;
  bool in_episode_ = false;
  int64_t step_ = 0;
  std::vector<int64_t> spell_start_;  // per robot; -1 when not in danger
  std::vector<float> previous_;       // per robot: the last trigger seen
  std::vector<int64_t> durations_;    // N of every recovered spell
  int64_t spells_ = 0;
  int64_t danger_steps_ = 0, decreases_ = 0;
};

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_RECOVERY_STATS_H_
