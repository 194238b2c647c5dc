// `ubsrl-learner`: the learner service (learner.h) behind a gRPC server with the ubsrl.v1
// Learner service, the standard grpc.health.v1 health service ("" and "ubsrl.v1.Learner"
// answer SERVING once the learner is ready, NOT_SERVING while it stops; no token needed) and
// server reflection (only without a token). Loopback by default; TLS and a shared token by
// flags (common/net/security.h), with a warning naming the risk when a non-loopback address
// lacks either. SIGINT/SIGTERM: the actors are told, the checkpoint is
// written, exit 0. Exit 0 also when the step budget is reached; 2 for bad flags or config;
// 1 for a failure while training.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "common/algo/config_validation.h"
#include "common/cli/cli_app.h"
#include "common/log/log.h"
#include "common/net/security.h"
#include "common/process_setup.h"
#include "server/learner/learner.h"
#include "server/learner/prometheus_text.h"
#include "server/learner/service_io.h"
#include "server/tool/config_flags.h"
#include "server/trainer/run_dir.h"

namespace ubsrl::learner {
namespace {

constexpr const char* kProgram = "ubsrl-learner";

struct Flags {
  tool::ConfigFlags config;
  std::string out;
  std::string address = "127.0.0.1:50051";
  std::string port_file;
  std::string metrics_address;  // empty: no metrics endpoint
  bool resume = false;
  bool resume_if_present = false;
  int queue_batches = 16;
  int snapshot_every = 20;
  int64_t tolerance_rounds = 256;
  int max_batch_transitions = 4096;
  bool lockstep = false;
  net::ServerSecurityFlags security;
};

void Log(const std::string& line) { log::Write(log::Level::kInfo, line); }
void Warn(const std::string& line) { log::Write(log::Level::kWarning, line); }

int Serve(Flags f) {
  if (f.resume_if_present) {
    std::error_code error;
    f.resume = std::filesystem::exists(trainer::RunDir(f.out).checkpoint(), error);
  }
  // From the start to the end (service_io.h), so a SIGTERM while the learner loads its
  // checkpoint, or after it has written its last one, only asks for (or repeats) the stop.
  ServiceIo io(&Log);
  auto config = tool::BuildConfig(f.config, f.resume, f.out);
  if (!config.ok()) {
    cli::PrintError(kProgram, std::string(config.status().message()));
    return cli::kExitUsage;
  }
  if (f.resume_if_present) {
    // A service manager starts a finished run again (a reboot): nothing to do is success.
    auto checkpoint = trainer::ReadCheckpoint(trainer::RunDir(f.out).checkpoint());
    if (checkpoint.ok() && checkpoint->env_steps() >= config->steps()) {
      Log(absl::StrFormat("the run in %s is complete (env step %d of %d); nothing to do", f.out,
                          checkpoint->env_steps(), config->steps()));
      return cli::kExitOk;
    }
  }
  // NOT_SERVING as soon as training ends, while the actors are told and the checkpoint is
  // written; set once the server runs.
  grpc::HealthCheckServiceInterface* health = nullptr;
  LearnerOptions options{.out_dir = f.out,
                         .resume = f.resume,
                         .progress = stderr,
                         .queue_batches = f.queue_batches,
                         // Lockstep: a snapshot after every round, and no data before the
                         // round it calls for (LearnerOptions.lockstep).
                         .tolerance_rounds = f.lockstep ? 0 : f.tolerance_rounds,
                         .snapshot_every_rounds = f.lockstep ? 1 : f.snapshot_every,
                         .limits = {.max_transitions = f.max_batch_transitions},
                         .lockstep = f.lockstep,
                         .on_stopping = [&health] {
                           if (health == nullptr) return;
                           health->SetServingStatus(false);
                           health->SetServingStatus("ubsrl.v1.Learner", false);
                         }};
  auto made = Learner::Create(*config, options);
  if (!made.ok()) {
    cli::PrintError(kProgram, std::string(made.status().message()));
    return cli::kExitUsage;
  }
  Learner& learner = **made;
  LearnerService service(&learner, learner.counters(), options.limits);
  learner.set_service(&service);

  auto security = net::MakeServerSecurity(f.security);
  if (!security.ok()) {
    cli::PrintError(kProgram, std::string(security.status().message()));
    return cli::kExitUsage;
  }
  if (!security->warning.empty()) Warn(security->warning);
  if (std::string w = net::ExposureWarning(f.address, *security); !w.empty()) {
    Warn(w);
  }
  service.RequireToken(security->token);
  grpc::EnableDefaultHealthCheckService(true);
  // The health service answers without the token (a load balancer's probe has none; it tells
  // only SERVING or NOT_SERVING). Reflection would describe the API to anyone, so it is on
  // only when no token is required.
  if (security->token.empty()) grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(f.address, security->credentials, &port);
  builder.RegisterService(&service);
  // A full batch plus room for its episode ends and framing.
  const int64_t max_message =
      static_cast<int64_t>(f.max_batch_transitions) * learner.layout().width * 4 + (1 << 20);
  builder.SetMaxReceiveMessageSize(static_cast<int>(std::min<int64_t>(max_message, INT32_MAX)));
  builder.SetMaxSendMessageSize(64 << 20);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    cli::PrintError(kProgram,
                    "cannot listen on " + f.address +
                        (security->tls ? " (in use, not an address of this host, or the TLS "
                                         "certificate and key do not load or do not match?)"
                                       : " (in use, or not an address of this host?)"));
    return cli::kExitUsage;
  }
  if (!f.port_file.empty()) std::ofstream(f.port_file) << port << "\n";
  const proto::TrainConfig& c = learner.experiment().config();
  Log(absl::StrFormat("%s: %s on %s (%d robot(s)), %d env steps, listening on %s (port %d)%s",
                      learner.experiment().experiment_id(), c.algorithm().algo(), c.scenario(),
                      c.robots(), c.steps(), f.address, port, f.resume ? ", resumed" : ""));
  health = server->GetHealthCheckService();
  if (!f.metrics_address.empty()) {
    absl::StatusOr<int> metrics_port = io.ServeMetrics(f.metrics_address, [&learner] {
      v1::LearnerStatus status;
      learner.FillStatus(&status);
      return PrometheusText(status);
    });
    if (!metrics_port.ok()) {
      cli::PrintError(kProgram, std::string(metrics_port.status().message()));
      server->Shutdown(std::chrono::system_clock::now());
      return cli::kExitUsage;
    }
    Log(absl::StrFormat("metrics on http://%s:%d/metrics",
                        f.metrics_address.substr(0, f.metrics_address.rfind(':')), *metrics_port));
  }
  health->SetServingStatus(true);
  health->SetServingStatus("ubsrl.v1.Learner", true);

  auto result = learner.Run();
  // Let the Shutdown messages reach the actors, then close everything.
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  if (!result.ok()) {
    cli::PrintError(kProgram, "training failed: " + std::string(result.status().message()));
    return cli::kExitFailure;
  }
  const std::string updates =
      algo::AlgorithmIsOnPolicy(c.algorithm().algo())
          ? absl::StrFormat("%d rollout updates", result->rollout_updates)
          : absl::StrFormat("%d + %d updates", result->safe_updates, result->unsafe_updates);
  Log(absl::StrFormat("%s at env step %d: %d episodes, %s in %.1f s; checkpoint in %s",
                      result->stopped ? "stopped" : "done", result->env_steps, result->episodes,
                      updates, result->seconds, f.out));
  return cli::kExitOk;
}

}  // namespace
}  // namespace ubsrl::learner

int main(int argc, char** argv) {
  ubsrl::SetUpProcess();
  ubsrl::log::Init(ubsrl::learner::kProgram);
  using ubsrl::learner::Flags;
  CLI::App app("The ubsrl learner service: replay stores, training, parameter snapshots.");
  ubsrl::cli::ConfigureApp(app, ubsrl::learner::kProgram, /*require_command=*/false);
  auto f = std::make_shared<Flags>();
  app.add_option("--out", f->out, "run directory: config, CSV logs, checkpoint.pb, best.pb")
      ->required();
  CLI::Option* resume =
      app.add_flag("--resume", f->resume, "continue the run checkpointed in --out");
  app.add_flag("--resume-if-present", f->resume_if_present,
               "continue the run in --out if it holds a checkpoint, else start it (for a service "
               "manager that restarts the learner)")
      ->excludes(resume);
  ubsrl::tool::AddConfigFlags(&app, &f->config);
  app.add_option("--address", f->address,
                 "where to listen (host:port; port 0 picks a free one); loopback by default");
  app.add_option("--port-file", f->port_file, "write the port listened on to this file");
  app.add_option("--metrics-address", f->metrics_address,
                 "serve Prometheus metrics at http://HOST:PORT/metrics (off by default; "
                 "loopback unless told otherwise)");
  app.add_option("--queue-batches", f->queue_batches, "ingest queue capacity, in batches")
      ->check(CLI::Range(2, 1 << 16));
  CLI::Option* snapshot_every = app.add_option("--snapshot-every", f->snapshot_every,
                                               "update rounds between parameter snapshots")
                                    ->check(CLI::Range(1, 1 << 20));
  CLI::Option* tolerance =
      app.add_option("--tolerance-rounds", f->tolerance_rounds,
                     "rate limiter slack: update rounds data may run ahead of the learner")
          ->check(CLI::Range(int64_t{0}, int64_t{1} << 30));
  app.add_flag("--lockstep", f->lockstep,
               "one actor of one env, which waits for the snapshot of every update: the run is "
               "the one-process trainer's (ubsrl train --local), update for update")
      ->excludes(snapshot_every)
      ->excludes(tolerance);
  app.add_option("--max-batch-transitions", f->max_batch_transitions,
                 "the most transitions one actor batch may carry")
      ->check(CLI::Range(1, 1 << 16));
  ubsrl::net::AddServerSecurityFlags(&app, &f->security);
  int exit_code = ubsrl::cli::kExitOk;
  app.callback([f, &exit_code] { exit_code = ubsrl::learner::Serve(*f); });
  return ubsrl::cli::ParseAndRun(app, argc, argv, exit_code);
}
