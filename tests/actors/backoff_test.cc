#include "actors/backoff.h"

#include <catch2/catch.hpp>

namespace ubsrl::actor {
namespace {

using std::chrono::milliseconds;

TEST_CASE("Backoff ceilings double from 100 ms to the 5 s cap", "[actors][backoff]") {
  Backoff b;
  Rng rng(1);
  const int64_t expected[] = {100, 200, 400, 800, 1600, 3200, 5000, 5000, 5000};
  for (int64_t ceiling : expected) {
    CHECK(b.Ceiling() == milliseconds(ceiling));
    b.Next(rng);
  }
  for (int i = 0; i < 100; ++i) b.Next(rng);
  CHECK(b.Ceiling() == milliseconds(5000));
}

TEST_CASE("Backoff delays are full jitter: within [0, ceiling] and spread over it",
          "[actors][backoff]") {
  Rng rng(7);
  for (int attempt = 0; attempt < 8; ++attempt) {
    int64_t lo = INT64_MAX, hi = 0;
    double sum = 0;
    constexpr int kDraws = 2000;
    int64_t ceiling = 0;
    for (int i = 0; i < kDraws; ++i) {
      Backoff b;
      for (int n = 0; n < attempt; ++n) b.Next(rng);
      ceiling = b.Ceiling().count();
      const int64_t d = b.Next(rng).count();
      REQUIRE(d >= 0);
      REQUIRE(d <= ceiling);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
      sum += static_cast<double>(d);
    }
    CHECK(lo < ceiling / 10 + 1);
    CHECK(hi > ceiling * 9 / 10);
    CHECK(sum / kDraws == Approx(ceiling / 2.0).epsilon(0.1));
  }
}

TEST_CASE("Backoff Reset starts over at the initial ceiling", "[actors][backoff]") {
  Backoff b({.initial = milliseconds(10), .cap = milliseconds(50)});
  Rng rng(3);
  for (int i = 0; i < 5; ++i) b.Next(rng);
  CHECK(b.Ceiling() == milliseconds(50));
  CHECK(b.attempt() == 5);
  b.Reset();
  CHECK(b.attempt() == 0);
  CHECK(b.Ceiling() == milliseconds(10));
  CHECK(b.Next(rng) <= milliseconds(10));
}

}  // namespace
}  // namespace ubsrl::actor
