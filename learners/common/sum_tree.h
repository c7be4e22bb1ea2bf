#pragma once
// A sum tree over `capacity` leaves for proportional prioritized replay (Schaul et al., "Prioritized
// Experience Replay", ICLR 2016): O(log n) priority updates and prefix-sum sampling. Leaves live in the
// second half of one array (index capacity + i); node k holds the sum of its children 2k and 2k + 1.
//
// Thread safety: a value; one thread at a time.

#include <cstddef>
#include <vector>

namespace auvlab::learning {

class SumTree {
 public:
  explicit SumTree(std::size_t capacity);

  std::size_t capacity() const { return capacity_; }
  double total() const { return nodes_[1]; }
  double priority(std::size_t leaf) const { return nodes_[capacity_ + leaf]; }
  double maxPriority() const { return max_priority_; }
  void set(std::size_t leaf, double priority);
  /// The leaf whose cumulative range [prefix before it, prefix including it) contains `mass`
  /// (0 <= mass < total()).
  std::size_t find(double mass) const;

  const std::vector<double>& nodes() const { return nodes_; }
  void restore(std::vector<double> nodes, double max_priority);

 private:
  std::size_t capacity_;  // a power of two >= the requested capacity
  std::size_t used_leaves_;
  std::vector<double> nodes_;
  double max_priority_ = 1.0;
};

}  // namespace auvlab::learning
