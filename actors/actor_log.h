// The actor's log: one line per event on stderr, prefixed "ubsrl-actor[ID]: " so that the
// lines of many actors sharing a journal or terminal stay apart. Thread-safe (one fprintf
// per line); allocates per line, so not for the per-step path.
#ifndef UBSRL_ACTORS_ACTOR_LOG_H_
#define UBSRL_ACTORS_ACTOR_LOG_H_

#include <cstdio>
#include <string>
#include <utility>

#include "absl/strings/str_format.h"

namespace ubsrl::actor {

class ActorLog {
 public:
  explicit ActorLog(std::string actor_id) : prefix_("ubsrl-actor[" + actor_id + "]: ") {}

  template <typename... Args>
  void operator()(const absl::FormatSpec<Args...>& format, const Args&... args) const {
    const std::string line = prefix_ + absl::StrFormat(format, args...) + "\n";
    std::fputs(line.c_str(), stderr);
  }

 private:
  std::string prefix_;
};

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_ACTOR_LOG_H_
