#include "server/trainer/store_learner.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace ubsrl::trainer {
namespace {

const algo::EnvDims kDims{.robots = 2, .obs = 3, .state = 4, .action = 2};

// Records what the learner hands it and answers with priority |reward of robot 0|.
class FakeAlgorithm : public algo::Algorithm {
 public:
  FakeAlgorithm() { last_rewards.reserve(64); }  // Record() allocates nothing
  const algo::EnvDims& dims() const override { return kDims; }
  const proto::AlgorithmConfig& config() const override { return config_; }
  void Act(std::span<const float>, std::span<const float>, bool, Rng&, std::span<float>,
           std::span<algo::Tier>) override {}
  void ExportPolicy(proto::PolicySnapshot*) const override {}
  void SyncPolicy(policy::Policy*) const override {}
  bool RouteToUnsafe(std::span<const float>, std::span<const float>) const override {
    return false;
  }
  bool uses_unsafe_store() const override { return true; }
  void UpdateSafe(const algo::Batch& batch, std::span<float> priorities, Rng&) override {
    ++safe_calls;
    Record(batch, priorities);
  }
  void UpdateUnsafe(const algo::Batch& batch, std::span<float> priorities, Rng&) override {
    ++unsafe_calls;
    Record(batch, priorities);
  }
  void OnEpisodeEnd(std::span<const double>) override {}
  float CriticValue(int, std::span<const float>, std::span<const float>) override { return 0; }
  void AppendMetrics(std::vector<algo::Metric>*) const override {}
  absl::Status Save(proto::AlgorithmState*) const override { return absl::OkStatus(); }
  absl::Status Load(const proto::AlgorithmState&) override { return absl::OkStatus(); }

  int safe_calls = 0, unsafe_calls = 0;
  bool batch_consistent = true;
  float last_weight_max = 0.0f;
  std::vector<float> last_rewards;  // robot 0's reward of each sample of the last batch

 private:
  void Record(const algo::Batch& batch, std::span<float> priorities) {
    last_weight_max = 0.0f;
    last_rewards.clear();
    for (int b = 0; b < batch.size(); ++b) {
      // Rows were made with reward_0 = k, cost_0 = k + 0.5 and state[0] = -k.
      const float k = batch.reward(0)(b);
      batch_consistent = batch_consistent && batch.cost(0)(b) == k + 0.5f &&
                         batch.state()(0, b) == -k && priorities[b] == 0.0f;
      priorities[b] = k;
      last_rewards.push_back(k);
      last_weight_max = std::max(last_weight_max, batch.weights(b));
    }
  }
  proto::AlgorithmConfig config_;
};

std::vector<float> Row(const algo::TransitionLayout& layout, float k) {
  std::vector<float> row(layout.width, 0.0f);
  row[layout.reward] = k;
  row[layout.cost] = k + 0.5f;
  row[layout.state] = -k;
  return row;
}

TEST_CASE("A store learner trains once it holds a batch", "[trainer][store]") {
  const algo::TransitionLayout layout(kDims);
  proto::ReplayConfig replay;
  replay.set_capacity(64);
  auto made = StoreLearner::Create(StoreKind::kSafe, replay, 8, layout, 100);
  REQUIRE(made.ok());
  StoreLearner& learner = **made;
  FakeAlgorithm algorithm;
  Rng rng(3);
  for (int k = 0; k < 7; ++k) REQUIRE(learner.Insert(Row(layout, k)).ok());
  CHECK_FALSE(learner.ready());
  auto ran = learner.TrainStep(algorithm, 0, rng);
  REQUIRE(ran.ok());
  CHECK_FALSE(*ran);
  CHECK(algorithm.safe_calls == 0);

  REQUIRE(learner.Insert(Row(layout, 7)).ok());
  ran = learner.TrainStep(algorithm, 0, rng);
  REQUIRE(ran.ok());
  CHECK(*ran);
  CHECK(algorithm.safe_calls == 1);
  CHECK(algorithm.unsafe_calls == 0);
  CHECK(algorithm.batch_consistent);
  CHECK(algorithm.last_weight_max == Approx(1.0f));
  CHECK(learner.updates() == 1);
  // The TD errors came back as priorities (|delta| + eps)^alpha for the sampled items (item k
  // has reward k); the others keep the priority they were inserted with, 1.
  REQUIRE(algorithm.last_rewards.size() == 8);
  int sampled = 0;
  for (replay::ItemId id = 0; id < 8; ++id) {
    INFO("item " << id);
    const double p = learner.replay().Priority(id);
    const bool drawn = std::ranges::count(algorithm.last_rewards, static_cast<float>(id)) > 0;
    sampled += drawn ? 1 : 0;
    if (drawn) {
      CHECK(p == Approx(std::pow(static_cast<double>(id) + replay.eps(), replay.alpha())));
    } else {
      CHECK(p == 1.0);
    }
  }
  CHECK(sampled >= 1);
}

TEST_CASE("The unsafe learner feeds UpdateUnsafe", "[trainer][store]") {
  const algo::TransitionLayout layout(kDims);
  proto::ReplayConfig replay;
  replay.set_capacity(16);
  auto made = StoreLearner::Create(StoreKind::kUnsafe, replay, 4, layout, 0);
  REQUIRE(made.ok());
  FakeAlgorithm algorithm;
  Rng rng(5);
  for (int k = 0; k < 4; ++k) REQUIRE((*made)->Insert(Row(layout, k)).ok());
  const auto ran = (*made)->TrainStep(algorithm, 0, rng);
  REQUIRE(ran.ok());
  CHECK(*ran);
  CHECK(algorithm.unsafe_calls == 1);
  CHECK(algorithm.safe_calls == 0);
  CHECK(algorithm.batch_consistent);
  CHECK((*made)->updates() == 1);
}

TEST_CASE("Store learner errors name the store", "[trainer][store]") {
  const algo::TransitionLayout layout(kDims);
  proto::ReplayConfig replay;
  replay.set_capacity(4);
  auto too_big = StoreLearner::Create(StoreKind::kUnsafe, replay, 8, layout, 0);
  REQUIRE(absl::IsInvalidArgument(too_big.status()));
  CHECK(std::string(too_big.status().message()).rfind("unsafe store: ", 0) == 0);
  CHECK(std::string(too_big.status().message()).find("batch_size") != std::string::npos);

  auto made = StoreLearner::Create(StoreKind::kSafe, replay, 2, layout, 0);
  REQUIRE(made.ok());
  const std::vector<float> short_row(3, 0.0f);
  const absl::Status s = (*made)->Insert(short_row);
  REQUIRE(absl::IsInvalidArgument(s));
  CHECK(std::string(s.message()).rfind("safe store: ", 0) == 0);
  CHECK(std::string(s.message()).find("row has 3 floats") != std::string::npos);
}

TEST_CASE("Insert and TrainStep do not allocate", "[trainer][store]") {
  const algo::TransitionLayout layout(kDims);
  proto::ReplayConfig replay;
  replay.set_capacity(32);
  auto made = StoreLearner::Create(StoreKind::kSafe, replay, 16, layout, 1000);
  REQUIRE(made.ok());
  FakeAlgorithm algorithm;
  Rng rng(9);
  std::vector<std::vector<float>> rows;
  for (int k = 0; k < 64; ++k) rows.push_back(Row(layout, static_cast<float>(k % 5)));
  for (int k = 0; k < 16; ++k) REQUIRE((*made)->Insert(rows[k]).ok());
  const uint64_t before = testing::AllocationCount();
  for (int k = 16; k < 64; ++k) {
    const bool inserted = (*made)->Insert(rows[k]).ok();
    const auto trained = (*made)->TrainStep(algorithm, static_cast<uint64_t>(k), rng);
    if (!inserted || !trained.ok() || !*trained) FAIL("insert or train step failed");
  }
  CHECK(testing::AllocationCount() == before);
}

}  // namespace
}  // namespace ubsrl::trainer
