// SPDX-License-Identifier: MIT
// Splitting SOIs into objects: smooth, colour-coherent patches grown by union-find on the grid,
// then merged across convex connections (LCCP, Stein, Schoeler, Papon & Woergoetter, CVPR 2014,
// eq. 3: convex when (n_a - n_b) . (c_a - c_b) > 0) with similar colour.
#include <fmt/format.h>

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
  return Status::Ok();
}

namespace {

struct Patch {
  int size = 0;
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_lab = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid() const { return sum_p / std::max(1, size); }
  Eigen::Vector3d normal() const {
    const double l = sum_n.norm();
    return l > 0 ? Eigen::Vector3d(sum_n / l) : Eigen::Vector3d::Zero();
  }
  Eigen::Vector3d lab() const { return sum_lab / std::max(1, size); }
  void Add(const Patch& o) {
    size += o.size;
    sum_p += o.sum_p;
    sum_n += o.sum_n;
    sum_lab += o.sum_lab;
  }
};

// Splits one SOI; returns pixel lists of the parts.
std::vector<std::vector<int>> SplitOne(const SplitOptions& o, const OrganizedCloud& cloud,
                                       const Soi& soi, const std::vector<int>& owner, int self,
                                       const std::vector<Eigen::Vector3f>& lab) {
  const int w = cloud.width, h = cloud.height;
  const int s = o.normal_step;
  auto in_soi = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && owner[static_cast<std::size_t>(y * w + x)] == self;
  };
  auto pt = [&](int x, int y) -> const Eigen::Vector3f& {
    return cloud.points[static_cast<std::size_t>(y * w + x)];
  };
  // Normals from central differences on the grid, oriented towards the camera.
  std::map<int, Eigen::Vector3f> normal;
  for (int i : soi.pixels) {
    const int x = i % w, y = i / w;
    if (!(in_soi(x - s, y) && in_soi(x + s, y) && in_soi(x, y - s) && in_soi(x, y + s))) continue;
    Eigen::Vector3f n = (pt(x + s, y) - pt(x - s, y)).cross(pt(x, y + s) - pt(x, y - s));
    const float l = n.norm();
    if (!(l > 0)) continue;
    n /= l;
    if (n.dot(pt(x, y)) > 0) n = -n;
    normal.emplace(i, n);
  }
  const float cos_n = static_cast<float>(std::cos(o.normal_angle_deg * std::numbers::pi / 180));
  const float c2 = static_cast<float>(o.colour_distance * o.colour_distance);
  std::map<int, int> local;
  for (int i : soi.pixels) local.emplace(i, static_cast<int>(local.size()));
  internal::UnionFind uf(local.size());
  auto similar = [&](int a, int b) {
    if ((lab[static_cast<std::size_t>(a)] - lab[static_cast<std::size_t>(b)]).squaredNorm() >= c2)
      return false;
    auto na = normal.find(a), nb = normal.find(b);
    if (na != normal.end() && nb != normal.end() && na->second.dot(nb->second) < cos_n) return false;
    return true;
  };
  for (int i : soi.pixels) {
    const int x = i % w, y = i / w;
    if (in_soi(x - 1, y) && similar(i, i - 1)) uf.Unite(local[i], local[i - 1]);
    if (in_soi(x, y - 1) && similar(i, i - w)) uf.Unite(local[i], local[i - w]);
  }
  // Patch statistics.
  std::map<int, Patch> patches;
  for (int i : soi.pixels) {
    Patch& p = patches[uf.Find(local[i])];
    ++p.size;
    p.sum_p += cloud.points[static_cast<std::size_t>(i)].cast<double>();
    p.sum_lab += lab[static_cast<std::size_t>(i)].cast<double>();
    auto it = normal.find(i);
    if (it != normal.end()) p.sum_n += it->second.cast<double>();
  }
  // Borders between patches (4-neighbour pixel pairs).
  std::map<std::pair<int, int>, int> border;
  for (int i : soi.pixels) {
    const int x = i % w, y = i / w;
    const int a = uf.Find(local[i]);
    for (int j : {x > 0 ? i - 1 : -1, y > 0 ? i - w : -1}) {
      if (j < 0 || owner[static_cast<std::size_t>(j)] != self) continue;
      const int b = uf.Find(local[j]);
      if (a != b) ++border[{std::min(a, b), std::max(a, b)}];
    }
  }
  // Patch-level union-find: small patches join their longest-border neighbour; large patches
  // merge across convex, colour-compatible connections.
  std::map<int, int> pid;
  for (const auto& [root, p] : patches) pid.emplace(root, static_cast<int>(pid.size()));
  internal::UnionFind puf(pid.size());
  std::vector<Patch> merged(pid.size());
  for (const auto& [root, p] : patches) merged[static_cast<std::size_t>(pid[root])] = p;
  std::map<int, std::pair<int, int>> best_border;  // small patch -> (length, neighbour)
  for (const auto& [ab, len] : border) {
    for (int k = 0; k < 2; ++k) {
      const int me = k == 0 ? ab.first : ab.second, other = k == 0 ? ab.second : ab.first;
      if (patches[me].size >= o.patch_min_points) continue;
      auto& bb = best_border[me];
      if (len > bb.first) bb = {len, other};
    }
  }
  std::vector<std::tuple<double, int, int>> edges;
  for (const auto& [ab, len] : border) {
    const Patch& a = patches[ab.first];
    const Patch& b = patches[ab.second];
    if (a.size < o.patch_min_points || b.size < o.patch_min_points) continue;
    const Eigen::Vector3d d = a.centroid() - b.centroid();
    const Eigen::Vector3d na = a.normal(), nb = b.normal();
    const double convexity = (na - nb).dot(d.normalized());
    const double parallel = na.dot(nb);
    const bool convex = convexity > -0.05 || parallel > 0.985;  // ~10 deg flat tolerance.
    const double dc = (a.lab() - b.lab()).norm();
    if (convex && dc < o.merge_colour_distance) edges.emplace_back(dc, ab.first, ab.second);
  }
  std::sort(edges.begin(), edges.end());
  for (const auto& [dc, a, b] : edges) puf.Unite(pid[a], pid[b]);
  for (const auto& [small, bb] : best_border) puf.Unite(pid[small], pid[bb.second]);
  std::map<int, std::vector<int>> parts;
  for (int i : soi.pixels) parts[puf.Find(pid[uf.Find(local[i])])].push_back(i);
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
  std::vector<int> owner(cloud.size(), -1);
  for (std::size_t k = 0; k < sois.size(); ++k)
    for (int i : sois[k].pixels) owner[static_cast<std::size_t>(i)] = static_cast<int>(k);
  const PlaneFrame frame = MakePlaneFrame(support);
  std::vector<Soi> out;
  for (std::size_t k = 0; k < sois.size(); ++k) {
    for (auto& px : SplitOne(o, cloud, sois[k], owner, static_cast<int>(k), lab)) {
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
