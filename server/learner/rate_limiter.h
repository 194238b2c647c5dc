// Data versus updates, in Reverb's form (a samples-per-insert ratio with a tolerance), set so
// that a distributed run takes update rounds per env step as `ubsrl train --local` does: one
// round of `updates_per_round` gradient steps for every `update_every` env steps once
// `update_after` env steps are in (server/trainer/local_trainer.cc). The learner thread asks
// it before each step of its loop:
//   CanUpdate  a round is due: the rounds done are fewer than the env steps in call for;
//   CanIngest  the backlog of due rounds is within `tolerance_rounds`, so more data may come.
// When actors outrun the learner, ingestion pauses (the bounded queue fills, the gRPC reactors
// stop reading, flow control slows the actors); when the learner outruns them it waits.
// Pure arithmetic: not thread-safe, O(1), no allocation.
#ifndef UBSRL_SERVER_LEARNER_RATE_LIMITER_H_
#define UBSRL_SERVER_LEARNER_RATE_LIMITER_H_

#include <cstdint>

namespace ubsrl::learner {

class RateLimiter {
 public:
  // update_every >= 1; tolerance_rounds >= 0.
  RateLimiter(int64_t update_after, int64_t update_every, int64_t tolerance_rounds);

  // Rounds the local trainer has taken after `env_steps` env steps: one at every step s with
  // s >= update_after and s % update_every == 0 (steps counted from 1).
  int64_t RoundsDue(int64_t env_steps) const;

  bool CanUpdate(int64_t env_steps, int64_t rounds_done) const {
    return rounds_done < RoundsDue(env_steps);
  }
  bool CanIngest(int64_t env_steps, int64_t rounds_done) const {
    return RoundsDue(env_steps) - rounds_done <= tolerance_rounds_;
  }

  int64_t tolerance_rounds() const { return tolerance_rounds_; }
  // Env steps per update round, for status (samples per insert = batch size * updates per
  // round / this).
  int64_t update_every() const { return update_every_; }

 private:
  int64_t update_after_, update_every_, tolerance_rounds_;
};

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_RATE_LIMITER_H_
