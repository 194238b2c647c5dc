// The main() of every Google Benchmark binary (ubsrl_benchmark() in cmake/ubsrl_helpers.cmake):
// benchmark_main's, with the malloc tuning every ubsrl binary starts with, so the figures
// are those of the tuned allocator the trainer runs with.
#include <benchmark/benchmark.h>

#include "common/malloc_tuning.h"

int main(int argc, char** argv) {
  ubsrl::TuneMallocForThroughput();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
