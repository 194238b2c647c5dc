// The memory a training run will allocate, estimated from its config before anything is
// allocated, so that a replay capacity or network width too large for the machine is refused
// with the field that causes it instead of ending in std::bad_alloc.
#ifndef UBSRL_SERVER_TRAINER_MEMORY_BUDGET_H_
#define UBSRL_SERVER_TRAINER_MEMORY_BUDGET_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "common/algo/transition.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::trainer {

// One part of the run's memory, named by the config field that sizes it.
struct MemoryPart {
  std::string field;  // e.g. "algorithm.safe_replay.capacity"
  double bytes = 0;
};

// The large allocations of a run of `config` (resolved) on an env of `dims`: each replay
// store the algorithm keeps (rows, ids, sum-tree: PrioritizedReplay::BytesFor) and, per
// network family, every robot's networks with their gradients, Adam moments, targets and
// batch buffers. An upper estimate within a small factor; small buffers are left out.
std::vector<MemoryPart> EstimateRunMemory(const proto::TrainConfig& config,
                                          const algo::EnvDims& dims);

// Physical memory of this machine, or the cgroup's memory.max when that is lower.
double MachineMemoryBytes();

// ResourceExhausted when the parts add up to more than `available` bytes, naming the largest
// part's field and value, the bytes it needs and the total.
absl::Status CheckMemoryBudget(const proto::TrainConfig& config, const algo::EnvDims& dims,
                               double available);

// "1.5 GiB", "640 MiB", "12 KiB", "100 B".
std::string FormatBytes(double bytes);

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_MEMORY_BUDGET_H_
