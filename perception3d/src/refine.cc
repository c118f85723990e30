// SPDX-License-Identifier: MIT
// GrabCut mask refinement (Rother, Kolmogorov & Blake, SIGGRAPH 2004) through OpenCV, seeded from
// the SOI mask (foreground) and the supporting plane's inliers (background).
#include <fmt/format.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "curio/perception3d/refine.h"

namespace curio::perception3d {

Status RefineOptions::Validate() const {
  if (iterations < 1)
    return InvalidArgument(fmt::format("RefineOptions::iterations = {}; must be >= 1", iterations));
  if (margin_px < 1)
    return InvalidArgument(fmt::format("RefineOptions::margin_px = {}; must be >= 1", margin_px));
  return Status::Ok();
}

Result<std::vector<Soi>> RefineMasks(const RefineOptions& o, const OrganizedCloud& cloud,
                                     const std::vector<std::uint8_t>& plane_mask,
                                     std::vector<Soi> sois) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  if (!cloud.has_color() || !cloud.is_organized()) return sois;
  if (plane_mask.size() != cloud.size())
    return InvalidArgument(fmt::format("plane mask has {} pixels, cloud {}", plane_mask.size(),
                                       cloud.size()));
  const int w = cloud.width, h = cloud.height;
  std::vector<int> owner(cloud.size(), -1);
  for (std::size_t k = 0; k < sois.size(); ++k)
    for (int i : sois[k].pixels) owner[static_cast<std::size_t>(i)] = static_cast<int>(k);
  const cv::Mat dilate_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9));
  const cv::Mat erode_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  for (std::size_t k = 0; k < sois.size(); ++k) {
    Soi& soi = sois[k];
    const int x0 = std::max(0, soi.x0 - o.margin_px), y0 = std::max(0, soi.y0 - o.margin_px);
    const int x1 = std::min(w - 1, soi.x1 + o.margin_px), y1 = std::min(h - 1, soi.y1 + o.margin_px);
    const int cw = x1 - x0 + 1, ch = y1 - y0 + 1;
    cv::Mat img(ch, cw, CV_8UC3), self(ch, cw, CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < ch; ++y)
      for (int x = 0; x < cw; ++x) {
        const std::size_t i = cloud.Index(x0 + x, y0 + y);
        const Rgb8 c = cloud.colors[i];
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(c.b, c.g, c.r);
        self.at<std::uint8_t>(y, x) = owner[i] == static_cast<int>(k) ? 255 : 0;
      }
    cv::Mat near_self, core;
    cv::dilate(self, near_self, dilate_kernel);
    cv::erode(self, core, erode_kernel);
    cv::Mat mask(ch, cw, CV_8UC1, cv::Scalar(cv::GC_PR_BGD));
    int fg_seeds = 0;
    for (int y = 0; y < ch; ++y)
      for (int x = 0; x < cw; ++x) {
        const std::size_t i = cloud.Index(x0 + x, y0 + y);
        std::uint8_t& m = mask.at<std::uint8_t>(y, x);
        const bool other = owner[i] >= 0 && owner[i] != static_cast<int>(k);
        if (other) m = cv::GC_BGD;
        else if (core.at<std::uint8_t>(y, x)) m = cv::GC_FGD, ++fg_seeds;
        else if (self.at<std::uint8_t>(y, x)) m = cv::GC_PR_FGD;
        else if (plane_mask[i] && !near_self.at<std::uint8_t>(y, x)) m = cv::GC_BGD;
      }
    if (fg_seeds == 0) continue;
    cv::Mat bgd, fgd;
    try {
      cv::grabCut(img, mask, cv::Rect(), bgd, fgd, o.iterations, cv::GC_INIT_WITH_MASK);
    } catch (const cv::Exception&) {
      continue;  // degenerate colour model (e.g. no background pixels): keep the SOI mask.
    }
    std::vector<int> px;
    for (int y = 0; y < ch; ++y)
      for (int x = 0; x < cw; ++x) {
        const std::uint8_t m = mask.at<std::uint8_t>(y, x);
        if (m == cv::GC_FGD || m == cv::GC_PR_FGD) px.push_back(static_cast<int>(cloud.Index(x0 + x, y0 + y)));
      }
    // Keep the old mask when GrabCut collapsed or exploded it.
    const double ratio = static_cast<double>(px.size()) / static_cast<double>(soi.pixels.size());
    if (ratio < 0.5 || ratio > 2.0) continue;
    std::sort(px.begin(), px.end());
    soi.pixels = std::move(px);
    soi.x0 = w, soi.y0 = h, soi.x1 = -1, soi.y1 = -1;
    for (int i : soi.pixels) {
      soi.x0 = std::min(soi.x0, i % w), soi.x1 = std::max(soi.x1, i % w);
      soi.y0 = std::min(soi.y0, i / w), soi.y1 = std::max(soi.y1, i / w);
    }
  }
  return sois;
}

}  // namespace curio::perception3d
