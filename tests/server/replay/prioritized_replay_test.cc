#include "server/replay/prioritized_replay.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "common/rng.h"

namespace ubsrl::replay {
namespace {

std::unique_ptr<PrioritizedReplay> MakeReplay(size_t capacity, size_t width, double alpha,
                                              double eps = 1e-6) {
  ReplayConfig config;
  config.capacity = capacity;
  config.batch_size = 1;
  config.alpha = alpha;
  config.eps = eps;
  auto replay = PrioritizedReplay::Create(config, width);
  REQUIRE(replay.ok());
  return *std::move(replay);
}

// A row whose floats all equal `value`, to tell rows apart.
std::vector<float> RowOf(size_t width, float value) { return std::vector<float>(width, value); }

ItemId InsertOrDie(PrioritizedReplay& replay, float value,
                   std::optional<float> td_error = std::nullopt) {
  auto id = replay.Insert(RowOf(replay.row_width(), value), td_error);
  REQUIRE(id.ok());
  return *id;
}

// Counts how often each item is drawn in `draws` samples taken `batch` at a time.
std::vector<double> DrawCounts(const PrioritizedReplay& replay, size_t batch, size_t draws,
                               uint64_t seed) {
  std::vector<double> counts(replay.size(), 0.0);
  SampleBatch out(batch, replay.row_width());
  Rng rng(seed);
  for (size_t done = 0; done < draws; done += batch) {
    REQUIRE(replay.Sample(0.4, rng, out.output()).ok());
    for (const ItemId id : out.ids()) counts[id] += 1.0;
  }
  return counts;
}

// Pearson's chi-square of `counts` against probabilities `p` (summing to 1).
double ChiSquare(const std::vector<double>& counts, const std::vector<double>& p) {
  double n = 0.0;
  for (const double c : counts) n += c;
  double chi2 = 0.0;
  for (size_t i = 0; i < counts.size(); ++i) {
    const double expected = n * p[i];
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
  }
  return chi2;
}

// Critical value of chi-square with 49 degrees of freedom at p = 1e-4 (Wilson-Hilferty).
// Stratified sampling has less variance than the multinomial this assumes, so it is loose.
constexpr double kChiSquare49At1e4 = 94.8;

TEST_CASE("PrioritizedReplay::Create rejects a bad config or width", "[prioritized_replay]") {
  ReplayConfig config;
  config.eps = 0.0;
  auto bad_config = PrioritizedReplay::Create(config, 4);
  REQUIRE_FALSE(bad_config.ok());
  CHECK(std::string(bad_config.status().message()).find("eps") != std::string::npos);

  auto bad_width = PrioritizedReplay::Create(ReplayConfig{.capacity = 8, .batch_size = 2}, 0);
  REQUIRE_FALSE(bad_width.ok());
  CHECK(std::string(bad_width.status().message()).find("row_width") != std::string::npos);
}

bool Says(const absl::Status& status, const std::string& words) {
  INFO(status.message());
  return std::string(status.message()).find(words) != std::string::npos;
}

TEST_CASE("PrioritizedReplay::Insert validates the row and the TD error", "[prioritized_replay]") {
  auto replay = MakeReplay(4, 3, 0.6);
  const absl::Status short_row = replay->Insert(RowOf(2, 1.0f)).status();
  CHECK(short_row.code() == absl::StatusCode::kInvalidArgument);
  CHECK(Says(short_row, "row has 2 floats, the store's row_width is 3"));
  const absl::Status nan = replay->Insert(RowOf(3, 1.0f), NAN).status();
  CHECK(nan.code() == absl::StatusCode::kInvalidArgument);
  CHECK(Says(nan, "TD error nan"));
  const absl::Status inf = replay->Insert(RowOf(3, 1.0f), INFINITY).status();
  CHECK(inf.code() == absl::StatusCode::kInvalidArgument);
  CHECK(Says(inf, "TD error inf"));
  CHECK(replay->size() == 0);
  CHECK(replay->total_inserts() == 0);
}

TEST_CASE("replay sampling frequency matches p_i / sum p", "[prioritized_replay]") {
  // 50 items, priorities spread over ~15x; 200k draws, stratified in batches of 40.
  constexpr size_t kItems = 50;
  constexpr double kAlpha = 0.7;
  constexpr double kEps = 1e-3;
  auto replay = MakeReplay(kItems, 2, kAlpha, kEps);
  std::vector<double> p(kItems);
  double total = 0.0;
  for (size_t i = 0; i < kItems; ++i) {
    const float td = (i % 2 == 0 ? 1.0f : -1.0f) * 0.05f * static_cast<float>((i * 37) % 50 + 1);
    InsertOrDie(*replay, static_cast<float>(i), td);
    p[i] = std::pow(std::fabs(static_cast<double>(td)) + kEps, kAlpha);
    total += p[i];
    REQUIRE(replay->Priority(i) == Approx(p[i]).epsilon(1e-12));
  }
  for (double& v : p) v /= total;
  REQUIRE(replay->TotalPriority() == Approx(total).epsilon(1e-12));

  constexpr size_t kDraws = 200'000;
  const std::vector<double> counts = DrawCounts(*replay, 40, kDraws, 20160101);
  CHECK(ChiSquare(counts, p) < kChiSquare49At1e4);
  // Per item: within 5 binomial standard deviations of the expected count.
  for (size_t i = 0; i < kItems; ++i) {
    const double expected = kDraws * p[i];
    INFO("item " << i << " expected " << expected << " got " << counts[i]);
    CHECK(std::fabs(counts[i] - expected) < 5.0 * std::sqrt(expected * (1.0 - p[i])));
  }
}

TEST_CASE("replay with alpha = 0 samples uniformly with unit weights", "[prioritized_replay]") {
  constexpr size_t kItems = 50;
  auto replay = MakeReplay(kItems, 1, 0.0);
  for (size_t i = 0; i < kItems; ++i) {
    // Wildly different TD errors, and some without one: all must get p = 1.
    if (i % 3 == 0) {
      InsertOrDie(*replay, 0.0f);
    } else {
      InsertOrDie(*replay, 0.0f, std::pow(10.0f, static_cast<float>(i % 7) - 3.0f));
    }
  }
  for (size_t i = 0; i < kItems; ++i) REQUIRE(replay->Priority(i) == 1.0);
  const std::vector<ItemId> ids = {3, 4, 5};
  const std::vector<float> tds = {100.0f, 0.0f, -7.0f};
  REQUIRE(replay->UpdatePriorities(ids, tds).ok());
  for (size_t i = 0; i < kItems; ++i) REQUIRE(replay->Priority(i) == 1.0);

  CHECK(ChiSquare(DrawCounts(*replay, 40, 200'000, 3), std::vector<double>(kItems, 0.02)) <
        kChiSquare49At1e4);
  SampleBatch out(32, 1);
  Rng rng(5);
  REQUIRE(replay->Sample(0.7, rng, out.output()).ok());
  for (const float w : out.weights()) CHECK(w == 1.0f);
}

TEST_CASE("replay importance weights match a hand-computed example", "[prioritized_replay]") {
  // alpha = 1, eps = 0.5: TD errors 3.5, 0.5, 0.5, 1.5 give p = 4, 1, 1, 2 (total 8). A batch
  // of 4 cuts [0, 8) into [0,2) [2,4) [4,6) [6,8), which fall on A, A, B or C, D whatever the
  // random draws. P = 1/2, 1/8, 1/8, 1/4 and N = 4, so (N P)^-beta = 2^-beta, 2^beta, 2^beta,
  // 1; divided by the batch maximum 2^beta: w_A = 4^-beta, w_B = w_C = 1, w_D = 2^-beta.
  auto replay = MakeReplay(4, 2, 1.0, 0.5);
  InsertOrDie(*replay, 10.0f, 3.5f);
  InsertOrDie(*replay, 20.0f, -0.5f);
  InsertOrDie(*replay, 30.0f, 0.5f);
  InsertOrDie(*replay, 40.0f, 1.5f);
  REQUIRE(replay->Priority(0) == 4.0);
  REQUIRE(replay->Priority(1) == 1.0);
  REQUIRE(replay->Priority(3) == 2.0);

  SampleBatch out(4, 2);
  Rng rng(11);
  bool saw_b = false;
  bool saw_c = false;
  for (int round = 0; round < 20; ++round) {
    const double beta = std::vector<double>{0.0, 0.5, 1.0, 0.4}[round % 4];
    REQUIRE(replay->Sample(beta, rng, out.output()).ok());
    INFO("round " << round << " beta " << beta);
    CHECK(out.ids()[0] == 0);
    CHECK(out.ids()[1] == 0);
    CHECK((out.ids()[2] == 1 || out.ids()[2] == 2));
    CHECK(out.ids()[3] == 3);
    saw_b = saw_b || out.ids()[2] == 1;
    saw_c = saw_c || out.ids()[2] == 2;
    const double n_p_max = std::pow(4 * 0.125, -beta);
    CHECK(out.weights()[0] == Approx(std::pow(4 * 0.5, -beta) / n_p_max));
    CHECK(out.weights()[0] == Approx(std::pow(4.0, -beta)));
    CHECK(out.weights()[1] == out.weights()[0]);
    CHECK(out.weights()[2] == 1.0f);
    CHECK(out.weights()[3] == Approx(std::pow(2.0, -beta)));
    CHECK(out.row(0)[1] == 10.0f);
    CHECK(out.row(2)[0] == 10.0f * static_cast<float>(out.ids()[2] + 1));
    CHECK(out.row(3)[1] == 40.0f);
  }
  CHECK(saw_b);
  CHECK(saw_c);
  REQUIRE(replay->Sample(0.5, rng, out.output()).ok());
  CHECK(out.weights()[0] == Approx(0.5));                  // 4^-0.5
  CHECK(out.weights()[3] == Approx(0.70710678118654752));  // 2^-0.5
}

TEST_CASE("replay stratification gives each of B equal items exactly once",
          "[prioritized_replay]") {
  auto replay = MakeReplay(8, 1, 0.6);
  for (int i = 0; i < 8; ++i) InsertOrDie(*replay, static_cast<float>(i));
  SampleBatch out(8, 1);
  Rng rng(1);
  for (int round = 0; round < 10; ++round) {
    REQUIRE(replay->Sample(1.0, rng, out.output()).ok());
    for (size_t b = 0; b < 8; ++b) CHECK(out.ids()[b] == b);
  }
}

TEST_CASE("replay ring overwrite: FIFO, and stale ids skipped by UpdatePriorities",
          "[prioritized_replay]") {
  auto replay = MakeReplay(4, 2, 1.0, 0.5);
  for (int i = 0; i < 4; ++i) InsertOrDie(*replay, static_cast<float>(i));
  SampleBatch out(4, 2);
  Rng rng(2);
  REQUIRE(replay->Sample(1.0, rng, out.output()).ok());
  const std::vector<ItemId> sampled = {0, 1, 2, 3};

  // Two more inserts overwrite the two oldest slots (ids 0 and 1).
  CHECK(InsertOrDie(*replay, 4.0f) == 4);
  CHECK(InsertOrDie(*replay, 5.0f) == 5);
  CHECK(replay->size() == 4);
  CHECK(replay->total_inserts() == 6);
  CHECK_FALSE(replay->Contains(0));
  CHECK_FALSE(replay->Contains(1));
  CHECK(replay->Contains(2));
  CHECK(replay->Contains(5));
  CHECK_FALSE(replay->Contains(6));
  CHECK(replay->Row(4)[0] == 4.0f);
  CHECK(replay->Row(2)[1] == 2.0f);

  const double p4 = replay->Priority(4);
  const double p5 = replay->Priority(5);
  auto updated = replay->UpdatePriorities(sampled, std::vector<float>{9.5f, 9.5f, 1.5f, 2.5f});
  REQUIRE(updated.ok());
  CHECK(*updated == 2);
  CHECK(replay->Priority(2) == 2.0);
  CHECK(replay->Priority(3) == 3.0);
  CHECK(replay->Priority(4) == p4);  // untouched by the stale updates for ids 0 and 1
  CHECK(replay->Priority(5) == p5);
  CHECK(replay->TotalPriority() == Approx(2.0 + 3.0 + p4 + p5));

  // A repeated id takes its last value.
  REQUIRE(replay->UpdatePriorities(std::vector<ItemId>{3, 3}, std::vector<float>{0.5f, 6.5f}).ok());
  CHECK(replay->Priority(3) == 7.0);
}

TEST_CASE("new replay items get the current maximum priority", "[prioritized_replay]") {
  auto replay = MakeReplay(3, 1, 1.0, 0.5);
  CHECK(replay->Priority(InsertOrDie(*replay, 0.0f)) == 1.0);  // empty store: p = 1
  REQUIRE(replay->UpdatePriorities(std::vector<ItemId>{0}, std::vector<float>{4.5f}).ok());
  CHECK(replay->Priority(InsertOrDie(*replay, 1.0f)) == 5.0);
  // The maximum is over what is stored now, so it falls when the top item's error falls.
  REQUIRE(replay->UpdatePriorities(std::vector<ItemId>{0, 1}, std::vector<float>{0.0f, 1.5f}).ok());
  CHECK(replay->MaxPriority() == 2.0);
  CHECK(replay->Priority(InsertOrDie(*replay, 2.0f)) == 2.0);
  // An actor-computed TD error (Ape-X) is used as given, above or below the maximum.
  CHECK(replay->Priority(InsertOrDie(*replay, 3.0f, 9.5f)) == 10.0);
  CHECK(replay->Priority(InsertOrDie(*replay, 4.0f, 0.0f)) == 0.5);
}

TEST_CASE("PrioritizedReplay::Sample reports what the caller got wrong", "[prioritized_replay]") {
  auto replay = MakeReplay(8, 2, 0.6);
  Rng rng(3);
  SampleBatch four(4, 2);
  const absl::Status empty_store = replay->Sample(0.5, rng, four.output());
  CHECK(empty_store.code() == absl::StatusCode::kFailedPrecondition);
  CHECK(Says(empty_store, "batch 4 exceeds the 0 items stored"));
  for (int i = 0; i < 3; ++i) InsertOrDie(*replay, 1.0f);
  const absl::Status too_big = replay->Sample(0.5, rng, four.output());
  CHECK(too_big.code() == absl::StatusCode::kFailedPrecondition);
  CHECK(Says(too_big, "batch 4 exceeds the 3 items stored"));
  InsertOrDie(*replay, 1.0f);
  CHECK(replay->Sample(0.5, rng, four.output()).ok());
  for (const double beta : {1.5, static_cast<double>(NAN)}) {
    const absl::Status bad_beta = replay->Sample(beta, rng, four.output());
    CHECK(bad_beta.code() == absl::StatusCode::kInvalidArgument);
    CHECK(Says(bad_beta, "beta must be in [0, 1]"));
  }
  SampleBatch wrong_width(4, 3);
  const absl::Status width = replay->Sample(0.5, rng, wrong_width.output());
  CHECK(width.code() == absl::StatusCode::kInvalidArgument);
  CHECK(Says(width, "4 ids need 4 weights and 8 row floats, got 4 and 12"));
  SampleOutput empty;
  const absl::Status no_batch = replay->Sample(0.5, rng, empty);
  CHECK(no_batch.code() == absl::StatusCode::kInvalidArgument);
  CHECK(Says(no_batch, "batch size is 0"));
}

TEST_CASE("PrioritizedReplay::UpdatePriorities is all or nothing on bad input",
          "[prioritized_replay]") {
  auto replay = MakeReplay(4, 1, 1.0, 0.5);
  for (int i = 0; i < 3; ++i) InsertOrDie(*replay, 0.0f, 0.5f);  // p = 1
  // Refused with InvalidArgument and these words.
  const auto refused = [&](std::vector<ItemId> ids, std::vector<float> tds,
                           const std::string& words) {
    const absl::Status s = replay->UpdatePriorities(ids, tds).status();
    return s.code() == absl::StatusCode::kInvalidArgument && Says(s, words);
  };
  CHECK(refused({0, 1}, {1.0f}, "2 ids but 1 TD errors"));
  CHECK(refused({0, 3}, {1.5f, 1.5f}, "id 3 was never issued (3 inserts so far)"));
  CHECK(refused({0, 1}, {1.5f, NAN}, "TD error nan for id 1"));
  CHECK(refused({0, 1}, {1.5f, -INFINITY}, "TD error -inf for id 1"));
  for (ItemId id = 0; id < 3; ++id) CHECK(replay->Priority(id) == 1.0);
}

TEST_CASE("replay sampling is reproducible under a seed", "[prioritized_replay]") {
  auto replay = MakeReplay(100, 3, 0.6);
  Rng fill(9);
  for (int i = 0; i < 100; ++i) {
    InsertOrDie(*replay, static_cast<float>(i), static_cast<float>(fill.Uniform(0.0, 5.0)));
  }
  SampleBatch a(32, 3), b(32, 3);
  Rng rng_a(42), rng_b(42);
  REQUIRE(replay->Sample(0.4, rng_a, a.output()).ok());
  REQUIRE(replay->Sample(0.4, rng_b, b.output()).ok());
  CHECK(std::vector<ItemId>(a.ids().begin(), a.ids().end()) ==
        std::vector<ItemId>(b.ids().begin(), b.ids().end()));
  // w_k = (N P_k)^-beta / max_j (N P_j)^-beta = (p_min / p_k)^beta over the batch.
  double p_min = replay->Priority(a.ids()[0]);
  for (const ItemId id : a.ids()) p_min = std::min(p_min, replay->Priority(id));
  for (size_t k = 0; k < 32; ++k) {
    INFO("sample " << k);
    CHECK(a.row(k)[0] == static_cast<float>(a.ids()[k]));
    CHECK(a.weights()[k] == Approx(std::pow(p_min / replay->Priority(a.ids()[k]), 0.4)));
    CHECK(b.weights()[k] == a.weights()[k]);
  }
  CHECK(*std::max_element(a.weights().begin(), a.weights().end()) == 1.0f);
}

}  // namespace
}  // namespace ubsrl::replay
