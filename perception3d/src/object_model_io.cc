// SPDX-License-Identifier: MIT
// Versioned binary files for object models:
//   "CURIOOBJ" | u32 version | u64 payload bytes | payload | u64 FNV-1a(payload)
// little-endian, counts before arrays. Version 2 appends the unregistered views (same records as
// the registered ones) after the registered views; version 1 files (without them) are still read.
// Every read is bounds-checked, so a truncated or corrupt
// file is refused with the byte offset and the field being read; saving is atomic.
#include <fmt/format.h>

#include <cstring>
#include <string>
#include <type_traits>

#include "curio/core/file.h"
#include "curio/perception3d/object_model.h"

namespace curio::perception3d {
namespace {

constexpr char kMagic[8] = {'C', 'U', 'R', 'I', 'O', 'O', 'B', 'J'};
constexpr std::uint32_t kVersion = 2;
constexpr std::uint32_t kOldestVersion = 1;
constexpr std::size_t kHeader = 8 + 4 + 8;

class Writer {
 public:
  template <typename T>
  void Put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    out_.append(p, sizeof(T));
  }
  void PutString(const std::string& s) {
    Put(static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  void PutFloats(const float* p, std::size_t n) {
    out_.append(reinterpret_cast<const char*>(p), n * sizeof(float));
  }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string_view data, std::string path, std::size_t base)
      : data_(data), path_(std::move(path)), base_(base) {}
  template <typename T>
  Status Get(T& v, const std::string& field) {
    CURIO_RETURN_IF_ERROR(Need(sizeof(T), field));
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return Status::Ok();
  }
  Status GetFloats(float* p, std::size_t n, const std::string& field) {
    CURIO_RETURN_IF_ERROR(Need(n * sizeof(float), field));
    std::memcpy(p, data_.data() + pos_, n * sizeof(float));
    pos_ += n * sizeof(float);
    return Status::Ok();
  }
  Status GetString(std::string& s, const std::string& field) {
    std::uint32_t n = 0;
    CURIO_RETURN_IF_ERROR(Get(n, field));
    CURIO_RETURN_IF_ERROR(Need(n, field));
    s.assign(data_.data() + pos_, n);
    pos_ += n;
    return Status::Ok();
  }
  /// A count of records of `record_bytes` each; refuses counts the remaining bytes cannot hold.
  Status GetCount(std::uint32_t& n, std::size_t record_bytes, const std::string& field) {
    CURIO_RETURN_IF_ERROR(Get(n, field));
    if (static_cast<std::size_t>(n) * record_bytes > data_.size() - pos_) {
      return InvalidData(fmt::format("{}: corrupt model file: {} = {} does not fit in the {} bytes "
                                     "left at byte {}",
                                     path_, field, n, data_.size() - pos_, base_ + pos_));
    }
    return Status::Ok();
  }
  bool AtEnd() const { return pos_ == data_.size(); }
  std::size_t pos() const { return pos_; }

 private:
  Status Need(std::size_t n, const std::string& field) {
    if (n > data_.size() - pos_) {
      return InvalidData(fmt::format("{}: truncated model file: needs {} more bytes for {} at byte {}",
                                     path_, n, field, base_ + pos_));
    }
    return Status::Ok();
  }
  std::string_view data_;
  std::string path_;
  std::size_t base_;
  std::size_t pos_ = 0;
};

constexpr std::size_t kSiftRecord = (2 + 3 + kSiftDims) * sizeof(float);
constexpr std::size_t kShotRecord = (3 + kShotDims) * sizeof(float);
constexpr std::size_t kSurfaceRecord = 3 * sizeof(float) + 3;

void PutView(Writer& w, const ObjectView& v) {
  const Eigen::Matrix4d T = v.model_T_camera.matrix();
  for (int i = 0; i < 16; ++i) w.Put(T.data()[i]);
  w.Put(static_cast<std::uint32_t>(v.sift_points.size()));
  for (std::size_t k = 0; k < v.sift_points.size(); ++k) {
    w.PutFloats(v.sift_pixels[k].data(), 2);
    w.PutFloats(v.sift_points[k].data(), 3);
    w.PutFloats(v.sift.row(static_cast<Eigen::Index>(k)).data(), kSiftDims);
  }
  w.Put(static_cast<std::uint32_t>(v.shot_points.size()));
  for (std::size_t k = 0; k < v.shot_points.size(); ++k) {
    w.PutFloats(v.shot_points[k].data(), 3);
    w.PutFloats(v.shot.row(static_cast<Eigen::Index>(k)).data(), kShotDims);
  }
  w.Put(static_cast<std::uint32_t>(v.surface.size()));
  for (std::size_t k = 0; k < v.surface.size(); ++k) {
    w.PutFloats(v.surface[k].data(), 3);
    w.Put(v.surface_colors[k].r);
    w.Put(v.surface_colors[k].g);
    w.Put(v.surface_colors[k].b);
  }
}

// One view record; `f` names it in messages ("views[3]").
Status GetView(Reader& r, const std::string& path, const std::string& f, ObjectView& v) {
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) CURIO_RETURN_IF_ERROR(r.Get(T.data()[i], f + ".pose"));
  if (!T.allFinite()) return InvalidData(fmt::format("{}: corrupt model file: {}.pose is not finite", path, f));
  v.model_T_camera.matrix() = T;
  std::uint32_t n = 0;
  CURIO_RETURN_IF_ERROR(r.GetCount(n, kSiftRecord, f + ".sift"));
  v.sift_pixels.resize(n);
  v.sift_points.resize(n);
  v.sift.resize(n, kSiftDims);
  for (std::uint32_t k = 0; k < n; ++k) {
    CURIO_RETURN_IF_ERROR(r.GetFloats(v.sift_pixels[k].data(), 2, f + ".sift"));
    CURIO_RETURN_IF_ERROR(r.GetFloats(v.sift_points[k].data(), 3, f + ".sift"));
    Eigen::Matrix<float, 1, kSiftDims> row;
    CURIO_RETURN_IF_ERROR(r.GetFloats(row.data(), kSiftDims, f + ".sift"));
    v.sift.row(k) = row;
  }
  CURIO_RETURN_IF_ERROR(r.GetCount(n, kShotRecord, f + ".shot"));
  v.shot_points.resize(n);
  v.shot.resize(n, kShotDims);
  for (std::uint32_t k = 0; k < n; ++k) {
    CURIO_RETURN_IF_ERROR(r.GetFloats(v.shot_points[k].data(), 3, f + ".shot"));
    Eigen::Matrix<float, 1, kShotDims> row;
    CURIO_RETURN_IF_ERROR(r.GetFloats(row.data(), kShotDims, f + ".shot"));
    v.shot.row(k) = row;
  }
  CURIO_RETURN_IF_ERROR(r.GetCount(n, kSurfaceRecord, f + ".surface"));
  v.surface.resize(n);
  v.surface_colors.resize(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    CURIO_RETURN_IF_ERROR(r.GetFloats(v.surface[k].data(), 3, f + ".surface"));
    CURIO_RETURN_IF_ERROR(r.Get(v.surface_colors[k].r, f + ".surface"));
    CURIO_RETURN_IF_ERROR(r.Get(v.surface_colors[k].g, f + ".surface"));
    CURIO_RETURN_IF_ERROR(r.Get(v.surface_colors[k].b, f + ".surface"));
  }
  return Status::Ok();
}

}  // namespace

Status SaveObjectModel(const std::string& path, const ObjectModel& m) {
  Writer w;
  w.PutString(m.label);
  w.Put(m.intrinsics.fx);
  w.Put(m.intrinsics.fy);
  w.Put(m.intrinsics.cx);
  w.Put(m.intrinsics.cy);
  w.Put(static_cast<std::int32_t>(m.intrinsics.width));
  w.Put(static_cast<std::int32_t>(m.intrinsics.height));
  w.Put(m.view_success.a);
  w.Put(m.view_success.b);
  w.Put(m.confidence_calibration.a);
  w.Put(m.confidence_calibration.b);
  w.Put(static_cast<std::uint8_t>(m.calibrated ? 1 : 0));
  for (const auto* list : {&m.views, &m.unregistered}) {
    w.Put(static_cast<std::uint32_t>(list->size()));
    for (const ObjectView& v : *list) PutView(w, v);
  }
  const std::string& payload = w.str();
  Writer file;
  file.str().append(kMagic, sizeof(kMagic));
  file.Put(kVersion);
  file.Put(static_cast<std::uint64_t>(payload.size()));
  file.str() += payload;
  file.Put(Fnv1a64(payload));
  return WriteFileAtomically(path, file.str());
}

Result<ObjectModel> LoadObjectModel(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(std::string data, ReadFile(path));
  if (data.size() < kHeader || std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0) {
    return InvalidData(fmt::format("{}: not a curio object model (missing \"CURIOOBJ\" header)", path));
  }
  std::uint32_t version = 0;
  std::uint64_t size = 0;
  std::memcpy(&version, data.data() + 8, 4);
  std::memcpy(&size, data.data() + 12, 8);
  if (version < kOldestVersion || version > kVersion) {
    return Unsupported(fmt::format("{}: object model version {}; this curio reads versions {} to {}",
                                   path, version, kOldestVersion, kVersion));
  }
  if (size > data.size() - kHeader || data.size() - kHeader - size < 8) {
    return InvalidData(fmt::format("{}: truncated model file: header announces {} payload bytes, "
                                   "the file has {} after the header",
                                   path, size, data.size() - kHeader));
  }
  std::string_view payload(data.data() + kHeader, size);
  std::uint64_t checksum = 0;
  std::memcpy(&checksum, data.data() + kHeader + size, 8);
  if (checksum != Fnv1a64(payload)) {
    return InvalidData(fmt::format("{}: corrupt model file: checksum mismatch", path));
  }
  Reader r(payload, path, kHeader);
  ObjectModel m;
  std::int32_t width = 0, height = 0;
  std::uint8_t calibrated = 0;
  CURIO_RETURN_IF_ERROR(r.GetString(m.label, "label"));
  CURIO_RETURN_IF_ERROR(r.Get(m.intrinsics.fx, "intrinsics.fx"));
  CURIO_RETURN_IF_ERROR(r.Get(m.intrinsics.fy, "intrinsics.fy"));
  CURIO_RETURN_IF_ERROR(r.Get(m.intrinsics.cx, "intrinsics.cx"));
  CURIO_RETURN_IF_ERROR(r.Get(m.intrinsics.cy, "intrinsics.cy"));
  CURIO_RETURN_IF_ERROR(r.Get(width, "intrinsics.width"));
  CURIO_RETURN_IF_ERROR(r.Get(height, "intrinsics.height"));
  m.intrinsics.width = width;
  m.intrinsics.height = height;
  CURIO_RETURN_IF_ERROR(r.Get(m.view_success.a, "view_success.a"));
  CURIO_RETURN_IF_ERROR(r.Get(m.view_success.b, "view_success.b"));
  CURIO_RETURN_IF_ERROR(r.Get(m.confidence_calibration.a, "confidence_calibration.a"));
  CURIO_RETURN_IF_ERROR(r.Get(m.confidence_calibration.b, "confidence_calibration.b"));
  CURIO_RETURN_IF_ERROR(r.Get(calibrated, "calibrated"));
  m.calibrated = calibrated != 0;
  if (Status s = m.intrinsics.Validate(); !s.ok()) {
    return InvalidData(fmt::format("{}: corrupt model file: {}", path, s.message()));
  }
  for (const char* name : {"views", "unregistered"}) {
    if (version < 2 && std::string_view(name) == "unregistered") break;
    std::vector<ObjectView>& list = std::string_view(name) == "views" ? m.views : m.unregistered;
    std::uint32_t n = 0;
    CURIO_RETURN_IF_ERROR(r.GetCount(n, 16 * sizeof(double) + 12, name));
    for (std::uint32_t vi = 0; vi < n; ++vi) {
      ObjectView v;
      CURIO_RETURN_IF_ERROR(GetView(r, path, fmt::format("{}[{}]", name, vi), v));
      list.push_back(std::move(v));
    }
  }
  if (!r.AtEnd()) {
    return InvalidData(fmt::format("{}: corrupt model file: {} unexpected bytes after the last view",
                                   path, payload.size() - r.pos()));
  }
  return m;
}

}  // namespace curio::perception3d
