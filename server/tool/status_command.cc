// `ubsrl status [--learner ADDR] [--json] [--watch [--interval S]]`: a running learner's
// status (proto/ubsrl/v1/learner_service.proto LearnerStatus) as a readable table, or as
// protobuf's JSON of the message (docs/distributed.md, "Status").
// `ubsrl status --health [--watch]`: the standard grpc.health.v1 check of the learner service
// (proto/health/health_probe.proto): prints SERVING or NOT_SERVING, exit 0 only for SERVING;
// with --watch, every change until the learner goes away (exit 0 once it was seen serving).
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/net/security.h"
#include "health/health_probe.grpc.pb.h"
#include "server/tool/commands.h"
#include "server/tool/episode_report.h"
#include "server/tool/status_table.h"
#include "ubsrl/v1/learner_service.grpc.pb.h"

namespace ubsrl::tool {
namespace {

// The name ubsrl-learner registers with the health service, beside "" for the server.
constexpr char kLearnerService[] = "ubsrl.v1.Learner";

struct StatusOptions {
  std::string learner = "127.0.0.1:50051";
  bool json = false, watch = false, health = false;
  double interval = 1.0;
  double timeout = 5.0;
  net::ClientSecurityFlags security;
};

void Print(const v1::LearnerStatus& status, bool json) {
  if (json) {
    PrintJson(status);
    std::printf("\n");
  } else {
    std::fputs(StatusTable(status).c_str(), stdout);
  }
  std::fflush(stdout);
}

std::string Unreachable(const StatusOptions& o, const grpc::Status& s, bool tls) {
  if (s.error_code() == grpc::StatusCode::UNAUTHENTICATED) {
    return absl::StrFormat("the learner at %s refused the call: %s", o.learner, s.error_message());
  }
  const net::ConnectHint hint = net::TlsHint(s.error_message(), tls);
  return absl::StrFormat("no learner answered at %s: %s (%s)", o.learner, s.error_message(),
                         !hint.text.empty() ? hint.text
                         : s.error_code() == grpc::StatusCode::UNAVAILABLE
                             ? "is ubsrl-learner running there? see --learner"
                             : "code " + std::to_string(s.error_code()));
}

const char* ServingName(grpc::health::v1::HealthCheckResponse::ServingStatus s) {
  return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(s).c_str();
}

int RunHealth(const StatusOptions& o, const std::shared_ptr<grpc::Channel>& channel,
              const net::ClientSecurity& security) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(kLearnerService);
  grpc::health::v1::HealthCheckResponse response;
  grpc::ClientContext context;
  security.Apply(&context);
  if (!o.watch) {
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(static_cast<int64_t>(o.timeout * 1000)));
    const grpc::Status s = stub->Check(&context, request, &response);
    if (!s.ok()) {
      PrintError(Unreachable(o, s, security.tls));
      return kExitFailure;
    }
    std::printf("%s\n", ServingName(response.status()));
    return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? kExitOk
                                                                               : kExitFailure;
  }
  std::unique_ptr<grpc::ClientReader<grpc::health::v1::HealthCheckResponse>> reader =
      stub->Watch(&context, request);
  bool served = false;
  std::optional<grpc::health::v1::HealthCheckResponse::ServingStatus> last;
  while (reader->Read(&response)) {
    served |= response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
    if (last == response.status()) continue;  // the server may repeat itself
    last = response.status();
    std::printf("%s\n", ServingName(response.status()));
    std::fflush(stdout);
  }
  const grpc::Status s = reader->Finish();
  if (!served) {
    if (!s.ok()) PrintError(Unreachable(o, s, security.tls));
    return kExitFailure;
  }
  return kExitOk;
}

int RunStatus(const StatusOptions& o) {
  absl::StatusOr<net::ClientSecurity> security = net::MakeClientSecurity(o.security);
  if (!security.ok()) {
    PrintError(std::string(security.status().message()));
    return kExitUsage;
  }
  if (!security->warning.empty()) PrintError("warning: " + security->warning);
  grpc::ChannelArguments args;
  security->Apply(&args);
  auto channel = grpc::CreateCustomChannel(o.learner, security->credentials, args);
  if (o.health) return RunHealth(o, channel, *security);
  auto stub = v1::Learner::NewStub(channel);
  if (!o.watch) {
    grpc::ClientContext context;
    security->Apply(&context);
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(static_cast<int64_t>(o.timeout * 1000)));
    v1::LearnerStatus status;
    const grpc::Status s = stub->GetStatus(&context, v1::GetStatusRequest(), &status);
    if (!s.ok()) {
      PrintError(Unreachable(o, s, security->tls));
      return kExitFailure;
    }
    Print(status, o.json);
    return kExitOk;
  }
  grpc::ClientContext context;
  security->Apply(&context);
  v1::WatchStatusRequest request;
  request.set_interval_seconds(o.interval);
  std::unique_ptr<grpc::ClientReader<v1::LearnerStatus>> reader =
      stub->WatchStatus(&context, request);
  v1::LearnerStatus status;
  int seen = 0;
  while (reader->Read(&status)) {
    if (seen++ > 0 && !o.json) std::printf("\n");
    Print(status, o.json);
  }
  const grpc::Status s = reader->Finish();
  if (!s.ok() && seen == 0) {
    PrintError(Unreachable(o, s, security->tls));
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void AddStatusCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<StatusOptions>();
  CLI::App* c = app.add_subcommand("status", "a running learner's status (ubsrl.v1 GetStatus)");
  c->add_option("--learner", o->learner, "the learner's address");
  CLI::Option* json = c->add_flag("--json", o->json, "print the status message as JSON");
  c->add_flag("--health", o->health,
              "only the grpc.health.v1 check: SERVING (exit 0) or NOT_SERVING (exit 1); with "
              "--watch, each change")
      ->excludes(json);
  c->add_flag("--watch", o->watch, "keep printing it (WatchStatus) until the learner stops");
  c->add_option("--interval", o->interval, "seconds between --watch updates")
      ->check(CLI::Range(0.05, 3600.0));
  c->add_option("--timeout", o->timeout, "seconds to wait for an answer")
      ->check(CLI::Range(0.1, 600.0));
  net::AddClientSecurityFlags(c, &o->security);
  c->callback([o, exit_code] { *exit_code = RunStatus(*o); });
}

}  // namespace ubsrl::tool
