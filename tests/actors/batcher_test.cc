#include "actors/batcher.h"

#include <catch2/catch.hpp>
#include <cstring>
#include <vector>

namespace ubsrl::actor {
namespace {

using std::chrono::milliseconds;

constexpr int kWidth = 3;

BatcherOptions Options(int max_rows, milliseconds max_age = milliseconds(50)) {
  return {.experiment_id = "exp-1",
          .stream_epoch = 77,
          .width = kWidth,
          .max_rows = max_rows,
          .max_age = max_age};
}

// Row r of a test stream: {r, r + 0.25, r + 0.5}.
std::vector<float> Row(int r) { return {r + 0.0f, r + 0.25f, r + 0.5f}; }

std::vector<float> Floats(const v1::TransitionBatch& b) {
  std::vector<float> v(b.rows().size() / sizeof(float));
  std::memcpy(v.data(), b.rows().data(), b.rows().size());
  return v;
}

v1::EpisodeEnd Episode(int steps) {
  v1::EpisodeEnd e;
  e.set_steps(steps);
  e.set_outcome("timeout");
  e.add_robot_costs(1.5);
  return e;
}

TEST_CASE("Batcher seals at max_rows with the fields of the wire message", "[actors][batcher]") {
  BatchPool pool(kWidth, 4, 8);
  Batcher batcher(Options(4), &pool);
  const Clock::time_point t0 = Clock::now();
  for (int r = 0; r < 3; ++r) {
    CHECK(batcher.Add(Row(r), nullptr, 5, t0) == nullptr);
  }
  CHECK(batcher.open_rows() == 3);
  std::unique_ptr<v1::ActorMessage> sealed = batcher.Add(Row(3), nullptr, 5, t0);
  REQUIRE(sealed != nullptr);
  REQUIRE(sealed->has_batch());
  const v1::TransitionBatch& b = sealed->batch();
  CHECK(b.experiment_id() == "exp-1");
  CHECK(b.stream_epoch() == 77);
  CHECK(b.sequence() == 1);
  CHECK(b.policy_version() == 5);
  CHECK(b.width() == kWidth);
  CHECK(b.count() == 4);
  CHECK(b.rows().size() == 4 * kWidth * sizeof(float));
  CHECK(Floats(b) == std::vector<float>{0, 0.25, 0.5, 1, 1.25, 1.5, 2, 2.25, 2.5, 3, 3.25, 3.5});
  CHECK(b.episodes_size() == 0);
  CHECK(batcher.open_rows() == 0);
}

TEST_CASE("Batcher numbers batches 1, 2, 3 in sealing order, by size or by hand",
          "[actors][batcher]") {
  BatchPool pool(kWidth, 2, 8);
  Batcher batcher(Options(2), &pool);
  const Clock::time_point t = Clock::now();
  std::vector<uint64_t> sequences;
  for (int r = 0; r < 4; ++r) {
    if (auto s = batcher.Add(Row(r), nullptr, 0, t)) sequences.push_back(s->batch().sequence());
  }
  batcher.Add(Row(4), nullptr, 0, t);
  sequences.push_back(batcher.Seal()->batch().sequence());
  CHECK(sequences == std::vector<uint64_t>{1, 2, 3});
  CHECK(batcher.last_sequence() == 3);
}

TEST_CASE("Batcher is due when its first row reaches max_age", "[actors][batcher]") {
  BatchPool pool(kWidth, 100, 4);
  Batcher batcher(Options(100, milliseconds(50)), &pool);
  const Clock::time_point t0 = Clock::now();
  CHECK_FALSE(batcher.Due(t0 + milliseconds(1000)));  // empty: never due
  batcher.Add(Row(0), nullptr, 0, t0);
  batcher.Add(Row(1), nullptr, 0, t0 + milliseconds(40));  // the first row sets the age
  CHECK_FALSE(batcher.Due(t0 + milliseconds(49)));
  CHECK(batcher.Due(t0 + milliseconds(50)));
  std::unique_ptr<v1::ActorMessage> sealed = batcher.Seal();
  CHECK(sealed->batch().count() == 2);
  CHECK_FALSE(batcher.Due(t0 + milliseconds(1000)));
  batcher.Add(Row(2), nullptr, 0, t0 + milliseconds(60));  // a new batch, a new age
  CHECK_FALSE(batcher.Due(t0 + milliseconds(100)));
  CHECK(batcher.Due(t0 + milliseconds(110)));
}

TEST_CASE("Batcher attaches an episode end to the batch holding its last row",
          "[actors][batcher]") {
  BatchPool pool(kWidth, 2, 8);
  Batcher batcher(Options(2), &pool);
  const Clock::time_point t = Clock::now();
  const v1::EpisodeEnd first = Episode(7), second = Episode(9);
  CHECK(batcher.Add(Row(0), nullptr, 0, t) == nullptr);
  // The row that fills the batch ends an episode: the episode goes with it.
  std::unique_ptr<v1::ActorMessage> a = batcher.Add(Row(1), &first, 0, t);
  REQUIRE(a != nullptr);
  REQUIRE(a->batch().episodes_size() == 1);
  CHECK(a->batch().episodes(0).steps() == 7);
  CHECK(a->batch().episodes(0).robot_costs(0) == 1.5);
  // An episode ending on the first row of the next batch is not in the previous one.
  CHECK(batcher.Add(Row(2), &second, 0, t) == nullptr);
  std::unique_ptr<v1::ActorMessage> b = batcher.Add(Row(3), nullptr, 0, t);
  REQUIRE(b != nullptr);
  REQUIRE(b->batch().episodes_size() == 1);
  CHECK(b->batch().episodes(0).steps() == 9);
}

TEST_CASE("Batcher SealsAfter counts the batches more rows would fill", "[actors][batcher]") {
  BatchPool pool(kWidth, 4, 8);
  Batcher batcher(Options(4), &pool);
  CHECK(batcher.SealsAfter(3) == 0);
  CHECK(batcher.SealsAfter(4) == 1);
  CHECK(batcher.SealsAfter(9) == 2);
  batcher.Add(Row(0), nullptr, 0, Clock::now());
  CHECK(batcher.SealsAfter(3) == 1);
  CHECK(batcher.SealsAfter(2) == 0);
}

TEST_CASE("Batcher reuses pooled batches without growing their rows", "[actors][batcher]") {
  BatchPool pool(kWidth, 2, 2);
  Batcher batcher(Options(2), &pool);
  const Clock::time_point t = Clock::now();
  const v1::EpisodeEnd end = Episode(3);
  for (int round = 0; round < 5; ++round) {
    batcher.Add(Row(0), &end, 1, t);
    std::unique_ptr<v1::ActorMessage> sealed = batcher.Add(Row(1), nullptr, 1, t);
    REQUIRE(sealed != nullptr);
    CHECK(sealed->batch().count() == 2);
    CHECK(sealed->batch().episodes_size() == 1);
    CHECK(sealed->batch().sequence() == static_cast<uint64_t>(2 * round + 1));
    const char* rows = sealed->batch().rows().data();
    pool.Give(std::move(sealed));
    batcher.Add(Row(2), nullptr, 1, t);
    // The same message (and rows buffer) comes back out of the pool.
    std::unique_ptr<v1::ActorMessage> next = batcher.Seal();
    CHECK(next->batch().rows().data() == rows);
    pool.Give(std::move(next));
  }
  CHECK(pool.made() == 1);
}

}  // namespace
}  // namespace ubsrl::actor
