// SPDX-License-Identifier: MIT
#include "curio/perception3d/pipeline.h"

#include <optional>

#include "curio/core/timer.h"
#include "hull.h"
#include "plane_internal.h"
#include "soi_internal.h"

namespace curio::perception3d {
namespace {
// The table is the support's inliers within 2 cm of its hull (the hull comes from the subsample,
// so full-resolution inliers at the rim lie up to a sample step outside it).
constexpr float kTableHullMarginM = 0.02f;
}  // namespace

Status AttentionOptions::Validate() const {
  CURIO_RETURN_IF_ERROR(plane.Validate());
  CURIO_RETURN_IF_ERROR(soi.Validate());
  CURIO_RETURN_IF_ERROR(split.Validate());
  return refine.Validate();
}

Result<AttentionResult> Attend(const AttentionOptions& o, const OrganizedCloud& cloud) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  AttentionResult r;
  Timer t;
  CURIO_ASSIGN_OR_RETURN(internal::SampleStage st, internal::FitPlanesOnSample(o.plane, cloud));
  // One full-resolution pass: plane labels and exact statistics, and for the support the
  // subsample points to, the SOI candidates and the table pixels inside its hull.
  const std::optional<int> guess = st.result.supporting;
  const int w = cloud.width, h = cloud.height;
  const Eigen::Vector3f* pts = cloud.points.data();
  std::vector<std::uint8_t> table;
  std::optional<internal::Candidates> cand;
  std::optional<internal::CandidateTest> test;
  internal::PassTotals totals;
  if (guess) {
    const Plane& g = st.result.planes[static_cast<std::size_t>(*guess)];
    test.emplace(o.soi, o.plane, g);
    const internal::HullTester table_hull(g.hull, kTableHullMarginM);
    cand.emplace(cloud.size());
    table.assign(cloud.size(), 0);
    const internal::CandidateParams& c = test->params();
    const internal::BandSpec band{*guess, c.band0, c.band_k, c.max_h};
    // Everything the hook reads is a copied plain value or pointer, kept in registers.
    totals = internal::ClassifyPixels(
        o.plane, cloud, st, band,
        [c, t = table_hull.view(), pts, w, h, cands = &*cand, table_p = table.data(),
         support_label = static_cast<std::int8_t>(*guess)](int y, const std::int8_t* lab, const std::uint8_t* in_band) {
          const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
          // SOI candidates: the band pixels that are not flying pixels and lie over the hull.
          Eigen::Vector2f uv;
          for (int x = 0; x < w; ++x) {
            if (!in_band[x]) continue;
            const std::size_t i = row + static_cast<std::size_t>(x);
            const Eigen::Vector3f& p = pts[i];
            if (!c.NotFlyingOverHull(pts, w, h, x, y, i, p, uv)) continue;
            cands->Add(i, uv, c.normal.dot(p - c.origin), p.z());
          }
          // Table: the support inliers inside its hull. The row's plane points lie on one line of
          // the plane (the plane cut by the row's plane of sight), which crosses the convex hull
          // in one interval: the hull test finds its ends, the pixels between are inside (up to
          // the inliers' noise about the plane, mm against the 2 cm margin).
          auto inside = [&](int x) {
            if (lab[x] != support_label) return false;
            const Eigen::Vector3f q = pts[row + static_cast<std::size_t>(x)] - c.origin;
            return t.Inside({c.ax.dot(q), c.ay.dot(q)});
          };
          int lo = 0;
          while (lo < w && !inside(lo)) ++lo;
          if (lo == w) return;
          int hi = w - 1;
          while (hi > lo && !inside(hi)) --hi;
          for (int x = lo; x <= hi; ++x) table_p[row + static_cast<std::size_t>(x)] = lab[x] == support_label ? 1 : 0;
        });
  } else {
    totals = internal::ClassifyPixels(o.plane, cloud, st, internal::BandSpec{},
                                      [](int, const std::int8_t*, const std::uint8_t*) {});
  }
  if (totals.valid == 0) return InvalidData("cloud has no valid points within range");
  internal::FinishStats(st, totals);
  internal::ChooseSupport(o.plane, st);
  r.planes = std::move(st.result);
  r.planes.summary.seconds = t.ElapsedSeconds();
  r.summary.plane_seconds = r.planes.summary.seconds;
  const Plane* support = r.planes.support();
  if (support == nullptr)
    return FailedPrecondition("no supporting plane: " + r.planes.summary.why_no_support);
  t.Reset();
  const auto support_label = static_cast<std::int8_t>(*r.planes.supporting);
  if (r.planes.supporting == guess) {
    r.sois = internal::ClusterCandidates(o.soi, cloud, test->frame(), *cand);
  } else {  // the exact statistics chose another plane than the subsample: its own passes.
    CURIO_ASSIGN_OR_RETURN(r.sois, ExtractSois(o.soi, o.plane, cloud, *support));
    const PlaneFrame frame = MakePlaneFrame(*support);
    const internal::HullTester hull(support->hull, kTableHullMarginM);
    table.assign(cloud.size(), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (r.planes.labels[i] == support_label && hull.Inside(frame.ToPlane(pts[i]).head<2>())) table[i] = 1;
  }
  r.summary.raw_sois = static_cast<int>(r.sois.size());
  r.summary.soi_seconds = t.ElapsedSeconds();
  if (o.split_sois) {
    t.Reset();
    CURIO_ASSIGN_OR_RETURN(r.sois, SplitSois(o.split, cloud, *support, std::move(r.sois)));
    r.summary.split_seconds = t.ElapsedSeconds();
  }
  if (o.refine_masks) {
    t.Reset();
    std::vector<std::uint8_t> inliers(cloud.size(), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) inliers[i] = r.planes.labels[i] == support_label ? 1 : 0;
    CURIO_ASSIGN_OR_RETURN(r.sois, RefineMasks(o.refine, cloud, inliers, std::move(r.sois)));
    r.summary.refine_seconds = t.ElapsedSeconds();
  }
  // Table: support inliers inside the hull that no SOI claims.
  r.table_mask = std::move(table);
  for (const Soi& s : r.sois)
    for (int i : s.pixels) r.table_mask[static_cast<std::size_t>(i)] = 0;
  return r;
}

}  // namespace curio::perception3d
