// SPDX-License-Identifier: MIT
#include "grid.h"

#include <algorithm>
#include <cmath>

namespace curio::perception3d::internal {

std::vector<int> LabelComponents(const std::vector<int>& mask, int width, int height, int& count,
                                 bool eight_connected) {
  UnionFind uf(mask.size());
  auto at = [width](int x, int y) { return y * width + x; };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int i = at(x, y);
      if (!mask[static_cast<std::size_t>(i)]) continue;
      if (x > 0 && mask[static_cast<std::size_t>(i - 1)]) uf.Unite(i, i - 1);
      if (y > 0 && mask[static_cast<std::size_t>(i - width)]) uf.Unite(i, i - width);
      if (eight_connected && y > 0) {
        if (x > 0 && mask[static_cast<std::size_t>(i - width - 1)]) uf.Unite(i, i - width - 1);
        if (x + 1 < width && mask[static_cast<std::size_t>(i - width + 1)]) uf.Unite(i, i - width + 1);
      }
    }
  std::vector<int> root_label(mask.size(), -1);
  std::vector<int> label(mask.size(), -1);
  count = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const auto r = static_cast<std::size_t>(uf.Find(static_cast<int>(i)));
    if (root_label[r] < 0) root_label[r] = count++;
    label[i] = root_label[r];
  }
  return label;
}

std::vector<int> SizeableComponents(const std::vector<int>& mask, int width, int height,
                                    int min_cells, double min_fraction) {
  int count = 0;
  const std::vector<int> label = LabelComponents(mask, width, height, count);
  std::vector<int> sizes(static_cast<std::size_t>(count), 0);
  for (int l : label)
    if (l >= 0) ++sizes[static_cast<std::size_t>(l)];
  const int largest = sizes.empty() ? 0 : *std::max_element(sizes.begin(), sizes.end());
  std::vector<int> cells;
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] < 0) continue;
    const int sz = sizes[static_cast<std::size_t>(label[i])];
    if (sz >= min_cells && sz >= min_fraction * largest) cells.push_back(static_cast<int>(i));
  }
  return cells;
}

float EstimateFocalLength(const OrganizedCloud& cloud) {
  std::vector<float> f;
  f.reserve(static_cast<std::size_t>((cloud.height + 7) / 8) * static_cast<std::size_t>((cloud.width + 7) / 8));
  for (int y = 0; y < cloud.height; y += 8)
    for (int x = 0; x + 1 < cloud.width; x += 8) {
      const Eigen::Vector3f& p = cloud.points[cloud.Index(x, y)];
      const Eigen::Vector3f& q = cloud.points[cloud.Index(x + 1, y)];
      if (!p.allFinite() || !q.allFinite()) continue;
      const float dx = std::abs(q.x() - p.x());
      if (dx <= 0 || std::abs(q.z() - p.z()) > 0.01f * p.z()) continue;
      f.push_back(p.z() / dx);
    }
  if (f.size() < 10) return 525.0f;
  std::nth_element(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(f.size() / 2), f.end());
  return f[f.size() / 2];
}

std::vector<int> LargestComponent(const std::vector<int>& mask, int width, int height) {
  int count = 0;
  const std::vector<int> label = LabelComponents(mask, width, height, count);
  std::vector<int> sizes(static_cast<std::size_t>(count), 0);
  for (int l : label)
    if (l >= 0) ++sizes[static_cast<std::size_t>(l)];
  int best = -1;
  for (int l = 0; l < count; ++l)
    if (best < 0 || sizes[static_cast<std::size_t>(l)] > sizes[static_cast<std::size_t>(best)]) best = l;
  std::vector<int> cells;
  for (std::size_t i = 0; i < label.size(); ++i)
    if (label[i] == best && best >= 0) cells.push_back(static_cast<int>(i));
  return cells;
}

}  // namespace curio::perception3d::internal
