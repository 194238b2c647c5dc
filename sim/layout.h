// Random placement with keepouts, as Safety-Gymnasium does it (utils/random_generator.py):
// each object draws up to 100 times uniformly from its placement rectangle shrunk by its
// own keepout, and needs dist >= keepout_self + keepout_other to every object placed
// before it. A scenario retries the whole layout (up to 10000 times) when one fails.
#ifndef UBSRL_SIM_LAYOUT_H_
#define UBSRL_SIM_LAYOUT_H_

#include <span>
#include <vector>

#include "common/rng.h"
#include "sim/geometry.h"

namespace ubsrl::sim {

class Layout {
 public:
  static constexpr int kDrawsPerObject = 100;
  static constexpr int kLayoutAttempts = 10000;

  explicit Layout(int capacity = 64) { placed_.reserve(capacity); }

  void Clear() { placed_.clear(); }
  // Registers an already-placed object.
  void Add(Vec2 p, double keepout) { placed_.push_back({p, keepout}); }
  // True when `p` keeps `keepout` clear of every registered object.
  bool Fits(Vec2 p, double keepout) const;
  // Draws a position for a new object, registers it and returns true; false when no draw
  // fits (the caller restarts the layout).
  bool Place(Rng& rng, const Extents& extents, double keepout, Vec2* out);
  // Place() for each of `out` in turn; false at the first that finds no place.
  bool PlaceAll(Rng& rng, const Extents& extents, double keepout, std::span<Vec2> out);

  // Calls `attempt` until it returns true, at most kLayoutAttempts times; returns whether
  // it did. `attempt` lays out the whole scene (clearing its Layout first) and returns
  // false when some object found no place.
  template <typename Attempt>
  static bool Retry(Attempt attempt) {
    for (int i = 0; i < kLayoutAttempts; ++i) {
      if (attempt()) return true;
    }
    return false;
  }

 private:
  struct Placed {
    Vec2 p;
    double keepout;
  };
  std::vector<Placed> placed_;
};

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_LAYOUT_H_
