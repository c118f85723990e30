// SPDX-License-Identifier: MIT
#pragma once

// The plain interface to ROS 1 bags behind the bag importer (import_bag.cc) and its test. Only
// import_rosbag.cc includes ROS headers; it is compiled as C++17 because ROS 1's generated message
// headers use std::allocator<void>::rebind, which C++20 removed. So this header holds standard
// C++17 types only, and the ROS errors (rosbag::BagException, deserialisation overruns) reach the
// caller as std::exception: the caller catches them and locates them.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace curio::session::rosbag_io {

inline constexpr const char* kImageType = "sensor_msgs/Image";
inline constexpr const char* kCameraInfoType = "sensor_msgs/CameraInfo";
inline constexpr const char* kStringType = "std_msgs/String";

/// sensor_msgs/Image.
struct Image {
  double stamp = 0.0;  // header stamp, seconds (0 = none)
  std::string frame_id;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::string encoding;
  bool big_endian = false;
  std::uint32_t step = 0;  // bytes per row
  std::vector<std::uint8_t> data;
};

/// The fields of sensor_msgs/CameraInfo that curio uses.
struct CameraInfo {
  double stamp = 0.0;
  std::string frame_id;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::string distortion_model;
  std::vector<double> d;
  std::array<double, 9> k{};  // row-major 3x3: fx 0 cx / 0 fy cy / 0 0 1
};

struct Topic {
  std::string name;
  std::string type;  // e.g. "sensor_msgs/Image"; the first connection's when several disagree
  bool mixed_types = false;  // connections of this topic carry different types
  std::size_t messages = 0;
};

/// A bag open for reading. Every call may throw std::exception (rosbag's, or a deserialisation
/// overrun of a damaged message).
class Reader {
 public:
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// The topics, by name.
  std::vector<Topic> Topics() const;
  /// Bag (receive) times of the messages of `topic`, in bag order; `index` below counts in it.
  std::vector<double> Times(const std::string& topic);
  /// The message type of message `index` of `topic`.
  std::string DataType(const std::string& topic, std::size_t index);
  /// False when the message is of another type.
  bool ReadImage(const std::string& topic, std::size_t index, Image* out);
  bool ReadCameraInfo(const std::string& topic, std::size_t index, CameraInfo* out);
  bool ReadString(const std::string& topic, std::size_t index, std::string* out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A bag open for writing (uncompressed chunks); Close() writes the index.
class Writer {
 public:
  explicit Writer(const std::string& path);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void WriteImage(const std::string& topic, double bag_time, const Image& image);
  void WriteCameraInfo(const std::string& topic, double bag_time, const CameraInfo& info);
  void WriteString(const std::string& topic, double bag_time, const std::string& text);
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace curio::session::rosbag_io
