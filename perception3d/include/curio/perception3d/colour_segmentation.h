// SPDX-License-Identifier: MIT
#pragma once

// Colour-only attention for recordings without depth (spec 001 §2.2-2.3): classify pixels by
// colour (thresholds around class prototypes, or nearest neighbour among prototypes including
// background classes), clean the masks with closing then opening, label connected components,
// drop components below a size, and report their centroids.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/image.h"

namespace curio::perception3d {

struct ColourClass {
  std::string name;
  Rgb8 prototype;
  bool background = false;  // nearest-neighbour mode: pixels of this class are not objects.
};

enum class ColourClassifier {
  kThreshold,         // a pixel belongs to the nearest object class within max_distance.
  kNearestNeighbour,  // a pixel belongs to its nearest class (object or background).
};

struct ColourSegmentationOptions {
  std::vector<ColourClass> classes;  // >= 1 object class.
  ColourClassifier classifier = ColourClassifier::kThreshold;
  double max_distance = 25;  // CIE Lab Delta E; > 0 (threshold mode, and NN rejection).
  int closing_radius_px = 2;  // morphological closing then opening, elliptic; >= 0.
  int opening_radius_px = 2;
  int min_pixels = 150;       // components smaller than this are dropped; >= 1.
  Status Validate() const;
};

struct ColourBlob {
  int class_index = 0;               // into options.classes.
  std::vector<int> pixels;           // y * width + x, ascending.
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive bounding box.
};

/// Segments a colour image into blobs of the object classes, largest first within a class order.
/// InvalidArgument for invalid options; InvalidData for an empty image.
Result<std::vector<ColourBlob>> SegmentByColour(const ColourSegmentationOptions& options,
                                                const ColorImage& image);

}  // namespace curio::perception3d
