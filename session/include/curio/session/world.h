// SPDX-License-Identifier: MIT
#pragma once

// The tabletop world of the George experiment (paper §4.2.1): a table with ten fixed places, a
// catalogue of eighteen household objects with one predominant colour, a pan-tilt camera that sees
// part of the table, and a Kinect-like RGB-D renderer (640x480, depth noise growing with z²,
// disparity quantisation, missing depth in projector shadows and at depth edges, colour noise and
// the brightness shift P' = A + P of seeds/001 §3.2 eq. 3.1).
//
// Frames: the robot base frame (metres, x forward, y left, z up, origin on the table top below the
// pan-tilt unit); the camera optical frame (x right, y down, z forward).

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/core/rng.h"
#include "curio/core/status.h"
#include "curio/perception3d/image.h"
#include "curio/session/recording.h"

namespace curio::session {

enum class Primitive : std::uint8_t {
  kBox,            // size = (length x, width y, height z)
  kCylinder,       // upright; size = (diameter, diameter, height)
  kLyingCylinder,  // axis along local x; size = (length, diameter, diameter)
  kSphere,         // size = (diameter, diameter, diameter)
};

/// One catalogue entry (paper Figure 7: ordinary household objects, one predominant colour).
struct ObjectModel {
  std::string type;    // "pepsi can"
  std::string colour;  // predominant colour name
  std::string shape;   // "compact" | "elongated" (derived from the dimensions, see Catalogue)
  Primitive primitive = Primitive::kBox;
  Eigen::Vector3d size{0.1, 0.1, 0.1};   // metres, see Primitive
  std::array<std::uint8_t, 3> rgb{0, 0, 0};        // surface colour (sRGB)
  std::array<std::uint8_t, 3> label_rgb{255, 255, 255};  // printed label background
  double label_fraction = 0.35;  // share of the surface parameter range covered by the label
};

/// The 18 objects; shape is "elongated" when the longest dimension is >= 2x the shortest.
const std::vector<ObjectModel>& Catalogue();
/// Index of a catalogue type name; NotFound naming it.
Result<std::size_t> FindModel(const std::string& type);
/// The colour values used by the catalogue (red, green, blue, yellow, orange, white).
std::vector<std::string> CatalogueColours();

struct Place {
  std::string id;  // "p1" .. "p10"
  double x = 0.0;  // robot base frame
  double y = 0.0;
};

/// The table: a rectangle on z = 0 and the ten fixed places (two rows of five).
struct Table {
  double x_min = 0.30, x_max = 1.10;  // forward extent
  double y_min = -0.85, y_max = 0.85;  // left-right extent
  std::vector<Place> places;
  static Table Default();
  Result<Place> FindPlace(const std::string& id) const;
};

struct PanTilt {
  double pan = 0.0;   // radians, positive = left
  double tilt = 0.6;  // radians, positive = down
};

/// The camera: a pinhole at `position` turned by pan-tilt.
struct Camera {
  Eigen::Vector3d position{0.0, 0.0, 0.55};
  Intrinsics intrinsics{525.0, 525.0, 319.5, 239.5, 640, 480};  // Kinect
  PanTilt view;
  /// Camera axes in the base frame: right (x_c), down (y_c), forward (z_c).
  void Axes(Eigen::Vector3d* right, Eigen::Vector3d* down, Eigen::Vector3d* forward) const;
  /// Camera-optical-to-base transform, row-major 4x4 (FrameEntry::pose).
  std::array<double, 16> Pose() const;
  /// Pan-tilt that centres base-frame point `p` in the image.
  PanTilt LookAt(const Eigen::Vector3d& p) const;
  /// Projects a base-frame point; false when behind the camera.
  bool Project(const Eigen::Vector3d& p, double* u, double* v) const;
};

/// An object placed on the table.
struct PlacedObject {
  std::string id;          // scenario id ("o1")
  std::size_t model = 0;   // catalogue index
  Eigen::Vector2d xy{0.7, 0.0};
  double yaw = 0.0;        // radians about z
};

struct Scene {
  Table table = Table::Default();
  std::vector<PlacedObject> objects;
};

/// Kinect-like sensor model. Defaults follow Nguyen, Izadi & Lovell (3DIMPVT 2012) for the axial
/// noise sigma(z) = a + b (z - 0.4)^2 and Khoshelham & Elberink (Sensors 2012) for disparity
/// quantisation (1/8 pixel steps, baseline 7.5 cm): the quantisation step grows with z² too.
struct SensorModel {
  double noise_a = 0.0005;           // metres (calibrated on the mOSD tables, tests/session/noise_test.cc)
  double noise_b = 0.0016;           // 1/metre
  double baseline = 0.075;           // projector-camera baseline (metres)
  double disparity_focal = 580.0;    // IR camera focal length used for the disparity (pixels)
  double disparity_subpixel = 8.0;   // disparity steps per pixel
  double min_range = 0.45, max_range = 4.0;  // metres; outside: no reading
  double edge_dropout = 0.6;         // probability of losing a pixel at a depth edge
  double edge_jump = 0.03;           // relative depth jump that makes an edge (3 % of z)
  double colour_noise = 2.5;         // std. dev. of per-channel colour noise (8-bit units)
  double brightness = 0.0;           // A of P' = A + P (8-bit units, may be negative)
  bool shadows = true;               // drop depth where the projector cannot see the point
  Status Validate() const;
};

/// What the renderer knows about each object in a frame (before sensor noise).
struct RenderedObject {
  std::string id;
  int visible_pixels = 0;   // pixels where the object is the nearest surface
  int projected_pixels = 0; // pixels where the object would be seen without occluders
  std::array<int, 4> box{0, 0, 0, 0};  // of the visible pixels, x1/y1 exclusive
  bool touches_border = false;
};

struct RenderedFrame {
  perception3d::ColorImage color;
  perception3d::DepthImage depth;  // millimetres (metres_per_unit = 0.001)
  /// Per-pixel index into `objects` + 1 of the nearest surface; 0 = table or background.
  std::vector<std::uint8_t> labels;
  std::vector<RenderedObject> objects;  // one per scene object, in scene order
  /// Truth for truth.json: visible objects with box and run-length mask.
  FrameTruth Truth(int frame_index) const;
};

/// Ray-casting renderer. Deterministic: one (scene, camera, sensor, rng) gives one frame.
class Renderer {
 public:
  /// `threads` rows-in-parallel workers (>= 1; the frame does not depend on it).
  explicit Renderer(SensorModel sensor = {}, int threads = 2);
  const SensorModel& sensor() const { return sensor_; }
  /// Renders `scene` through `camera`; `rng` drives the sensor noise. `ideal` skips all noise.
  RenderedFrame Render(const Scene& scene, const Camera& camera, Rng& rng,
                       bool ideal = false) const;
  /// Paints objects with printed-package textures (session/src/texture.h) instead of their plain
  /// albedo, for the object-type study (issue 11). Off by default; recordings never use it.
  void set_textured(bool on) { textured_ = on; }

 private:
  SensorModel sensor_;
  int threads_ = 2;
  bool textured_ = false;
  std::vector<float> normals_;  // a table of standard normal draws, indexed by random bits
};

}  // namespace curio::session
