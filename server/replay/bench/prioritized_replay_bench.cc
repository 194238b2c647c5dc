// Throughput of one replay store at the paper's size (capacity 1e6) with 150-float rows:
// Insert (first fill, then steady-state overwrite), Sample(512) and UpdatePriorities(512).
// Built with the benchmarks, never run by ctest. Usage: prioritized_replay_bench [width]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "common/malloc_tuning.h"
#include "common/rng.h"
#include "server/replay/prioritized_replay.h"

namespace ubsrl::replay {
namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int Run(size_t width) {
  constexpr size_t kCapacity = 1'000'000;
  constexpr size_t kBatch = 512;
  constexpr int kRounds = 2000;
  ReplayConfig config;
  config.capacity = kCapacity;
  config.batch_size = kBatch;
  auto created = PrioritizedReplay::Create(config, width);
  if (!created.ok()) {
    std::fprintf(stderr, "%s\n", created.status().ToString().c_str());
    return 1;
  }
  PrioritizedReplay& replay = **created;
  Rng rng(1);
  std::vector<float> row(width);
  for (float& v : row) v = static_cast<float>(rng.Normal());
  const double row_mb = static_cast<double>(width * sizeof(float)) / 1e6;

  for (const char* phase : {"first fill", "overwrite"}) {
    const auto start = std::chrono::steady_clock::now();
    for (size_t i = 0; i < kCapacity; ++i) {
      const auto id = i % 2 == 0 ? replay.Insert(row) : replay.Insert(row, row[i % width]);
      if (!id.ok()) return 1;
    }
    const double s = Seconds(start);
    std::printf("insert (%s): %.2f M rows/s, %.0f MB/s, %.0f ns/row\n", phase, kCapacity / s / 1e6,
                kCapacity * row_mb / s, s / kCapacity * 1e9);
  }

  SampleBatch out(kBatch, width);
  std::vector<float> td_errors(kBatch);
  double sample_s = 0.0;
  double update_s = 0.0;
  for (int round = 0; round < kRounds; ++round) {
    auto start = std::chrono::steady_clock::now();
    if (!replay.Sample(0.4, rng, out.output()).ok()) return 1;
    sample_s += Seconds(start);
    for (float& td : td_errors) td = static_cast<float>(rng.Uniform(0.0, 2.0));
    start = std::chrono::steady_clock::now();
    if (!replay.UpdatePriorities(out.ids(), td_errors).ok()) return 1;
    update_s += Seconds(start);
  }
  std::printf("sample(%zu): %.0f batches/s, %.1f us/batch, %.2f M rows/s\n", kBatch,
              kRounds / sample_s, sample_s / kRounds * 1e6, kRounds * kBatch / sample_s / 1e6);
  std::printf("update_priorities(%zu): %.0f batches/s, %.1f us/batch\n", kBatch, kRounds / update_s,
              update_s / kRounds * 1e6);
  return 0;
}

}  // namespace
}  // namespace ubsrl::replay

int main(int argc, char** argv) {
  ubsrl::TuneMallocForThroughput();
  const size_t width = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 150;
  return ubsrl::replay::Run(width);
}
