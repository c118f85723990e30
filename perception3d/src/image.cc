// SPDX-License-Identifier: MIT
#include "curio/perception3d/image.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace curio::perception3d {

Status CameraIntrinsics::Validate() const {
  auto bad = [](const char* field, double v, const char* rule) {
    return InvalidArgument(fmt::format("CameraIntrinsics::{} = {}; must be {}", field, v, rule));
  };
  if (!(std::isfinite(fx) && fx > 0)) return bad("fx", fx, "finite and > 0");
  if (!(std::isfinite(fy) && fy > 0)) return bad("fy", fy, "finite and > 0");
  if (!std::isfinite(cx)) return bad("cx", cx, "finite");
  if (!std::isfinite(cy)) return bad("cy", cy, "finite");
  if (width < 0) return bad("width", width, ">= 0");
  if (height < 0) return bad("height", height, ">= 0");
  return Status::Ok();
}

OrganizedCloud::OrganizedCloud(int w, int h, bool with_color)
    : width(w),
      height(h),
      points(static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
             Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN())) {
  if (with_color) colors.assign(points.size(), Rgb8{});
}

std::size_t OrganizedCloud::CountValid() const {
  std::size_t n = 0;
  for (const auto& p : points) n += p.allFinite() ? 1U : 0U;
  return n;
}

ColorImage OrganizedCloud::ToColorImage() const {
  ColorImage image;
  if (colors.empty()) return image;
  image.width = width;
  image.height = height;
  image.pixels = colors;
  return image;
}

Status OrganizedCloud::CheckConsistent(const std::string& source) const {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (width < 0 || height < 0 || points.size() != n)
    return InvalidData(fmt::format("{}: cloud of {}x{} holds {} points", source, width, height,
                                   points.size()));
  if (!colors.empty() && colors.size() != n)
    return InvalidData(fmt::format("{}: {} colours for {} points", source, colors.size(), n));
  if (!labels.empty() && labels.size() != n)
    return InvalidData(fmt::format("{}: {} labels for {} points", source, labels.size(), n));
  return Status::Ok();
}

Status RequireOrganized(const OrganizedCloud& cloud, const std::string& source) {
  CURIO_RETURN_IF_ERROR(cloud.CheckConsistent(source));
  if (cloud.empty()) return InvalidData(fmt::format("{}: cloud is empty (0 points)", source));
  if (!cloud.is_organized())
    return InvalidData(fmt::format(
        "{}: cloud is not organized (width x height = {} x {}); an organized (image-grid) cloud "
        "from a depth sensor is required",
        source, cloud.width, cloud.height));
  if (std::none_of(cloud.points.begin(), cloud.points.end(),
                   [](const Eigen::Vector3f& p) { return p.allFinite(); }))
    return InvalidData(fmt::format("{}: cloud has no valid points (all {} are NaN)", source,
                                   cloud.size()));
  return Status::Ok();
}

Result<OrganizedCloud> BackProject(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                   const ColorImage* color, const std::string& source) {
  CURIO_RETURN_IF_ERROR(intrinsics.Validate());
  if (depth.empty() || depth.width <= 0 || depth.height <= 0)
    return InvalidData(fmt::format("{}: depth image is empty", source));
  if (depth.raw.size() != depth.size() ||
      depth.size() != static_cast<std::size_t>(depth.width) * static_cast<std::size_t>(depth.height))
    return InvalidData(fmt::format("{}: depth image of {}x{} holds {} values", source, depth.width,
                                   depth.height, depth.raw.size()));
  if (!(std::isfinite(depth.metres_per_unit) && depth.metres_per_unit > 0))
    return InvalidArgument(fmt::format("{}: depth scale {} metres per unit; must be > 0", source,
                                       depth.metres_per_unit));
  if ((intrinsics.width != 0 && intrinsics.width != depth.width) ||
      (intrinsics.height != 0 && intrinsics.height != depth.height))
    return InvalidData(fmt::format("{}: depth image is {}x{} but the intrinsics are for {}x{}",
                                   source, depth.width, depth.height, intrinsics.width,
                                   intrinsics.height));
  if (color != nullptr && (color->width != depth.width || color->height != depth.height))
    return InvalidData(fmt::format("{}: depth image is {}x{} but the colour image is {}x{}", source,
                                   depth.width, depth.height, color->width, color->height));
  OrganizedCloud cloud(depth.width, depth.height, color != nullptr);
  // PCL's ImageGrabber computes in float with the reciprocal focal lengths; doing the same makes
  // the result bit-identical to clouds that PCL wrote from the same depth image.
  const float scale = static_cast<float>(depth.metres_per_unit);
  const float inv_fx = 1.0f / static_cast<float>(intrinsics.fx);
  const float inv_fy = 1.0f / static_cast<float>(intrinsics.fy);
  const float cx = static_cast<float>(intrinsics.cx);
  const float cy = static_cast<float>(intrinsics.cy);
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const std::size_t i = depth.Index(u, v);
      if (color != nullptr) cloud.colors[i] = color->pixels[i];
      const std::uint16_t raw = depth.raw[i];
      if (raw == 0) continue;
      const float z = static_cast<float>(raw) * scale;
      cloud.points[i] = Eigen::Vector3f((static_cast<float>(u) - cx) * z * inv_fx,
                                        (static_cast<float>(v) - cy) * z * inv_fy, z);
    }
  }
  return cloud;
}

std::ostream& operator<<(std::ostream& os, const Rgb8& c) {
  return os << "rgb(" << int{c.r} << "," << int{c.g} << "," << int{c.b} << ")";
}

std::ostream& operator<<(std::ostream& os, const CameraIntrinsics& k) {
  return os << "fx=" << k.fx << " fy=" << k.fy << " cx=" << k.cx << " cy=" << k.cy << " "
            << k.width << "x" << k.height;
}

}  // namespace curio::perception3d
