// The shared bearer token of a learner and its actors (docs/operations.md, "Token"): read from a
// file or the UBSRL_TOKEN environment variable, never from the command line (which other users
// of the machine can read in /proc). Sent as gRPC metadata "authorization: Bearer <token>";
// compared in constant time by the learner.
#ifndef UBSRL_COMMON_NET_TOKEN_H_
#define UBSRL_COMMON_NET_TOKEN_H_

#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace ubsrl::net {

// The metadata key (gRPC keys are lower case) and the environment variable.
inline constexpr char kAuthorizationKey[] = "authorization";
inline constexpr char kTokenEnv[] = "UBSRL_TOKEN";
// A token is 16 to 4096 visible ASCII characters (0x21..0x7E): it goes into a header.
inline constexpr size_t kMinTokenChars = 16;
inline constexpr size_t kMaxTokenChars = 4096;

struct Token {
  std::string value;    // empty: no token configured
  std::string source;   // "--token-file F", "UBSRL_TOKEN" or empty
  std::string warning;  // e.g. a token file other users can read; empty if none
};

// The token from `token_file` (when not empty: its content, trailing whitespace and newlines
// dropped), else from UBSRL_TOKEN if set, else none. InvalidArgument names the source and
// the rule broken; NotFound/PermissionDenied for an unreadable file.
absl::StatusOr<Token> LoadToken(const std::string& token_file);

// Checks `token` against the rules above; the message names what is wrong, not the token.
absl::Status ValidateToken(std::string_view token);

// "Bearer <token>", the metadata value.
std::string BearerValue(std::string_view token);

// Whether `got` (a metadata value) is exactly BearerValue(expected). Constant time in the
// length of `got`, so the comparison does not tell how much of a guess was right.
bool BearerMatches(std::string_view expected_token, std::string_view got);

}  // namespace ubsrl::net

#endif  // UBSRL_COMMON_NET_TOKEN_H_
