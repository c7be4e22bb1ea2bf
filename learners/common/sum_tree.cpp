#include "sum_tree.h"

#include <algorithm>
#include <stdexcept>

namespace auvlab::learning {

SumTree::SumTree(std::size_t capacity) : used_leaves_(capacity) {
  if (capacity == 0) throw std::invalid_argument("sum tree capacity must be positive");
  capacity_ = 1;
  while (capacity_ < capacity) capacity_ <<= 1;
  nodes_.assign(2 * capacity_, 0.0);
}

void SumTree::set(std::size_t leaf, double priority) {
  if (leaf >= used_leaves_) throw std::out_of_range("sum tree leaf out of range");
  if (!(priority >= 0.0)) throw std::invalid_argument("priorities must be non-negative");
  max_priority_ = std::max(max_priority_, priority);
  // Parents are recomputed from their children, so sums never drift over millions of updates.
  std::size_t k = capacity_ + leaf;
  nodes_[k] = priority;
  for (k >>= 1; k >= 1; k >>= 1) nodes_[k] = nodes_[2 * k] + nodes_[2 * k + 1];
}

std::size_t SumTree::find(double mass) const {
  std::size_t k = 1;
  while (k < capacity_) {
    const std::size_t left = 2 * k;
    if (mass < nodes_[left] || nodes_[left + 1] <= 0.0) {
      k = left;
    } else {
      mass -= nodes_[left];
      k = left + 1;
    }
  }
  return std::min(k - capacity_, used_leaves_ - 1);
}

void SumTree::restore(std::vector<double> nodes, double max_priority) {
  if (nodes.size() != nodes_.size()) throw std::invalid_argument("sum tree size mismatch");
  nodes_ = std::move(nodes);
  max_priority_ = max_priority;
}

}  // namespace auvlab::learning
