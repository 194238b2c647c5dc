// The learner as the benchmarks run it: a config that only ingests, and `ubsrl-learner` as a
// child process.
//
// IngestOnlyConfig: the scenario's default run with a step budget no benchmark reaches,
// update_after at the budget (so the rate limiter never asks for an update round and never
// holds ingestion back), no evaluation and no checkpoint before the final one. Warm-up and
// stores are the defaults: actors act uniformly at random for start_steps, then with the
// (untrained) policy; U_S and U_D hold 1e6 rows each.
//
// LearnerProcess: `ubsrl-learner` (next to this executable) with that config in a run folder
// under `dir`, on 127.0.0.1 with a port of the system's choosing (--port-file); its status
// through GetStatus; stopped by its pid (SIGTERM: it tells its actors, writes its checkpoint
// and exits 0).
#ifndef UBSRL_SERVER_LEARNER_BENCH_LEARNER_PROCESS_H_
#define UBSRL_SERVER_LEARNER_BENCH_LEARNER_PROCESS_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/learner/bench/bench_support.h"
#include "ubsrl/config.pb.h"
#include "ubsrl/v1/learner_service.grpc.pb.h"

namespace ubsrl::learner::bench {

inline constexpr int64_t kIngestOnlySteps = int64_t{1} << 50;

proto::TrainConfig IngestOnlyConfig(const std::string& scenario);

class LearnerProcess {
 public:
  // Starts it and waits (up to 30 s) until it listens.
  static absl::StatusOr<std::unique_ptr<LearnerProcess>> Start(const std::string& scenario,
                                                               const std::string& dir);

  const std::string& address() const { return address_; }
  pid_t pid() const { return child_.process.pid(); }
  Child& child() { return child_; }
  // GetStatus, with a 5 s deadline.
  absl::StatusOr<v1::LearnerStatus> Status();
  // SIGTERM; returns its exit code (0: a clean stop).
  int Stop();

 private:
  LearnerProcess(Child child, std::string address);

  Child child_;
  std::string address_;
  std::unique_ptr<v1::Learner::Stub> stub_;
};

}  // namespace ubsrl::learner::bench

#endif  // UBSRL_SERVER_LEARNER_BENCH_LEARNER_PROCESS_H_
