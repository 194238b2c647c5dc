#include "server/learner/batch_validation.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace ubsrl::learner {
namespace {

constexpr const char* kExperiment = "exp-1";
constexpr uint64_t kEpoch = 7;

// Robots 2, obs 3, state 4, action 2: 35 floats a row. The columns the refusals name:
//   action 20..23 | reward 24, 25 | cost 26, 27 | trigger 28, 29 | next trigger 30, 31 |
//   done 32 | tier 33, 34
algo::TransitionLayout Layout() {
  return algo::TransitionLayout({.robots = 2, .obs = 3, .state = 4, .action = 2});
}

BatchLimits Limits() { return {.max_transitions = 8}; }

// Row r of a valid batch, packed the way actors pack theirs; values sit on the edges of their
// domains (actions -1 and 1, cost 0, triggers 0 and 1, recovery tier).
std::vector<float> Row(const algo::TransitionLayout& layout, int r) {
  const float f = static_cast<float>(r);
  const std::vector<float> state = {f, -f, 0.5f, 100.0f};
  const std::vector<float> next_state = {f + 1, -f - 1, 0.25f, -100.0f};
  const std::vector<float> obs = {1, 2, 3, 4, 5, f};
  const std::vector<float> next_obs = {6, 5, 4, 3, 2, -f};
  const std::vector<float> actions = {-1.0f, 1.0f, 0.0f, 0.5f};
  const std::vector<float> rewards = {-3.5f, 12.0f};  // rewards have no domain
  const std::vector<float> costs = {0.0f, 0.25f};
  const std::vector<float> triggers = {0.0f, 1.0f};
  const std::vector<float> next_triggers = {1.0f, 0.0f};
  const std::vector<algo::Tier> tiers = {
      algo::Tier::kEvolution, r % 2 == 0 ? algo::Tier::kRecovery : algo::Tier::kEvolution};
  std::vector<float> row(layout.width);
  algo::PackTransition(layout,
                       {.state = state,
                        .next_state = next_state,
                        .obs = obs,
                        .next_obs = next_obs,
                        .actions = actions,
                        .rewards = rewards,
                        .costs = costs,
                        .triggers = triggers,
                        .next_triggers = next_triggers,
                        .done = r % 2 == 1,
                        .tiers = tiers},
                       row);
  return row;
}

v1::TransitionBatch Batch(int count) {
  const algo::TransitionLayout layout = Layout();
  v1::TransitionBatch b;
  b.set_experiment_id(kExperiment);
  b.set_stream_epoch(kEpoch);
  b.set_sequence(3);
  b.set_policy_version(11);
  b.set_width(layout.width);
  b.set_count(count);
  std::string rows;
  for (int r = 0; r < count; ++r) {
    const std::vector<float> row = Row(layout, r);
    rows.append(reinterpret_cast<const char*>(row.data()), row.size() * sizeof(float));
  }
  b.set_rows(rows);
  return b;
}

// A valid batch of two rows, two priorities and one episode end.
v1::TransitionBatch Good() {
  v1::TransitionBatch b = Batch(2);
  b.add_priorities(0.0f);
  b.add_priorities(2.5f);
  v1::EpisodeEnd* ep = b.add_episodes();
  ep->set_episode_return(-12.5);
  ep->set_episode_cost(0.25);
  ep->set_steps(40);
  ep->set_outcome("risk");
  ep->add_robot_costs(0.0);
  ep->add_robot_costs(0.25);
  return b;
}

void SetValue(v1::TransitionBatch& b, int row, int column, float v) {
  std::string* rows = b.mutable_rows();
  const size_t k = static_cast<size_t>(row) * Layout().width + column;
  std::memcpy(rows->data() + k * sizeof(float), &v, sizeof(float));
}

absl::Status Validate(const v1::TransitionBatch& b, BatchLimits limits = Limits()) {
  return ValidateBatch(b, kExperiment, kEpoch, Layout(), limits);
}

// The refusal's code, its whole message, and the reason the counters file it under.
void CheckRefused(const absl::Status& s, absl::StatusCode code, const std::string& reason,
                  const std::string& message) {
  CHECK(s.code() == code);
  CHECK(std::string(s.message()) == message);
  CHECK(RefusalReason(s) == reason);
}

TEST_CASE("The test layout has the columns the refusals name", "[learner][validation]") {
  const algo::TransitionLayout l = Layout();
  CHECK(l.width == 35);
  CHECK(l.action == 20);
  CHECK(l.cost == 26);
  CHECK(l.trigger == 28);
  CHECK(l.next_trigger == 30);
  CHECK(l.done == 32);
  CHECK(l.tier == 33);
}

TEST_CASE("ValidateBatch accepts a batch packed by PackTransition", "[learner][validation]") {
  CHECK(Validate(Good()).ok());
  CHECK(Validate(Batch(1)).ok());
  CHECK(Validate(Batch(8)).ok());  // count == max
  v1::TransitionBatch no_priorities = Good();
  no_priorities.clear_priorities();
  CHECK(Validate(no_priorities).ok());
  for (const char* outcome : {"success", "timeout"}) {
    v1::TransitionBatch b = Good();
    b.mutable_episodes(0)->set_outcome(outcome);
    INFO(outcome);
    CHECK(Validate(b).ok());
  }
}

TEST_CASE("ValidateBatch refuses another experiment's batch", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  b.set_experiment_id("exp-2");
  CheckRefused(Validate(b), absl::StatusCode::kFailedPrecondition, "experiment",
               "experiment: batch 3 is for experiment 'exp-2', this learner runs 'exp-1'");
}

TEST_CASE("ValidateBatch refuses another stream epoch", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  b.set_stream_epoch(8);
  CheckRefused(Validate(b), absl::StatusCode::kFailedPrecondition, "epoch",
               "epoch: batch 3 has stream_epoch 8, the stream's hello said 7");
}

TEST_CASE("ValidateBatch refuses another width", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  b.set_width(34);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "shape",
               "shape: batch 3 has width 34; this experiment's transitions are 35 floats");
}

TEST_CASE("ValidateBatch refuses a count of 0 or above the limit", "[learner][validation]") {
  v1::TransitionBatch empty = Batch(1);
  empty.set_count(0);
  empty.clear_rows();
  CheckRefused(Validate(empty), absl::StatusCode::kInvalidArgument, "shape",
               "shape: batch 3 has count 0; must be in [1, 8]");
  CheckRefused(Validate(Batch(9)), absl::StatusCode::kInvalidArgument, "shape",
               "shape: batch 3 has count 9; must be in [1, 8]");
}

TEST_CASE("ValidateBatch refuses rows of the wrong byte size", "[learner][validation]") {
  v1::TransitionBatch short_rows = Good();
  short_rows.mutable_rows()->resize(2 * 35 * 4 - 4);
  CheckRefused(Validate(short_rows), absl::StatusCode::kInvalidArgument, "shape",
               "shape: batch 3 has 276 bytes of rows; 2 x 35 floats are 280 bytes");
  v1::TransitionBatch long_rows = Good();
  long_rows.mutable_rows()->append("\0", 1);
  CheckRefused(Validate(long_rows), absl::StatusCode::kInvalidArgument, "shape",
               "shape: batch 3 has 281 bytes of rows; 2 x 35 floats are 280 bytes");
}

TEST_CASE("ValidateBatch refuses priorities of the wrong count", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  b.clear_priorities();
  b.add_priorities(1.0f);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "shape",
               "shape: batch 3 has 1 priorities for 2 transitions");
  b.add_priorities(1.0f);
  b.add_priorities(1.0f);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "shape",
               "shape: batch 3 has 3 priorities for 2 transitions");
}

TEST_CASE("ValidateBatch refuses NaN and infinity, naming row and column",
          "[learner][validation]") {
  v1::TransitionBatch nan = Good();
  SetValue(nan, 1, 5, std::numeric_limits<float>::quiet_NaN());  // next state, in no domain
  CheckRefused(Validate(nan), absl::StatusCode::kInvalidArgument, "non_finite",
               "non_finite: batch 3 row 1 column 5 is nan");
  v1::TransitionBatch inf = Good();
  SetValue(inf, 0, 24, std::numeric_limits<float>::infinity());  // a reward
  CheckRefused(Validate(inf), absl::StatusCode::kInvalidArgument, "non_finite",
               "non_finite: batch 3 row 0 column 24 is inf");
  v1::TransitionBatch cost = Good();
  SetValue(cost, 1, 27, std::numeric_limits<float>::infinity());  // inside the cost domain
  CheckRefused(Validate(cost), absl::StatusCode::kInvalidArgument, "non_finite",
               "non_finite: batch 3 row 1 column 27 is inf");
}

TEST_CASE("ValidateBatch finds one NaN anywhere in a 256-row batch", "[learner][validation]") {
  const BatchLimits limits;  // 4096 rows
  REQUIRE(Validate(Batch(256), limits).ok());
  const int cells[][2] = {{0, 0}, {0, 34}, {17, 3}, {128, 20}, {200, 32}, {255, 0}, {255, 34}};
  for (const auto& [row, column] : cells) {
    v1::TransitionBatch b = Batch(256);
    SetValue(b, row, column, std::numeric_limits<float>::quiet_NaN());
    const absl::Status s = Validate(b, limits);
    INFO("row " << row << " column " << column);
    CheckRefused(s, absl::StatusCode::kInvalidArgument, "non_finite",
                 "non_finite: batch 3 row " + std::to_string(row) + " column " +
                     std::to_string(column) + " is nan");
  }
}

TEST_CASE("ValidateBatch refuses an action outside [-1, 1]", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  SetValue(b, 0, 21, 1.5f);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 row 0: action 1.5 at column 21 is outside [-1, 1]");
  v1::TransitionBatch low = Good();
  SetValue(low, 1, 23, -1.01f);
  CheckRefused(Validate(low), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 row 1: action -1.01 at column 23 is outside [-1, 1]");
}

TEST_CASE("ValidateBatch refuses a negative cost", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  SetValue(b, 1, 27, -1.0f);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 row 1: cost -1 at column 27 is outside [0, inf]");
}

TEST_CASE("ValidateBatch refuses a trigger outside [0, 1]", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  SetValue(b, 0, 28, 2.0f);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 row 0: trigger 2 at column 28 is outside [0, 1]");
  v1::TransitionBatch next = Good();
  SetValue(next, 0, 31, -0.5f);
  CheckRefused(Validate(next), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 row 0: next trigger -0.5 at column 31 is outside [0, 1]");
}

TEST_CASE("ValidateBatch refuses a done that is not 0 or 1", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  SetValue(b, 1, 32, 0.5f);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 row 1: done is 0.5, not 0 or 1");
}

TEST_CASE("ValidateBatch refuses a tier that is not 0 or 1", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  SetValue(b, 0, 34, 2.0f);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 row 0: tier 2 at column 34 is outside [0, 1]");
  v1::TransitionBatch half = Good();
  SetValue(half, 1, 34, 0.5f);
  CheckRefused(Validate(half), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 row 1: tier of robot 1 is 0.5, not 0 or 1");
}

TEST_CASE("ValidateBatch refuses a negative or non-finite priority", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  b.set_priorities(1, -0.5f);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "domain",
               "domain: batch 3 priority 1 is -0.5; must be finite and >= 0");
  b.set_priorities(0, std::numeric_limits<float>::quiet_NaN());
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "non_finite",
               "non_finite: batch 3 priority 0 is nan; must be finite and >= 0");
}

TEST_CASE("ValidateBatch refuses an episode end with the wrong robot costs",
          "[learner][validation]") {
  v1::TransitionBatch b = Good();
  b.mutable_episodes(0)->add_robot_costs(0.0);
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "episode",
               "episode: batch 3 episode 0: needs 2 robot costs, a finite return and cost, "
               "steps >= 1 and an outcome of success, risk or timeout; got 3 costs, return "
               "-12.5, cost 0.25, 40 steps, 'risk'");
  v1::TransitionBatch negative = Good();
  negative.mutable_episodes(0)->set_robot_costs(1, -2.0);
  CheckRefused(Validate(negative), absl::StatusCode::kInvalidArgument, "episode",
               "episode: batch 3 episode 0: robot cost -2");
}

TEST_CASE("ValidateBatch refuses an episode end with a non-finite return",
          "[learner][validation]") {
  v1::TransitionBatch b = Good();
  b.mutable_episodes(0)->set_episode_return(std::numeric_limits<double>::infinity());
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "episode",
               "episode: batch 3 episode 0: needs 2 robot costs, a finite return and cost, "
               "steps >= 1 and an outcome of success, risk or timeout; got 2 costs, return "
               "inf, cost 0.25, 40 steps, 'risk'");
}

TEST_CASE("ValidateBatch refuses an episode end with an unknown outcome", "[learner][validation]") {
  v1::TransitionBatch b = Good();
  b.mutable_episodes(0)->set_outcome("crash");
  CheckRefused(Validate(b), absl::StatusCode::kInvalidArgument, "episode",
               "episode: batch 3 episode 0: needs 2 robot costs, a finite return and cost, "
               "steps >= 1 and an outcome of success, risk or timeout; got 2 costs, return "
               "-12.5, cost 0.25, 40 steps, 'crash'");
}

TEST_CASE("ValidateBatch refuses an episode end outside its batch's rows or out of order",
          "[learner][validation]") {
  v1::TransitionBatch past = Good();
  past.mutable_episodes(0)->set_row(2);  // the batch has rows 0 and 1
  CheckRefused(Validate(past), absl::StatusCode::kInvalidArgument, "episode",
               "episode: batch 3 episode 0 ends at row 2; must be in [0, 2)"
               " (the batch's rows, not before the previous episode's end)");
  v1::TransitionBatch negative = Good();
  negative.mutable_episodes(0)->set_row(-1);
  CheckRefused(Validate(negative), absl::StatusCode::kInvalidArgument, "episode",
               "episode: batch 3 episode 0 ends at row -1; must be in [0, 2)"
               " (the batch's rows, not before the previous episode's end)");
  v1::TransitionBatch order = Good();
  order.mutable_episodes(0)->set_row(1);
  *order.add_episodes() = order.episodes(0);
  REQUIRE(Validate(order).ok());  // two ends at one row: not decreasing
  order.mutable_episodes(1)->set_row(0);
  CheckRefused(Validate(order), absl::StatusCode::kInvalidArgument, "episode",
               "episode: batch 3 episode 1 ends at row 0; must be in [1, 2)"
               " (the batch's rows, not before the previous episode's end)");
}

v1::Hello GoodHello() {
  v1::Hello h;
  h.set_actor_id("actor-1.a_B");
  h.set_host("node-3");
  h.set_envs(16);
  h.set_build_version("ubsrl 0.1.0");
  h.set_stream_epoch(kEpoch);
  return h;
}

TEST_CASE("ValidateHello accepts a good hello and the edges of its ranges",
          "[learner][validation]") {
  CHECK(ValidateHello(GoodHello()).ok());
  v1::Hello edges = GoodHello();
  edges.set_actor_id(std::string(64, 'a'));
  edges.set_envs(4096);
  CHECK(ValidateHello(edges).ok());
  edges.set_actor_id("a");
  edges.set_envs(1);
  CHECK(ValidateHello(edges).ok());
}

TEST_CASE("ValidateHello refuses an actor id that is empty or too long", "[learner][validation]") {
  v1::Hello h = GoodHello();
  h.set_actor_id("");
  CheckRefused(ValidateHello(h), absl::StatusCode::kInvalidArgument, "handshake",
               "handshake: actor_id must be 1 to 64 characters, got 0");
  h.set_actor_id(std::string(65, 'a'));
  CheckRefused(ValidateHello(h), absl::StatusCode::kInvalidArgument, "handshake",
               "handshake: actor_id must be 1 to 64 characters, got 65");
}

TEST_CASE("ValidateHello refuses an actor id with a space or a slash", "[learner][validation]") {
  v1::Hello h = GoodHello();
  h.set_actor_id("actor 1");
  CheckRefused(ValidateHello(h), absl::StatusCode::kInvalidArgument, "handshake",
               "handshake: actor_id 'actor 1' has a character outside [A-Za-z0-9._-]");
  h.set_actor_id("actor/1");
  CheckRefused(ValidateHello(h), absl::StatusCode::kInvalidArgument, "handshake",
               "handshake: actor_id 'actor/1' has a character outside [A-Za-z0-9._-]");
}

TEST_CASE("ValidateHello refuses envs outside [1, 4096]", "[learner][validation]") {
  v1::Hello h = GoodHello();
  h.set_envs(0);
  CheckRefused(ValidateHello(h), absl::StatusCode::kInvalidArgument, "handshake",
               "handshake: envs must be in [1, 4096], got 0");
  h.set_envs(4097);
  CheckRefused(ValidateHello(h), absl::StatusCode::kInvalidArgument, "handshake",
               "handshake: envs must be in [1, 4096], got 4097");
}

TEST_CASE("ValidateHello refuses stream epoch 0", "[learner][validation]") {
  v1::Hello h = GoodHello();
  h.set_stream_epoch(0);
  CheckRefused(ValidateHello(h), absl::StatusCode::kInvalidArgument, "handshake",
               "handshake: stream_epoch must be nonzero");
}

TEST_CASE("RefusalReason reads the word before the first colon", "[learner][validation]") {
  CHECK(RefusalReason(absl::InvalidArgumentError("sequence: batch 4 out of order: x")) ==
        "sequence");
  CHECK(RefusalReason(absl::InvalidArgumentError("no reason here")) == "other");
  CHECK(RefusalReason(absl::OkStatus()) == "other");
}

}  // namespace
}  // namespace ubsrl::learner
