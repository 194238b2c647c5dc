#include "common/process_setup.h"

#include "absl/synchronization/mutex.h"
#include "common/malloc_tuning.h"

namespace ubsrl {

void SetUpProcess() {
  TuneMallocForThroughput();
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
}

}  // namespace ubsrl
