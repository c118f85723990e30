// SPDX-License-Identifier: MIT
#pragma once

// Reading and writing RGB-D data: PCD clouds (through PCL's reader), 8-bit colour and 16-bit depth
// images (PNG, TIFF, anything OpenCV decodes), camera intrinsics (Open3D/curio JSON, PCL
// ImageGrabber XML). Every error is a Status whose message names the file and the problem; files
// are never partially written (encode in memory, then curio::WriteFileAtomically).

#include <optional>
#include <string>

#include "curio/core/result.h"
#include "curio/perception3d/image.h"

namespace curio::perception3d {

/// Reads a PCD file (ascii, binary or binary_compressed) with fields x y z and optionally colour
/// ("rgb" float-packed or uint32, or "rgba") and "label" — PointXYZ, PointXYZRGB, PointXYZRGBA,
/// PointXYZRGBL. Keeps the organized layout (width x height) and NaN holes.
/// NotFound if the file does not exist; InvalidData for a corrupt or truncated file or missing
/// x/y/z fields, e.g. `a.pcd: missing field "z" (fields: x y rgb)`.
Result<OrganizedCloud> ReadPcd(const std::string& path);

/// Writes a binary PCD (x y z rgb [label]) keeping the grid, atomically.
Status WritePcd(const std::string& path, const OrganizedCloud& cloud);

/// Reads an 8-bit colour image (PNG, TIFF, JPEG...; grey images are expanded to RGB).
/// InvalidData when it cannot be decoded or is 16-bit.
Result<ColorImage> ReadColorImage(const std::string& path);

/// Reads a single-channel 16-bit depth image (PNG or TIFF); raw values are kept and
/// `metres_per_unit` (> 0) is stored. InvalidData when the image is not 16-bit single channel.
Result<DepthImage> ReadDepthImage(const std::string& path, double metres_per_unit);

/// Writes an 8-bit RGB PNG / a 16-bit grey PNG atomically. InvalidArgument for an empty image
/// or a path not ending in ".png"; IoError when the file cannot be written.
Status WritePng(const std::string& path, const ColorImage& image);
Status WritePng(const std::string& path, const DepthImage& image);

/// Intrinsics as read from a file, with the depth scale when the file states one.
struct IntrinsicsFile {
  CameraIntrinsics intrinsics;
  std::optional<double> depth_metres_per_unit;  // PCL XML "z_multiplication_factor".
};

/// Reads intrinsics. By extension:
///  - `.json`: Open3D's PinholeCameraIntrinsic {"width","height","intrinsic_matrix":[9 numbers,
///    column-major]} or curio's {"fx","fy","cx","cy","width","height"[,"depth_metres_per_unit"]};
///  - `.xml`: PCL ImageGrabber <depth><focal_length_x>... (the <depth> block; falls back to <rgb>).
/// NotFound when missing; InvalidData naming file and field otherwise.
Result<IntrinsicsFile> ReadIntrinsics(const std::string& path);

/// Writes curio's intrinsics JSON atomically.
Status WriteIntrinsicsJson(const std::string& path, const IntrinsicsFile& intrinsics);

/// An RGB-D input: either a PCD path, or depth + colour + intrinsics paths.
struct RgbdSource {
  std::string pcd;              // organized PCD; when set, the others are ignored.
  std::string depth;            // 16-bit PNG/TIFF.
  std::string color;            // optional 8-bit colour image of the same size.
  std::string intrinsics;       // JSON or XML; required with depth.
  double depth_metres_per_unit = 0;  // 0: take it from the intrinsics file, else 0.001.
};

/// Loads an organized cloud from a source (ReadPcd, or ReadDepthImage + ReadColorImage +
/// ReadIntrinsics + BackProject). Fails with InvalidArgument when depth is given without
/// intrinsics, and with RequireOrganized's errors when the result is not a usable grid.
Result<OrganizedCloud> LoadRgbd(const RgbdSource& source);

}  // namespace curio::perception3d
