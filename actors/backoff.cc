#include "actors/backoff.h"

#include <algorithm>
#include <cstdint>

namespace ubsrl::actor {

std::chrono::milliseconds Backoff::Ceiling() const {
  const int64_t cap = options_.cap.count();
  int64_t ceiling = options_.initial.count();
  for (int n = 0; n < attempt_ && ceiling < cap; ++n) ceiling *= 2;
  return std::chrono::milliseconds(std::min(ceiling, cap));
}

std::chrono::milliseconds Backoff::Next(Rng& rng) {
  const int64_t ceiling = Ceiling().count();
  ++attempt_;
  return std::chrono::milliseconds(static_cast<int64_t>(rng.Below(ceiling + 1)));
}

}  // namespace ubsrl::actor
