// The actor process (`ubsrl-actor`, docs/design.md §2): K environments stepped with the learner's
// newest policy, their transitions streamed to the learner in batches over one Connect
// stream, reconnecting whenever the stream fails.
//
// Threads: the stepping thread (Run) steps the envs, builds batches and writes them on the
// stream (gRPC sync API); one reader thread per stream fills an Inbox with snapshots, acks
// and Shutdown (learner_link.h); a watchdog bounds the handshake and the stop.
//
// The rules:
//  - Handshake: Hello{actor_id, host, envs, build_version = cli::VersionText("ubsrl"),
//    stream_epoch}, then the Experiment. Refused (exit 2) when its build_version or the
//    shapes of the scenario made here from its config differ (handshake.h), or when the
//    learner refuses the Hello. Stepping starts with the first policy_snapshot.
//  - Start steps: contract with the learner: its snapshots carry uniform_random until its env
//    steps reach config.start_steps (off-policy algorithms; on-policy ones have no warm-up).
//    The actor acts uniform random (tiers from triggers, as the local trainer) while the
//    newest snapshot says so, and with the policy (exploration on) from the first that does
//    not.
//  - Noise: the snapshot's exploration_noise times --noise-scale (Ape-X's per-actor noise).
//  - Batching: a batch is sealed at max_rows rows (--batch-transitions, at most the
//    Experiment's max_batch_transitions) or when its first row is --batch-age-ms old, and
//    before the first row of a new policy version (one policy_version per batch).
//  - Back-pressure: at most --max-unacked-batches sealed, unacked batches. Connected, the
//    actor steps only when the batches that step could seal fit, so nothing is dropped;
//    a learner that stops reading also blocks Write (HTTP/2 flow control).
//  - Reconnect: when the stream fails (not on a refusal), after a backoff delay (100 ms
//    doubling to 5 s, full jitter; back to 100 ms after a stream that lived 2 s or more):
//    Hello again with the same epoch, drop the batches through Experiment.acked_sequence,
//    resend the rest in order. Disconnected, the actor keeps stepping until the buffer is
//    full and then pauses; a step that seals more batches than there is room for drops the
//    oldest (logged, counted).
//  - Refusal: a stream the learner ends with INVALID_ARGUMENT, FAILED_PRECONDITION or
//    another non-retryable code (learner_link.h IsRetryable): the status is logged, exit 1.
//  - Stop: SIGINT/SIGTERM: seal and send what is batched, wait up to 2 s for the acks,
//    WritesDone, exit 0. A Shutdown from the learner: nothing more is written (the message's
//    contract), WritesDone, exit 0. Either way the counters are logged.
#ifndef UBSRL_ACTORS_ACTOR_H_
#define UBSRL_ACTORS_ACTOR_H_

#include <cstdint>
#include <optional>
#include <string>

#include "common/net/security.h"

namespace ubsrl::actor {

struct ActorOptions {
  std::string learner = "127.0.0.1:50051";
  int envs = 1;
  std::string id;                // empty: DefaultActorId()
  std::optional<uint64_t> seed;  // acting generator; default: ActingSeed(config seed, index)
  double noise_scale = 1.0;
  int batch_transitions = 256;
  int batch_age_ms = 50;
  int max_unacked_batches = 64;
  net::ClientSecurityFlags security;  // TLS and the token (common/net/security.h)
};

// "<hostname>-<pid>", with characters outside [A-Za-z0-9._-] replaced by '-', at most 64.
std::string DefaultActorId();
// Whether `id` is a valid Hello.actor_id: [A-Za-z0-9._-]{1,64}.
bool ValidActorId(const std::string& id);

// Runs the actor until it is stopped or fails; returns the process exit code: 0 stopped
// (signal or the learner's Shutdown), 1 a failure (a refused batch, a bad snapshot),
// 2 a refused handshake or sizes that cannot work.
int RunActor(const ActorOptions& options);

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_ACTOR_H_
