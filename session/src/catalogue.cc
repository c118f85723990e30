// SPDX-License-Identifier: MIT
// The catalogue of 18 household objects (paper §4.2.1, Figure 7), the table and its ten places.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "curio/session/world.h"

namespace curio::session {
namespace {

ObjectModel Make(const char* type, const char* colour, Primitive p, double sx, double sy, double sz,
                 std::array<std::uint8_t, 3> rgb, std::array<std::uint8_t, 3> label) {
  ObjectModel m;
  m.type = type;
  m.colour = colour;
  m.primitive = p;
  m.size = {sx, sy, sz};
  m.rgb = rgb;
  m.label_rgb = label;
  // Shape class: elongated when the longest extent is at least twice the middle one.
  std::array<double, 3> d{sx, sy, sz};
  std::sort(d.begin(), d.end());
  m.shape = d[2] >= 2.0 * d[1] ? "elongated" : "compact";
  return m;
}

std::vector<ObjectModel> BuildCatalogue() {
  using P = Primitive;
  const std::array<std::uint8_t, 3> white{240, 240, 235};
  const std::array<std::uint8_t, 3> silver{200, 200, 205};
  return {
      Make("coke can", "red", P::kCylinder, 0.066, 0.066, 0.122, {200, 22, 30}, white),
      Make("pepsi can", "blue", P::kCylinder, 0.066, 0.066, 0.122, {22, 52, 170}, white),
      Make("sprite can", "green", P::kCylinder, 0.066, 0.066, 0.122, {30, 150, 62}, silver),
      Make("fanta can", "orange", P::kCylinder, 0.066, 0.066, 0.122, {240, 122, 22}, white),
      Make("ice tea bottle", "green", P::kCylinder, 0.070, 0.070, 0.240, {40, 140, 52}, white),
      Make("water bottle", "blue", P::kCylinder, 0.065, 0.065, 0.230, {45, 92, 200}, white),
      Make("ketchup bottle", "red", P::kCylinder, 0.060, 0.060, 0.200, {190, 28, 26}, white),
      Make("mustard bottle", "yellow", P::kCylinder, 0.055, 0.055, 0.190, {230, 200, 32},
           {200, 40, 30}),
      Make("banana", "yellow", P::kLyingCylinder, 0.190, 0.040, 0.040, {236, 206, 52},
           {90, 70, 30}),
      Make("cucumber", "green", P::kLyingCylinder, 0.200, 0.045, 0.045, {42, 112, 40},
           {90, 150, 70}),
      Make("milk box", "white", P::kBox, 0.070, 0.070, 0.200, {236, 236, 230}, {40, 80, 190}),
      Make("corn flakes", "yellow", P::kBox, 0.190, 0.070, 0.270, {232, 192, 40}, {200, 30, 30}),
      Make("tea box", "yellow", P::kBox, 0.130, 0.070, 0.075, {226, 206, 48}, {30, 110, 50}),
      Make("coffee box", "red", P::kBox, 0.100, 0.100, 0.140, {178, 30, 34}, {230, 210, 160}),
      Make("mug", "blue", P::kCylinder, 0.085, 0.085, 0.095, {36, 70, 180}, white),
      Make("apple", "red", P::kSphere, 0.080, 0.080, 0.080, {196, 34, 30}, {210, 120, 40}),
      Make("orange", "orange", P::kSphere, 0.075, 0.075, 0.075, {244, 132, 28}, {230, 160, 60}),
      Make("sponge", "yellow", P::kBox, 0.100, 0.070, 0.040, {238, 214, 60}, {60, 140, 60}),
  };
}

}  // namespace

const std::vector<ObjectModel>& Catalogue() {
  static const std::vector<ObjectModel> kCatalogue = BuildCatalogue();
  return kCatalogue;
}

Result<std::size_t> FindModel(const std::string& type) {
  const auto& c = Catalogue();
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i].type == type) return i;
  return NotFound(fmt::format("no object type \"{}\" in the catalogue", type));
}

std::vector<std::string> CatalogueColours() {
  std::vector<std::string> out;
  for (const auto& m : Catalogue())
    if (std::find(out.begin(), out.end(), m.colour) == out.end()) out.push_back(m.colour);
  return out;
}

Table Table::Default() {
  Table t;
  // Two rows of five places, 30 cm apart; a place and one two columns away are never in one view.
  const double rows[2] = {0.55, 0.85};
  const double cols[5] = {0.60, 0.30, 0.0, -0.30, -0.60};
  int n = 1;
  for (double x : rows)
    for (double y : cols) t.places.push_back({fmt::format("p{}", n++), x, y});
  return t;
}

Result<Place> Table::FindPlace(const std::string& id) const {
  for (const auto& p : places)
    if (p.id == id) return p;
  return NotFound(fmt::format("no place \"{}\" on the table", id));
}

void Camera::Axes(Eigen::Vector3d* right, Eigen::Vector3d* down, Eigen::Vector3d* forward) const {
  const double cp = std::cos(view.pan), sp = std::sin(view.pan);
  const double ct = std::cos(view.tilt), st = std::sin(view.tilt);
  *forward = {ct * cp, ct * sp, -st};
  *right = {sp, -cp, 0.0};
  *down = {-st * cp, -st * sp, -ct};
}

std::array<double, 16> Camera::Pose() const {
  Eigen::Vector3d r, d, f;
  Axes(&r, &d, &f);
  // Columns: the camera axes in the base frame; translation: the optical centre. Rounded to 1e-9
  // so that the manifest's text is the same on every machine.
  auto q = [](double v) { return std::round(v * 1e9) / 1e9; };
  return {q(r.x()), q(d.x()), q(f.x()), q(position.x()), q(r.y()), q(d.y()), q(f.y()), q(position.y()),
          q(r.z()), q(d.z()), q(f.z()), q(position.z()), 0.0, 0.0, 0.0, 1.0};
}

PanTilt Camera::LookAt(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d v = p - position;
  return {std::atan2(v.y(), v.x()), std::atan2(-v.z(), std::hypot(v.x(), v.y()))};
}

bool Camera::Project(const Eigen::Vector3d& p, double* u, double* v) const {
  Eigen::Vector3d r, d, f;
  Axes(&r, &d, &f);
  const Eigen::Vector3d q = p - position;
  const double z = q.dot(f);
  if (z <= 1e-6) return false;
  *u = intrinsics.fx * q.dot(r) / z + intrinsics.cx;
  *v = intrinsics.fy * q.dot(d) / z + intrinsics.cy;
  return true;
}

Status SensorModel::Validate() const {
  if (!(noise_a >= 0.0)) return InvalidArgument(fmt::format("SensorModel::noise_a = {}; must be >= 0", noise_a));
  if (!(noise_b >= 0.0)) return InvalidArgument(fmt::format("SensorModel::noise_b = {}; must be >= 0", noise_b));
  if (!(baseline > 0.0)) return InvalidArgument(fmt::format("SensorModel::baseline = {}; must be > 0", baseline));
  if (!(disparity_focal > 0.0))
    return InvalidArgument(fmt::format("SensorModel::disparity_focal = {}; must be > 0", disparity_focal));
  if (!(disparity_subpixel >= 1.0))
    return InvalidArgument(
        fmt::format("SensorModel::disparity_subpixel = {}; must be >= 1", disparity_subpixel));
  if (!(min_range > 0.0 && max_range > min_range && max_range < 65.0))
    return InvalidArgument(fmt::format(
        "SensorModel::min_range = {}, max_range = {}; need 0 < min_range < max_range < 65",
        min_range, max_range));
  if (!(edge_dropout >= 0.0 && edge_dropout <= 1.0))
    return InvalidArgument(fmt::format("SensorModel::edge_dropout = {}; must be in [0, 1]", edge_dropout));
  if (!(edge_jump > 0.0)) return InvalidArgument(fmt::format("SensorModel::edge_jump = {}; must be > 0", edge_jump));
  if (!(colour_noise >= 0.0))
    return InvalidArgument(fmt::format("SensorModel::colour_noise = {}; must be >= 0", colour_noise));
  if (!std::isfinite(brightness) || std::abs(brightness) > 255.0)
    return InvalidArgument(fmt::format("SensorModel::brightness = {}; must be in [-255, 255]", brightness));
  return Status::Ok();
}

}  // namespace curio::session
