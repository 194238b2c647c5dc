#include "common/net/token.h"

#include <sys/stat.h>

#include <cstdlib>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/io/atomic_file.h"

namespace ubsrl::net {

absl::Status ValidateToken(std::string_view token) {
  if (token.size() < kMinTokenChars || token.size() > kMaxTokenChars) {
    return absl::InvalidArgumentError(
        absl::StrFormat("the token has %d characters; it must have %d to %d", token.size(),
                        kMinTokenChars, kMaxTokenChars));
  }
  for (size_t i = 0; i < token.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c < 0x21 || c > 0x7E) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "the token's character %d is not visible ASCII (no spaces, controls or non-ASCII)",
          i + 1));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<Token> LoadToken(const std::string& token_file) {
  Token t;
  if (!token_file.empty()) {
    t.source = "--token-file " + token_file;
    absl::StatusOr<std::string> text = io::ReadFile(token_file);
    if (!text.ok()) {
      return absl::Status(
          text.status().code(),
          absl::StrCat("--token-file: cannot read '", token_file, "': ", text.status().message()));
    }
    t.value = *std::move(text);
    while (!t.value.empty() && (t.value.back() == '\n' || t.value.back() == '\r' ||
                                t.value.back() == ' ' || t.value.back() == '\t')) {
      t.value.pop_back();
    }
    struct stat st = {};
    if (stat(token_file.c_str(), &st) == 0 && (st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
      t.warning = absl::StrFormat(
          "the token file '%s' can be read by other users (mode %04o); chmod 600 it", token_file,
          st.st_mode & 07777);
    }
  } else if (const char* env = std::getenv(kTokenEnv); env != nullptr) {
    t.source = kTokenEnv;
    t.value = env;
  } else {
    return t;
  }
  if (absl::Status s = ValidateToken(t.value); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(t.source, ": ", s.message()));
  }
  return t;
}

std::string BearerValue(std::string_view token) { return "Bearer " + std::string(token); }

bool BearerMatches(std::string_view expected_token, std::string_view got) {
  constexpr std::string_view kPrefix = "Bearer ";
  const size_t want = kPrefix.size() + expected_token.size();
  // Every byte of `got` is looked at whatever matched so far; the length check is folded in.
  unsigned diff = got.size() == want ? 0u : 1u;
  for (size_t i = 0; i < got.size(); ++i) {
    const char expected = i < kPrefix.size() ? kPrefix[i]
                          : i < want         ? expected_token[i - kPrefix.size()]
                                             : '\0';
    diff |= static_cast<unsigned char>(got[i] ^ expected);
  }
  return diff == 0 && !expected_token.empty();
}

}  // namespace ubsrl::net
