#include "server/replay/sum_tree.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <vector>

#include "common/rng.h"

namespace ubsrl::replay {
namespace {

// Exclusive prefix sums of `p`, summed left to right in double.
std::vector<double> Cumulative(const std::vector<double>& p) {
  std::vector<double> c(p.size() + 1, 0.0);
  for (size_t i = 0; i < p.size(); ++i) c[i + 1] = c[i] + p[i];
  return c;
}

TEST_CASE("SumTree total, max and leaves track random updates", "[sum_tree]") {
  for (const size_t capacity : {1, 2, 3, 5, 7, 8, 9, 100, 1000, 1025}) {
    SumTree tree(capacity);
    std::vector<double> p(capacity, 0.0);
    Rng rng(capacity);
    for (int step = 0; step < 2000; ++step) {
      const size_t i = rng.Below(capacity);
      // A quarter of the updates set 0, the rest span six decades.
      p[i] = rng.Below(4) == 0 ? 0.0 : std::pow(10.0, rng.Uniform(-3.0, 3.0));
      tree.Set(i, p[i]);
      if (step % 97 == 0 || step == 1999) {
        double sum = 0.0;
        for (const double v : p) sum += v;
        INFO("capacity " << capacity << " step " << step);
        REQUIRE(tree.Total() == Approx(sum).epsilon(1e-13).margin(1e-300));
        REQUIRE(tree.Max() == *std::max_element(p.begin(), p.end()));
        for (size_t k = 0; k < capacity; ++k) REQUIRE(tree.Get(k) == p[k]);
      }
    }
  }
}

TEST_CASE("SumTree does not drift: sums are recomputed, not accumulated", "[sum_tree]") {
  SumTree tree(1000);
  Rng rng(7);
  for (int step = 0; step < 200000; ++step) {
    tree.Set(rng.Below(1000), std::pow(10.0, rng.Uniform(-6.0, 6.0)));
  }
  double sum = 0.0;
  for (size_t k = 0; k < 1000; ++k) sum += tree.Get(k);
  CHECK(tree.Total() == Approx(sum).epsilon(1e-13));
  // Delta-updated trees keep a rounding residue here; this one returns exactly to zero.
  for (size_t k = 0; k < 1000; ++k) tree.Set(k, 0.0);
  CHECK(tree.Total() == 0.0);
  CHECK(tree.Max() == 0.0);
}

TEST_CASE("SumTree::Find honours interval boundaries exactly", "[sum_tree]") {
  // Integer priorities are exact in double, so every boundary can be hit exactly.
  // Zeros (including the first and last leaf) own an empty interval and are never found.
  const std::vector<double> p = {0, 3, 1, 0, 0, 5, 2, 1, 0, 4, 0};
  SumTree tree(p.size());
  for (size_t i = 0; i < p.size(); ++i) tree.Set(i, p[i]);
  const std::vector<double> c = Cumulative(p);
  REQUIRE(tree.Total() == c.back());
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] == 0.0) continue;
    INFO("leaf " << i);
    CHECK(tree.Find(c[i]) == i);                           // lower edge belongs to i
    CHECK(tree.Find(c[i] + 0.5 * p[i]) == i);              // middle
    CHECK(tree.Find(std::nextafter(c[i + 1], 0.0)) == i);  // just below the upper edge
  }
  CHECK(tree.Find(-1.0) == 1);      // below 0 acts as 0: the first positive leaf
  CHECK(tree.Find(c.back()) == 9);  // at the total: the last positive leaf
  CHECK(tree.Find(1e300) == 9);
}

TEST_CASE("SumTree::Find agrees with a linear scan on random priorities", "[sum_tree]") {
  for (const size_t capacity : {1, 6, 33, 1000}) {
    SumTree tree(capacity);
    std::vector<double> p(capacity);
    Rng rng(100 + capacity);
    for (size_t i = 0; i < capacity; ++i) {
      p[i] = rng.Below(5) == 0 ? 0.0 : rng.Uniform(0.01, 10.0);
      tree.Set(i, p[i]);
    }
    if (tree.Total() == 0.0) tree.Set(0, p[0] = 1.0);
    const std::vector<double> c = Cumulative(p);
    const double tolerance = 1e-12 * c.back();  // tree and scan round differently
    for (int draw = 0; draw < 5000; ++draw) {
      const double prefix = rng.Uniform() * tree.Total();
      const size_t i = tree.Find(prefix);
      INFO("capacity " << capacity << " prefix " << prefix << " leaf " << i);
      REQUIRE(i < capacity);
      REQUIRE(p[i] > 0.0);
      REQUIRE(c[i] - tolerance <= prefix);
      REQUIRE(prefix < c[i + 1] + tolerance);
    }
  }
}

TEST_CASE("SumTree::Clear zeroes every priority", "[sum_tree]") {
  SumTree tree(5);
  for (size_t i = 0; i < 5; ++i) tree.Set(i, 1.0 + static_cast<double>(i));
  tree.Clear();
  CHECK(tree.Total() == 0.0);
  CHECK(tree.Max() == 0.0);
  for (size_t i = 0; i < 5; ++i) CHECK(tree.Get(i) == 0.0);
  tree.Set(3, 2.0);
  CHECK(tree.Find(0.0) == 3);
}

}  // namespace
}  // namespace ubsrl::replay
