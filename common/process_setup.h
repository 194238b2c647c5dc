// What every ubsrl binary does first thing in main(): the malloc thresholds of
// malloc_tuning.h, and Abseil's mutex deadlock detection turned off. Debian's libabsl is
// built with it on, so every absl::Mutex::Lock would also update a process-wide lock graph;
// and because that library is not built with ThreadSanitizer, the graph's own locking is
// invisible to it and shows up as false data races in the sanitizer build. Lock order is
// documented and reviewed instead (ABSL_GUARDED_BY annotations). Idempotent.
#ifndef UBSRL_COMMON_PROCESS_SETUP_H_
#define UBSRL_COMMON_PROCESS_SETUP_H_

namespace ubsrl {

void SetUpProcess();

}  // namespace ubsrl

#endif  // UBSRL_COMMON_PROCESS_SETUP_H_
