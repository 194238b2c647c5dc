#include "common/net/security.h"

#include <catch2/catch.hpp>
#include <string>

#include "tests/support/temp_dir.h"

namespace ubsrl::net {
namespace {

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_CASE("ExposureWarning names the missing protection for a non-loopback address",
          "[net][security]") {
  ServerSecurity none;
  ServerSecurity token_only;
  token_only.token = "correct-horse-battery-staple";
  ServerSecurity tls_only;
  tls_only.tls = true;
  ServerSecurity both = token_only;
  both.tls = true;
  for (const char* loopback : {"127.0.0.1:50051", "127.0.0.2:1", "localhost:50051", "[::1]:50051",
                               "unix:/run/ubsrl.sock"}) {
    INFO(loopback);
    CHECK(IsLoopbackAddress(loopback));
    CHECK(ExposureWarning(loopback, none).empty());
  }
  for (const char* wide : {"0.0.0.0:50051", "10.0.0.1:50051", "[::]:50051", "learner:50051"}) {
    INFO(wide);
    CHECK_FALSE(IsLoopbackAddress(wide));
    CHECK(Has(ExposureWarning(wide, none), "without TLS or a token: anyone who can reach"));
    CHECK(Has(ExposureWarning(wide, token_only), "without TLS: the token and all data cross"));
    CHECK(Has(ExposureWarning(wide, tls_only), "with TLS but no token"));
    CHECK(ExposureWarning(wide, both).empty());
  }
}

TEST_CASE("TlsHint tells a TLS mismatch from a learner that is down", "[net][security]") {
  const ConnectHint plain_to_tls = TlsHint(
      "failed to connect to all addresses; last error: UNAVAILABLE: ipv4:127.0.0.1:5: Socket "
      "closed",
      /*tls=*/false);
  CHECK(Has(plain_to_tls.text, "may serve TLS"));
  CHECK_FALSE(plain_to_tls.settled);
  CHECK(Has(TlsHint("... Socket closed", true).text, "client certificate"));
  const ConnectHint tls_to_plain = TlsHint(
      "Ssl handshake failed: SSL_ERROR_SSL: error:0A00010B:SSL routines::wrong version "
      "number",
      true);
  CHECK(tls_to_plain.settled);
  CHECK(Has(tls_to_plain.text, "does not serve TLS"));
  const ConnectHint unverified = TlsHint(
      "Ssl handshake failed: SSL_ERROR_SSL: error:0A000086:SSL routines::certificate verify "
      "failed",
      true);
  CHECK(unverified.settled);
  CHECK(Has(unverified.text, "--tls-ca"));
  const ConnectHint down = TlsHint(
      "failed to connect to all addresses; last error: UNKNOWN: ipv4:127.0.0.1:5: Failed to "
      "connect to remote host: Connection refused",
      false);
  CHECK(down.text.empty());
  CHECK_FALSE(down.settled);
}

TEST_CASE("security flags refuse unreadable or non-PEM files, naming the flag", "[net][security]") {
  testing::TempDir dir;
  testing::WriteBytes(dir.File("not.pem"), "hello\n");
  ServerSecurityFlags server;
  server.tls_cert = dir.File("not.pem");
  server.tls_key = dir.File("not.pem");
  absl::StatusOr<ServerSecurity> s = MakeServerSecurity(server);
  CHECK(absl::IsInvalidArgument(s.status()));
  CHECK(Has(std::string(s.status().message()),
            "--tls-cert: '" + dir.File("not.pem") + "' is not PEM"));
  ClientSecurityFlags client;
  client.tls_ca = dir.File("missing.pem");
  absl::StatusOr<ClientSecurity> c = MakeClientSecurity(client);
  CHECK(absl::IsNotFound(c.status()));
  CHECK(Has(std::string(c.status().message()), "--tls-ca: cannot read"));
  ClientSecurityFlags name_only;
  name_only.tls_server_name = "learner";
  c = MakeClientSecurity(name_only);
  CHECK(absl::IsInvalidArgument(c.status()));
  CHECK(Has(std::string(c.status().message()), "--tls-server-name: only with --tls"));
}

TEST_CASE("the client credentials are TLS exactly when a TLS flag is given", "[net][security]") {
  ClientSecurityFlags plain;
  absl::StatusOr<ClientSecurity> c = MakeClientSecurity(plain);
  REQUIRE(c.ok());
  CHECK_FALSE(c->tls);
  ClientSecurityFlags tls;
  tls.tls = true;
  tls.tls_server_name = "learner";
  c = MakeClientSecurity(tls);
  REQUIRE(c.ok());
  CHECK(c->tls);
  CHECK(c->server_name == "learner");
}

}  // namespace
}  // namespace ubsrl::net
