// Issue 13's security acceptance tests, with real processes on loopback
// (tests/support/learner_harness.h): a learner that requires the shared token refuses calls
// without it or with a wrong one (UNAUTHENTICATED, status and streams alike) and trains with
// actors that have it; TLS with a certificate made by openssl at test time, with and without
// client certificates; and the clear actor-side errors of a TLS mismatch.
#include <grpcpp/grpcpp.h>
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "tests/support/cli_harness.h"
#include "tests/support/learner_harness.h"

namespace ubsrl::testing {
namespace {

constexpr char kToken[] = "correct-horse-battery-staple";

std::string TokenFile(const Cli& cli, const std::string& name, const std::string& token) {
  const std::string path = cli.Write(name, token + "\n");
  REQUIRE(chmod(path.c_str(), 0600) == 0);
  return path;
}

// A CA, a server certificate for 127.0.0.1 and "learner", and a client certificate, made
// with openssl in the test's directory (ca.pem, server.pem/key, client.pem/key).
void MakeCertificates(const Cli& cli) {
  const CliRun r = cli.Shell(R"(cd "$DIR" && set -e
    ec='-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes'
    openssl req -x509 $ec -keyout ca.key -out ca.pem -days 2 -subj '/CN=ubsrl test CA'
    openssl req $ec -keyout server.key -out server.csr -subj '/CN=learner'
    printf 'subjectAltName=IP:127.0.0.1,DNS:learner\n' > san.ext
    openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -days 2 \
      -extfile san.ext -out server.pem
    openssl req $ec -keyout client.key -out client.csr -subj '/CN=actor'
    openssl x509 -req -in client.csr -CA ca.pem -CAkey ca.key -CAcreateserial -days 2 \
      -out client.pem
    # A second CA that signed nothing here.
    openssl req -x509 $ec -keyout other.key -out other.pem -days 2 -subj '/CN=other CA')");
  INFO(r.both());
  REQUIRE(r.code == 0);
}

std::string ReadFile(const Cli& cli, const std::string& name) { return ReadText(cli.path(name)); }

std::shared_ptr<grpc::ChannelCredentials> Tls(const Cli& cli, bool client_certificate) {
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = ReadFile(cli, "ca.pem");
  if (client_certificate) {
    o.pem_cert_chain = ReadFile(cli, "client.pem");
    o.pem_private_key = ReadFile(cli, "client.key");
  }
  return grpc::SslCredentials(o);
}

int64_t EnvStepsOf(const v1::LearnerStatus& s, const std::string& id) {
  const v1::ActorStatus* a = FindActor(s, id);
  return a != nullptr ? a->env_steps() : 0;
}

TEST_CASE("learner auth: with a token, calls without it or with a wrong one get UNAUTHENTICATED",
          "[learner][auth]") {
  Cli cli;
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  const std::string token = TokenFile(cli, "token", kToken);
  LearnerProcess learner = StartLearner(cli, "learner.log",
                                        {"--config", config, "--out", cli.path("run"), "--address",
                                         "127.0.0.1:0", "--token-file", token});
  const std::string bearer = std::string("Bearer ") + kToken;

  // GetStatus: none, wrong, right.
  LearnerClient none(learner.address);
  CHECK_FALSE(none.Status().has_value());
  CHECK(none.last_error().error_code() == grpc::StatusCode::UNAUTHENTICATED);
  CHECK(Has(none.last_error().error_message(), "requires a token"));
  LearnerClient wrong(learner.address, grpc::InsecureChannelCredentials(),
                      "Bearer correct-horse-battery-stapler");
  CHECK_FALSE(wrong.Status().has_value());
  CHECK(wrong.last_error().error_code() == grpc::StatusCode::UNAUTHENTICATED);
  CHECK(wrong.last_error().error_message() == "the token is wrong");
  LearnerClient right(learner.address, grpc::InsecureChannelCredentials(), bearer);
  REQUIRE(right.Status().has_value());

  // Connect and WatchStatus without the token end at once.
  {
    ActorStream stream(none);
    const grpc::Status s = stream.Finish();
    CHECK(s.error_code() == grpc::StatusCode::UNAUTHENTICATED);
  }
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + seconds(10));
    v1::WatchStatusRequest request;
    auto reader = wrong.stub().WatchStatus(&context, request);
    v1::LearnerStatus ignored;
    CHECK_FALSE(reader->Read(&ignored));
    CHECK(reader->Finish().error_code() == grpc::StatusCode::UNAUTHENTICATED);
  }
  // none, wrong, the stream and the watch: four refusals, counted.
  CHECK(right.RequireStatus().ingest().unauthenticated_calls() == 4);

  // ubsrl status: refused without the token, answered with it (file or environment).
  const CliRun refused = cli("status --learner " + learner.address);
  INFO(refused.both());
  CHECK(refused.code == 1);
  CHECK(Has(refused.err, "the learner at " + learner.address + " refused the call"));
  CHECK(cli("status --learner " + learner.address + " --token-file '" + token + "'").code == 0);
  CHECK(cli.Shell("UBSRL_TOKEN='" + std::string(kToken) + "' \"$BIN\" status --learner " +
                  learner.address)
            .code == 0);

  // An actor without the token stops at its handshake with exit 2; one with it trains.
  std::unique_ptr<Process> intruder = StartActor(cli, learner.address, "intruder", 1);
  const std::optional<int> intruder_code = intruder->Wait(seconds(30));
  INFO(intruder->log());
  CHECK(intruder_code == 2);
  CHECK(Has(intruder->log(), "UNAUTHENTICATED"));
  std::unique_ptr<Process> actor =
      StartActor(cli, learner.address, "actor-1", 2, {"--token-file", token});
  const v1::LearnerStatus trained =
      right.StatusWhen([](const v1::LearnerStatus& s) { return EnvStepsOf(s, "actor-1") > 500; },
                       seconds(60), "the actor with the token streaming");
  CHECK(FindActor(trained, "intruder") == nullptr);
  learner.process->Stop();
  CHECK(learner.process->Wait(seconds(30)) == 0);
  CHECK(actor->Wait(seconds(30)) == 0);
}

TEST_CASE("learner auth: TLS with a certificate made at test time, client certificates too",
          "[learner][auth][tls]") {
  Cli cli;
  MakeCertificates(cli);
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  const std::string token = TokenFile(cli, "token", kToken);
  const std::string bearer = std::string("Bearer ") + kToken;

  SECTION("server certificate and token") {
    LearnerProcess learner = StartLearner(
        cli, "learner.log",
        {"--config", config, "--out", cli.path("run"), "--address", "127.0.0.1:0", "--tls-cert",
         cli.path("server.pem"), "--tls-key", cli.path("server.key"), "--token-file", token});
    LearnerClient tls(learner.address, Tls(cli, false), bearer);
    REQUIRE(tls.Status().has_value());
    // The certificate holds "learner" too: a name override is checked against it.
    LearnerClient named(learner.address, Tls(cli, false), bearer, "learner");
    CHECK(named.Status().has_value());
    LearnerClient misnamed(learner.address, Tls(cli, false), bearer, "someone-else");
    CHECK_FALSE(misnamed.Status().has_value());
    // TLS is not a token: without it, UNAUTHENTICATED over TLS as well.
    LearnerClient tls_no_token(learner.address, Tls(cli, false));
    CHECK_FALSE(tls_no_token.Status().has_value());
    CHECK(tls_no_token.last_error().error_code() == grpc::StatusCode::UNAUTHENTICATED);

    std::unique_ptr<Process> actor =
        StartActor(cli, learner.address, "actor-1", 2,
                   {"--tls-ca", cli.path("ca.pem"), "--token-file", token});
    tls.StatusWhen([](const v1::LearnerStatus& s) { return EnvStepsOf(s, "actor-1") > 500; },
                   seconds(60), "the TLS actor streaming");
    const CliRun status = cli("status --learner " + learner.address + " --tls-ca '" +
                              cli.path("ca.pem") + "' --token-file '" + token + "'");
    INFO(status.both());
    CHECK(status.code == 0);
    CHECK(Has(status.out, "actor-1"));

    // Plaintext to the TLS learner: a clear error, exit 2, not endless retries.
    std::unique_ptr<Process> plain =
        StartActor(cli, learner.address, "plain", 1, {"--token-file", token});
    const std::optional<int> plain_code = plain->Wait(seconds(60));
    INFO(plain->log());
    CHECK(plain_code == 2);
    CHECK(Has(plain->log(), "it may serve TLS (connect with --tls-ca or --tls)"));
    // A CA that did not sign the learner's certificate: settled at the first try.
    std::unique_ptr<Process> untrusting =
        StartActor(cli, learner.address, "untrusting", 1,
                   {"--tls-ca", cli.path("other.pem"), "--token-file", token});
    const std::optional<int> untrusting_code = untrusting->Wait(seconds(30));
    INFO(untrusting->log());
    CHECK(untrusting_code == 2);
    CHECK(Has(untrusting->log(), "the learner's TLS certificate did not verify"));
    learner.process->Stop();
    CHECK(learner.process->Wait(seconds(30)) == 0);
    CHECK(actor->Wait(seconds(30)) == 0);
  }

  SECTION("client certificates required") {
    LearnerProcess learner =
        StartLearner(cli, "learner.log",
                     {"--config", config, "--out", cli.path("run"), "--address", "127.0.0.1:0",
                      "--tls-cert", cli.path("server.pem"), "--tls-key", cli.path("server.key"),
                      "--tls-client-ca", cli.path("ca.pem")});
    LearnerClient with_cert(learner.address, Tls(cli, true));
    CHECK(with_cert.Status().has_value());
    LearnerClient without_cert(learner.address, Tls(cli, false));
    CHECK_FALSE(without_cert.Status().has_value());
    CHECK(without_cert.last_error().error_code() == grpc::StatusCode::UNAVAILABLE);
    std::unique_ptr<Process> actor =
        StartActor(cli, learner.address, "actor-1", 2,
                   {"--tls-ca", cli.path("ca.pem"), "--tls-cert", cli.path("client.pem"),
                    "--tls-key", cli.path("client.key")});
    with_cert.StatusWhen([](const v1::LearnerStatus& s) { return EnvStepsOf(s, "actor-1") > 500; },
                         seconds(60), "the actor with a client certificate streaming");
    const CliRun no_cert = cli("status --learner " + learner.address + " --tls-ca '" +
                               cli.path("ca.pem") + "' --timeout 5");
    INFO(no_cert.both());
    CHECK(no_cert.code == 1);
    CHECK(Has(no_cert.err, "may require a client certificate"));
    learner.process->Stop();
    CHECK(learner.process->Wait(seconds(30)) == 0);
    CHECK(actor->Wait(seconds(30)) == 0);
  }
}

TEST_CASE("learner auth: TLS to a plaintext learner is a settled, clear error",
          "[learner][auth][tls]") {
  Cli cli;
  MakeCertificates(cli);
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  LearnerProcess learner =
      StartLearner(cli, "learner.log",
                   {"--config", config, "--out", cli.path("run"), "--address", "127.0.0.1:0"});
  std::unique_ptr<Process> actor =
      StartActor(cli, learner.address, "tls-actor", 1, {"--tls-ca", cli.path("ca.pem")});
  const std::optional<int> code = actor->Wait(seconds(30));
  INFO(actor->log());
  CHECK(code == 2);
  CHECK(Has(actor->log(), "the learner does not serve TLS"));
  learner.process->Stop();
  CHECK(learner.process->Wait(seconds(30)) == 0);
}

TEST_CASE("learner auth: bad security flags are one line and exit 2", "[learner][auth]") {
  Cli cli;
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(1000));
  const std::string base = "--config '" + config + "' --out '" + cli.path("run") + "' ";
  const std::string short_token = TokenFile(cli, "short", "tiny");
  const std::string not_pem = cli.Write("not.pem", "hello\n");
  struct Case {
    std::string program, flags;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"ubsrl-learner",
       base + "--token-file '" + short_token + "'",
       {"--token-file", "the token has 4 characters; it must have 16 to 4096"}},
      {"ubsrl-learner", base + "--tls-cert '" + not_pem + "'", {"--tls-cert", "--tls-key"}},
      {"ubsrl-learner",
       base + "--tls-cert '" + not_pem + "' --tls-key '" + not_pem + "'",
       {"--tls-cert", "is not PEM"}},
      {"ubsrl-learner",
       base + "--tls-client-ca '" + not_pem + "'",
       {"--tls-client-ca", "--tls-cert"}},
      {"ubsrl-actor", "--token-file /no/such/token", {"--token-file: cannot read"}},
      {"ubsrl-actor", "--tls-server-name learner", {"--tls-server-name: only with --tls"}},
      {"ubsrl", "status --tls-ca '" + not_pem + "'", {"--tls-ca", "is not PEM"}},
  };
  for (const Case& c : cases) {
    INFO(c.program << " " << c.flags);
    const CliRun r = cli.Shell("\"$BINDIR/" + c.program + "\" " + c.flags);
    RequireUsageError(r, c.says, c.program + ": ");
  }
}

}  // namespace
}  // namespace ubsrl::testing
