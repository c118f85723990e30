// SPDX-License-Identifier: MIT
#pragma once

// Importers from the layouts people already have into the curio recording format:
//  - TUM RGB-D (Sturm et al., IROS 2012): rgb.txt / depth.txt ("timestamp path" lines, '#'
//    comments), 16-bit depth PNG with factor 5000 (depth_scale 1/5000 m), pairs associated by
//    nearest timestamp within max_dt; intrinsics default to fx = fy = 525, cx = 319.5, cy = 239.5;
//  - a PCD sequence: every organized *.pcd of a folder in name order, kept as PCD frames; the
//    timestamps come from PCL grabber names (frame_YYYYMMDDTHHMMSS.ffffff.pcd) or 30 Hz, the
//    intrinsics are fitted to the points (u = fx x/z + cx, least squares);
//  - PCL ImageGrabber frames: frame_<ts>_rgb.tiff + frame_<ts>_depth.tiff (16-bit mm) + an
//    intrinsics XML (frame_<ts>.xml or frame_<ts>_intrinsics.xml);
//  - a ROS 1 bag (*.bag, read with Debian's rosbag_storage; only when curio was built with it):
//    a sensor_msgs/Image depth topic (16UC1 in mm or 32FC1 in metres, stored as mm), a colour
//    topic (rgb8, bgr8, rgba8, bgra8) paired with it by nearest header stamp within max_dt, an
//    optional sensor_msgs/CameraInfo topic for the intrinsics and an optional std_msgs/String
//    topic whose messages become tutor lines (time = bag time from the first frame). A topic
//    that is not in the bag is replaced by the only topic of its kind, when there is one.
// Every imported frame is decoded and re-encoded, so a bad input file is reported, never copied.

#include <string>
#include <vector>

#include "curio/core/progress.h"
#include "curio/core/result.h"

namespace curio::session {

enum class ImportLayout { kAuto, kTum, kPcdSequence, kImageGrabber, kRosbag };

struct ImportOptions {
  ImportLayout layout = ImportLayout::kAuto;
  std::string transcript;   // optional transcript.jsonl to include (validated)
  std::string intrinsics;   // optional override (JSON or PCL XML)
  int max_frames = 0;       // 0 = all
  double max_dt = 0.02;     // TUM / bag association tolerance (seconds)
  // ROS bag topics (a topic missing from the bag is replaced by the only one of its kind).
  std::string depth_topic = "/camera/depth_registered/image_raw";  // sensor_msgs/Image
  std::string color_topic = "/camera/rgb/image_color";             // sensor_msgs/Image
  std::string info_topic = "/camera/rgb/camera_info";              // sensor_msgs/CameraInfo
  std::string speech_topic = "/tutor/speech";  // std_msgs/String; ignored when `transcript` is set
  bool overwrite = false;
  ProgressFn progress;
  Status Validate() const;
};

struct ImportSummary {
  std::string layout;  // "tum" | "pcd" | "grabber" | "rosbag"
  int frames = 0;
  int utterances = 0;
  int skipped = 0;                // input entries left out (each has a warning)
  std::vector<Status> warnings;   // located: file and line
  std::string Summary() const;
};

/// Detects the layout of `input`: a *.bag file → ROS bag; a *.pcd file → PCD sequence; a folder
/// with rgb.txt + depth.txt → TUM; *_depth.tiff → grabber; *.pcd → PCD sequence.
/// NotFound / InvalidArgument naming the input otherwise.
Result<ImportLayout> DetectLayout(const std::string& input);

Result<ImportSummary> Import(const std::string& input, const std::string& out_dir,
                             const ImportOptions& options = {});

/// Seconds since midnight of day 0 (1970-01-01) of a PCL grabber timestamp
/// "YYYYMMDDTHHMMSS.ffffff"; InvalidData when malformed.
Result<double> ParseGrabberTimestamp(const std::string& stamp);

}  // namespace curio::session
