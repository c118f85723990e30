// SPDX-License-Identifier: MIT
#include "curio/perception3d/debug_image.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace curio::perception3d {

ColorImage RenderDebugImage(const OrganizedCloud& cloud, const AttentionResult& result,
                            const std::vector<int>& labels) {
  const int w = cloud.width, h = cloud.height;
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = cloud.Index(x, y);
      if (cloud.has_color()) {
        const Rgb8 c = cloud.colors[i];
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(c.b, c.g, c.r);
      } else {
        const float z = cloud.points[i].z();
        const auto g = static_cast<std::uint8_t>(std::isfinite(z) ? std::clamp(255.0f - 80.0f * z, 0.0f, 255.0f) : 0.0f);
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(g, g, g);
      }
    }
  for (std::size_t i = 0; i < result.table_mask.size() && i < cloud.size(); ++i) {
    if (!result.table_mask[i]) continue;
    cv::Vec3b& p = img.at<cv::Vec3b>(static_cast<int>(i) / w, static_cast<int>(i) % w);
    p = cv::Vec3b(static_cast<std::uint8_t>((p[0] + 255) / 2), static_cast<std::uint8_t>(p[1] / 2),
                  static_cast<std::uint8_t>(p[2] / 2));
  }
  for (std::size_t k = 0; k < result.sois.size(); ++k) {
    const Soi& s = result.sois[k];
    const int label = k < labels.size() ? labels[k] : s.id;
    // Golden-angle hues give distinct, deterministic colours per id.
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((label * 137) % 180, 220, 255)), bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
    cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
    for (int i : s.pixels) {
      mask.at<std::uint8_t>(i / w, i % w) = 255;
      cv::Vec3b& p = img.at<cv::Vec3b>(i / w, i % w);
      for (int ch = 0; ch < 3; ++ch) p[ch] = static_cast<std::uint8_t>((p[ch] + c[ch]) / 2);
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(img, contours, -1, cv::Scalar(c[0], c[1], c[2]), 2);
    const cv::Point at((s.x0 + s.x1) / 2 - 8, (s.y0 + s.y1) / 2 + 8);
    cv::putText(img, std::to_string(label), at, cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(0, 0, 0), 4);
    cv::putText(img, std::to_string(label), at, cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(255, 255, 255), 2);
  }
  ColorImage out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      out.at(x, y) = Rgb8{p[2], p[1], p[0]};
    }
  return out;
}

}  // namespace curio::perception3d
