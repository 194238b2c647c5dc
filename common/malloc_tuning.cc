#include "common/malloc_tuning.h"

#include <malloc.h>

namespace ubsrl {

void TuneMallocForThroughput() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
}

}  // namespace ubsrl
