// SPDX-License-Identifier: MIT
#pragma once

// The curio recording format, version 1 (docs/formats.md "## session"): a folder holding
//   manifest.json     sensor, intrinsics, depth scale, frames with timestamps (written last)
//   frames/           NNNNNN_depth.png (16-bit) + NNNNNN_color.png (8-bit RGB), or NNNNNN.pcd
//   transcript.jsonl  one utterance per line: time, speaker, text, optional parsed form
//   truth.json        optional ground truth for evaluation (objects, places, per-frame boxes and
//                     run-length masks, the referent of each utterance, expected robot actions)
// Readers return located errors (file, line, field); the writer writes every file atomically and
// the manifest last, so a folder with a manifest is always a complete recording.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "curio/core/json.h"
#include "curio/core/result.h"
#include "curio/core/status.h"
#include "curio/perception3d/image.h"

namespace curio::session {

inline constexpr int kFormatVersion = 1;
inline constexpr const char* kFormatName = "curio-recording";
inline constexpr const char* kManifestFile = "manifest.json";
inline constexpr const char* kTranscriptFile = "transcript.jsonl";
inline constexpr const char* kTruthFile = "truth.json";

/// Pinhole intrinsics of the depth-registered colour camera (pixels): perception3d's type.
/// In a recording width and height are required (>= 1).
using Intrinsics = perception3d::CameraIntrinsics;

struct SensorInfo {
  std::string name = "kinect";  // free text, e.g. "simulated-kinect", "tum-freiburg1"
  Intrinsics intrinsics{525.0, 525.0, 319.5, 239.5, 640, 480};
  double depth_scale = 0.001;   // metres per depth unit (0.001 = mm; TUM: 1/5000)
  Status Validate() const;
};

/// One RGB-D frame: a depth + colour PNG pair, or one organized PCD (paths relative to the folder).
struct FrameEntry {
  int index = 0;
  double time = 0.0;  // seconds from the start of the recording, strictly increasing
  std::string depth;  // 16-bit grey PNG, value * depth_scale = metres, 0 = no reading
  std::string color;  // 8-bit RGB PNG
  std::string cloud;  // organized PCD with x y z rgb(a); used when depth/color are empty
  /// Optional camera pose when the frame was taken: the 4x4 transform (row-major) from the camera
  /// optical frame (x right, y down, z forward) to the robot base frame (x forward, y left, z
  /// up), metres — the robot's proprioception (pan-tilt state), not ground truth.
  std::optional<std::array<double, 16>> pose;
};

struct Manifest {
  int version = kFormatVersion;
  SensorInfo sensor;
  std::vector<FrameEntry> frames;
  std::string transcript = kTranscriptFile;
  std::string truth;                          // empty when the recording has no truth
  json::Json source = json::Json::object();   // provenance (importer, simulator options, seed)
};

/// One line of transcript.jsonl.
struct Utterance {
  double time = 0.0;
  std::string speaker;  // "tutor" or "robot"
  std::string text;
  json::Json parsed;    // optional parsed form (null when absent), e.g. {"act":"tellThis",...}
};

// ---- ground truth -------------------------------------------------------------------------------

struct TruthObject {
  std::string id;      // unique in the recording, e.g. "o1"
  std::string type;    // e.g. "pepsi can"
  std::string colour;  // e.g. "blue"
  std::string shape;   // "compact" or "elongated"
};

struct TruthPlace {
  std::string id;  // e.g. "p3"
  double x = 0.0;  // table coordinates (metres, table frame: x right, y away from the robot)
  double y = 0.0;
};

/// A change of the scene made by the tutor.
struct TruthEvent {
  double time = 0.0;
  std::string action;  // "put" or "remove"
  std::string object;
  std::string place;
};

/// An object seen in one frame: bounding box (x0, y0, x1, y1 exclusive), the fraction of its
/// projected area that is not occluded, and a run-length mask over row-major pixel indices
/// [start0, length0, start1, length1, ...].
struct ObjectInFrame {
  std::string object;
  std::array<int, 4> box{0, 0, 0, 0};
  double visible_fraction = 1.0;
  bool touches_border = false;
  std::vector<std::uint32_t> mask_rle;
};

struct FrameTruth {
  int frame = 0;
  double pan = 0.0;   // camera pan (radians, positive = left)
  double tilt = 0.0;  // camera tilt (radians, positive = down)
  std::vector<ObjectInFrame> objects;
};

/// The referent of a transcript line (1-based line number in transcript.jsonl).
struct UtteranceTruth {
  int line = 0;
  std::string referent;  // object id, empty when the utterance refers to no object
  int script_line = 0;   // Table 4 line that produced it, 0 if none
};

/// A robot action the scenario expects (paper Table 3), tied to the Table 4 script line.
struct ExpectedAction {
  int script_line = 0;
  double time = 0.0;
  std::string action;  // attend, askThisOpen, askThisPolar, update, lookAround, askForObject,
                       // answerValue, askIfValue, point, askIfPoint
  std::string object;  // may be empty
  std::string concept_name;  // may be empty
  std::string value;         // may be empty
};

struct Truth {
  std::vector<TruthObject> objects;
  std::vector<TruthPlace> places;
  std::vector<TruthEvent> events;
  std::vector<FrameTruth> frames;
  std::vector<UtteranceTruth> utterances;
  std::vector<ExpectedAction> expected_actions;
  json::Json scenario = json::Json::object();  // scenario name, run, drawn variables
  const TruthObject* FindObject(const std::string& id) const;
};

/// Everything in a recording except the images (load those with LoadFrame, frame_io.h).
struct Recording {
  std::string dir;
  Manifest manifest;
  std::vector<Utterance> transcript;
  std::optional<Truth> truth;
};

// ---- readers (first error, located) -------------------------------------------------------------

/// Parses manifest text; `file` names it in messages.
Result<Manifest> ParseManifest(const json::Json& doc, const std::string& file);
Result<Manifest> ReadManifest(const std::string& dir);
Result<std::vector<Utterance>> ReadTranscript(const std::string& path);
Result<Truth> ParseTruth(const json::Json& doc, const std::string& file);
Result<Truth> ReadTruth(const std::string& path);
/// Parses transcript.jsonl keeping the good lines: every malformed line is skipped and its located
/// problem appended to `skipped` (for long runs over recordings with a few garbage lines).
Result<std::vector<Utterance>> ReadTranscriptSkipping(const std::string& path, std::vector<Status>* skipped);
/// Manifest + transcript + truth (if named); for a full check of every file use Validate. With
/// `skipped`, malformed transcript lines are skipped and reported there instead of failing.
Result<Recording> ReadRecording(const std::string& dir, std::vector<Status>* skipped = nullptr);

// ---- JSON forms (fixed key order, so one recording gives one byte sequence) ----------------------

json::OrderedJson ToJson(const Manifest& manifest);
json::OrderedJson ToJson(const Utterance& utterance);
json::OrderedJson ToJson(const Truth& truth);

/// Run-length mask helpers (ObjectInFrame::mask_rle).
std::vector<std::uint32_t> EncodeMaskRle(const std::vector<std::uint8_t>& mask);
/// Decodes into a mask of `pixels` entries (1 = inside); InvalidData when runs overlap, are out of
/// order or run past the end.
Result<std::vector<std::uint8_t>> DecodeMaskRle(const std::vector<std::uint32_t>& rle,
                                                std::size_t pixels);

}  // namespace curio::session
