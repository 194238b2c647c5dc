// The actor's log: one line per event through the process log (common/log/log.h), named
// "ubsrl-actor[ID]" (RunActor names it) so that the lines of many actors sharing a journal or
// terminal stay apart. Thread-safe; allocates per line, so not for the per-step path.
#ifndef UBSRL_ACTORS_ACTOR_LOG_H_
#define UBSRL_ACTORS_ACTOR_LOG_H_

#include "absl/strings/str_format.h"
#include "common/log/log.h"

namespace ubsrl::actor {

class ActorLog {
 public:
  template <typename... Args>
  void operator()(const absl::FormatSpec<Args...>& format, const Args&... args) const {
    log::Info(format, args...);
  }
};

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_ACTOR_LOG_H_
