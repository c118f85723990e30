// SPDX-License-Identifier: MIT
// GrabCut mask refinement (Rother, Kolmogorov & Blake, SIGGRAPH 2004) through OpenCV, seeded from
// the SOI mask (foreground) and the supporting plane's inliers (background).
#include <fmt/format.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "curio/perception3d/refine.h"

namespace curio::perception3d {

Status RefineOptions::Validate() const {
  if (iterations < 1)
    return InvalidArgument(fmt::format("RefineOptions::iterations = {}; must be >= 1", iterations));
  if (margin_px < 1)
    return InvalidArgument(fmt::format("RefineOptions::margin_px = {}; must be >= 1", margin_px));
  if (max_side_px != 0 && max_side_px < 16)
    return InvalidArgument(fmt::format("RefineOptions::max_side_px = {}; must be 0 or >= 16", max_side_px));
  return Status::Ok();
}

namespace {

// GrabCut's colour model as OpenCV stores it (grabcut.cpp, class GMM): 5 components, the
// weights, then 5 BGR means, then 5 row-major 3x3 covariances, 65 doubles.
class ColourGmm {
 public:
  explicit ColourGmm(const cv::Mat& model) {
    constexpr int kComponents = 5;
    if (model.type() != CV_64FC1 || model.total() != 13 * kComponents) return;
    const auto* m = model.ptr<double>(0);
    for (int c = 0; c < kComponents; ++c) {
      if (!(m[c] > 0)) continue;
      const cv::Matx33d cov(m + 4 * kComponents + 9 * c);  // after the weights and the means.
      const double det = cv::determinant(cov);
      if (!(det > 1e-12)) continue;
      Component k;
      k.mean = cv::Vec3d(m[kComponents + 3 * c], m[kComponents + 3 * c + 1], m[kComponents + 3 * c + 2]);
      k.inv = cov.inv();
      k.weight = m[c] / std::sqrt(det);
      components_.push_back(k);
    }
  }
  bool empty() const { return components_.empty(); }
  // Mixture density up to the common (2 pi)^(3/2) factor.
  double operator()(const cv::Vec3d& bgr) const {
    double p = 0;
    for (const Component& k : components_) {
      const cv::Vec3d d = bgr - k.mean;
      p += k.weight * std::exp(-0.5 * d.dot(k.inv * d));
    }
    return p;
  }

 private:
  struct Component {
    cv::Vec3d mean;
    cv::Matx33d inv;
    double weight = 0;
  };
  std::vector<Component> components_;
};

// Binary mask (0/255) resized by area averaging, then thresholded at one half.
cv::Mat Shrink(const cv::Mat& m, cv::Size size) {
  cv::Mat out;
  cv::resize(m, out, size, 0, 0, cv::INTER_AREA);
  cv::threshold(out, out, 127, 255, cv::THRESH_BINARY);
  return out;
}

}  // namespace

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
    // Full-resolution crop: colour, this SOI, other SOIs, plane inliers.
    cv::Mat img(ch, cw, CV_8UC3), self(ch, cw, CV_8UC1), other(ch, cw, CV_8UC1), plane(ch, cw, CV_8UC1);
    for (int y = 0; y < ch; ++y) {
      auto* ip = img.ptr<cv::Vec3b>(y);
      auto* sp = self.ptr<std::uint8_t>(y);
      auto* op = other.ptr<std::uint8_t>(y);
      auto* pp = plane.ptr<std::uint8_t>(y);
      for (int x = 0; x < cw; ++x) {
        const std::size_t i = cloud.Index(x0 + x, y0 + y);
        const Rgb8 c = cloud.colors[i];
        ip[x] = cv::Vec3b(c.b, c.g, c.r);
        sp[x] = owner[i] == static_cast<int>(k) ? 255 : 0;
        op[x] = owner[i] >= 0 && owner[i] != static_cast<int>(k) ? 255 : 0;
        pp[x] = plane_mask[i] ? 255 : 0;
      }
    }
    cv::Mat near_self, core, plane_bg;
    cv::dilate(self, near_self, dilate_kernel);
    cv::erode(self, core, erode_kernel);
    cv::bitwise_and(plane, ~near_self, plane_bg);
    // Seeds: other SOIs and plane pixels away from the SOI are background, the SOI's 2-px erosion
    // foreground, the SOI probable foreground, the rest of the crop probable background.
    auto seeds = [](const cv::Mat& oth, const cv::Mat& cor, const cv::Mat& slf, const cv::Mat& bg,
                    int& fg_seeds) {
      cv::Mat mask(oth.size(), CV_8UC1, cv::Scalar(cv::GC_PR_BGD));
      fg_seeds = 0;
      for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x) {
          std::uint8_t& m = mask.at<std::uint8_t>(y, x);
          if (oth.at<std::uint8_t>(y, x)) m = cv::GC_BGD;
          else if (cor.at<std::uint8_t>(y, x)) m = cv::GC_FGD, ++fg_seeds;
          else if (slf.at<std::uint8_t>(y, x)) m = cv::GC_PR_FGD;
          else if (bg.at<std::uint8_t>(y, x)) m = cv::GC_BGD;
        }
      return mask;
    };
    // Coarse-to-fine (cf. Lombaert, Sun, Grady & Xu, ICCV 2005, banded graph cuts): GrabCut on
    // the crop shrunk to at most max_side_px, the result scaled back up, and the pixels within
    // a shrink factor of its border re-decided at full resolution by the two colour models.
    const double scale = o.max_side_px > 0 ? std::max(1.0, static_cast<double>(std::max(cw, ch)) / o.max_side_px) : 1.0;
    const cv::Size small(std::max(1, static_cast<int>(std::lround(cw / scale))),
                         std::max(1, static_cast<int>(std::lround(ch / scale))));
    const bool shrink = scale > 1.0;
    cv::Mat small_img;
    if (shrink) cv::resize(img, small_img, small, 0, 0, cv::INTER_AREA);
    int fg_seeds = 0;
    cv::Mat mask = shrink ? seeds(Shrink(other, small), Shrink(core, small), Shrink(self, small),
                                  Shrink(plane_bg, small), fg_seeds)
                          : seeds(other, core, self, plane_bg, fg_seeds);
    if (fg_seeds == 0) continue;
    cv::Mat bgd, fgd;
    try {
      cv::grabCut(shrink ? small_img : img, mask, cv::Rect(), bgd, fgd, o.iterations,
                  cv::GC_INIT_WITH_MASK);
    } catch (const cv::Exception&) {
      continue;  // degenerate colour model (e.g. no background pixels): keep the SOI mask.
    }
    cv::Mat fg = (mask & 1) * 255;  // GC_FGD = 1, GC_PR_FGD = 3.
    if (shrink) {
      cv::Mat up;
      cv::resize(fg, up, img.size(), 0, 0, cv::INTER_LINEAR);
      cv::threshold(up, fg, 127, 255, cv::THRESH_BINARY);
      const int r = static_cast<int>(std::ceil(scale));
      const cv::Mat band_kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1));
      cv::Mat grown, shrunk;
      cv::dilate(fg, grown, band_kernel);
      cv::erode(fg, shrunk, band_kernel);
      const ColourGmm fg_model(fgd), bg_model(bgd);
      if (!fg_model.empty() && !bg_model.empty())
        for (int y = 0; y < ch; ++y)
          for (int x = 0; x < cw; ++x) {
            if (grown.at<std::uint8_t>(y, x) == shrunk.at<std::uint8_t>(y, x)) continue;
            const cv::Vec3b c = img.at<cv::Vec3b>(y, x);
            const cv::Vec3d bgr(c[0], c[1], c[2]);
            fg.at<std::uint8_t>(y, x) = fg_model(bgr) > bg_model(bgr) ? 255 : 0;
          }
      // Hard constraints hold at full resolution too.
      fg.setTo(255, core);
      fg.setTo(0, other);
      fg.setTo(0, plane_bg);
    }
    std::vector<int> px;
    for (int y = 0; y < ch; ++y)
      for (int x = 0; x < cw; ++x)
        if (fg.at<std::uint8_t>(y, x)) px.push_back(static_cast<int>(cloud.Index(x0 + x, y0 + y)));
    // Keep the old mask when GrabCut collapsed or exploded it.
    const double ratio = static_cast<double>(px.size()) / static_cast<double>(soi.pixels.size());
    if (ratio < 0.5 || ratio > 2.0) continue;
    soi.pixels = std::move(px);  // ascending: rows, then columns.
    soi.x0 = w, soi.y0 = h, soi.x1 = -1, soi.y1 = -1;
    for (int i : soi.pixels) {
      soi.x0 = std::min(soi.x0, i % w), soi.x1 = std::max(soi.x1, i % w);
      soi.y0 = std::min(soi.y0, i / w), soi.y1 = std::max(soi.y1, i / w);
    }
  }
  return sois;
}

}  // namespace curio::perception3d
