#include "common/net/security.h"

#include <grpcpp/client_context.h>

#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "common/io/atomic_file.h"
#include "common/net/token.h"

namespace ubsrl::net {
namespace {

absl::StatusOr<std::string> ReadPem(const char* flag, const std::string& path) {
  absl::StatusOr<std::string> text = io::ReadFile(path);
  if (!text.ok()) {
    return absl::Status(text.status().code(), absl::StrCat(flag, ": cannot read '", path,
                                                           "': ", text.status().message()));
  }
  std::string pem = *std::move(text);
  if (!absl::StrContains(pem, "-----BEGIN ")) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, ": '", path, "' is not PEM (no -----BEGIN line)"));
  }
  return pem;
}

}  // namespace

void AddServerSecurityFlags(CLI::App* app, ServerSecurityFlags* f) {
  CLI::Option* cert = app->add_option("--tls-cert", f->tls_cert,
                                      "serve TLS with this certificate chain (PEM file)");
  CLI::Option* key = app->add_option("--tls-key", f->tls_key, "the TLS private key (PEM file)");
  cert->needs(key);
  key->needs(cert);
  app->add_option("--tls-client-ca", f->tls_client_ca,
                  "require client certificates signed by this CA (PEM file)")
      ->needs(cert);
  app->add_option("--token-file", f->token_file,
                  "require this shared token (file; or UBSRL_TOKEN) on every Learner call");
}

absl::StatusOr<ServerSecurity> MakeServerSecurity(const ServerSecurityFlags& f) {
  ServerSecurity s;
  absl::StatusOr<Token> token = LoadToken(f.token_file);
  if (!token.ok()) return token.status();
  s.token = token->value;
  s.warning = token->warning;
  if (f.tls_cert.empty()) {
    s.credentials = grpc::InsecureServerCredentials();
    return s;
  }
  grpc::SslServerCredentialsOptions options;
  absl::StatusOr<std::string> cert = ReadPem("--tls-cert", f.tls_cert);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadPem("--tls-key", f.tls_key);
  if (!key.ok()) return key.status();
  options.pem_key_cert_pairs.push_back({*key, *cert});
  if (!f.tls_client_ca.empty()) {
    absl::StatusOr<std::string> ca = ReadPem("--tls-client-ca", f.tls_client_ca);
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = *ca;
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
    s.client_certificates = true;
  }
  s.credentials = grpc::SslServerCredentials(options);
  s.tls = true;
  return s;
}

bool IsLoopbackAddress(const std::string& address) {
  return absl::StartsWith(address, "127.") || absl::StartsWith(address, "localhost:") ||
         absl::StartsWith(address, "[::1]:") || absl::StartsWith(address, "unix:");
}

std::string ExposureWarning(const std::string& address, const ServerSecurity& s) {
  if (IsLoopbackAddress(address) || (s.tls && !s.token.empty())) return "";
  if (!s.tls && s.token.empty()) {
    return "listening on " + address +
           " without TLS or a token: anyone who can reach this address can send data into the "
           "run, change what it learns and read its status (see --tls-cert and --token-file)";
  }
  if (!s.tls) {
    return "listening on " + address +
           " without TLS: the token and all data cross the network in clear text, so anyone "
           "on the path can read the token and then act as an actor (see --tls-cert)";
  }
  return "listening on " + address + " with TLS but no token" +
         (s.client_certificates ? std::string(" (client certificates are required)")
                                : std::string(": anyone who can reach this address can send "
                                              "data into the run (see --token-file)"));
}

grpc::Status CheckBearer(const grpc::ServerContextBase& context, const std::string& token) {
  if (token.empty()) return grpc::Status::OK;
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find(kAuthorizationKey);
  if (it == metadata.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "this learner requires a token: no authorization metadata in the call "
                        "(pass --token-file or set UBSRL_TOKEN)");
  }
  if (!BearerMatches(token, std::string_view(it->second.data(), it->second.size()))) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "the token is wrong");
  }
  return grpc::Status::OK;
}

void AddClientSecurityFlags(CLI::App* app, ClientSecurityFlags* f) {
  app->add_flag("--tls", f->tls, "connect with TLS, trusting gRPC's default root certificates");
  app->add_option("--tls-ca", f->tls_ca, "connect with TLS, trusting this CA (PEM file)");
  CLI::Option* cert =
      app->add_option("--tls-cert", f->tls_cert, "present this client certificate (PEM file)");
  CLI::Option* key =
      app->add_option("--tls-key", f->tls_key, "the client certificate's key (PEM file)");
  cert->needs(key);
  key->needs(cert);
  app->add_option("--tls-server-name", f->tls_server_name,
                  "the name the learner's certificate must hold (default: the address's host)");
  app->add_option("--token-file", f->token_file,
                  "send this shared token (file; or UBSRL_TOKEN) with every call");
}

absl::StatusOr<ClientSecurity> MakeClientSecurity(const ClientSecurityFlags& f) {
  ClientSecurity s;
  absl::StatusOr<Token> token = LoadToken(f.token_file);
  if (!token.ok()) return token.status();
  if (!token->value.empty()) s.bearer = BearerValue(token->value);
  s.warning = token->warning;
  s.tls = f.tls || !f.tls_ca.empty() || !f.tls_cert.empty();
  if (!s.tls) {
    if (!f.tls_server_name.empty()) {
      return absl::InvalidArgumentError("--tls-server-name: only with --tls or --tls-ca");
    }
    s.credentials = grpc::InsecureChannelCredentials();
    return s;
  }
  grpc::SslCredentialsOptions options;
  if (!f.tls_ca.empty()) {
    absl::StatusOr<std::string> ca = ReadPem("--tls-ca", f.tls_ca);
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = *ca;
  }
  if (!f.tls_cert.empty()) {
    absl::StatusOr<std::string> cert = ReadPem("--tls-cert", f.tls_cert);
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadPem("--tls-key", f.tls_key);
    if (!key.ok()) return key.status();
    options.pem_cert_chain = *cert;
    options.pem_private_key = *key;
  }
  s.credentials = grpc::SslCredentials(options);
  s.server_name = f.tls_server_name;
  return s;
}

ClientSecurity PlaintextClientSecurity() {
  ClientSecurity s;
  s.credentials = grpc::InsecureChannelCredentials();
  return s;
}

ConnectHint TlsHint(const std::string& message, bool tls) {
  if (message.find("wrong version number") != std::string::npos) {
    return {
        "the learner does not serve TLS; connect without --tls/--tls-ca, or start the "
        "learner with --tls-cert and --tls-key",
        true};
  }
  if (message.find("certificate verify failed") != std::string::npos) {
    return {
        "the learner's TLS certificate did not verify: it is not signed by the CA given with "
        "--tls-ca, or it does not hold the name connected to (see --tls-server-name)",
        true};
  }
  if (message.find("Socket closed") != std::string::npos) {
    return {tls ? "the learner closed the connection during the TLS handshake: it may require a "
                  "client certificate (--tls-cert and --tls-key)"
                : "the learner closed the connection at once: it may serve TLS (connect with "
                  "--tls-ca or --tls)",
            false};
  }
  return {};
}

void ClientSecurity::Apply(grpc::ClientContext* context) const {
  if (!bearer.empty()) context->AddMetadata(kAuthorizationKey, bearer);
}

void ClientSecurity::Apply(grpc::ChannelArguments* args) const {
  if (!server_name.empty()) args->SetSslTargetNameOverride(server_name);
}

}  // namespace ubsrl::net
