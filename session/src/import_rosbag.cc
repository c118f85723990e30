// SPDX-License-Identifier: MIT
// rosbag_io.h over Debian's rosbag_storage: the only translation unit that includes ROS headers
// (C++17, see rosbag_io.h). Reading keeps the bag's index entry of each message (a
// rosbag::MessageInstance, cheap: pointers and offsets), so a message is deserialised only when it
// is asked for.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>

#include <map>
#include <stdexcept>

#include "rosbag_io.h"

namespace curio::session::rosbag_io {

namespace {

ros::Time ToRos(double seconds) {
  ros::Time t;
  t.fromSec(seconds);
  return t;
}

double FromRos(const ros::Time& t) { return t.toSec(); }

}  // namespace

struct Reader::Impl {
  rosbag::Bag bag;
  // Per topic: the View that owns the bag's index (kept alive) and its messages in bag order.
  struct Messages {
    std::unique_ptr<rosbag::View> view;
    std::vector<rosbag::MessageInstance> list;
  };
  std::map<std::string, Messages> topics;

  Messages& Of(const std::string& topic) {
    auto it = topics.find(topic);
    if (it != topics.end()) return it->second;
    Messages m;
    m.view = std::make_unique<rosbag::View>(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& i : *m.view) m.list.push_back(i);
    return topics.emplace(topic, std::move(m)).first->second;
  }
  const rosbag::MessageInstance& At(const std::string& topic, std::size_t index) {
    Messages& m = Of(topic);
    if (index >= m.list.size())
      throw std::out_of_range("topic " + topic + " has no message " + std::to_string(index));
    return m.list[index];
  }
};

Reader::Reader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->bag.open(path, rosbag::bagmode::Read);
}

Reader::~Reader() = default;

std::vector<Topic> Reader::Topics() const {
  rosbag::View all(impl_->bag);
  std::map<std::string, Topic> by_name;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    Topic& t = by_name[c->topic];
    if (t.name.empty()) {
      t.name = c->topic;
      t.type = c->datatype;
    } else if (t.type != c->datatype) {
      t.mixed_types = true;
    }
  }
  for (auto& [name, t] : by_name) {
    rosbag::View v(impl_->bag, rosbag::TopicQuery(name));
    t.messages = v.size();
  }
  std::vector<Topic> out;
  for (auto& [name, t] : by_name) out.push_back(std::move(t));
  return out;
}

std::vector<double> Reader::Times(const std::string& topic) {
  std::vector<double> out;
  for (const rosbag::MessageInstance& m : impl_->Of(topic).list)
    out.push_back(FromRos(m.getTime()));
  return out;
}

std::string Reader::DataType(const std::string& topic, std::size_t index) {
  return impl_->At(topic, index).getDataType();
}

bool Reader::ReadImage(const std::string& topic, std::size_t index, Image* out) {
  const auto m = impl_->At(topic, index).instantiate<sensor_msgs::Image>();
  if (!m) return false;
  out->stamp = FromRos(m->header.stamp);
  out->frame_id = m->header.frame_id;
  out->width = m->width;
  out->height = m->height;
  out->encoding = m->encoding;
  out->big_endian = m->is_bigendian != 0;
  out->step = m->step;
  out->data = std::move(m->data);
  return true;
}

bool Reader::ReadCameraInfo(const std::string& topic, std::size_t index, CameraInfo* out) {
  const auto m = impl_->At(topic, index).instantiate<sensor_msgs::CameraInfo>();
  if (!m) return false;
  out->stamp = FromRos(m->header.stamp);
  out->frame_id = m->header.frame_id;
  out->width = m->width;
  out->height = m->height;
  out->distortion_model = m->distortion_model;
  out->d = m->D;
  for (std::size_t i = 0; i < 9; ++i) out->k[i] = m->K[i];
  return true;
}

bool Reader::ReadString(const std::string& topic, std::size_t index, std::string* out) {
  const auto m = impl_->At(topic, index).instantiate<std_msgs::String>();
  if (!m) return false;
  *out = m->data;
  return true;
}

struct Writer::Impl {
  rosbag::Bag bag;
};

Writer::Writer(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->bag.open(path, rosbag::bagmode::Write);
}

Writer::~Writer() = default;

void Writer::WriteImage(const std::string& topic, double bag_time, const Image& image) {
  sensor_msgs::Image m;
  m.header.stamp = ToRos(image.stamp);
  m.header.frame_id = image.frame_id;
  m.width = image.width;
  m.height = image.height;
  m.encoding = image.encoding;
  m.is_bigendian = image.big_endian ? 1 : 0;
  m.step = image.step;
  m.data = image.data;
  impl_->bag.write(topic, ToRos(bag_time), m);
}

void Writer::WriteCameraInfo(const std::string& topic, double bag_time, const CameraInfo& info) {
  sensor_msgs::CameraInfo m;
  m.header.stamp = ToRos(info.stamp);
  m.header.frame_id = info.frame_id;
  m.width = info.width;
  m.height = info.height;
  m.distortion_model = info.distortion_model;
  m.D = info.d;
  for (std::size_t i = 0; i < 9; ++i) m.K[i] = info.k[i];
  impl_->bag.write(topic, ToRos(bag_time), m);
}

void Writer::WriteString(const std::string& topic, double bag_time, const std::string& text) {
  std_msgs::String m;
  m.data = text;
  impl_->bag.write(topic, ToRos(bag_time), m);
}

void Writer::Close() { impl_->bag.close(); }

}  // namespace curio::session::rosbag_io
