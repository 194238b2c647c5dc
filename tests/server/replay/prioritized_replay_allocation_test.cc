// Insert, Sample and UpdatePriorities must not touch the heap (docs/design.md: no allocation in hot
// loops). The allocation counter (tests/support) counts operator new and malloc.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "common/rng.h"
#include "server/replay/prioritized_replay.h"
#include "tests/support/alloc_counter.h"

namespace ubsrl::replay {
namespace {

TEST_CASE("replay Insert, Sample and UpdatePriorities do not allocate", "[prioritized_replay]") {
  constexpr size_t kWidth = 150;
  constexpr size_t kBatch = 512;
  ReplayConfig config;
  config.capacity = 4096;
  config.batch_size = kBatch;
  auto created = PrioritizedReplay::Create(config, kWidth);
  REQUIRE(created.ok());
  PrioritizedReplay& replay = **created;
  const std::vector<float> row(kWidth, 0.5f);
  std::vector<float> td_errors(kBatch, 0.25f);
  SampleBatch out(kBatch, kWidth);
  Rng rng(1);

  const uint64_t before = ubsrl::testing::AllocationCount();
  bool all_ok = true;
  // Fill, wrap the ring twice, and run sample/update rounds, with and without actor TD errors.
  for (size_t i = 0; i < 3 * config.capacity; ++i) {
    const auto id = i % 2 == 0 ? replay.Insert(row) : replay.Insert(row, 0.1f * (i % 13));
    all_ok = all_ok && id.ok();
  }
  for (int round = 0; round < 50; ++round) {
    all_ok = all_ok && replay.Sample(0.4 + 0.01 * round, rng, out.output()).ok();
    for (size_t b = 0; b < kBatch; ++b) td_errors[b] = static_cast<float>(rng.Uniform(-2, 2));
    all_ok = all_ok && replay.Insert(row).ok();  // may make a sampled id stale
    // The insert overwrote the oldest item: its draws are skipped, every other one applied.
    const ItemId evicted = replay.total_inserts() - 1 - config.capacity;
    const auto stale = static_cast<size_t>(std::count(out.ids().begin(), out.ids().end(), evicted));
    const auto updated = replay.UpdatePriorities(out.ids(), td_errors);
    all_ok = all_ok && updated.ok() && *updated == kBatch - stale;
  }
  const uint64_t allocations = ubsrl::testing::AllocationCount() - before;

  CHECK(all_ok);
  CHECK(allocations == 0);
}

TEST_CASE("the replay allocation counter sees allocations", "[prioritized_replay]") {
  const uint64_t before = ubsrl::testing::NewCount();
  auto v = std::make_unique<std::vector<int>>(100);
  CHECK(ubsrl::testing::NewCount() - before == 2);  // the vector and its buffer
}

}  // namespace
}  // namespace ubsrl::replay
