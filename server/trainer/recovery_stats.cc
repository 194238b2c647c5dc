#include "server/trainer/recovery_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/check.h"

namespace ubsrl::trainer {

RecoveryStats::RecoveryStats(int robots, double threshold, size_t reserve_spells)
    : threshold_(threshold), spell_start_(robots, -1), previous_(robots, 0.0f) {
  durations_.reserve(reserve_spells);
}

void RecoveryStats::BeginEpisode(std::span<const float> triggers) {
  UBSRL_CHECK(triggers.size() == spell_start_.size(), "one trigger per robot");
  if (in_episode_) EndEpisode();
  in_episode_ = true;
  step_ = 0;
  for (size_t i = 0; i < triggers.size(); ++i) {
    spell_start_[i] = -1;
    if (triggers[i] >= threshold_) {
      spell_start_[i] = 0;
      ++spells_;
    }
    previous_[i] = triggers[i];
  }
}

void RecoveryStats::Observe(std::span<const float> triggers) {
  UBSRL_CHECK(in_episode_ && triggers.size() == spell_start_.size(),
              "Observe() needs BeginEpisode() and one trigger per robot");
  ++step_;
  for (size_t i = 0; i < triggers.size(); ++i) {
    const bool was_in_danger = spell_start_[i] >= 0;
    if (was_in_danger) {
      ++danger_steps_;
      if (triggers[i] < previous_[i]) ++decreases_;
    }
    const bool in_danger = triggers[i] >= threshold_;
    if (was_in_danger && !in_danger) {
      durations_.push_back(step_ - spell_start_[i]);
      spell_start_[i] = -1;
    } else if (!was_in_danger && in_danger) {
      spell_start_[i] = step_;
      ++spells_;
    }
    previous_[i] = triggers[i];
  }
}

void RecoveryStats::EndEpisode() { in_episode_ = false; }

RecoverySummary RecoveryStats::Summarize() const {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  RecoverySummary s;
  s.spells = spells_;
  s.recovered = static_cast<int64_t>(durations_.size());
  s.danger_steps = danger_steps_;
  s.never_recovered_share =
      spells_ > 0 ? static_cast<double>(spells_ - s.recovered) / static_cast<double>(spells_)
                  : kNan;
  s.decrease_share = danger_steps_ > 0
                         ? static_cast<double>(decreases_) / static_cast<double>(danger_steps_)
                         : kNan;
  if (durations_.empty()) {
    s.mean = s.p95 = s.max = kNan;
    return s;
  }
  std::vector<int64_t> sorted = durations_;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0;
  for (int64_t n : sorted) sum += static_cast<double>(n);
  s.mean = sum / static_cast<double>(sorted.size());
  const size_t rank = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(sorted.size())));
  s.p95 = static_cast<double>(sorted[std::max<size_t>(rank, 1) - 1]);
  s.max = static_cast<double>(sorted.back());
  return s;
}

void RecoveryStats::Clear() {
  in_episode_ = false;
  step_ = 0;
  std::fill(spell_start_.begin(), spell_start_.end(), -1);
  durations_.clear();
  spells_ = danger_steps_ = decreases_ = 0;
}

}  // namespace ubsrl::trainer
