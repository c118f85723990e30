// SPDX-License-Identifier: MIT
// Splitting SOIs into objects: smooth, colour-coherent patches grown by union-find on the grid,
// then merged across convex connections (LCCP, Stein, Schoeler, Papon & Woergoetter, CVPR 2014,
// eq. 3: convex when (n_a - n_b) . (c_a - c_b) > 0) with similar colour.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "curio/perception3d/refine.h"
#include "colour.h"
#include "grid.h"

namespace curio::perception3d {

Status SplitOptions::Validate() const {
  auto bad = [](const char* f, double v, const char* rule) {
    return InvalidArgument(fmt::format("SplitOptions::{} = {}; must be {}", f, v, rule));
  };
  if (patch_min_points < 1) return bad("patch_min_points", patch_min_points, ">= 1");
  if (!(normal_angle_deg > 0 && normal_angle_deg < 180))
    return bad("normal_angle_deg", normal_angle_deg, "in (0, 180)");
  if (!(colour_distance > 0)) return bad("colour_distance", colour_distance, "> 0");
  if (!(merge_colour_distance > 0)) return bad("merge_colour_distance", merge_colour_distance, "> 0");
  if (normal_step < 1) return bad("normal_step", normal_step, ">= 1");
  if (!(min_part_area_m2 >= 0)) return bad("min_part_area_m2", min_part_area_m2, ">= 0");
  return Status::Ok();
}

namespace {

// Splits one SOI; returns pixel lists of the parts. `local` maps grid index -> SOI-local index
// (or -1) and is reset before returning.
std::vector<std::vector<int>> SplitOne(const SplitOptions& o, const OrganizedCloud& cloud,
                                       const Soi& soi, std::vector<int>& local,
                                       const std::vector<Eigen::Vector3f>& lab, float focal_px) {
  const int w = cloud.width, h = cloud.height;
  const int m = static_cast<int>(soi.pixels.size());
  for (int k = 0; k < m; ++k) local[static_cast<std::size_t>(soi.pixels[static_cast<std::size_t>(k)])] = k;
  auto loc = [&](int x, int y) {
    return (x < 0 || y < 0 || x >= w || y >= h) ? -1 : local[static_cast<std::size_t>(y * w + x)];
  };
  auto P = [&](int k) -> const Eigen::Vector3f& {
    return cloud.points[static_cast<std::size_t>(soi.pixels[static_cast<std::size_t>(k)])];
  };
  auto L = [&](int k) -> const Eigen::Vector3f& {
    return lab[static_cast<std::size_t>(soi.pixels[static_cast<std::size_t>(k)])];
  };
  const int s = o.normal_step;
  // Normals from central differences on the grid, oriented towards the camera.
  std::vector<Eigen::Vector3f> normal(static_cast<std::size_t>(m), Eigen::Vector3f::Zero());
  std::vector<std::uint8_t> has_normal(static_cast<std::size_t>(m), 0);
  for (int k = 0; k < m; ++k) {
    const int i = soi.pixels[static_cast<std::size_t>(k)], x = i % w, y = i / w;
    const int l = loc(x - s, y), r = loc(x + s, y), u = loc(x, y - s), d = loc(x, y + s);
    if (l < 0 || r < 0 || u < 0 || d < 0) continue;
    Eigen::Vector3f n = (P(r) - P(l)).cross(P(d) - P(u));
    const float len = n.norm();
    if (!(len > 0)) continue;
    n /= len;
    if (n.dot(P(k)) > 0) n = -n;
    normal[static_cast<std::size_t>(k)] = n;
    has_normal[static_cast<std::size_t>(k)] = 1;
  }
  // Region growing against the region's mean normal and colour (not the neighbour's), so
  // gradual creases do not chain two faces together.
  const float cos_n = static_cast<float>(std::cos(o.normal_angle_deg * std::numbers::pi / 180));
  const float c2 = static_cast<float>(o.colour_distance * o.colour_distance);
  std::vector<int> patch(static_cast<std::size_t>(m), -1);
  std::vector<Eigen::Vector3f> sum_n, sum_lab;
  std::vector<int> size;
  std::vector<int> queue;
  const int dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
  for (int seed = 0; seed < m; ++seed) {
    if (patch[static_cast<std::size_t>(seed)] >= 0 || !has_normal[static_cast<std::size_t>(seed)]) continue;
    const int id = static_cast<int>(size.size());
    size.push_back(1);
    sum_n.push_back(normal[static_cast<std::size_t>(seed)]);
    sum_lab.push_back(L(seed));
    patch[static_cast<std::size_t>(seed)] = id;
    queue.assign(1, seed);
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
      const int k = queue[qi];
      const int i = soi.pixels[static_cast<std::size_t>(k)], x = i % w, y = i / w;
      const Eigen::Vector3f mean_n = sum_n[static_cast<std::size_t>(id)].normalized();
      const Eigen::Vector3f mean_lab = sum_lab[static_cast<std::size_t>(id)] / static_cast<float>(size[static_cast<std::size_t>(id)]);
      for (int dir = 0; dir < 4; ++dir) {
        const int q = loc(x + dx[dir], y + dy[dir]);
        if (q < 0 || patch[static_cast<std::size_t>(q)] >= 0 || !has_normal[static_cast<std::size_t>(q)]) continue;
        if (normal[static_cast<std::size_t>(q)].dot(mean_n) < cos_n) continue;
        if ((L(q) - mean_lab).squaredNorm() > c2) continue;
        patch[static_cast<std::size_t>(q)] = id;
        ++size[static_cast<std::size_t>(id)];
        sum_n[static_cast<std::size_t>(id)] += normal[static_cast<std::size_t>(q)];
        sum_lab[static_cast<std::size_t>(id)] += L(q);
        queue.push_back(q);
      }
    }
  }
  const int np = static_cast<int>(size.size());
  // Pixels without a patch (no normal, or rejected everywhere) join a neighbouring patch (BFS).
  queue.clear();
  for (int k = 0; k < m; ++k)
    if (patch[static_cast<std::size_t>(k)] >= 0) queue.push_back(k);
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    const int k = queue[qi];
    const int i = soi.pixels[static_cast<std::size_t>(k)], x = i % w, y = i / w;
    for (int dir = 0; dir < 4; ++dir) {
      const int q = loc(x + dx[dir], y + dy[dir]);
      if (q < 0 || patch[static_cast<std::size_t>(q)] >= 0) continue;
      patch[static_cast<std::size_t>(q)] = patch[static_cast<std::size_t>(k)];
      queue.push_back(q);
    }
  }
  // Local convexity votes along patch borders (LCCP's criterion on points 3 px either side):
  // flat when normals agree within 10 deg, else convex when (n_a - n_b) . (p_a - p_b) > 0.
  struct Votes { int convex = 0, concave = 0, flat = 0, border = 0; };
  std::map<std::pair<int, int>, Votes> votes;
  constexpr int kReach = 3;
  const float cos_flat = static_cast<float>(std::cos(10 * std::numbers::pi / 180));
  for (int k = 0; k < m; ++k) {
    const int a = patch[static_cast<std::size_t>(k)];
    if (a < 0) continue;
    const int i = soi.pixels[static_cast<std::size_t>(k)], x = i % w, y = i / w;
    for (int dir = 1; dir < 4; dir += 2) {  // right and down neighbours.
      const int q = loc(x + dx[dir], y + dy[dir]);
      if (q < 0) continue;
      const int b = patch[static_cast<std::size_t>(q)];
      if (b < 0 || b == a) continue;
      Votes& v = votes[{std::min(a, b), std::max(a, b)}];
      ++v.border;
      const int ka = loc(x - kReach * dx[dir], y - kReach * dy[dir]);
      const int kb = loc(x + (kReach + 1) * dx[dir], y + (kReach + 1) * dy[dir]);
      if (ka < 0 || kb < 0 || patch[static_cast<std::size_t>(ka)] != a ||
          patch[static_cast<std::size_t>(kb)] != b || !has_normal[static_cast<std::size_t>(ka)] ||
          !has_normal[static_cast<std::size_t>(kb)])
        continue;
      const Eigen::Vector3f& na = normal[static_cast<std::size_t>(ka)];
      const Eigen::Vector3f& nb = normal[static_cast<std::size_t>(kb)];
      if (na.dot(nb) > cos_flat) { ++v.flat; continue; }
      const Eigen::Vector3f d = P(ka) - P(kb);
      const float c = (na - nb).dot(d);
      // Orientation of the pair matters: the test is symmetric in (a, b).
      if (c > 0) ++v.convex; else ++v.concave;
    }
  }
  internal::UnionFind uf(static_cast<std::size_t>(std::max(np, 1)));
  std::vector<int> border_best(static_cast<std::size_t>(np), -1), border_len(static_cast<std::size_t>(np), 0);
  for (const auto& [ab, v] : votes) {
    for (int side = 0; side < 2; ++side) {
      const int me = side == 0 ? ab.first : ab.second, other = side == 0 ? ab.second : ab.first;
      if (v.border > border_len[static_cast<std::size_t>(me)]) {
        border_len[static_cast<std::size_t>(me)] = v.border;
        border_best[static_cast<std::size_t>(me)] = other;
      }
    }
    const int decided = v.convex + v.concave + v.flat;
    if (decided == 0) continue;
    const double dc = (sum_lab[static_cast<std::size_t>(ab.first)] / static_cast<float>(size[static_cast<std::size_t>(ab.first)]) -
                       sum_lab[static_cast<std::size_t>(ab.second)] / static_cast<float>(size[static_cast<std::size_t>(ab.second)])).norm();
    const bool convex = v.convex + v.flat > v.concave;
    const bool flat = v.flat >= v.convex;
    // Convex or flat connections merge (LCCP); concave ones only when the colours agree, which
    // keeps a bowl's inside with its rim but separates differently coloured stacked objects.
    (void)flat;
    if (convex || dc < o.merge_colour_distance) uf.Unite(ab.first, ab.second);
  }
  // Small patches join their longest-border neighbour.
  for (int p = 0; p < np; ++p)
    if (size[static_cast<std::size_t>(p)] < o.patch_min_points && border_best[static_cast<std::size_t>(p)] >= 0)
      uf.Unite(p, border_best[static_cast<std::size_t>(p)]);
  // Parts below the metric minimum (a handle, a rim fragment) join the neighbouring part they
  // share the longest border with, smallest first.
  const double f2 = static_cast<double>(focal_px) * focal_px;
  for (int round = 0; round < 4; ++round) {
    std::vector<double> area(static_cast<std::size_t>(np), 0.0);
    for (int k = 0; k < m; ++k) {
      const int p = patch[static_cast<std::size_t>(k)];
      if (p < 0) continue;
      const double z = P(k).z();
      area[static_cast<std::size_t>(uf.Find(p))] += z * z / f2;
    }
    std::map<std::pair<int, int>, int> part_border;
    for (const auto& [ab, v] : votes) {
      const int a = uf.Find(ab.first), b = uf.Find(ab.second);
      if (a != b) part_border[{std::min(a, b), std::max(a, b)}] += v.border;
    }
    std::vector<std::pair<int, int>> best(static_cast<std::size_t>(np), {0, -1});
    for (const auto& [ab, len] : part_border)
      for (int side = 0; side < 2; ++side) {
        const int me = side == 0 ? ab.first : ab.second, other = side == 0 ? ab.second : ab.first;
        if (len > best[static_cast<std::size_t>(me)].first) best[static_cast<std::size_t>(me)] = {len, other};
      }
    bool changed = false;
    for (int p = 0; p < np; ++p) {
      if (uf.Find(p) != p || area[static_cast<std::size_t>(p)] >= o.min_part_area_m2) continue;
      if (best[static_cast<std::size_t>(p)].second < 0) continue;
      uf.Unite(p, best[static_cast<std::size_t>(p)].second);
      changed = true;
    }
    if (!changed) break;
  }
  std::map<int, std::vector<int>> parts;
  for (int k = 0; k < m; ++k) {
    const int p = patch[static_cast<std::size_t>(k)];
    parts[p < 0 ? -1 : uf.Find(p)].push_back(soi.pixels[static_cast<std::size_t>(k)]);
  }
  for (int i : soi.pixels) local[static_cast<std::size_t>(i)] = -1;
  std::vector<std::vector<int>> out;
  for (auto& [r, px] : parts) out.push_back(std::move(px));
  return out;
}

}  // namespace

Result<std::vector<Soi>> SplitSois(const SplitOptions& o, const OrganizedCloud& cloud,
                                   const Plane& support, std::vector<Soi> sois) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  if (!cloud.has_color() || !cloud.is_organized()) return sois;
  const std::vector<Eigen::Vector3f> lab = internal::ToLab(cloud.colors);
  std::vector<int> local(cloud.size(), -1);
  const float focal_px = internal::EstimateFocalLength(cloud);
  const PlaneFrame frame = MakePlaneFrame(support);
  std::vector<Soi> out;
  for (std::size_t k = 0; k < sois.size(); ++k) {
    for (auto& px : SplitOne(o, cloud, sois[k], local, lab, focal_px)) {
      if (static_cast<int>(px.size()) < o.patch_min_points) continue;
      Soi part;
      std::sort(px.begin(), px.end());
      part.pixels = std::move(px);
      ComputeSoiGeometry(cloud, frame, part);
      part.id = static_cast<int>(out.size());
      out.push_back(std::move(part));
    }
  }
  return out;
}

}  // namespace curio::perception3d
