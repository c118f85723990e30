// SPDX-License-Identifier: MIT
#pragma once

#include <filesystem>
#include <string>

#include "curio/perception3d/image.h"
#include "curio/session/writer.h"

namespace curio::session::testing {

/// A fresh empty folder under the test output folder.
inline std::string FreshDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(CURIO_TEST_OUTPUT_DIR) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

/// A tiny valid recording: 8x6 pixels, 3 frames, 3 utterances, truth with two objects.
inline Status WriteTinyRecording(const std::string& dir) {
  SensorInfo sensor;
  sensor.name = "test";
  sensor.intrinsics = {5.0, 5.0, 3.5, 2.5, 8, 6};
  WriterOptions wo;
  wo.overwrite = true;
  CURIO_ASSIGN_OR_RETURN(RecordingWriter w, RecordingWriter::Create(dir, sensor, wo));
  for (int f = 0; f < 3; ++f) {
    perception3d::ColorImage c(8, 6, {static_cast<std::uint8_t>(40 * f), 100, 200});
    perception3d::DepthImage d(8, 6, 0.001);
    for (std::size_t i = 0; i < d.raw.size(); ++i) d.raw[i] = static_cast<std::uint16_t>(800 + i + f);
    CURIO_RETURN_IF_ERROR(w.AddFrame(0.5 * f, c, d));
  }
  w.AddUtterance({0.2, "tutor", "This is a red object.", {{"act", "tellThis"}, {"value", "red"}}});
  w.AddUtterance({0.6, "robot", "OK.", nullptr});
  w.AddUtterance({1.1, "tutor", "What colour is the mug?", nullptr});
  Truth t;
  t.objects = {{"o1", "coke can", "red", "compact"}, {"o2", "mug", "blue", "compact"}};
  t.places = {{"p1", 0.55, 0.6}};
  t.events = {{0.0, "put", "o1", "p1"}};
  FrameTruth ft;
  ft.frame = 1;
  ObjectInFrame of;
  of.object = "o1";
  of.box = {1, 1, 3, 3};
  of.mask_rle = {9, 2, 17, 2};
  ft.objects.push_back(of);
  t.frames.push_back(ft);
  t.utterances = {{1, "o1", 15}, {3, "o2", 20}};
  t.expected_actions = {{16, 0.7, "update", "o1", "colour", "red"}};
  w.SetTruth(t);
  return w.Finish();
}

}  // namespace curio::session::testing
