// TLS and the shared token for the learner's gRPC endpoints (docs/operations.md, "TLS and
// token"): the flags, and the credentials they make, for the server (ubsrl-learner) and for
// its clients (ubsrl-actor, ubsrl status). Loopback and plaintext without a token is the
// default; a learner reachable from other hosts should have both.
//
// Flags (all optional):
//   server  --tls-cert F --tls-key F   serve TLS with this certificate chain and key (PEM)
//           --tls-client-ca F          and require client certificates signed by this CA
//           --token-file F             require "authorization: Bearer <token>" on the Learner
//                                      service's calls (or UBSRL_TOKEN in the environment)
//   client  --tls                      TLS, trusting gRPC's default roots
//           --tls-ca F                 TLS, trusting this CA (PEM) instead
//           --tls-cert F --tls-key F   present this client certificate (implies TLS)
//           --tls-server-name NAME     the name the server certificate must hold, if not the
//                                      address's host
//           --token-file F             send the token (or UBSRL_TOKEN)
#ifndef UBSRL_COMMON_NET_SECURITY_H_
#define UBSRL_COMMON_NET_SECURITY_H_

#include <grpcpp/security/credentials.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/channel_arguments.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace ubsrl::net {

struct ServerSecurityFlags {
  std::string tls_cert, tls_key, tls_client_ca, token_file;
};
void AddServerSecurityFlags(CLI::App* app, ServerSecurityFlags* flags);

struct ServerSecurity {
  std::shared_ptr<grpc::ServerCredentials> credentials;  // TLS or insecure
  std::string token;                                     // empty: no token required
  bool tls = false, client_certificates = false;
  std::string warning;  // about the token file; empty if none
};
// Reads the files; errors name the flag and the file.
absl::StatusOr<ServerSecurity> MakeServerSecurity(const ServerSecurityFlags& flags);

// A warning naming the risk when `address` is not loopback and TLS or the token is missing;
// empty otherwise.
std::string ExposureWarning(const std::string& address, const ServerSecurity& security);
bool IsLoopbackAddress(const std::string& address);

// OK when no token is required or the call carries it; UNAUTHENTICATED otherwise, with a
// message that says what was missing or wrong (never the expected token).
grpc::Status CheckBearer(const grpc::ServerContextBase& context, const std::string& token);

struct ClientSecurityFlags {
  bool tls = false;
  std::string tls_ca, tls_cert, tls_key, tls_server_name, token_file;
};
void AddClientSecurityFlags(CLI::App* app, ClientSecurityFlags* flags);

struct ClientSecurity {
  std::shared_ptr<grpc::ChannelCredentials> credentials;  // TLS or insecure
  std::string server_name;                                // the TLS name override, if any
  std::string bearer;                                     // "Bearer <token>", empty without a token
  bool tls = false;
  std::string warning;  // about the token file; empty if none

  // Adds the token to a call. Every ClientContext of a Learner call goes through this.
  void Apply(grpc::ClientContext* context) const;
  // Adds what the credentials need to channel arguments (the TLS name override).
  void Apply(grpc::ChannelArguments* args) const;
};
absl::StatusOr<ClientSecurity> MakeClientSecurity(const ClientSecurityFlags& flags);
// Plaintext, no token: what MakeClientSecurity gives for no flags and no UBSRL_TOKEN.
ClientSecurity PlaintextClientSecurity();

// What a failed connection's gRPC message says about a TLS mismatch, for a client that used
// TLS or not. `settled`: the cause is certain and retrying cannot help (a certificate that
// does not verify, TLS to a plaintext server); otherwise the hint is a likely cause (a server
// that closes plaintext connections at once serves TLS or wants a client certificate) that a
// caller should trust only when it repeats. Empty `text` when the message shows none.
struct ConnectHint {
  std::string text;
  bool settled = false;
};
ConnectHint TlsHint(const std::string& grpc_message, bool tls);

}  // namespace ubsrl::net

#endif  // UBSRL_COMMON_NET_SECURITY_H_
