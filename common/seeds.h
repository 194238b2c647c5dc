// Every random stream of a training run derives from TrainConfig.seed alone, one stream per
// use, so a run is reproducible from its config and no two uses share draws. Actor processes
// (actors/) take their streams from the same seed and their actor index (Experiment.
// actor_index); the local trainer is actor 0.
#ifndef UBSRL_COMMON_SEEDS_H_
#define UBSRL_COMMON_SEEDS_H_

#include <cstdint>

#include "common/rng.h"

namespace ubsrl {

enum class SeedStream : uint64_t {
  kTrainEpisodes = 0x7EA1'0000'0000'0001ull,
  kEvalEpisodes = 0x7EA1'0000'0000'0002ull,
  kAlgorithm = 0x7EA1'0000'0000'0003ull,
  kActing = 0x7EA1'0000'0000'0004ull,
  kLearning = 0x7EA1'0000'0000'0005ull,
};

// The base seed of `stream` for run seed `seed`. O(1).
inline uint64_t StreamSeed(uint64_t seed, SeedStream stream) {
  return Rng(seed ^ static_cast<uint64_t>(stream)).NextU64();
}

// Scenario seed of training episode k (k = 0, 1, ... across resumes) of actor `actor_index`.
// Each actor owns a block of 2^40 consecutive seeds after the stream's base, so for
// actor_index < 2^24 and k < 2^40 no two (actor, episode) pairs share a seed; actor 0 (the
// local trainer) gets base + k, the seeds of the one-process trainer before actors existed.
inline uint64_t TrainEpisodeSeed(uint64_t seed, int actor_index, int64_t k) {
  return StreamSeed(seed, SeedStream::kTrainEpisodes) + (static_cast<uint64_t>(actor_index) << 40) +
         static_cast<uint64_t>(k);
}
// Scenario seed of evaluation episode j (the same j at every evaluation, so evaluations
// compare like with like).
inline uint64_t EvalEpisodeSeed(uint64_t seed, int64_t j) {
  return StreamSeed(seed, SeedStream::kEvalEpisodes) + static_cast<uint64_t>(j);
}
// Seed of actor `actor_index`'s acting generator (exploration noise, uniform random
// actions); actor 0's is the local trainer's first acting seed.
inline uint64_t ActingSeed(uint64_t seed, int actor_index) {
  return StreamSeed(seed, SeedStream::kActing) + static_cast<uint64_t>(actor_index);
}

}  // namespace ubsrl

#endif  // UBSRL_COMMON_SEEDS_H_
