#include "server/trainer/recovery_stats.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

namespace ubsrl::trainer {
namespace {

// Feeds one robot's trigger sequence (element 0 is the state after Reset()) as one episode.
void Episode(RecoveryStats& stats, const std::vector<float>& triggers) {
  stats.BeginEpisode(std::span<const float>(&triggers[0], 1));
  for (size_t t = 1; t < triggers.size(); ++t) {
    stats.Observe(std::span<const float>(&triggers[t], 1));
  }
  stats.EndEpisode();
}

TEST_CASE("Recovery time counts steps from e >= m to e < m", "[trainer][recovery]") {
  RecoveryStats stats(1, 0.5);
  // In danger at t = 2 (0.5 counts: e >= m), safe again at t = 5: N = 3.
  Episode(stats, {0.0f, 0.2f, 0.5f, 0.9f, 0.7f, 0.1f, 0.0f});
  const RecoverySummary s = stats.Summarize();
  CHECK(s.spells == 1);
  CHECK(s.recovered == 1);
  CHECK(s.mean == 3.0);
  CHECK(s.p95 == 3.0);
  CHECK(s.max == 3.0);
  CHECK(s.never_recovered_share == 0.0);
  // Danger steps taken from t = 2, 3, 4; the trigger fell after t = 3 and t = 4.
  CHECK(s.danger_steps == 3);
  CHECK(s.decrease_share == Approx(2.0 / 3.0));
}

TEST_CASE("Open spells at the episode end are never recovered", "[trainer][recovery]") {
  RecoveryStats stats(1, 0.5);
  Episode(stats, {0.9f, 0.3f});              // danger from Reset(), N = 1
  Episode(stats, {0.0f, 0.6f, 0.6f, 0.7f});  // still in danger when the episode ends
  Episode(stats, {0.0f, 0.6f, 0.0f, 0.8f, 0.8f, 0.8f, 0.4f});  // N = 1, then N = 3
  const RecoverySummary s = stats.Summarize();
  CHECK(s.spells == 4);
  CHECK(s.recovered == 3);
  CHECK(s.never_recovered_share == Approx(0.25));
  CHECK(s.mean == Approx(5.0 / 3.0));
  CHECK(s.p95 == 3.0);  // nearest rank: ceil(0.95 * 3) = 3rd of {1, 1, 3}
  CHECK(s.max == 3.0);
  // Danger steps: t = 0 (fell); t = 1, 2 (rose or held); t = 1 (fell), 3, 4 (held), 5 (fell).
  CHECK(s.danger_steps == 7);
  CHECK(s.decrease_share == Approx(3.0 / 7.0));
}

TEST_CASE("Robots are tracked separately", "[trainer][recovery]") {
  RecoveryStats stats(2, 1.0);
  const std::vector<float> t0 = {0.0f, 1.0f}, t1 = {1.0f, 1.0f}, t2 = {0.0f, 0.5f};
  stats.BeginEpisode(t0);
  stats.Observe(t1);
  stats.Observe(t2);
  stats.EndEpisode();
  const RecoverySummary s = stats.Summarize();
  CHECK(s.spells == 2);
  CHECK(s.recovered == 2);
  CHECK(s.mean == Approx(1.5));  // robot 0: N = 1, robot 1: N = 2
  CHECK(s.max == 2.0);
  // Robot 0 from t = 1 (fell), robot 1 from t = 0 (held) and t = 1 (fell).
  CHECK(s.danger_steps == 3);
  CHECK(s.decrease_share == Approx(2.0 / 3.0));
}

TEST_CASE("Without spells the figures are NaN, and Clear() forgets", "[trainer][recovery]") {
  RecoveryStats stats(1, 0.5);
  Episode(stats, {0.0f, 0.1f, 0.4f});
  RecoverySummary s = stats.Summarize();
  CHECK(s.spells == 0);
  CHECK(std::isnan(s.mean));
  CHECK(std::isnan(s.p95));
  CHECK(std::isnan(s.never_recovered_share));
  CHECK(std::isnan(s.decrease_share));
  Episode(stats, {0.9f, 0.1f});
  CHECK(stats.Summarize().recovered == 1);
  stats.Clear();
  s = stats.Summarize();
  CHECK(s.spells == 0);
  CHECK(s.recovered == 0);
  CHECK(std::isnan(s.mean));
  CHECK(s.danger_steps == 0);
}

}  // namespace
}  // namespace ubsrl::trainer
