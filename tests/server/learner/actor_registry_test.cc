#include "server/learner/actor_registry.h"

#include <catch2/catch.hpp>
#include <string>
#include <vector>

namespace ubsrl::learner {
namespace {

// ---- CheckSequence ---------------------------------------------------------------------

TEST_CASE("CheckSequence accepts the batch after the last accepted", "[learner][registry]") {
  std::string why = "untouched";
  CHECK(CheckSequence(1, 0, 0, &why) == SequenceVerdict::kAccept);
  CHECK(CheckSequence(6, 0, 5, &why) == SequenceVerdict::kAccept);  // first after a reconnect
  CHECK(CheckSequence(6, 5, 5, &why) == SequenceVerdict::kAccept);
  CHECK(why == "untouched");
}

TEST_CASE("CheckSequence drops a resend of what the learner holds", "[learner][registry]") {
  std::string why = "untouched";
  CHECK(CheckSequence(1, 0, 5, &why) == SequenceVerdict::kDuplicate);
  CHECK(CheckSequence(5, 0, 5, &why) == SequenceVerdict::kDuplicate);
  CHECK(CheckSequence(4, 3, 5, &why) == SequenceVerdict::kDuplicate);  // resends in order
  CHECK(why == "untouched");
}

TEST_CASE("CheckSequence refuses sequence 0", "[learner][registry]") {
  std::string why;
  CHECK(CheckSequence(0, 0, 0, &why) == SequenceVerdict::kRefuse);
  CHECK(why == "batch sequence numbers start at 1, got 0");
}

TEST_CASE("CheckSequence refuses a gap, naming the next expected", "[learner][registry]") {
  std::string why;
  CHECK(CheckSequence(8, 0, 5, &why) == SequenceVerdict::kRefuse);
  CHECK(why == "batch 8 out of order: the learner holds up to 5, so the next is 6");
  CHECK(CheckSequence(2, 0, 0, &why) == SequenceVerdict::kRefuse);
  CHECK(why == "batch 2 out of order: the learner holds up to 0, so the next is 1");
}

TEST_CASE("CheckSequence refuses a repeat or a decrease on one stream", "[learner][registry]") {
  std::string why;
  CHECK(CheckSequence(4, 4, 5, &why) == SequenceVerdict::kRefuse);
  CHECK(why == "batch 4 after batch 4 on this stream: a duplicate");
  CHECK(CheckSequence(3, 4, 5, &why) == SequenceVerdict::kRefuse);
  CHECK(why == "batch 3 after batch 4 on this stream: out of order");
  CHECK(CheckSequence(6, 6, 6, &why) == SequenceVerdict::kRefuse);
  CHECK(why == "batch 6 after batch 6 on this stream: a duplicate");
}

// ---- ActorRegistry ---------------------------------------------------------------------

v1::Hello Hello(const std::string& id, uint64_t epoch) {
  v1::Hello h;
  h.set_actor_id(id);
  h.set_host("host-" + id);
  h.set_envs(8);
  h.set_stream_epoch(epoch);
  return h;
}

TEST_CASE("Attach numbers new actors 0, 1, ... with nothing acked", "[learner][registry]") {
  ActorRegistry registry;
  const ActorRegistry::Attached a = registry.Attach(Hello("actor-a", 11));
  REQUIRE(a.record != nullptr);
  CHECK(a.record->id == "actor-a");
  CHECK(a.record->index == 0);
  CHECK(a.acked_sequence == 0);
  CHECK(a.stream_serial != 0);
  const ActorRegistry::Attached b = registry.Attach(Hello("actor-b", 12));
  CHECK(b.record->index == 1);
  CHECK(b.acked_sequence == 0);
  CHECK(b.stream_serial != a.stream_serial);
  CHECK(registry.size() == 2);
  // A reconnect of the first keeps its index and does not add an actor.
  CHECK(registry.Attach(Hello("actor-a", 11)).record->index == 0);
  CHECK(registry.size() == 2);
}

TEST_CASE("Attach in the same epoch acks what the learner holds", "[learner][registry]") {
  ActorRegistry registry;
  const ActorRegistry::Attached first = registry.Attach(Hello("actor-a", 11));
  first.record->last_sequence.store(7);
  registry.Detach(*first.record, first.stream_serial);
  const ActorRegistry::Attached again = registry.Attach(Hello("actor-a", 11));
  CHECK(again.record == first.record);
  CHECK(again.acked_sequence == 7);
  CHECK(again.record->last_sequence.load() == 7);
  CHECK(again.record->epoch.load() == 11);
}

TEST_CASE("Attach in a new epoch restarts the sequence space", "[learner][registry]") {
  ActorRegistry registry;
  const ActorRegistry::Attached first = registry.Attach(Hello("actor-a", 11));
  first.record->last_sequence.store(7);
  const ActorRegistry::Attached restarted = registry.Attach(Hello("actor-a", 12));
  CHECK(restarted.record == first.record);
  CHECK(restarted.record->index == 0);
  CHECK(restarted.acked_sequence == 0);
  CHECK(restarted.record->last_sequence.load() == 0);
  CHECK(restarted.record->epoch.load() == 12);
}

TEST_CASE("A second Attach supersedes the first stream", "[learner][registry]") {
  ActorRegistry registry;
  const ActorRegistry::Attached old_stream = registry.Attach(Hello("actor-a", 11));
  CHECK_FALSE(ActorRegistry::Superseded(*old_stream.record, old_stream.stream_serial));
  const ActorRegistry::Attached new_stream = registry.Attach(Hello("actor-a", 11));
  CHECK(ActorRegistry::Superseded(*old_stream.record, old_stream.stream_serial));
  CHECK_FALSE(ActorRegistry::Superseded(*new_stream.record, new_stream.stream_serial));
  // Another actor's attach supersedes nothing of this one.
  registry.Attach(Hello("actor-b", 11));
  CHECK_FALSE(ActorRegistry::Superseded(*new_stream.record, new_stream.stream_serial));
}

TEST_CASE("Only the live stream's Detach disconnects the actor", "[learner][registry]") {
  ActorRegistry registry;
  const ActorRegistry::Attached old_stream = registry.Attach(Hello("actor-a", 11));
  const ActorRegistry::Attached new_stream = registry.Attach(Hello("actor-a", 11));
  registry.Detach(*old_stream.record, old_stream.stream_serial);
  std::vector<v1::ActorStatus> s = registry.Status(0, 100.0);
  REQUIRE(s.size() == 1);
  CHECK(s[0].connected());
  CHECK_FALSE(ActorRegistry::Superseded(*new_stream.record, new_stream.stream_serial));
  registry.Detach(*new_stream.record, new_stream.stream_serial);
  s = registry.Status(0, 101.0);
  REQUIRE(s.size() == 1);
  CHECK_FALSE(s[0].connected());
  CHECK(s[0].steps_per_second() == 0.0);
  // The record stays, for status and for the actor's next reconnect.
  CHECK(registry.size() == 1);
  CHECK(registry.Attach(Hello("actor-a", 11)).record == new_stream.record);
  CHECK(registry.Status(0, 102.0)[0].connected());
}

TEST_CASE("Status reports each actor's record, sorted by id", "[learner][registry]") {
  ActorRegistry registry;
  const double before = UnixSeconds();
  const ActorRegistry::Attached b = registry.Attach(Hello("actor-b", 21));
  const ActorRegistry::Attached a = registry.Attach(Hello("actor-a", 11));
  a.record->env_steps.store(1500);
  a.record->resent.store(40);
  a.record->policy_version.store(9);
  b.record->policy_version.store(12);

  const std::vector<v1::ActorStatus> s = registry.Status(12, 1000.0);
  REQUIRE(s.size() == 2);
  const v1::ActorStatus& sa = s[0];
  CHECK(sa.actor_id() == "actor-a");
  CHECK(sa.host() == "host-actor-a");
  CHECK(sa.connected());
  CHECK(sa.connected_since() >= before);
  CHECK(sa.connected_since() <= UnixSeconds());
  CHECK(sa.envs() == 8);
  CHECK(sa.actor_index() == 1);
  CHECK(sa.stream_epoch() == 11);
  CHECK(sa.env_steps() == 1500);
  CHECK(sa.resent_transitions() == 40);
  CHECK(sa.policy_version() == 9);
  CHECK(sa.version_lag() == 3);
  const v1::ActorStatus& sb = s[1];
  CHECK(sb.actor_id() == "actor-b");
  CHECK(sb.actor_index() == 0);
  CHECK(sb.stream_epoch() == 21);
  CHECK(sb.env_steps() == 0);
  CHECK(sb.policy_version() == 12);
  CHECK(sb.version_lag() == 0);
}

TEST_CASE("Status rates env steps between calls at least 0.2 s apart", "[learner][registry]") {
  ActorRegistry registry;
  const ActorRegistry::Attached a = registry.Attach(Hello("actor-a", 11));
  a.record->env_steps.store(100);
  CHECK(registry.Status(0, 1000.0)[0].steps_per_second() == 0.0);  // the first sets the base
  a.record->env_steps.store(600);
  CHECK(registry.Status(0, 1002.0)[0].steps_per_second() == Approx(250.0));
  a.record->env_steps.store(700);
  CHECK(registry.Status(0, 1002.1)[0].steps_per_second() == Approx(250.0));  // too soon: kept
  CHECK(registry.Status(0, 1003.0)[0].steps_per_second() == Approx(100.0));
}

}  // namespace
}  // namespace ubsrl::learner
