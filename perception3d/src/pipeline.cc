// SPDX-License-Identifier: MIT
#include "curio/perception3d/pipeline.h"

#include "curio/core/timer.h"

namespace curio::perception3d {

Status AttentionOptions::Validate() const {
  CURIO_RETURN_IF_ERROR(plane.Validate());
  CURIO_RETURN_IF_ERROR(soi.Validate());
  CURIO_RETURN_IF_ERROR(split.Validate());
  return refine.Validate();
}

Result<AttentionResult> Attend(const AttentionOptions& o, const OrganizedCloud& cloud) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  AttentionResult r;
  CURIO_ASSIGN_OR_RETURN(r.planes, FitPlanes(o.plane, cloud));
  r.summary.plane_seconds = r.planes.summary.seconds;
  const Plane* support = r.planes.support();
  if (support == nullptr)
    return FailedPrecondition("no supporting plane: " + r.planes.summary.why_no_support);
  Timer t;
  CURIO_ASSIGN_OR_RETURN(r.sois, ExtractSois(o.soi, o.plane, cloud, *support));
  r.summary.raw_sois = static_cast<int>(r.sois.size());
  r.summary.soi_seconds = t.ElapsedSeconds();
  const std::vector<std::uint8_t> inliers = PlaneInlierMask(o.plane, *support, cloud);
  if (o.split_sois) {
    t.Reset();
    CURIO_ASSIGN_OR_RETURN(r.sois, SplitSois(o.split, cloud, *support, std::move(r.sois)));
    r.summary.split_seconds = t.ElapsedSeconds();
  }
  if (o.refine_masks) {
    t.Reset();
    CURIO_ASSIGN_OR_RETURN(r.sois, RefineMasks(o.refine, cloud, inliers, std::move(r.sois)));
    r.summary.refine_seconds = t.ElapsedSeconds();
  }
  // Table: support inliers inside the hull that no SOI claims.
  const PlaneFrame frame = MakePlaneFrame(*support);
  r.table_mask.assign(cloud.size(), 0);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (inliers[i] && InsideHull(support->hull, frame.ToPlane(cloud.points[i]).head<2>(), 0.02f))
      r.table_mask[i] = 1;
  for (const Soi& s : r.sois)
    for (int i : s.pixels) r.table_mask[static_cast<std::size_t>(i)] = 0;
  return r;
}

}  // namespace curio::perception3d
