// ubsrl-bench-replay (with bench_sum_tree.cc): one PrioritizedReplay store at the sizes the
// learner runs, rows as wide as a circle transition (134 floats) and a 3-robot
// formation_circle one (292; `ubsrl scenarios` and common/algo/transition.h give both):
//   - Insert into a full store (steady state: each insert overwrites the oldest row), and
//     the first fill of an empty 1e6 store (page faults included);
//   - Sample(B) at B = 256 and 512, beta 0.4;
//   - UpdatePriorities(B) on ids drawn by Sample().
// items_per_second is rows (insert, sample) or priorities (update); bytes_per_second is the
// rows' floats copied. Built with the benchmarks, never run by ctest.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "common/check.h"
#include "common/rng.h"
#include "server/replay/prioritized_replay.h"

namespace ubsrl::replay {
namespace {

constexpr int64_t kPaperCapacity = 1'000'000;  // UBSRL Table 1, per store
constexpr size_t kCircleWidth = 134;
constexpr size_t kFormationWidth = 292;
constexpr double kBeta = 0.4;
// Per-iteration inputs cycle through tables this long (a power of two), drawn beforehand.
constexpr size_t kTable = 1 << 10;

std::vector<float> Normals(size_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(rng.Normal());
  return v;
}

std::unique_ptr<PrioritizedReplay> EmptyStore(size_t capacity, size_t width) {
  ReplayConfig config;
  config.capacity = capacity;
  auto created = PrioritizedReplay::Create(config, width);
  UBSRL_CHECK(created.ok(), "bench_replay: PrioritizedReplay::Create failed");
  return *std::move(created);
}

// One insert: odd calls bring the actor's TD error (Ape-X), even ones take the store's max
// priority (Schaul Alg. 1), as the two ingestion paths do.
bool InsertOne(PrioritizedReplay& store, const std::vector<float>& row,
               const std::vector<float>& td_errors, size_t i) {
  const auto id = i % 2 == 1 ? store.Insert(row, td_errors[i % kTable]) : store.Insert(row);
  benchmark::DoNotOptimize(id);
  return id.ok();
}

// The full store of this shape the cases share: a family runs its argument sets in order
// and consecutive ones of one shape reuse the fill, and at most one store (1.2 GB at
// 1e6 x 292) is alive. Cases leave it full; their priority updates stay in it.
PrioritizedReplay& FullStore(size_t capacity, size_t width) {
  static std::unique_ptr<PrioritizedReplay> store;
  if (store == nullptr || store->capacity() != capacity || store->row_width() != width) {
    store.reset();
    store = EmptyStore(capacity, width);
    const std::vector<float> row = Normals(width, 1);
    const std::vector<float> td_errors = Normals(kTable, 2);
    for (size_t i = 0; i < capacity; ++i) {
      UBSRL_CHECK(InsertOne(*store, row, td_errors, i), "bench_replay: fill failed");
    }
  }
  return *store;
}

void SetRowRates(benchmark::State& state, size_t rows_per_iteration, size_t width) {
  const auto rows = static_cast<int64_t>(state.iterations() * rows_per_iteration);
  state.SetItemsProcessed(rows);
  state.SetBytesProcessed(rows * static_cast<int64_t>(width * sizeof(float)));
}

void InsertLoop(benchmark::State& state, PrioritizedReplay& store) {
  const std::vector<float> row = Normals(store.row_width(), 3);
  const std::vector<float> td_errors = Normals(kTable, 4);
  size_t i = 0;
  for (auto _ : state) {
    if (!InsertOne(store, row, td_errors, i++)) {
      state.SkipWithError("Insert failed");
      break;
    }
  }
  SetRowRates(state, 1, store.row_width());
}

// Args: capacity, row width.
void BM_Insert(benchmark::State& state) {
  InsertLoop(state, FullStore(state.range(0), state.range(1)));
}

// Args: capacity, row width; runs exactly kPaperCapacity iterations into a fresh store.
void BM_InsertFirstFill(benchmark::State& state) {
  const std::unique_ptr<PrioritizedReplay> store = EmptyStore(state.range(0), state.range(1));
  InsertLoop(state, *store);
}

// Args: capacity, row width, batch B.
void BM_Sample(benchmark::State& state) {
  const PrioritizedReplay& store = FullStore(state.range(0), state.range(1));
  SampleBatch batch(state.range(2), store.row_width());
  const SampleOutput out = batch.output();
  Rng rng(5);
  for (auto _ : state) {
    if (!store.Sample(kBeta, rng, out).ok()) {
      state.SkipWithError("Sample failed");
      break;
    }
    benchmark::DoNotOptimize(out.rows.data());
    benchmark::ClobberMemory();
  }
  SetRowRates(state, batch.size(), store.row_width());
}

// Args: capacity, batch B. The ids of kBatches samples drawn beforehand are updated in
// turn, so a batch's tree paths are not all cached as they are right after its Sample().
void BM_UpdatePriorities(benchmark::State& state) {
  constexpr size_t kBatches = 64;
  PrioritizedReplay& store = FullStore(state.range(0), kCircleWidth);
  const size_t batch = state.range(1);
  std::vector<SampleBatch> samples;
  samples.reserve(kBatches);
  Rng rng(6);
  for (size_t k = 0; k < kBatches; ++k) {
    samples.emplace_back(batch, store.row_width());
    UBSRL_CHECK(store.Sample(kBeta, rng, samples.back().output()).ok(), "bench_replay: Sample");
  }
  std::vector<float> td_errors(batch * kBatches);
  for (float& td : td_errors) td = static_cast<float>(rng.Uniform(0.0, 2.0));
  size_t k = 0;
  for (auto _ : state) {
    const std::span<const float> td(td_errors.data() + k * batch, batch);
    const auto updated = store.UpdatePriorities(samples[k].ids(), td);
    if (!updated.ok()) {
      state.SkipWithError("UpdatePriorities failed");
      break;
    }
    benchmark::DoNotOptimize(*updated);
    k = (k + 1) % kBatches;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * batch));
}

// Argument sets, capacity outermost and batch innermost: consecutive cases of a family share
// FullStore()'s fill.
constexpr int64_t kCapacities[] = {100'000, kPaperCapacity};
constexpr int64_t kWidths[] = {kCircleWidth, kFormationWidth};
constexpr int64_t kBatchSizes[] = {256, 512};

void StoreShapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"capacity", "width"});
  for (int64_t capacity : kCapacities) {
    for (int64_t width : kWidths) b->Args({capacity, width});
  }
}

void SampleShapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"capacity", "width", "batch"});
  for (int64_t capacity : kCapacities) {
    for (int64_t width : kWidths) {
      for (int64_t batch : kBatchSizes) b->Args({capacity, width, batch});
    }
  }
}

void UpdateShapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"capacity", "batch"});
  for (int64_t capacity : kCapacities) {
    for (int64_t batch : kBatchSizes) b->Args({capacity, batch});
  }
}

BENCHMARK(BM_InsertFirstFill)
    ->ArgNames({"capacity", "width"})
    ->Args({kPaperCapacity, kCircleWidth})
    ->Args({kPaperCapacity, kFormationWidth})
    ->Iterations(kPaperCapacity);
BENCHMARK(BM_Insert)->Apply(StoreShapes);
BENCHMARK(BM_Sample)->Apply(SampleShapes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_UpdatePriorities)->Apply(UpdateShapes)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ubsrl::replay
