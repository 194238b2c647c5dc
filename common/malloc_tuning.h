// Process start-up tuning of glibc malloc (build notes, pitfall 3): Eigen's GEMM packing
// buffers and gRPC's ~133 KB message buffers otherwise get mmapped and page-faulted on
// every use, costing 2.5-5.7x. Every ubsrl binary calls this first thing in main().
#ifndef UBSRL_COMMON_MALLOC_TUNING_H_
#define UBSRL_COMMON_MALLOC_TUNING_H_

namespace ubsrl {

// Raises M_MMAP_THRESHOLD to 256 MiB and M_TRIM_THRESHOLD to 512 MiB. Idempotent.
void TuneMallocForThroughput();

}  // namespace ubsrl

#endif  // UBSRL_COMMON_MALLOC_TUNING_H_
