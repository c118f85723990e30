// SPDX-License-Identifier: MIT
// The ROS 1 bag importer (import.h) over rosbag_io.h (the ROS side, import_rosbag.cc, is C++17).
// Pass 1 reads every depth and colour message once for its header stamp, encoding and size and
// keeps only the stamp; the pairs are then decoded one at a time, so a long bag never sits in
// memory. Every exception from the bag (rosbag's, a deserialisation overrun) is caught and
// reported with the file, the topic and the message index.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "curio/core/text.h"
#include "curio/core/json_text.h"
#include "curio/session/writer.h"
#include "fields.h"
#include "import_internal.h"
#include "rosbag_io.h"

namespace curio::session::internal {

namespace {

namespace fs = std::filesystem;

using rosbag_io::kCameraInfoType;
using rosbag_io::kImageType;
using rosbag_io::kStringType;

enum class Kind { kDepth, kColor, kInfo, kSpeech };

const char* KindName(Kind k) {
  switch (k) {
    case Kind::kDepth: return "depth image";
    case Kind::kColor: return "colour image";
    case Kind::kInfo: return "camera info";
    case Kind::kSpeech: return "speech";
  }
  return "?";
}

const char* KindOption(Kind k) {
  switch (k) {
    case Kind::kDepth: return "--depth-topic";
    case Kind::kColor: return "--color-topic";
    case Kind::kInfo: return "--info-topic";
    case Kind::kSpeech: return "--speech-topic";
  }
  return "?";
}

bool IsDepthEncoding(const std::string& e) { return e == "16UC1" || e == "32FC1"; }
bool IsColorEncoding(const std::string& e) {
  return e == "rgb8" || e == "bgr8" || e == "rgba8" || e == "bgra8";
}

/// Where a message is: file, and "topic T, message N" (N counted from 0 in bag order).
struct Cursor {
  std::string file;
  std::string topic;
  int index = -1;
  Location Where() const {
    Location l = Loc(file);
    if (!topic.empty()) l.field = index >= 0 ? fmt::format("{} message {}", topic, index) : topic;
    return l;
  }
};

struct TopicInfo {
  std::string type;
  std::string encoding;  // images: the first message's encoding
};

/// A message kept between the passes: its stamps and its index in the topic (bag order).
struct Entry {
  double stamp = 0.0;  // header stamp (bag time when the header has none), seconds
  double bag_time = 0.0;
  int index = 0;
};

std::size_t BytesPerPixel(const std::string& e) {
  if (e == "16UC1") return 2;
  if (e == "32FC1" || e == "rgba8" || e == "bgra8") return 4;
  return 3;
}

/// Checks one image message of a depth or colour topic: encoding, sizes, data length.
Status CheckImage(
    const rosbag_io::Image& m, Kind kind, const Cursor& at, int first_w, int first_h) {
  const bool depth = kind == Kind::kDepth;
  if (depth ? !IsDepthEncoding(m.encoding) : !IsColorEncoding(m.encoding))
    return Unsupported(
        fmt::format("encoding \"{}\" is not a supported {} encoding ({})",
                    text::Printable(m.encoding),
                    KindName(kind),
                    depth ? "16UC1 in mm, 32FC1 in metres" : "rgb8, bgr8, rgba8, bgra8"),
        at.Where());
  if (m.width == 0 || m.height == 0 || m.width > 16384 || m.height > 16384)
    return InvalidData(fmt::format("image size {}x{} is out of range", m.width, m.height),
                       at.Where());
  const std::size_t row = static_cast<std::size_t>(m.width) * BytesPerPixel(m.encoding);
  if (m.step < row)
    return InvalidData(
        fmt::format(
            "step {} is less than width {} x {} bytes", m.step, m.width, BytesPerPixel(m.encoding)),
        at.Where());
  const std::size_t need = static_cast<std::size_t>(m.step) * m.height;
  if (m.data.size() < need)
    return InvalidData(fmt::format("data has {} bytes; step {} x height {} needs {}",
                                   m.data.size(),
                                   m.step,
                                   m.height,
                                   need),
                       at.Where());
  if (first_w > 0 &&
      (static_cast<int>(m.width) != first_w || static_cast<int>(m.height) != first_h))
    return InvalidData(fmt::format("size {}x{} differs from the topic's first message's {}x{}",
                                   m.width,
                                   m.height,
                                   first_w,
                                   first_h),
                       at.Where());
  return Status::Ok();
}

template <typename T>
T ReadScalar(const std::uint8_t* p, bool big_endian) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

/// Depth in mm (metres_per_unit 0.001); 32FC1 metres are rounded to mm, NaN / <= 0 / > 65.535 m
/// become 0 (no reading) and are counted in `dropped`.
perception3d::DepthImage ToDepth(const rosbag_io::Image& m, std::int64_t* dropped) {
  const int w = static_cast<int>(m.width), h = static_cast<int>(m.height);
  perception3d::DepthImage d(w, h, 0.001);
  const bool be = m.big_endian;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = m.data.data() + static_cast<std::size_t>(y) * m.step;
    for (int x = 0; x < w; ++x) {
      std::uint16_t v = 0;
      if (m.encoding == "16UC1") {
        v = ReadScalar<std::uint16_t>(row + 2 * static_cast<std::size_t>(x), be);
      } else {
        const float f = ReadScalar<float>(row + 4 * static_cast<std::size_t>(x), be);
        const double mm = std::round(static_cast<double>(f) * 1000.0);
        if (std::isfinite(mm) && mm >= 1.0 && mm <= 65535.0)
          v = static_cast<std::uint16_t>(mm);
        else if (!(std::isnan(f) || f == 0.0f))
          ++*dropped;
      }
      d.raw[d.Index(x, y)] = v;
    }
  }
  return d;
}

perception3d::ColorImage ToColor(const rosbag_io::Image& m) {
  const int w = static_cast<int>(m.width), h = static_cast<int>(m.height);
  perception3d::ColorImage c(w, h);
  const std::size_t bpp = BytesPerPixel(m.encoding);
  const bool bgr = m.encoding == "bgr8" || m.encoding == "bgra8";
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = m.data.data() + static_cast<std::size_t>(y) * m.step;
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = row + bpp * static_cast<std::size_t>(x);
      c.at(x, y) =
          bgr ? perception3d::Rgb8{p[2], p[1], p[0]} : perception3d::Rgb8{p[0], p[1], p[2]};
    }
  }
  return c;
}

class BagImporter {
 public:
  BagImporter(const std::string& path, const std::string& out, const ImportOptions& o)
      : path_(path), out_(out), o_(o) {
    at_.file = fs::path(path).filename().string();
    summary_.layout = "rosbag";
  }

  Result<ImportSummary> Run() {
    try {
      return RunUnchecked();
    } catch (const std::exception& e) {
      if (!bag_)
        return InvalidData(fmt::format("not a readable ROS 1 bag (not a bag, truncated or "
                                       "unindexed): {}",
                                       e.what()),
                           Loc(at_.file));
      return InvalidData(fmt::format("cannot read the bag: {}", e.what()), at_.Where());
    }
  }

 private:
  Result<ImportSummary> RunUnchecked() {
    bag_ = std::make_unique<rosbag_io::Reader>(path_);
    CURIO_RETURN_IF_ERROR(ListTopics());
    CURIO_ASSIGN_OR_RETURN(std::string depth_topic, Choose(Kind::kDepth, o_.depth_topic));
    CURIO_ASSIGN_OR_RETURN(std::string color_topic, Choose(Kind::kColor, o_.color_topic));
    CURIO_ASSIGN_OR_RETURN(std::string info_topic, Choose(Kind::kInfo, o_.info_topic));
    std::string speech_topic;
    if (o_.transcript.empty()) {
      CURIO_ASSIGN_OR_RETURN(speech_topic, Choose(Kind::kSpeech, o_.speech_topic));
    }
    CURIO_ASSIGN_OR_RETURN(std::vector<Entry> depth, ReadStamps(depth_topic, Kind::kDepth));
    CURIO_ASSIGN_OR_RETURN(std::vector<Entry> color, ReadStamps(color_topic, Kind::kColor));
    if (depth.empty() || color.empty())
      return InvalidData(fmt::format("the depth topic {} has {} messages and the colour topic "
                                     "{} {}; both need at least one",
                                     depth_topic,
                                     depth.size(),
                                     color_topic,
                                     color.size()),
                         Loc(at_.file));
    depth = Increasing(std::move(depth), depth_topic);
    color = Increasing(std::move(color), color_topic);
    std::vector<double> dt, ct;
    for (const auto& e : depth) dt.push_back(e.stamp);
    for (const auto& e : color) ct.push_back(e.stamp);
    std::vector<std::size_t> unpaired;
    const auto pairs = AssociateNearest(dt, ct, o_.max_dt, &unpaired);
    for (std::size_t i : unpaired)
      Skip(InvalidData(fmt::format("no unused colour image ({}) within {} s of depth stamp {:.6f}",
                                   color_topic,
                                   o_.max_dt,
                                   depth[i].stamp),
                       Cursor{at_.file, depth_topic, depth[i].index}.Where()));
    if (pairs.empty())
      return InvalidData(fmt::format("no depth image of {} has a colour image of {} within {} s",
                                     depth_topic,
                                     color_topic,
                                     o_.max_dt),
                         Loc(at_.file));

    const Entry& first = depth[pairs.front().first];
    CURIO_ASSIGN_OR_RETURN(SensorInfo sensor, Sensor(info_topic, depth_topic, first));
    CURIO_ASSIGN_OR_RETURN(RecordingWriter writer,
                           RecordingWriter::Create(out_, sensor, {o_.overwrite}));
    std::int64_t dropped = 0;
    rosbag_io::Image dm, cm;
    for (std::size_t n = 0; n < pairs.size(); ++n) {
      if (!ReportProgress(o_.progress,
                          static_cast<std::int64_t>(n),
                          static_cast<std::int64_t>(pairs.size()),
                          "import"))
        return Cancelled("import interrupted");
      const Entry& de = depth[pairs[n].first];
      const Entry& ce = color[pairs[n].second];
      CURIO_RETURN_IF_ERROR(Read(color_topic, ce.index, &cm));
      CURIO_RETURN_IF_ERROR(Read(depth_topic, de.index, &dm));
      if (dm.width != cm.width || dm.height != cm.height)
        return InvalidData(fmt::format("depth image {}x{} does not match its colour image {}x{} "
                                       "({} message {}); the depth must be registered to colour",
                                       dm.width,
                                       dm.height,
                                       cm.width,
                                       cm.height,
                                       color_topic,
                                       ce.index),
                           at_.Where());
      const Status added =
          writer.AddFrame(de.stamp - first.stamp, ToColor(cm), ToDepth(dm, &dropped));
      if (!added.ok()) return added.WithLocation(at_.Where());
      if (Enough(o_, writer)) break;
    }
    at_.topic.clear(), at_.index = -1;
    if (dropped > 0)
      summary_.warnings.push_back(InvalidData(
          fmt::format("{} depth pixels of 32FC1 images were negative, infinite or beyond 65.535 m "
                      "and became 0 (no reading)",
                      dropped),
          Cursor{at_.file, depth_topic, -1}.Where()));
    if (!speech_topic.empty()) {
      CURIO_RETURN_IF_ERROR(ReadSpeech(speech_topic, first.bag_time, writer));
    } else {
      CURIO_RETURN_IF_ERROR(AddTranscript(o_, writer, &summary_));
    }
    writer.SetSource({{"importer", "rosbag"},
                      {"input", fs::path(path_).filename().string()},
                      {"depth_topic", depth_topic},
                      {"color_topic", color_topic},
                      {"info_topic", info_topic},
                      {"speech_topic", speech_topic},
                      {"time_offset", first.stamp},
                      {"bag_time_offset", first.bag_time}});
    summary_.frames = writer.frame_count();
    CURIO_RETURN_IF_ERROR(writer.Finish());
    return summary_;
  }

  void Skip(Status warning) {
    ++summary_.skipped;
    summary_.warnings.push_back(std::move(warning));
  }

  /// Reads image message `index` of `topic` (the cursor then names it).
  Status Read(const std::string& topic, int index, rosbag_io::Image* out) {
    at_.topic = topic, at_.index = index;
    if (!bag_->ReadImage(topic, static_cast<std::size_t>(index), out))
      return InvalidData(fmt::format("message is a {}, not a {}",
                                     bag_->DataType(topic, static_cast<std::size_t>(index)),
                                     kImageType),
                         at_.Where());
    return Status::Ok();
  }

  Status ListTopics() {
    for (rosbag_io::Topic& t : bag_->Topics()) {
      if (t.mixed_types)
        return InvalidData("topic carries more than one message type",
                           Cursor{at_.file, t.name, -1}.Where());
      TopicInfo& info = topics_[t.name];
      info.type = t.type;
      if (t.type != kImageType || t.messages == 0) continue;
      rosbag_io::Image first;
      at_.topic = t.name, at_.index = 0;
      if (bag_->ReadImage(t.name, 0, &first)) info.encoding = first.encoding;
    }
    at_.topic.clear(), at_.index = -1;
    return Status::Ok();
  }

  bool Fits(Kind k, const TopicInfo& t) const {
    switch (k) {
      case Kind::kDepth: return t.type == kImageType && IsDepthEncoding(t.encoding);
      case Kind::kColor: return t.type == kImageType && IsColorEncoding(t.encoding);
      case Kind::kInfo: return t.type == kCameraInfoType;
      case Kind::kSpeech: return t.type == kStringType;
    }
    return false;
  }

  std::string TopicList() const {
    std::string s;
    for (const auto& [name, t] : topics_)
      s += fmt::format("{}{} ({}{})",
                       s.empty() ? "" : ", ",
                       name,
                       t.type,
                       t.encoding.empty() ? "" : " " + t.encoding);
    return s.empty() ? "none" : s;
  }

  /// The topic to read for `k`: `wanted` when the bag has it, else the only topic of that kind;
  /// "" for an optional kind with no topic.
  Result<std::string> Choose(Kind k, const std::string& wanted) {
    const char* expected = k == Kind::kInfo     ? kCameraInfoType
                           : k == Kind::kSpeech ? kStringType
                                                : kImageType;
    const bool required = k == Kind::kDepth || k == Kind::kColor;
    if (!wanted.empty()) {
      auto it = topics_.find(wanted);
      if (it != topics_.end()) {
        if (it->second.type != expected)
          return InvalidArgument(
              fmt::format("{} topic is a {}, expected {}", KindName(k), it->second.type, expected),
              Cursor{at_.file, wanted, -1}.Where());
        return wanted;  // its encoding is checked message by message
      }
    }
    std::vector<std::string> fit;
    for (const auto& [name, t] : topics_)
      if (Fits(k, t)) fit.push_back(name);
    if (fit.size() == 1) {
      summary_.warnings.push_back(
          InvalidData(fmt::format("{} topic \"{}\" is not in the bag; using {}, its only {} topic",
                                  KindName(k),
                                  wanted,
                                  fit.front(),
                                  KindName(k)),
                      Loc(at_.file)));
      return fit.front();
    }
    if (fit.size() > 1) {
      std::string names;
      for (const auto& f : fit) names += (names.empty() ? "" : ", ") + f;
      return InvalidArgument(fmt::format("{} topic \"{}\" is not in the bag and {} topics could "
                                         "be it ({}); choose one with {}",
                                         KindName(k),
                                         wanted,
                                         fit.size(),
                                         names,
                                         KindOption(k)),
                             Loc(at_.file));
    }
    if (!required) {
      summary_.warnings.push_back(InvalidData(
          fmt::format("no {} topic ({} \"{}\" is not in the bag)", KindName(k), expected, wanted),
          Loc(at_.file)));
      return std::string();
    }
    return NotFound(fmt::format("no {} topic: \"{}\" is not in the bag and no other {} topic "
                                "has a {} encoding; topics: {}",
                                KindName(k),
                                wanted,
                                expected,
                                KindName(k),
                                TopicList()),
                    Loc(at_.file));
  }

  Result<std::vector<Entry>> ReadStamps(const std::string& topic, Kind k) {
    const std::vector<double> times = bag_->Times(topic);
    std::vector<Entry> out;
    int first_w = 0, first_h = 0;
    rosbag_io::Image img;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const int index = static_cast<int>(i);
      CURIO_RETURN_IF_ERROR(Read(topic, index, &img));
      CURIO_RETURN_IF_ERROR(CheckImage(img, k, at_, first_w, first_h));
      if (first_w == 0)
        first_w = static_cast<int>(img.width), first_h = static_cast<int>(img.height);
      out.push_back(Entry{img.stamp != 0.0 ? img.stamp : times[i], times[i], index});
    }
    at_.topic.clear(), at_.index = -1;
    return out;
  }

  /// The entries sorted by stamp; a repeated stamp is left out with a warning.
  std::vector<Entry> Increasing(std::vector<Entry> in, const std::string& topic) {
    std::stable_sort(
        in.begin(), in.end(), [](const Entry& a, const Entry& b) { return a.stamp < b.stamp; });
    std::vector<Entry> out;
    out.reserve(in.size());
    for (const Entry& e : in) {
      if (!out.empty() && !(e.stamp > out.back().stamp)) {
        Skip(
            InvalidData(fmt::format("stamp {:.9f} repeats message {}'s", e.stamp, out.back().index),
                        Cursor{at_.file, topic, e.index}.Where()));
        continue;
      }
      out.push_back(e);
    }
    return out;
  }

  Result<SensorInfo> Sensor(const std::string& info_topic,
                            const std::string& depth_topic,
                            const Entry& first_depth) {
    rosbag_io::Image img;
    CURIO_RETURN_IF_ERROR(Read(depth_topic, first_depth.index, &img));
    const int w = static_cast<int>(img.width), h = static_cast<int>(img.height);
    SensorInfo sensor;
    sensor.name = "rosbag";
    sensor.depth_scale = 0.001;
    CURIO_ASSIGN_OR_RETURN(auto ko, OverrideIntrinsics(o_));
    if (ko) {
      sensor.intrinsics = FromCamera(ko->intrinsics, w, h);
      return sensor;
    }
    perception3d::CameraIntrinsics cam;  // the ROS / TUM default of a 640x480 Kinect, scaled
    cam.fx = cam.fy = 525.0 * w / 640.0;
    cam.cx = (w - 1) / 2.0, cam.cy = (h - 1) / 2.0;
    if (!info_topic.empty()) {
      rosbag_io::CameraInfo info;
      at_.topic = info_topic, at_.index = 0;
      if (bag_->Times(info_topic).empty()) {
        summary_.warnings.push_back(InvalidData(
            fmt::format("camera info topic has no message; using fx = fy = {}, cx = {}, cy = {}",
                        cam.fx,
                        cam.cx,
                        cam.cy),
            Cursor{at_.file, info_topic, -1}.Where()));
      } else if (!bag_->ReadCameraInfo(info_topic, 0, &info)) {
        return InvalidData(
            fmt::format(
                "message is a {}, not a {}", bag_->DataType(info_topic, 0), kCameraInfoType),
            at_.Where());
      } else {
        if ((info.width != 0 || info.height != 0) &&
            (static_cast<int>(info.width) != w || static_cast<int>(info.height) != h))
          return InvalidData(fmt::format("camera info is for {}x{} images but the images of {} are "
                                         "{}x{}",
                                         info.width,
                                         info.height,
                                         depth_topic,
                                         w,
                                         h),
                             at_.Where());
        const auto& k = info.k;
        if (k[0] > 0.0 && k[4] > 0.0 && std::isfinite(k[0]) && std::isfinite(k[4]) &&
            std::isfinite(k[2]) && std::isfinite(k[5])) {
          cam.fx = k[0], cam.cx = k[2], cam.fy = k[4], cam.cy = k[5];
        } else {
          summary_.warnings.push_back(InvalidData(
              fmt::format("camera matrix K has no focal length (uncalibrated); using fx = fy = {}, "
                          "cx = {}, cy = {}",
                          cam.fx,
                          cam.cx,
                          cam.cy),
              at_.Where()));
        }
      }
      at_.topic.clear(), at_.index = -1;
    }
    cam.width = w, cam.height = h;
    sensor.intrinsics = cam;
    return sensor;
  }

  Status ReadSpeech(const std::string& topic, double bag_t0, RecordingWriter& w) {
    const std::vector<double> times = bag_->Times(topic);
    std::string text;
    for (std::size_t i = 0; i < times.size(); ++i) {
      at_.topic = topic, at_.index = static_cast<int>(i);
      if (!bag_->ReadString(topic, i, &text))
        return InvalidData(
            fmt::format("message is a {}, not a {}", bag_->DataType(topic, i), kStringType),
            at_.Where());
      if (text::Trim(text).empty() || !json::IsUtf8(text)) {
        Skip(InvalidData(text::Trim(text).empty() ? "empty speech message left out"
                                                  : "speech message is not UTF-8 text; left out",
                         at_.Where()));
        continue;
      }
      Utterance u;
      u.time = times[i] - bag_t0;
      u.speaker = "tutor";
      u.text = text;
      w.AddUtterance(std::move(u));
      ++summary_.utterances;
    }
    at_.topic.clear(), at_.index = -1;
    return Status::Ok();
  }

  std::string path_, out_;
  const ImportOptions& o_;
  Cursor at_;
  std::unique_ptr<rosbag_io::Reader> bag_;
  std::map<std::string, TopicInfo> topics_;
  ImportSummary summary_;
};

}  // namespace

Result<ImportSummary> ImportRosbag(const std::string& bag,
                                   const std::string& out,
                                   const ImportOptions& o) {
  if (!fs::is_regular_file(bag)) return NotFound(fmt::format("{}: no such bag file", bag));
  BagImporter importer(bag, out, o);
  return importer.Run();
}

}  // namespace curio::session::internal
