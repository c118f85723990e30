// SPDX-License-Identifier: MIT
#include "curio/perception3d/evaluation.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace curio::perception3d {

Result<SceneScore> ScoreSegmentation(const OrganizedCloud& cloud,
                                     const std::vector<std::vector<int>>& segments,
                                     const std::vector<std::uint8_t>& table_mask, double match_iou) {
  if (!cloud.has_labels()) return InvalidData("cloud has no \"label\" field to score against");
  const std::size_t n = cloud.size();
  if (!table_mask.empty() && table_mask.size() != n)
    return InvalidData(fmt::format("table mask has {} pixels, cloud {}", table_mask.size(), n));
  // Object index per pixel (dense ids), -1 for none/table.
  std::map<int, int> dense;
  std::vector<int> obj(n, -1);
  std::size_t table_gt = 0, table_pred = 0, table_both = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t l = cloud.labels[i];
    const bool is_table = l >= 1 && l <= 9;
    const bool pred = !table_mask.empty() && table_mask[i] != 0;
    table_gt += is_table ? 1U : 0U;
    table_pred += pred ? 1U : 0U;
    table_both += (is_table && pred) ? 1U : 0U;
    if (l >= 10) {
      const int id = static_cast<int>(l / 10);
      auto it = dense.emplace(id, static_cast<int>(dense.size())).first;
      obj[i] = it->second;
    }
  }
  SceneScore score;
  score.objects = static_cast<int>(dense.size());
  score.segments = static_cast<int>(segments.size());
  const std::size_t union_t = table_gt + table_pred - table_both;
  score.table_iou = union_t == 0 ? 0.0 : static_cast<double>(table_both) / static_cast<double>(union_t);
  const std::size_t no = dense.size(), ns = segments.size();
  std::vector<std::size_t> obj_size(no, 0);
  for (int o : obj)
    if (o >= 0) ++obj_size[static_cast<std::size_t>(o)];
  std::vector<std::vector<std::size_t>> overlap(ns, std::vector<std::size_t>(no, 0));
  std::vector<std::size_t> seg_size(ns, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    for (int i : segments[s]) {
      if (i < 0 || static_cast<std::size_t>(i) >= n)
        return InvalidData(fmt::format("segment {} holds pixel {} outside the {}-pixel grid", s, i, n));
      ++seg_size[s];
      const int o = obj[static_cast<std::size_t>(i)];
      if (o >= 0) ++overlap[s][static_cast<std::size_t>(o)];
    }
  }
  for (const auto& [id, o] : dense) {
    ObjectScore os;
    os.object_id = id;
    const auto k = static_cast<std::size_t>(o);
    os.pixels = obj_size[k];
    int pieces = 0;
    for (std::size_t s = 0; s < ns; ++s) {
      const std::size_t inter = overlap[s][k];
      const double iou = static_cast<double>(inter) /
                         static_cast<double>(obj_size[k] + seg_size[s] - inter);
      if (iou > os.best_iou) {
        os.best_iou = iou;
        os.best_segment = static_cast<int>(s);
      }
      if (static_cast<double>(inter) >= 0.2 * static_cast<double>(obj_size[k])) ++pieces;
    }
    // IoU > 0.5 pairs are necessarily one-to-one; at exactly 0.5 ties are possible but harmless.
    os.matched = os.best_iou >= match_iou;
    score.matched += os.matched ? 1 : 0;
    score.over_segmented += pieces >= 2 ? 1 : 0;
    score.per_object.push_back(os);
  }
  for (std::size_t s = 0; s < ns; ++s) {
    int holds = 0;
    for (std::size_t k = 0; k < no; ++k)
      if (static_cast<double>(overlap[s][k]) >= 0.2 * static_cast<double>(obj_size[k])) ++holds;
    score.under_segmented += holds >= 2 ? 1 : 0;
  }
  return score;
}

}  // namespace curio::perception3d
