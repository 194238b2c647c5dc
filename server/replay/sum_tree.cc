#include "server/replay/sum_tree.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "common/check.h"

namespace ubsrl::replay {

SumTree::SumTree(size_t capacity)
    : capacity_(capacity),
      leaves_(std::bit_ceil(capacity)),
      sums_(2 * leaves_, 0.0),
      maxima_(2 * leaves_, 0.0) {
  UBSRL_CHECK(capacity > 0, "SumTree capacity must be > 0");
}

double SumTree::BytesFor(double capacity) {
  const double leaves = std::exp2(std::ceil(std::log2(std::max(capacity, 1.0))));
  return 2 * 2 * leaves * sizeof(double);
}

void SumTree::Set(size_t index, double priority) {
  UBSRL_CHECK(index < capacity_, "SumTree::Set index out of range");
  UBSRL_CHECK(std::isfinite(priority) && priority >= 0.0,
              "SumTree::Set priority must be finite and >= 0");
  size_t node = leaves_ + index;
  sums_[node] = priority;
  maxima_[node] = priority;
  for (node /= 2; node >= 1; node /= 2) {
    sums_[node] = sums_[2 * node] + sums_[2 * node + 1];
    maxima_[node] = std::max(maxima_[2 * node], maxima_[2 * node + 1]);
  }
}

double SumTree::Get(size_t index) const {
  UBSRL_CHECK(index < capacity_, "SumTree::Get index out of range");
  return sums_[leaves_ + index];
}

size_t SumTree::Find(double prefix) const {
  UBSRL_CHECK(Total() > 0.0, "SumTree::Find needs a positive total");
  UBSRL_CHECK(!std::isnan(prefix), "SumTree::Find prefix is NaN");
  prefix = std::max(prefix, 0.0);
  // Invariant: sums_[node] > 0. Going left needs prefix < left sum (so left > 0); going right
  // needs a right sum > 0, else the prefix overshot by rounding and the left side is taken.
  size_t node = 1;
  while (node < leaves_) {
    const size_t left = 2 * node;
    if (prefix < sums_[left] || !(sums_[left + 1] > 0.0)) {
      node = left;
    } else {
      prefix -= sums_[left];
      node = left + 1;
    }
  }
  return node - leaves_;
}

void SumTree::Clear() {
  std::fill(sums_.begin(), sums_.end(), 0.0);
  std::fill(maxima_.begin(), maxima_.end(), 0.0);
}

}  // namespace ubsrl::replay
