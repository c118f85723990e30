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
  std::vector<std::uint8_t> cand, table;
  std::vector<int> cand_pixels;
  std::optional<internal::CandidateTest> test;
  internal::PassTotals totals;
  if (guess) {
    const Plane& g = st.result.planes[static_cast<std::size_t>(*guess)];
    test.emplace(o.soi, o.plane, g);
    const internal::HullTester table_hull(g.hull, kTableHullMarginM);
    cand.assign(cloud.size(), 0);
    table.assign(cloud.size(), 0);
    // Everything the hook reads is a copied plain value or pointer, kept in registers.
    totals = internal::ClassifyPixels(
        o.plane, cloud, st,
        [c = test->params(), t = table_hull.view(), pts, w, h, cand_p = cand.data(), table_p = table.data(),
         support_label = *guess](std::size_t i, int x, int y, const Eigen::Vector3f& p, int label) {
          if (label == support_label) {  // an inlier is never a candidate (it is below the band).
            const Eigen::Vector3f q = p - c.origin;
            if (t.Inside({c.ax.dot(q), c.ay.dot(q)})) table_p[i] = 1;
            return;
          }
          if (c(pts, w, h, x, y, i, p, c.Height(p))) cand_p[i] = 1;
        });
    // Candidates in raster order.
    for (std::size_t i = 0; i < cand.size(); ++i)
      if (cand[i]) cand_pixels.push_back(static_cast<int>(i));
  } else {
    totals = internal::ClassifyPixels(o.plane, cloud, st, [](std::size_t, int, int, const Eigen::Vector3f&, int) {});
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
    r.sois = internal::ClusterCandidates(o.soi, cloud, test->frame(), cand, cand_pixels);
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
