#include "sim/layout.h"

namespace ubsrl::sim {

bool Layout::Fits(Vec2 p, double keepout) const {
  for (const Placed& o : placed_) {
    if (Distance(p, o.p) < keepout + o.keepout) return false;
  }
  return true;
}

bool Layout::Place(Rng& rng, const Extents& extents, double keepout, Vec2* out) {
  const Extents e = extents.Shrunk(keepout);
  for (int i = 0; i < kDrawsPerObject; ++i) {
    const Vec2 p{rng.Uniform(e.xmin, e.xmax), rng.Uniform(e.ymin, e.ymax)};
    if (Fits(p, keepout)) {
      Add(p, keepout);
      *out = p;
      return true;
    }
  }
  return false;
}

bool Layout::PlaceAll(Rng& rng, const Extents& extents, double keepout, std::span<Vec2> out) {
  for (Vec2& p : out) {
    if (!Place(rng, extents, keepout, &p)) return false;
  }
  return true;
}

}  // namespace ubsrl::sim
