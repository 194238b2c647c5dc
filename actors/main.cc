// `ubsrl-actor`: one actor process (actors/actor.h). Flags as in common/cli: --help and
// --version on stdout with exit 0, a bad flag as one line on stderr with exit 2.
#include <string>

#include "actors/actor.h"
#include "common/cli/cli_app.h"
#include "common/net/security.h"
#include "common/process_setup.h"

int main(int argc, char** argv) {
  ubsrl::SetUpProcess();
  using ubsrl::actor::ActorOptions;
  ActorOptions o;
  CLI::App app(
      "Step K environments with the learner's policy and stream their transitions to the "
      "learner (reconnects on failure; SIGINT/SIGTERM flushes and exits 0).");
  ubsrl::cli::ConfigureApp(app, "ubsrl-actor", /*require_command=*/false);
  app.add_option("--learner", o.learner, "the learner's address, host:port");
  app.add_option("--envs", o.envs, "environments stepped together (one batched forward pass)")
      ->check(CLI::Range(1, 4096));
  app.add_option("--id", o.id, "actor id, [A-Za-z0-9._-]{1,64} (default: hostname-pid)")
      ->check(CLI::Validator(
          [](std::string& id) {
            return ubsrl::actor::ValidActorId(id) ? std::string()
                                                  : "must be 1 to 64 of [A-Za-z0-9._-]";
          },
          "ID"));
  app.add_option("--seed", o.seed,
                 "seed of the exploration noise and random actions (default: from the "
                 "experiment's seed and this actor's index)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--noise-scale", o.noise_scale,
                 "multiplies the snapshot's exploration noise (Ape-X per-actor noise)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--batch-transitions", o.batch_transitions,
                 "transitions per batch (at most the learner's limit)")
      ->check(CLI::Range(1, 65536));
  app.add_option("--batch-age-ms", o.batch_age_ms,
                 "a batch is sent when its first transition is this old")
      ->check(CLI::Range(1, 60000));
  app.add_option("--max-unacked-batches", o.max_unacked_batches,
                 "batches sent but not acked before stepping pauses")
      ->check(CLI::Range(1, 65536));
  ubsrl::net::AddClientSecurityFlags(&app, &o.security);
  int exit_code = ubsrl::cli::kExitOk;
  app.callback([&] { exit_code = ubsrl::actor::RunActor(o); });
  return ubsrl::cli::ParseAndRun(app, argc, argv, exit_code);
}
