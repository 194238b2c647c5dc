// Every random stream of a training run derives from TrainConfig.seed alone, one stream per
// use, so a run is reproducible from its config and no two uses share draws.
#ifndef UBSRL_SERVER_TRAINER_SEEDS_H_
#define UBSRL_SERVER_TRAINER_SEEDS_H_

#include <cstdint>

#include "common/rng.h"

namespace ubsrl::trainer {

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

// Scenario seed of training episode k (k = 0, 1, ... across resumes) and of evaluation
// episode j (the same j at every evaluation, so evaluations compare like with like).
inline uint64_t TrainEpisodeSeed(uint64_t seed, int64_t k) {
  return StreamSeed(seed, SeedStream::kTrainEpisodes) + static_cast<uint64_t>(k);
}
inline uint64_t EvalEpisodeSeed(uint64_t seed, int64_t j) {
  return StreamSeed(seed, SeedStream::kEvalEpisodes) + static_cast<uint64_t>(j);
}

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_SEEDS_H_
