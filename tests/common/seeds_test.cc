#include "common/seeds.h"

#include <catch2/catch.hpp>
#include <set>

namespace ubsrl {
namespace {

TEST_CASE("TrainEpisodeSeed of actor 0 is the one-process trainer's seed", "[seeds]") {
  for (uint64_t seed : {0ull, 1ull, 42ull, 0xFFFF'FFFF'FFFF'FFFFull}) {
    for (int64_t k : {0, 1, 2, 999, 1'000'000}) {
      // The formula before actors existed: the stream's base plus the episode index.
      CHECK(TrainEpisodeSeed(seed, 0, k) ==
            StreamSeed(seed, SeedStream::kTrainEpisodes) + static_cast<uint64_t>(k));
    }
  }
  // Pinned, so that a change of StreamSeed or Rng shows too.
  CHECK(TrainEpisodeSeed(1, 0, 0) == 0xD11F'13B7'F9F5'5998ull);
  CHECK(TrainEpisodeSeed(1, 0, 5) == 0xD11F'13B7'F9F5'599Dull);
}

TEST_CASE("TrainEpisodeSeed differs between actors and between episodes", "[seeds]") {
  std::set<uint64_t> seen;
  constexpr int kActors = 16, kEpisodes = 500;
  for (int a = 0; a < kActors; ++a) {
    for (int64_t k = 0; k < kEpisodes; ++k) seen.insert(TrainEpisodeSeed(7, a, k));
  }
  CHECK(seen.size() == static_cast<size_t>(kActors * kEpisodes));
  // Far apart too: an actor's late episodes do not run into the next actor's first.
  CHECK(TrainEpisodeSeed(7, 1, 0) - TrainEpisodeSeed(7, 0, 0) == (uint64_t{1} << 40));
  // Another run seed, other seeds.
  CHECK(TrainEpisodeSeed(8, 1, 0) != TrainEpisodeSeed(7, 1, 0));
}

TEST_CASE("ActingSeed of actor 0 is the trainer's acting stream, actors differ", "[seeds]") {
  CHECK(ActingSeed(3, 0) == StreamSeed(3, SeedStream::kActing));
  CHECK(ActingSeed(3, 1) != ActingSeed(3, 0));
  CHECK(Rng(ActingSeed(3, 1)).NextU64() != Rng(ActingSeed(3, 2)).NextU64());
}

TEST_CASE("Training and evaluation episodes draw from separate streams", "[seeds]") {
  CHECK(EvalEpisodeSeed(1, 0) == StreamSeed(1, SeedStream::kEvalEpisodes));
  CHECK(EvalEpisodeSeed(1, 0) != TrainEpisodeSeed(1, 0, 0));
}

}  // namespace
}  // namespace ubsrl
