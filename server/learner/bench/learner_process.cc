#include "server/learner/bench/learner_process.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_format.h"
#include "google/protobuf/text_format.h"

namespace ubsrl::learner::bench {

proto::TrainConfig IngestOnlyConfig(const std::string& scenario) {
  proto::TrainConfig c;
  c.set_scenario(scenario);
  c.set_steps(kIngestOnlySteps);
  c.set_update_after(kIngestOnlySteps);
  c.set_eval_every(kIngestOnlySteps);
  c.set_eval_episodes(0);
  c.set_checkpoint_every(kIngestOnlySteps);
  return c;
}

LearnerProcess::LearnerProcess(Child child, std::string address)
    : child_(std::move(child)),
      address_(std::move(address)),
      stub_(
          v1::Learner::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()))) {
}

absl::StatusOr<std::unique_ptr<LearnerProcess>> LearnerProcess::Start(const std::string& scenario,
                                                                      const std::string& dir) {
  const std::string config_path = dir + "/ingest_only.pbtxt", port_path = dir + "/port";
  std::string text;
  google::protobuf::TextFormat::PrintToString(IngestOnlyConfig(scenario), &text);
  std::ofstream(config_path) << text;
  std::remove(port_path.c_str());
  const std::vector<std::string> argv = {ExecutableDir() + "/ubsrl-learner",
                                         "--config",
                                         config_path,
                                         "--out",
                                         dir + "/run",
                                         "--address",
                                         "127.0.0.1:0",
                                         "--port-file",
                                         port_path};
  absl::StatusOr<Child> child = Child::Spawn(argv, dir + "/learner.log");
  if (!child.ok()) return child.status();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  int port = 0;
  while (port == 0) {
    if (std::optional<int> code = child->process.Poll()) {
      return absl::InternalError(
          absl::StrFormat("ubsrl-learner exited with %d: %s", *code, child->LogTail()));
    }
    if (std::chrono::steady_clock::now() > deadline) {
      return absl::DeadlineExceededError("ubsrl-learner did not listen within 30 s: " +
                                         child->LogTail());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ifstream in(port_path);
    if (!(in >> port)) port = 0;
  }
  return std::unique_ptr<LearnerProcess>(
      new LearnerProcess(*std::move(child), absl::StrFormat("127.0.0.1:%d", port)));
}

absl::StatusOr<v1::LearnerStatus> LearnerProcess::Status() {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  v1::LearnerStatus status;
  const grpc::Status s = stub_->GetStatus(&context, v1::GetStatusRequest(), &status);
  if (!s.ok()) {
    return absl::Status(static_cast<absl::StatusCode>(s.error_code()),
                        "GetStatus: " + s.error_message());
  }
  return status;
}

int LearnerProcess::Stop() { return child_.process.Stop(std::chrono::seconds(30)); }

}  // namespace ubsrl::learner::bench
