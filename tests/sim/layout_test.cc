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

TEST_CASE("PlaceAll is Place() in turn and stops at the first failure", "[layout]") {
  const Extents ext{-1.5, -1.5, 1.5, 1.5};
  Rng rng_all(5), rng_one(5);
  Layout all, one;
  std::vector<Vec2> pts(4);
  REQUIRE(all.PlaceAll(rng_all, ext, 0.3, pts));
  for (const Vec2& p : pts) {
    Vec2 q;
    REQUIRE(one.Place(rng_one, ext, 0.3, &q));
    CHECK(p.x == q.x);
    CHECK(p.y == q.y);
    CHECK_FALSE(all.Fits(p, 0.0));  // registered
  }
  Layout full;
  full.Add({0, 0}, 1.0);
  std::vector<Vec2> none(2, Vec2{9.0, 9.0});
  CHECK_FALSE(full.PlaceAll(rng_all, {-0.5, -0.5, 0.5, 0.5}, 0.1, none));
  CHECK(none[1].x == 9.0);  // not reached
}

TEST_CASE("Retry stops at the first layout that fits, within kLayoutAttempts", "[layout]") {
  int calls = 0;
  CHECK(Layout::Retry([&] { return ++calls == 3; }));
  CHECK(calls == 3);
  calls = 0;
  CHECK_FALSE(Layout::Retry([&] {
    ++calls;
    return false;
  }));
  CHECK(calls == Layout::kLayoutAttempts);
}

}  // namespace ubsrl::sim
