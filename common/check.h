// CHECK for programming errors (STYLE.md tier 1): a violated contract aborts with the
// condition, the place and a message. Runtime conditions use absl::Status instead.
#ifndef UBSRL_COMMON_CHECK_H_
#define UBSRL_COMMON_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define UBSRL_CHECK(cond, msg)                                                                 \
  do {                                                                                         \
    if (!(cond)) {                                                                             \
      std::fprintf(stderr, "%s:%d: check failed: %s: %s\n", __FILE__, __LINE__, #cond, (msg)); \
      std::abort();                                                                            \
    }                                                                                          \
  } while (false)

#endif  // UBSRL_COMMON_CHECK_H_
