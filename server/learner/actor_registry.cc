#include "server/learner/actor_registry.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_format.h"

namespace ubsrl::learner {

double UnixSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

SequenceVerdict CheckSequence(uint64_t sequence, uint64_t previous_on_stream,
                              uint64_t last_accepted, std::string* why) {
  if (sequence == 0) {
    *why = "batch sequence numbers start at 1, got 0";
    return SequenceVerdict::kRefuse;
  }
  if (previous_on_stream != 0 && sequence <= previous_on_stream) {
    *why =
        absl::StrFormat("batch %d after batch %d on this stream: %s", sequence, previous_on_stream,
                        sequence == previous_on_stream ? "a duplicate" : "out of order");
    return SequenceVerdict::kRefuse;
  }
  if (sequence <= last_accepted) return SequenceVerdict::kDuplicate;
  if (sequence != last_accepted + 1) {
    *why = absl::StrFormat("batch %d out of order: the learner holds up to %d, so the next is %d",
                           sequence, last_accepted, last_accepted + 1);
    return SequenceVerdict::kRefuse;
  }
  return SequenceVerdict::kAccept;
}

ActorRegistry::Attached ActorRegistry::Attach(const v1::Hello& hello, int max_actors) {
  MutexLock lock(&mu_);
  if (max_actors > 0 && static_cast<int>(actors_.size()) >= max_actors &&
      !actors_.contains(hello.actor_id())) {
    return {};
  }
  Entry& e = actors_[hello.actor_id()];
  if (e.record == nullptr) {
    e.record =
        std::make_shared<ActorRecord>(hello.actor_id(), static_cast<int>(actors_.size()) - 1);
  }
  ActorRecord& r = *e.record;
  const uint64_t first_held = std::max<uint64_t>(hello.next_sequence(), 1) - 1;
  if (r.epoch.load(std::memory_order_relaxed) != hello.stream_epoch()) {
    r.epoch.store(hello.stream_epoch(), std::memory_order_relaxed);
    r.last_sequence.store(first_held, std::memory_order_relaxed);
  } else if (first_held > r.last_sequence.load(std::memory_order_relaxed)) {
    // The actor dropped batches it could not hold while disconnected (and counted them):
    // the sequence space continues after them.
    r.dropped_batches.fetch_add(
        static_cast<int64_t>(first_held - r.last_sequence.load(std::memory_order_relaxed)),
        std::memory_order_relaxed);
    r.last_sequence.store(first_held, std::memory_order_relaxed);
  }
  e.host = hello.host();
  e.envs = hello.envs();
  e.connected = true;
  e.connected_since = UnixSeconds();
  const uint64_t serial = next_serial_++;
  r.stream_serial.store(serial, std::memory_order_release);
  return {.record = e.record,
          .acked_sequence = r.last_sequence.load(std::memory_order_relaxed),
          .stream_serial = serial};
}

void ActorRegistry::Detach(const ActorRecord& record, uint64_t stream_serial) {
  MutexLock lock(&mu_);
  auto it = actors_.find(record.id);
  if (it == actors_.end()) return;
  // Only the live stream's end disconnects the actor (a superseded one's does not).
  uint64_t expected = stream_serial;
  if (it->second.record->stream_serial.compare_exchange_strong(expected, 0,
                                                               std::memory_order_acq_rel)) {
    it->second.connected = false;
  }
}

std::vector<v1::ActorStatus> ActorRegistry::Status(uint64_t learner_version, double now) {
  MutexLock lock(&mu_);
  std::vector<v1::ActorStatus> out;
  out.reserve(actors_.size());
  for (auto& [id, e] : actors_) {
    const ActorRecord& r = *e.record;
    const int64_t steps = r.env_steps.load(std::memory_order_relaxed);
    if (e.rate_time > 0 && now - e.rate_time >= 0.2) {
      e.steps_per_second = (steps - e.rate_steps) / (now - e.rate_time);
      e.rate_steps = steps;
      e.rate_time = now;
    } else if (e.rate_time == 0) {
      // The first look: the rate since the actor connected.
      if (e.connected && now > e.connected_since) {
        e.steps_per_second = steps / (now - e.connected_since);
      }
      e.rate_steps = steps;
      e.rate_time = now;
    }
    v1::ActorStatus& s = out.emplace_back();
    s.set_actor_id(id);
    s.set_host(e.host);
    s.set_connected(e.connected);
    s.set_connected_since(e.connected_since);
    s.set_env_steps(steps);
    s.set_steps_per_second(e.connected ? e.steps_per_second : 0.0);
    const uint64_t v = r.policy_version.load(std::memory_order_relaxed);
    s.set_policy_version(v);
    s.set_version_lag(static_cast<int64_t>(learner_version) - static_cast<int64_t>(v));
    s.set_resent_transitions(r.resent.load(std::memory_order_relaxed));
    s.set_envs(e.envs);
    s.set_actor_index(r.index);
    s.set_stream_epoch(r.epoch.load(std::memory_order_relaxed));
    s.set_dropped_batches(r.dropped_batches.load(std::memory_order_relaxed));
  }
  return out;
}

int ActorRegistry::size() const {
  MutexLock lock(&mu_);
  return static_cast<int>(actors_.size());
}

}  // namespace ubsrl::learner
