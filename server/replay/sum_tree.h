// A fixed-capacity sum tree over non-negative priorities, the sampling index of prioritized
// replay (Schaul et al. 2016, Appendix B.2.1): leaf i holds priority p_i, every inner node
// the sum (and the maximum) of its two children.
//
// Layout: an implicit binary tree over bit_ceil(capacity) leaves in two flat arrays (sums and
// maxima, node 1 is the root, node k has children 2k and 2k+1); leaves past `capacity` stay
// 0. Any capacity works; the padding costs at most 2x leaves. Memory: 32 * bit_ceil(capacity)
// bytes (32 MiB at 1e6).
//
// Floating point: sums are doubles, and Set() recomputes every ancestor as the rounded sum of
// its two children instead of adding a delta, so no error accumulates however many updates
// happen (Reverb's incremental tree drifts and needs periodic O(n) rebuilds; this one does
// not). Total() differs from the exact sum by at most ~log2(capacity) * 2^-53 relative.
// Find() tolerates that residual by clamping: it always returns a leaf with p > 0.
//
// Thread-safety: none. One owner thread (docs/design.md §3, single-writer replay stores).
// Allocation: only in the constructor.
#ifndef UBSRL_SERVER_REPLAY_SUM_TREE_H_
#define UBSRL_SERVER_REPLAY_SUM_TREE_H_

#include <cstddef>
#include <vector>

namespace ubsrl::replay {

class SumTree {
 public:
  // All priorities start at 0. capacity > 0 (CHECKed).
  explicit SumTree(size_t capacity);
  // The bytes a tree of `capacity` leaves allocates (two arrays of 2 * bit_ceil(capacity)).
  static double BytesFor(double capacity);

  size_t capacity() const { return capacity_; }

  // Sets p_index = priority. index < capacity(), priority finite and >= 0 (CHECKed).
  // O(log n).
  void Set(size_t index, double priority);

  // p_index. index < capacity() (CHECKed). O(1).
  double Get(size_t index) const;

  // Sum of all priorities. O(1).
  double Total() const { return sums_[1]; }

  // Largest priority held, 0 when all are 0. O(1).
  double Max() const { return maxima_[1]; }

  // The leaf i with sum_{j<i} p_j <= prefix < sum_{j<=i} p_j (the cumulative property; leaves
  // with p = 0 own an empty interval and are never returned). A prefix below 0 acts as 0, one
  // at or past Total() (rounding) gives the last leaf with p > 0. Total() > 0 and prefix not
  // NaN (CHECKed). O(log n).
  size_t Find(double prefix) const;

  // Sets every priority to 0. O(n).
  void Clear();

 private:
  size_t capacity_;
  size_t leaves_;  // bit_ceil(capacity_): leaf i is node leaves_ + i
  std::vector<double> sums_;
  std::vector<double> maxima_;
};

}  // namespace ubsrl::replay

#endif  // UBSRL_SERVER_REPLAY_SUM_TREE_H_
