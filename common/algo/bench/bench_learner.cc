// ubsrl-bench-learner: speed of the learning core on one core.
//   - updates/s and effective GFLOP/s of one full UBSRL update (evolution tier on a U_S
//     batch + recovery tier on a U_D batch) at batch 512, for 1 and 3 robots and two
//     network widths;
//   - the same for a plain TD3/MATD3 update (twin critics, delayed actor), the figure to
//     set against PyTorch's (the Zen 5 PyTorch reference: 98 updates/s for one agent, 33/s for
//     three, one core, 60-dim obs, 256-wide layers);
//   - the single-core GEMM rate of this build (512x256 * 256x256, float); the ratio of an
//     update's GFLOP/s to it is the efficiency figure.
// FLOPs are counted exactly: every matrix product goes through nn::Gemm, which counts
// 2 m n k per call. Elementwise work (activations, Adam) is time but not counted.
//
//   - with --precision bf16 (or both), the same updates with algorithm.precision "bf16"
//     (bf16 operands, fp32 sums: common/nn/bf16_gemm.h), next to the bf16 GEMM rate.
//   - with --schedule concurrent (or both), the two-tier algorithms' rounds with
//     concurrent_tiers (the recovery step on a second thread, so two cores): rounds/s, and
//     GFLOP/s as the same products per round (counted on the sequential schedule, which
//     runs them all on this thread) times rounds/s. Its "% of GEMM" is against one core's.
//
//   ubsrl-bench-learner [--seconds S] [--algo ubsrl,td3] [--robots 1,3] [--widths 64,256]
//                       [--precision fp32|bf16|both] [--schedule sequential|concurrent|both]
//                       [--json]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "common/algo/algorithm.h"
#include "common/algo/config_validation.h"
#include "common/algo/transition.h"
#include "common/malloc_tuning.h"
#include "common/nn/gemm.h"
#include "common/rng.h"

ABSL_FLAG(double, seconds, 2.0, "timed seconds per configuration");
ABSL_FLAG(bool, json, false, "print JSON");
ABSL_FLAG(std::vector<std::string>, algo, std::vector<std::string>({"ubsrl", "td3"}),
          "algorithms to measure (comma-separated)");
ABSL_FLAG(std::vector<std::string>, robots, std::vector<std::string>({"1", "3"}),
          "robot counts to measure (comma-separated)");
ABSL_FLAG(std::vector<std::string>, widths, std::vector<std::string>({"64", "256"}),
          "hidden-layer widths to measure (comma-separated)");
ABSL_FLAG(std::string, precision, "fp32",
          "products' arithmetic: fp32, bf16 (algorithm.precision) or both");
ABSL_FLAG(std::string, schedule, "sequential",
          "update rounds of the two-tier algorithms: sequential (one core), concurrent "
          "(algorithm.concurrent_tiers, two threads) or both");

namespace ubsrl::algo {
namespace {

using Clock = std::chrono::steady_clock;

struct Row {
  std::string algo, precision, schedule;
  int robots, width;
  double updates_per_second, gflops;
};

double GemmRate(double seconds, nn::Precision precision) {
  nn::Matrix a = nn::Matrix::Random(512, 256), b = nn::Matrix::Random(256, 256);
  nn::Matrix c(512, 256);
  nn::GemmWorkspace ws;
  ws.set_precision(precision);
  double best = 0;
  for (int rep = 0; rep < 5; ++rep) {
    nn::Gemm(nn::Transpose::kNo, a, nn::Transpose::kNo, b, nn::GemmUpdate::kAssign, c, &ws);
    int64_t n = 0;
    const auto t0 = Clock::now();
    double elapsed = 0;
    while (elapsed < seconds / 5) {
      nn::Gemm(nn::Transpose::kNo, a, nn::Transpose::kNo, b, nn::GemmUpdate::kAssign, c, &ws);
      ++n;
      elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    best = std::max(best, 2.0 * 512 * 256 * 256 * n / elapsed / 1e9);
  }
  return best;
}

// `flops_per_update` > 0: the products of one update, for a schedule whose products do not
// all run on this thread (GemmFlops() counts the calling thread's).
Row Measure(const std::string& algo, const std::string& precision, bool concurrent, int robots,
            int width, double seconds, double flops_per_update = 0) {
  const EnvDims dims{.robots = robots, .obs = 60, .state = 60 * robots, .action = 2};
  proto::AlgorithmConfig config;
  config.set_algo(algo);
  config.set_precision(precision);
  config.set_batch_size(512);
  config.set_concurrent_tiers(concurrent);
  for (auto* n : {config.mutable_actor(), config.mutable_critic(), config.mutable_lyapunov()}) {
    n->add_hidden(width);
    n->add_hidden(width);
  }
  auto made = MakeAlgorithm(config, dims, 1);
  if (!made.ok()) {
    std::fprintf(stderr, "ubsrl-bench-learner: %s\n", made.status().ToString().c_str());
    std::exit(2);
  }
  Algorithm& a = **made;
  const TransitionLayout layout(dims);
  nn::Matrix rows = nn::Matrix::Random(layout.width, 512);
  rows.row(layout.done).setZero();
  nn::Vector weights = nn::Vector::Ones(512);
  const Batch batch{&layout, nn::ConstMatrixMap(rows.data(), layout.width, 512),
                    nn::ConstVectorMap(weights.data(), 512)};
  std::vector<float> priorities(512), unsafe_priorities(512);
  Rng rng(2);
  const Batch* unsafe = a.uses_unsafe_store() ? &batch : nullptr;
  auto update = [&] { a.UpdateRound(&batch, priorities, unsafe, unsafe_priorities, rng); };
  for (int i = 0; i < 10; ++i) update();
  const uint64_t flops0 = nn::GemmFlops();
  int64_t n = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  while (elapsed < seconds || n < 4) {
    update();
    ++n;
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  const double flops = flops_per_update > 0 ? flops_per_update * static_cast<double>(n)
                                            : static_cast<double>(nn::GemmFlops() - flops0);
  return {algo,
          precision,
          concurrent ? "concurrent" : "sequential",
          robots,
          width,
          n / elapsed,
          flops / elapsed / 1e9};
}

}  // namespace
}  // namespace ubsrl::algo

int main(int argc, char** argv) {
  ubsrl::TuneMallocForThroughput();
  absl::SetProgramUsageMessage(
      "ubsrl-bench-learner [--seconds S] [--algo ubsrl,td3] [--robots 1,3] [--widths 64,256] "
      "[--precision fp32|bf16|both] [--schedule sequential|concurrent|both] [--json]");
  absl::ParseCommandLine(argc, argv);
  const double seconds = absl::GetFlag(FLAGS_seconds);
  if (!(seconds > 0)) {
    std::fprintf(stderr, "ubsrl-bench-learner: --seconds must be > 0\n");
    return 2;
  }
  const std::string precision = absl::GetFlag(FLAGS_precision);
  std::vector<std::string> precisions;
  if (precision == "fp32" || precision == "both") precisions.push_back("fp32");
  if (precision == "bf16" || precision == "both") precisions.push_back("bf16");
  if (precisions.empty()) {
    std::fprintf(stderr, "ubsrl-bench-learner: --precision must be fp32, bf16 or both\n");
    return 2;
  }
  if (precisions.back() == "bf16" && !ubsrl::nn::Bf16Supported()) {
    std::fprintf(stderr,
                 "ubsrl-bench-learner: this CPU has no AVX512-BF16; the bf16 figures are the "
                 "emulated path's\n");
  }
  const std::string schedule = absl::GetFlag(FLAGS_schedule);
  if (schedule != "sequential" && schedule != "concurrent" && schedule != "both") {
    std::fprintf(stderr,
                 "ubsrl-bench-learner: --schedule must be sequential, concurrent or both\n");
    return 2;
  }
  const bool json = absl::GetFlag(FLAGS_json);
  std::vector<int> counts, widths;
  for (const auto& [flag, out] : {std::pair{absl::GetFlag(FLAGS_robots), &counts},
                                  std::pair{absl::GetFlag(FLAGS_widths), &widths}}) {
    for (const std::string& v : flag) {
      int n = 0;
      if (!absl::SimpleAtoi(v, &n) || n < 1 || n > 4096) {
        std::fprintf(stderr, "ubsrl-bench-learner: '%s' is not a robot count or width\n",
                     v.c_str());
        return 2;
      }
      out->push_back(n);
    }
  }
  // The efficiency figure is against the fp32 GEMM, the rate Eigen reaches on this core.
  const double gemm = ubsrl::algo::GemmRate(seconds, ubsrl::nn::Precision::kFp32);
  double gemm_bf16 = 0;
  if (precisions.back() == "bf16") {
    gemm_bf16 = ubsrl::algo::GemmRate(seconds, ubsrl::nn::Precision::kBf16);
  }
  std::vector<ubsrl::algo::Row> rows;
  // Keeps a row, and prints it at once unless the output is JSON.
  const auto add = [&](const ubsrl::algo::Row& r) {
    rows.push_back(r);
    if (json) return;
    std::printf(
        "%-6s %s %-10s robots %d width %3d: %8.1f updates/s  %6.1f GFLOP/s  (%3.0f%% of fp32 "
        "GEMM)\n",
        r.algo.c_str(), r.precision.c_str(), r.schedule.c_str(), r.robots, r.width,
        r.updates_per_second, r.gflops, 100 * r.gflops / gemm);
    std::fflush(stdout);
  };
  for (const std::string& p : precisions) {
    for (const std::string& algo : absl::GetFlag(FLAGS_algo)) {
      for (int robots : counts) {
        for (int width : widths) {
          const bool two_tiers = ubsrl::algo::AlgorithmUsesUnsafeStore(algo);
          // The sequential row also gives the concurrent one its products per round.
          const auto seq = ubsrl::algo::Measure(algo, p, false, robots, width, seconds);
          if (schedule != "concurrent" || !two_tiers) add(seq);
          if (schedule != "sequential" && two_tiers) {
            add(ubsrl::algo::Measure(algo, p, true, robots, width, seconds,
                                     seq.gflops * 1e9 / seq.updates_per_second));
          }
        }
      }
    }
  }
  if (json) {
    std::printf(
        "{\"gemm_gflops\": %.1f, \"gemm_bf16_gflops\": %.1f, \"batch\": 512, "
        "\"updates\": [\n",
        gemm, gemm_bf16);
    for (size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      std::printf(
          "  {\"algo\": \"%s\", \"precision\": \"%s\", \"schedule\": \"%s\", \"robots\": %d, "
          "\"width\": %d, \"updates_per_second\": %.1f, \"gflops\": %.1f, "
          "\"fraction_of_gemm\": %.3f}%s\n",
          r.algo.c_str(), r.precision.c_str(), r.schedule.c_str(), r.robots, r.width,
          r.updates_per_second, r.gflops, r.gflops / gemm, i + 1 < rows.size() ? "," : "");
    }
    std::printf("]}\n");
  } else {
    std::printf("single-core GEMM 512x256*256x256: %.1f GFLOP/s fp32", gemm);
    if (gemm_bf16 > 0) std::printf(", %.1f GFLOP/s bf16", gemm_bf16);
    std::printf("\n");
  }
  return 0;
}
