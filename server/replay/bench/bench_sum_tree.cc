// ubsrl-bench-replay's SumTree cases: Set() (a priority update: one leaf-to-root pass) and
// Find() (one prefix-sum descent, what Sample() does per item) on a tree of random
// priorities, at leaf indices and prefixes uniform over the tree. They are in the replay
// binary because the tree is the replay library's index and its cost is the part of
// Sample()/UpdatePriorities() these isolate; --benchmark_filter=SumTree runs them alone.
// items_per_second is Set or Find calls.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/rng.h"
#include "server/replay/sum_tree.h"

namespace ubsrl::replay {
namespace {

// Inputs cycle through tables this long (a power of two), drawn before the timed loop; long
// enough that the 1e6 tree's visited paths do not all stay cached.
constexpr size_t kTable = 1 << 16;

// A tree of `capacity` priorities uniform in [0, 1), from a fixed seed.
SumTree RandomTree(size_t capacity, Rng& rng) {
  SumTree tree(capacity);
  for (size_t i = 0; i < capacity; ++i) tree.Set(i, rng.Uniform());
  return tree;
}

// Arg: capacity.
void BM_SumTreeSet(benchmark::State& state) {
  Rng rng(7);
  SumTree tree = RandomTree(state.range(0), rng);
  std::vector<size_t> indices(kTable);
  std::vector<double> priorities(kTable);
  for (size_t k = 0; k < kTable; ++k) {
    indices[k] = rng.Below(tree.capacity());
    priorities[k] = rng.Uniform();
  }
  size_t k = 0;
  for (auto _ : state) {
    tree.Set(indices[k], priorities[k]);
    k = (k + 1) % kTable;
  }
  benchmark::DoNotOptimize(tree.Total());
  state.SetItemsProcessed(state.iterations());
}

// Arg: capacity.
void BM_SumTreeFind(benchmark::State& state) {
  Rng rng(8);
  const SumTree tree = RandomTree(state.range(0), rng);
  std::vector<double> prefixes(kTable);
  for (double& prefix : prefixes) prefix = rng.Uniform(0.0, tree.Total());
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tree.Find(prefixes[k]));
    k = (k + 1) % kTable;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_SumTreeSet)->ArgName("capacity")->Arg(10'000)->Arg(100'000)->Arg(1'000'000);
BENCHMARK(BM_SumTreeFind)->ArgName("capacity")->Arg(10'000)->Arg(100'000)->Arg(1'000'000);

}  // namespace
}  // namespace ubsrl::replay
