#include "sim/layout.h"

#include <catch2/catch.hpp>

namespace ubsrl::sim {

TEST_CASE("placements respect extents and keepouts, deterministically", "[layout]") {
  const Extents ext{-1.5, -1.5, 1.5, 1.5};
  auto place = [&](uint64_t seed) {
    Rng rng(seed);
    Layout layout;
    std::vector<Vec2> pts;
    for (int i = 0; i < 9; ++i) {
      Vec2 p;
      REQUIRE(layout.Place(rng, ext, 0.3, &p));
      pts.push_back(p);
    }
    return pts;
  };
  const auto a = place(3);
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(ext.Shrunk(0.3).Contains(a[i]));
    for (size_t j = 0; j < i; ++j) CHECK(Distance(a[i], a[j]) >= 0.6);
  }
  const auto b = place(3);
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].x == b[i].x);
    CHECK(a[i].y == b[i].y);
  }
}

TEST_CASE("a placement that cannot fit fails instead of overlapping", "[layout]") {
  Rng rng(1);
  Layout layout;
  layout.Add({0, 0}, 1.0);
  Vec2 p;
  CHECK_FALSE(layout.Place(rng, {-0.5, -0.5, 0.5, 0.5}, 0.1, &p));
  CHECK(layout.Fits({1.2, 0}, 0.1));
  CHECK_FALSE(layout.Fits({1.0, 0}, 0.1));
}

}  // namespace ubsrl::sim
