// SPDX-License-Identifier: MIT
#pragma once

// Image-grid helpers shared by the plane, SOI and colour pipelines: union-find and connected
// components on a width x height grid.

#include <cstdint>
#include <numeric>
#include <vector>

#include "curio/perception3d/image.h"

namespace curio::perception3d::internal {

/// Disjoint sets with path halving and union by size (Tarjan 1975).
class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int x) {
    auto* p = parent_.data();
    while (p[x] != x) {
      p[x] = p[p[x]];
      x = p[x];
    }
    return x;
  }
  /// Joins the sets of a and b; returns the new root.
  int Unite(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return a;
    if (size_[static_cast<std::size_t>(a)] < size_[static_cast<std::size_t>(b)]) std::swap(a, b);
    parent_[static_cast<std::size_t>(b)] = a;
    size_[static_cast<std::size_t>(a)] += size_[static_cast<std::size_t>(b)];
    return a;
  }
  int Size(int x) { return size_[static_cast<std::size_t>(Find(x))]; }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

/// 8-connected components of the non-zero cells; returns a label per cell (-1 for zero cells,
/// else 0..count-1 in raster order of first appearance) and sets `count`.
std::vector<int> LabelComponents(const std::vector<int>& mask, int width, int height, int& count,
                                 bool eight_connected = true);

/// Cell indices of the components with at least `min_cells` cells and `min_fraction` of the
/// largest component's size.
std::vector<int> SizeableComponents(const std::vector<int>& mask, int width, int height,
                                    int min_cells, double min_fraction);

/// Focal length (pixels) of an organized cloud's camera, estimated as the median of z / dx over
/// horizontally adjacent valid pixels at similar depth; 525 when it cannot be estimated.
float EstimateFocalLength(const OrganizedCloud& cloud);

/// Cell indices of the largest 8-connected component of the non-zero cells.
std::vector<int> LargestComponent(const std::vector<int>& mask, int width, int height);

}  // namespace curio::perception3d::internal
