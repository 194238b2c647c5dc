#include "server/learner/bench/synthetic_actor.h"

#include <chrono>
#include <cstdint>
#include <cstring>
#include <thread>
#include <vector>

#include "absl/random/random.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "actors/channel.h"
#include "actors/learner_link.h"
#include "common/algo/transition.h"
#include "common/cli/cli_app.h"
#include "common/net/security.h"
#include "common/rng.h"
#include "common/stop_signal.h"

namespace ubsrl::learner::bench {
namespace {

constexpr absl::Duration kPoll = absl::Milliseconds(20);
constexpr std::chrono::seconds kDrain{5};     // the wait for the last acks, and for the end
constexpr std::chrono::seconds kConnect{30};  // handshake attempts until this old

// The batch messages a stream sends: variants[k] carries k episode ends.
std::vector<v1::ActorMessage> BatchVariants(const v1::Experiment& e, uint64_t epoch, int rows,
                                            int episode_steps) {
  const int max_episodes = rows / episode_steps + 1;
  v1::ActorMessage plain;
  v1::TransitionBatch* b = plain.mutable_batch();
  b->set_experiment_id(e.experiment_id());
  b->set_stream_epoch(epoch);
  b->set_width(e.transition_width());
  b->set_count(rows);
  b->set_rows(SyntheticRows(e, rows, epoch));
  std::vector<v1::ActorMessage> variants(max_episodes + 1, plain);
  for (int k = 1; k <= max_episodes; ++k) {
    for (int n = 0; n < k; ++n) {
      v1::EpisodeEnd* end = variants[k].mutable_batch()->add_episodes();
      end->set_episode_return(1.0);
      end->set_episode_cost(0.0);
      end->set_steps(episode_steps);
      end->set_outcome("timeout");
      for (int i = 0; i < e.robots(); ++i) end->add_robot_costs(0.0);
      end->set_wall_seconds(1.0);
    }
  }
  return variants;
}

// Nonzero and different for every run of the process, as an actor's.
uint64_t DrawEpoch() {
  absl::BitGen bits;
  return absl::Uniform<uint64_t>(absl::IntervalClosed, bits, 1, UINT64_MAX);
}

}  // namespace

std::string SyntheticRows(const v1::Experiment& experiment, int rows, uint64_t seed) {
  const algo::TransitionLayout layout({.robots = experiment.robots(),
                                       .obs = experiment.obs_dim(),
                                       .state = experiment.state_dim(),
                                       .action = experiment.action_dim()});
  const algo::EnvDims& d = layout.dims;
  Rng rng(seed);
  std::vector<float> row(layout.width);
  std::string bytes(static_cast<size_t>(rows) * layout.width * sizeof(float), '\0');
  for (int r = 0; r < rows; ++r) {
    for (float& x : row) x = static_cast<float>(rng.Normal());
    const auto fill = [&](int first, int n, double lo, double hi) {
      for (int c = first; c < first + n; ++c) row[c] = static_cast<float>(rng.Uniform(lo, hi));
    };
    fill(layout.action, d.robots * d.action, -1, 1);
    fill(layout.cost, d.robots, 0, 0);
    fill(layout.trigger, d.robots, 0, 0.3);
    fill(layout.next_trigger, d.robots, 0, 0.3);
    fill(layout.done, 1, 0, 0);
    fill(layout.tier, d.robots, 0, 0);
    std::memcpy(bytes.data() + static_cast<size_t>(r) * layout.width * sizeof(float), row.data(),
                row.size() * sizeof(float));
  }
  return bytes;
}

SyntheticActorResult RunSyntheticActor(const SyntheticActorOptions& o) {
  SyntheticActorResult result;
  const uint64_t epoch = DrawEpoch();
  v1::Hello hello;
  hello.set_actor_id(o.id);
  hello.set_host("ubsrl-bench-ingest");
  hello.set_envs(1);
  hello.set_build_version(cli::VersionText("ubsrl"));
  hello.set_stream_epoch(epoch);
  hello.set_next_sequence(1);
  // The watchdog's grace outlasts the drain below: the stream ends by itself.
  actor::LearnerLink link(actor::MakeLearnerChannel(o.address, net::PlaintextClientSecurity()),
                          {.stop_grace = 3 * kDrain});
  // As the actor does, a handshake that fails for a retryable reason is tried again: with
  // many streams connecting at once, a connection attempt can time out (actors/channel.cc
  // sets gRPC's minimum reconnect backoff, which is also its connect timeout, to 100 ms).
  absl::StatusOr<v1::Experiment> experiment = link.Open(hello);
  const auto give_up = std::chrono::steady_clock::now() + kConnect;
  while (!experiment.ok() && actor::IsRetryable(experiment.status()) && !StopRequested() &&
         std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    experiment = link.Open(hello);
  }
  if (!experiment.ok()) {
    result.status = experiment.status();
    return result;
  }
  std::vector<v1::ActorMessage> variants =
      BatchVariants(*experiment, epoch, o.batch, o.episode_steps);
  actor::Inbox& inbox = link.inbox();
  uint64_t sequence = 0;
  int64_t rows = 0;
  while (!StopRequested() && !inbox.ended()) {
    const uint64_t generation = inbox.generation();
    if (sequence - inbox.acked() >= static_cast<uint64_t>(o.max_unacked)) {
      inbox.Wait(generation, kPoll);
      continue;
    }
    const int64_t episodes = (rows + o.batch) / o.episode_steps - rows / o.episode_steps;
    v1::ActorMessage& m = variants[episodes];
    m.mutable_batch()->set_sequence(sequence + 1);
    if (!link.Write(m)) break;  // the stream is gone: Close() says why
    ++sequence;
    rows += o.batch;
  }
  const auto deadline = std::chrono::steady_clock::now() + kDrain;
  while (inbox.acked() < sequence && !inbox.ended() &&
         std::chrono::steady_clock::now() < deadline) {
    inbox.Wait(inbox.generation(), kPoll);
  }
  result.batches_sent = static_cast<int64_t>(sequence);
  result.batches_acked = static_cast<int64_t>(inbox.acked());
  result.transitions_sent = rows;
  if (!inbox.ended()) {
    link.WritesDone();
    inbox.WaitEnded(absl::FromChrono(kDrain));
  }
  result.status = link.Close();
  if (result.status.ok() && result.batches_acked < result.batches_sent) {
    result.status = absl::DataLossError(absl::StrFormat("%d of %d batches not acked",
                                                        result.batches_sent - result.batches_acked,
                                                        result.batches_sent));
  }
  return result;
}

}  // namespace ubsrl::learner::bench
