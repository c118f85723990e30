// SPDX-License-Identifier: MIT
#pragma once

// Image and organized point cloud value types of the perception3d library. Plain data with
// row-major storage (index = y * width + x); no PCL or OpenCV types appear here.

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/core/status.h"

namespace curio::perception3d {

/// One 8-bit RGB pixel.
struct Rgb8 {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

/// An 8-bit colour image, width x height pixels, row-major.
struct ColorImage {
  int width = 0;
  int height = 0;
  std::vector<Rgb8> pixels;  // size width * height.

  ColorImage() = default;
  ColorImage(int w, int h, Rgb8 fill = {})
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill) {}
  bool empty() const { return pixels.empty(); }
  std::size_t size() const { return pixels.size(); }
  Rgb8& at(int x, int y) { return pixels[Index(x, y)]; }
  const Rgb8& at(int x, int y) const { return pixels[Index(x, y)]; }
  std::size_t Index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
  }
  friend bool operator==(const ColorImage&, const ColorImage&) = default;
};

/// A 16-bit depth image as the sensor stores it: metres = raw * metres_per_unit; raw 0 = no depth.
/// TUM RGB-D uses metres_per_unit = 1/5000, Kinect/OpenNI millimetre images 0.001.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> raw;  // size width * height.
  double metres_per_unit = 0.001;  // > 0.

  DepthImage() = default;
  DepthImage(int w, int h, double scale = 0.001)
      : width(w), height(h), raw(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0),
        metres_per_unit(scale) {}
  bool empty() const { return raw.empty(); }
  std::size_t size() const { return raw.size(); }
  std::size_t Index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
  }
  /// Depth in metres of pixel (x, y), NaN where raw is 0.
  float DepthM(int x, int y) const {
    const std::uint16_t v = raw[Index(x, y)];
    return v == 0 ? std::numeric_limits<float>::quiet_NaN()
                  : static_cast<float>(static_cast<double>(v) * metres_per_unit);
  }
  friend bool operator==(const DepthImage&, const DepthImage&) = default;
};

/// Pinhole intrinsics of a depth (or registered colour) camera, in pixels. width/height 0 means
/// "not given" (PCL ImageGrabber XML files omit them); BackProject then takes the image size.
struct CameraIntrinsics {
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  int width = 0;
  int height = 0;
  /// fx, fy > 0 and finite, cx, cy finite, width/height >= 0.
  Status Validate() const;
  friend bool operator==(const CameraIntrinsics&, const CameraIntrinsics&) = default;
};

/// A point cloud on the sensor grid: points[y * width + x] is the 3D point (metres, camera frame:
/// x right, y down, z forward) seen at pixel (x, y); holes are NaN in all three coordinates.
/// An unorganized cloud (e.g. a segmented model) has height 1 and width = number of points.
struct OrganizedCloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;  // size width * height; NaN = hole.
  std::vector<Rgb8> colors;             // empty, or size width * height.
  std::vector<std::uint32_t> labels;    // empty, or size width * height (PCD "label" field).

  OrganizedCloud() = default;
  /// A width x height cloud of holes, with colour storage when `with_color`.
  OrganizedCloud(int w, int h, bool with_color);

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_color() const { return !colors.empty(); }
  bool has_labels() const { return !labels.empty(); }
  /// True for a grid cloud (height > 1), as produced by a depth sensor.
  bool is_organized() const { return height > 1; }
  std::size_t Index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
  }
  /// True when point i has finite coordinates.
  bool IsValid(std::size_t i) const { return points[i].allFinite(); }
  /// Number of points with finite coordinates.
  std::size_t CountValid() const;
  /// The colours as an image of the same grid (black where no colour); empty without colour.
  ColorImage ToColorImage() const;
  /// Checks the sizes of points/colors/labels against width * height (InvalidData on mismatch).
  Status CheckConsistent(const std::string& source) const;
};

/// Fails with InvalidData "<source>: cloud is not organized (width x height = ...); ..." when the
/// cloud is not a grid, and with InvalidData "<source>: cloud has no valid points" when it is empty
/// or all NaN. `source` is usually the file name.
Status RequireOrganized(const OrganizedCloud& cloud, const std::string& source);

/// Back-projects a depth image to an organized cloud: for pixel (u, v) with depth z > 0,
/// x = (u - cx) * z / fx, y = (v - cy) * z / fy (pinhole model, Hartley & Zisserman eq. 6.1
/// inverted). Raw 0 stays a NaN hole and the grid is kept. `color` may be null; otherwise it
/// must have the depth image's size (InvalidData naming both sizes). Intrinsics with a non-zero
/// width/height must match the depth image too. `source` names the input in messages.
/// Float arithmetic follows PCL's ImageGrabber, so a PCL-written cloud is reproduced exactly.
Result<OrganizedCloud> BackProject(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                   const ColorImage* color = nullptr,
                                   const std::string& source = "<depth>");

std::ostream& operator<<(std::ostream& os, const Rgb8& c);
std::ostream& operator<<(std::ostream& os, const CameraIntrinsics& k);

}  // namespace curio::perception3d
