// The one log of every ubsrl binary (docs/operations.md, "Logs"): spdlog (Debian's
// libspdlog) writing one line per event to stderr, which journald and docker collect:
//
//   2026-12-18T16:30:00.123Z ubsrl-learner info: listening on 127.0.0.1:50051 (port 50051)
//
// UTC timestamps with milliseconds, the program (for an actor "ubsrl-actor[ID]"), the level,
// the message. gRPC's own log lines come through it too (at warning and above unless
// UBSRL_LOG_LEVEL=debug). The level is UBSRL_LOG_LEVEL (debug, info, warning, error; default
// info) or SetLevel. Thread-safe; each line is formatted into one write. Not for the
// per-step path (a line allocates).
//
// Not the command-line contract: bad input to a command is still the single line
// "<program>: <what>" of common/cli/cli_app.h, and the progress line stays a terminal display.
#ifndef UBSRL_COMMON_LOG_LOG_H_
#define UBSRL_COMMON_LOG_LOG_H_

#include <string>
#include <string_view>

#include "absl/strings/str_format.h"

namespace ubsrl::log {

enum class Level { kDebug, kInfo, kWarning, kError };

// Names the process's log `name` and reads UBSRL_LOG_LEVEL; call once, early in main (before
// this, lines go out under the name "ubsrl"). Routes gRPC's log into this one.
void Init(const std::string& name);
void SetLevel(Level level);
// Parses "debug" | "info" | "warning" | "error".
bool ParseLevel(std::string_view text, Level* level);

void Write(Level level, const std::string& message);

template <typename... Args>
void Info(const absl::FormatSpec<Args...>& format, const Args&... args) {
  Write(Level::kInfo, absl::StrFormat(format, args...));
}
template <typename... Args>
void Warning(const absl::FormatSpec<Args...>& format, const Args&... args) {
  Write(Level::kWarning, absl::StrFormat(format, args...));
}
template <typename... Args>
void Error(const absl::FormatSpec<Args...>& format, const Args&... args) {
  Write(Level::kError, absl::StrFormat(format, args...));
}
template <typename... Args>
void Debug(const absl::FormatSpec<Args...>& format, const Args&... args) {
  Write(Level::kDebug, absl::StrFormat(format, args...));
}

}  // namespace ubsrl::log

#endif  // UBSRL_COMMON_LOG_LOG_H_
