// SPDX-License-Identifier: MIT
// Colour-only fallback pipeline (spec 001 §2.2-2.3) with OpenCV morphology and labelling.
#include "curio/perception3d/colour_segmentation.h"

#include <fmt/format.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "colour.h"

namespace curio::perception3d {

Status ColourSegmentationOptions::Validate() const {
  auto bad = [](const char* f, double v, const char* rule) {
    return InvalidArgument(fmt::format("ColourSegmentationOptions::{} = {}; must be {}", f, v, rule));
  };
  const auto objects = std::count_if(classes.begin(), classes.end(),
                                     [](const ColourClass& c) { return !c.background; });
  if (objects < 1)
    return InvalidArgument("ColourSegmentationOptions::classes holds no object class; must be >= 1");
  if (!(max_distance > 0)) return bad("max_distance", max_distance, "> 0");
  if (closing_radius_px < 0) return bad("closing_radius_px", closing_radius_px, ">= 0");
  if (opening_radius_px < 0) return bad("opening_radius_px", opening_radius_px, ">= 0");
  if (min_pixels < 1) return bad("min_pixels", min_pixels, ">= 1");
  return Status::Ok();
}

Result<std::vector<ColourBlob>> SegmentByColour(const ColourSegmentationOptions& o,
                                                const ColorImage& image) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  if (image.empty() || image.size() != static_cast<std::size_t>(image.width) *
                                           static_cast<std::size_t>(image.height))
    return InvalidData("colour image is empty or inconsistent");
  std::vector<Eigen::Vector3f> proto;
  for (const auto& c : o.classes) proto.push_back(internal::RgbToLab(c.prototype));
  const float max2 = static_cast<float>(o.max_distance * o.max_distance);
  // Class per pixel (-1 none), by threshold or nearest neighbour.
  std::vector<int> cls(image.size(), -1);
  for (std::size_t i = 0; i < image.size(); ++i) {
    const Eigen::Vector3f lab = internal::RgbToLab(image.pixels[i]);
    int best = -1;
    float best_d = 0;
    for (std::size_t k = 0; k < proto.size(); ++k) {
      if (o.classifier == ColourClassifier::kThreshold && o.classes[k].background) continue;
      const float d = (lab - proto[k]).squaredNorm();
      if (best < 0 || d < best_d) {
        best = static_cast<int>(k);
        best_d = d;
      }
    }
    if (best >= 0 && best_d < max2 && !o.classes[static_cast<std::size_t>(best)].background) cls[i] = best;
  }
  std::vector<ColourBlob> blobs;
  const auto kernel = [](int r) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  };
  for (std::size_t k = 0; k < o.classes.size(); ++k) {
    if (o.classes[k].background) continue;
    cv::Mat mask(image.height, image.width, CV_8UC1, cv::Scalar(0));
    for (std::size_t i = 0; i < image.size(); ++i)
      if (cls[i] == static_cast<int>(k))
        mask.at<std::uint8_t>(static_cast<int>(i) / image.width, static_cast<int>(i) % image.width) = 255;
    if (o.closing_radius_px > 0) cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel(o.closing_radius_px));
    if (o.opening_radius_px > 0) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel(o.opening_radius_px));
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<ColourBlob> mine(static_cast<std::size_t>(std::max(0, n - 1)));
    for (int l = 1; l < n; ++l) {
      ColourBlob& b = mine[static_cast<std::size_t>(l - 1)];
      b.class_index = static_cast<int>(k);
      b.x0 = stats.at<int>(l, cv::CC_STAT_LEFT);
      b.y0 = stats.at<int>(l, cv::CC_STAT_TOP);
      b.x1 = b.x0 + stats.at<int>(l, cv::CC_STAT_WIDTH) - 1;
      b.y1 = b.y0 + stats.at<int>(l, cv::CC_STAT_HEIGHT) - 1;
      b.centroid_px = Eigen::Vector2d(centroids.at<double>(l, 0), centroids.at<double>(l, 1));
    }
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        const int l = labels.at<int>(y, x);
        if (l > 0) mine[static_cast<std::size_t>(l - 1)].pixels.push_back(y * image.width + x);
      }
    std::erase_if(mine, [&](const ColourBlob& b) { return static_cast<int>(b.pixels.size()) < o.min_pixels; });
    std::stable_sort(mine.begin(), mine.end(), [](const ColourBlob& a, const ColourBlob& b) {
      return a.pixels.size() > b.pixels.size();
    });
    for (auto& b : mine) blobs.push_back(std::move(b));
  }
  return blobs;
}

}  // namespace curio::perception3d
