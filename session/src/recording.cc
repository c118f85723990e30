// SPDX-License-Identifier: MIT
#include "curio/session/recording.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "curio/core/file.h"
#include "fields.h"
#include "parse.h"

namespace curio::session {

using internal::Element;
using internal::Fields;
using internal::Problems;

Status SensorInfo::Validate() const {
  CURIO_RETURN_IF_ERROR(intrinsics.Validate());
  if (intrinsics.width < 1 || intrinsics.height < 1)
    return InvalidArgument(fmt::format("SensorInfo::intrinsics = {}x{}; width and height must be >= 1",
                                       intrinsics.width, intrinsics.height));
  if (!(depth_scale > 0.0))
    return InvalidArgument(
        fmt::format("SensorInfo::depth_scale = {}; must be > 0 (metres per unit)", depth_scale));
  return Status::Ok();
}

const TruthObject* Truth::FindObject(const std::string& id) const {
  for (const auto& o : objects)
    if (o.id == id) return &o;
  return nullptr;
}

namespace {

/// A frame's "pose": 16 finite numbers, a rigid transform (orthonormal rotation, last row 0 0 0 1).
std::optional<std::array<double, 16>> ParsePose(internal::Fields& f) {
  const json::Json* a = f.Array("pose", false);
  if (a == nullptr) return std::nullopt;
  if (a->size() != 16) {
    f.Problem("pose", fmt::format("expected 16 numbers (a row-major 4x4 transform), got {}", a->size()));
    return std::nullopt;
  }
  std::array<double, 16> m{};
  for (std::size_t i = 0; i < 16; ++i) {
    if (!(*a)[i].is_number() || !std::isfinite((*a)[i].get<double>())) {
      f.Problem("pose", fmt::format("element {} is not a finite number", i));
      return std::nullopt;
    }
    m[i] = (*a)[i].get<double>();
  }
  if (std::abs(m[12]) > 1e-9 || std::abs(m[13]) > 1e-9 || std::abs(m[14]) > 1e-9 ||
      std::abs(m[15] - 1.0) > 1e-9) {
    f.Problem("pose", "the last row must be 0 0 0 1");
    return std::nullopt;
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double dot = 0;  // columns of the rotation must be orthonormal
      for (int k = 0; k < 3; ++k) dot += m[static_cast<std::size_t>(4 * k + r)] * m[static_cast<std::size_t>(4 * k + c)];
      if (std::abs(dot - (r == c ? 1.0 : 0.0)) > 1e-3) {
        f.Problem("pose", "the rotation part is not orthonormal (within 1e-3)");
        return std::nullopt;
      }
    }
  return m;
}

}  // namespace

namespace internal {

json::Json ReadJsonInto(const std::string& path, const std::string& name, Problems* problems,
                        std::string* text) {
  auto content = curio::ReadFile(path, ReadFileOptions{kMaxJsonFileBytes});
  if (!content) {
    problems->push_back(Status(content.error().code(), content.error().message(), internal::Loc(name)));
    return json::Json();
  }
  if (Status deep = CheckJsonNesting(*content, name, kMaxJsonDepth); !deep.ok()) {
    problems->push_back(std::move(deep));
    return json::Json();
  }
  auto doc = json::Parse(*content, name);
  if (!doc) {
    problems->push_back(doc.error());
    return json::Json();
  }
  if (text != nullptr) *text = std::move(*content);
  return std::move(*doc);
}

Manifest ParseManifestInto(const json::Json& doc, const std::string& file, Problems* problems) {
  Manifest m;
  Fields root(doc, Loc(file), problems);
  if (!root.ok()) return m;
  const std::string format = root.String("format");
  if (root.Has("format") && doc["format"].is_string() && format != kFormatName)
    root.Problem("format", fmt::format("expected \"{}\", got \"{}\"", kFormatName, format));
  m.version = root.Integer("version", kFormatVersion);
  if (m.version != kFormatVersion)
    root.Problem("version", fmt::format("unsupported version {}; this build reads version {}",
                                        m.version, kFormatVersion));
  if (const json::Json* s = root.Object("sensor")) {
    Fields sensor(*s, root.At("sensor"), problems);
    m.sensor.name = sensor.String("name", false);
    m.sensor.depth_scale = sensor.Number("depth_scale", 0.001);
    if (!(m.sensor.depth_scale > 0.0))
      sensor.Problem("depth_scale", fmt::format("must be > 0, got {}", m.sensor.depth_scale));
    if (const json::Json* in = sensor.Object("intrinsics")) {
      Fields intr(*in, sensor.At("intrinsics"), problems);
      Intrinsics& k = m.sensor.intrinsics;
      k.width = intr.Integer("width", 640);
      k.height = intr.Integer("height", 480);
      k.fx = intr.Number("fx", 525.0);
      k.fy = intr.Number("fy", 525.0);
      k.cx = intr.Number("cx", 319.5);
      k.cy = intr.Number("cy", 239.5);
      if (k.width < 1 || k.width > 16384)
        intr.Problem("width", fmt::format("must be in [1, 16384], got {}", k.width));
      if (k.height < 1 || k.height > 16384)
        intr.Problem("height", fmt::format("must be in [1, 16384], got {}", k.height));
      if (!(k.fx > 0.0)) intr.Problem("fx", fmt::format("must be > 0, got {}", k.fx));
      if (!(k.fy > 0.0)) intr.Problem("fy", fmt::format("must be > 0, got {}", k.fy));
    }
  }
  if (root.Has("transcript")) m.transcript = root.String("transcript");
  m.truth = root.String("truth", false);
  if (root.Has("source")) {
    if (const json::Json* src = root.Object("source")) m.source = *src;
  }
  if (const json::Json* frames = root.Array("frames")) {
    for (std::size_t i = 0; i < frames->size(); ++i) {
      Fields f((*frames)[i], root.At(Element("frames", i)), problems);
      if (!f.ok()) continue;
      FrameEntry e;
      e.index = f.Integer("index", static_cast<int>(i));
      if (e.index != static_cast<int>(i))
        f.Problem("index", fmt::format("expected {} (frames are listed in order), got {}", i,
                                       e.index));
      e.time = f.Number("time", 0.0);
      if (!m.frames.empty() && f.Has("time") && !(e.time > m.frames.back().time))
        f.Problem("time", fmt::format("timestamp {} is not after the previous frame's {}", e.time,
                                      m.frames.back().time));
      e.depth = f.String("depth", false);
      e.color = f.String("color", false);
      e.cloud = f.String("cloud", false);
      if (f.Has("pose")) e.pose = ParsePose(f);
      const bool pair = !e.depth.empty() || !e.color.empty();
      if (pair && (e.depth.empty() || e.color.empty()))
        f.Problem(e.depth.empty() ? "depth" : "color",
                  "a frame needs both \"depth\" and \"color\" images");
      if (!pair && e.cloud.empty())
        problems->push_back(InvalidData("a frame needs \"depth\" + \"color\" or \"cloud\"",
                                        f.where()));
      m.frames.push_back(std::move(e));
    }
  }
  return m;
}

std::vector<Utterance> ParseTranscriptInto(std::string_view text, const std::string& file,
                                           Problems* problems, std::vector<int>* lines) {
  std::vector<Utterance> out;
  int line = 0;
  std::size_t pos = 0;
  double last_time = -1e300;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view raw = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (raw.size() > kMaxTranscriptLineBytes) {
      problems->push_back(ResourceExhausted(
          fmt::format("line is {} bytes, longer than the limit of {}", raw.size(), kMaxTranscriptLineBytes),
          Loc(file, line)));
      continue;
    }
    if (raw.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    auto doc = json::Parse(raw, file, line);
    if (!doc) {
      problems->push_back(doc.error());
      continue;
    }
    Fields f(*doc, Loc(file, line), problems);
    if (!f.ok()) continue;
    Utterance u;
    u.time = f.Number("time", 0.0);
    u.speaker = f.String("speaker");
    u.text = f.String("text");
    if (f.Has("speaker") && (*doc)["speaker"].is_string() && u.speaker != "tutor" &&
        u.speaker != "robot")
      f.Problem("speaker", fmt::format("expected \"tutor\" or \"robot\", got \"{}\"", u.speaker));
    if (f.Has("time") && (*doc)["time"].is_number()) {
      if (u.time < last_time)
        f.Problem("time", fmt::format("time {} is before the previous line's {}", u.time,
                                      last_time));
      last_time = u.time;
    }
    if (f.Has("parsed")) {
      if (const json::Json* p = f.Object("parsed")) u.parsed = *p;
    }
    out.push_back(std::move(u));
    if (lines != nullptr) lines->push_back(line);
  }
  return out;
}

Truth ParseTruthInto(const json::Json& doc, const std::string& file, Problems* problems) {
  Truth t;
  Fields root(doc, Loc(file), problems);
  if (!root.ok()) return t;
  std::set<std::string> objects, places;
  if (const json::Json* arr = root.Array("objects")) {
    for (std::size_t i = 0; i < arr->size(); ++i) {
      Fields f((*arr)[i], root.At(Element("objects", i)), problems);
      if (!f.ok()) continue;
      TruthObject o{f.String("id"), f.String("type"), f.String("colour"), f.String("shape")};
      if (!o.id.empty() && !objects.insert(o.id).second)
        f.Problem("id", fmt::format("duplicate object id \"{}\"", o.id));
      if (!o.shape.empty() && o.shape != "compact" && o.shape != "elongated")
        f.Problem("shape", fmt::format("expected \"compact\" or \"elongated\", got \"{}\"",
                                       o.shape));
      t.objects.push_back(std::move(o));
    }
  }
  if (const json::Json* arr = root.Array("places", false)) {
    for (std::size_t i = 0; i < arr->size(); ++i) {
      Fields f((*arr)[i], root.At(Element("places", i)), problems);
      if (!f.ok()) continue;
      TruthPlace p{f.String("id"), f.Number("x", 0.0), f.Number("y", 0.0)};
      if (!p.id.empty() && !places.insert(p.id).second)
        f.Problem("id", fmt::format("duplicate place id \"{}\"", p.id));
      t.places.push_back(std::move(p));
    }
  }
  auto check_object = [&](Fields& f, const std::string& key, const std::string& id) {
    if (!id.empty() && objects.count(id) == 0)
      f.Problem(key, fmt::format("unknown object \"{}\" (not in \"objects\")", id));
  };
  if (const json::Json* arr = root.Array("events", false)) {
    for (std::size_t i = 0; i < arr->size(); ++i) {
      Fields f((*arr)[i], root.At(Element("events", i)), problems);
      if (!f.ok()) continue;
      TruthEvent e{f.Number("time", 0.0), f.String("action"), f.String("object"),
                   f.String("place", false)};
      if (e.action != "put" && e.action != "remove" && f.Has("action"))
        f.Problem("action", fmt::format("expected \"put\" or \"remove\", got \"{}\"", e.action));
      check_object(f, "object", e.object);
      if (!e.place.empty() && places.count(e.place) == 0)
        f.Problem("place", fmt::format("unknown place \"{}\" (not in \"places\")", e.place));
      t.events.push_back(std::move(e));
    }
  }
  if (const json::Json* arr = root.Array("frames", false)) {
    for (std::size_t i = 0; i < arr->size(); ++i) {
      Fields f((*arr)[i], root.At(Element("frames", i)), problems);
      if (!f.ok()) continue;
      FrameTruth ft;
      ft.frame = f.Integer("frame", 0);
      ft.pan = f.Number("pan", 0.0, false);
      ft.tilt = f.Number("tilt", 0.0, false);
      if (const json::Json* objs = f.Array("objects")) {
        for (std::size_t j = 0; j < objs->size(); ++j) {
          Fields g((*objs)[j], f.At(Element("objects", j)), problems);
          if (!g.ok()) continue;
          ObjectInFrame of;
          of.object = g.String("object");
          check_object(g, "object", of.object);
          if (const json::Json* box = g.Array("box")) {
            if (box->size() != 4 || !std::all_of(box->begin(), box->end(), [](const json::Json& v) {
                  return v.is_number_integer();
                })) {
              g.Problem("box", "expected 4 integers [x0, y0, x1, y1]");
            } else {
              for (int k = 0; k < 4; ++k) of.box[static_cast<std::size_t>(k)] = (*box)[static_cast<std::size_t>(k)].get<int>();
              if (of.box[0] >= of.box[2] || of.box[1] >= of.box[3])
                g.Problem("box", "expected x0 < x1 and y0 < y1");
            }
          }
          of.visible_fraction = g.Number("visible_fraction", 1.0, false);
          if (g.Has("touches_border")) {
            const json::Json& b = (*objs)[j]["touches_border"];
            if (b.is_boolean())
              of.touches_border = b.get<bool>();
            else
              g.Problem("touches_border", fmt::format("expected boolean, got {}", json::TypeName(b)));
          }
          if (const json::Json* rle = g.Array("mask_rle", false)) {
            for (const auto& v : *rle) {
              if (!v.is_number_unsigned()) {
                g.Problem("mask_rle", "expected non-negative integers");
                of.mask_rle.clear();
                break;
              }
              of.mask_rle.push_back(v.get<std::uint32_t>());
            }
            if (of.mask_rle.size() % 2 != 0) g.Problem("mask_rle", "expected (start, length) pairs");
          }
          ft.objects.push_back(std::move(of));
        }
      }
      t.frames.push_back(std::move(ft));
    }
  }
  if (const json::Json* arr = root.Array("utterances", false)) {
    for (std::size_t i = 0; i < arr->size(); ++i) {
      Fields f((*arr)[i], root.At(Element("utterances", i)), problems);
      if (!f.ok()) continue;
      UtteranceTruth u{f.Integer("line", 0), f.String("referent", false),
                       f.Integer("script_line", 0, false)};
      if (u.line < 1) f.Problem("line", fmt::format("must be >= 1, got {}", u.line));
      check_object(f, "referent", u.referent);
      t.utterances.push_back(std::move(u));
    }
  }
  if (const json::Json* arr = root.Array("expected_actions", false)) {
    static const std::set<std::string> kActions = {
        "attend",       "askThisOpen", "askThisPolar", "update", "lookAround", "askForObject",
        "answerValue",  "askIfValue",  "point",        "askIfPoint"};
    for (std::size_t i = 0; i < arr->size(); ++i) {
      Fields f((*arr)[i], root.At(Element("expected_actions", i)), problems);
      if (!f.ok()) continue;
      ExpectedAction a;
      a.script_line = f.Integer("script_line", 0);
      a.time = f.Number("time", 0.0, false);
      a.action = f.String("action");
      a.object = f.String("object", false);
      a.concept_name = f.String("concept", false);
      a.value = f.String("value", false);
      if (!a.action.empty() && kActions.count(a.action) == 0)
        f.Problem("action", fmt::format("unknown robot action \"{}\" (paper Table 3)", a.action));
      check_object(f, "object", a.object);
      t.expected_actions.push_back(std::move(a));
    }
  }
  if (root.Has("scenario")) {
    if (const json::Json* s = root.Object("scenario")) t.scenario = *s;
  }
  return t;
}

}  // namespace internal

namespace {

template <typename T>
Result<T> FirstProblemOr(T value, const Problems& problems, const std::string& text) {
  if (problems.empty()) return value;
  if (text.empty()) return problems.front();
  return internal::JsonLineIndex(text).Locate(problems.front());
}

}  // namespace

Result<Manifest> ParseManifest(const json::Json& doc, const std::string& file) {
  Problems p;
  Manifest m = internal::ParseManifestInto(doc, file, &p);
  return FirstProblemOr(std::move(m), p, "");
}

Result<Manifest> ReadManifest(const std::string& dir) {
  Problems p;
  std::string text;
  const json::Json doc =
      internal::ReadJsonInto((std::filesystem::path(dir) / kManifestFile).string(), kManifestFile,
                             &p, &text);
  if (!p.empty()) return p.front();
  Manifest m = internal::ParseManifestInto(doc, kManifestFile, &p);
  return FirstProblemOr(std::move(m), p, text);
}

Result<std::vector<Utterance>> ReadTranscript(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(std::string text, curio::ReadFile(path, ReadFileOptions{internal::kMaxTranscriptBytes}));
  Problems p;
  auto out = internal::ParseTranscriptInto(text, std::filesystem::path(path).filename().string(), &p);
  if (!p.empty()) return p.front();
  return out;
}

Result<Truth> ParseTruth(const json::Json& doc, const std::string& file) {
  Problems p;
  Truth t = internal::ParseTruthInto(doc, file, &p);
  return FirstProblemOr(std::move(t), p, "");
}

Result<Truth> ReadTruth(const std::string& path) {
  Problems p;
  std::string text;
  const std::string name = std::filesystem::path(path).filename().string();
  const json::Json doc = internal::ReadJsonInto(path, name, &p, &text);
  if (!p.empty()) return p.front();
  Truth t = internal::ParseTruthInto(doc, name, &p);
  return FirstProblemOr(std::move(t), p, text);
}

Result<std::vector<Utterance>> ReadTranscriptSkipping(const std::string& path,
                                                      std::vector<Status>* skipped) {
  CURIO_ASSIGN_OR_RETURN(std::string text, curio::ReadFile(path, ReadFileOptions{internal::kMaxTranscriptBytes}));
  Problems p;
  std::vector<int> lines;
  std::vector<Utterance> all = internal::ParseTranscriptInto(
      text, std::filesystem::path(path).filename().string(), &p, &lines);
  std::set<int> bad;
  for (const Status& s : p) bad.insert(s.location().line);
  std::vector<Utterance> out;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (bad.count(lines[i]) == 0) out.push_back(std::move(all[i]));
  if (skipped != nullptr) skipped->insert(skipped->end(), p.begin(), p.end());
  return out;
}

Result<Recording> ReadRecording(const std::string& dir, std::vector<Status>* skipped) {
  Recording r;
  r.dir = dir;
  CURIO_ASSIGN_OR_RETURN(r.manifest, ReadManifest(dir));
  const std::filesystem::path root(dir);
  const std::string transcript = (root / r.manifest.transcript).string();
  if (skipped != nullptr) {
    CURIO_ASSIGN_OR_RETURN(r.transcript, ReadTranscriptSkipping(transcript, skipped));
  } else {
    CURIO_ASSIGN_OR_RETURN(r.transcript, ReadTranscript(transcript));
  }
  if (!r.manifest.truth.empty()) {
    CURIO_ASSIGN_OR_RETURN(Truth t, ReadTruth((root / r.manifest.truth).string()));
    r.truth = std::move(t);
  }
  return r;
}

// ---- JSON forms ---------------------------------------------------------------------------------

json::OrderedJson ToJson(const Manifest& m) {
  json::OrderedJson j;
  j["format"] = kFormatName;
  j["version"] = m.version;
  const Intrinsics& k = m.sensor.intrinsics;
  j["sensor"] = {{"name", m.sensor.name},
                 {"depth_scale", m.sensor.depth_scale},
                 {"intrinsics",
                  {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy},
                   {"cx", k.cx}, {"cy", k.cy}}}};
  j["transcript"] = m.transcript;
  if (!m.truth.empty()) j["truth"] = m.truth;
  if (!m.source.empty()) j["source"] = json::OrderedJson::parse(m.source.dump());
  json::OrderedJson frames = json::OrderedJson::array();
  for (const auto& f : m.frames) {
    json::OrderedJson e;
    e["index"] = f.index;
    e["time"] = f.time;
    if (!f.depth.empty()) e["depth"] = f.depth;
    if (!f.color.empty()) e["color"] = f.color;
    if (!f.cloud.empty()) e["cloud"] = f.cloud;
    if (f.pose) {
      json::OrderedJson p = json::OrderedJson::array();
      for (double v : *f.pose) p.push_back(v);
      e["pose"] = std::move(p);
    }
    frames.push_back(std::move(e));
  }
  j["frames"] = std::move(frames);
  return j;
}

json::OrderedJson ToJson(const Utterance& u) {
  json::OrderedJson j;
  j["time"] = u.time;
  j["speaker"] = u.speaker;
  j["text"] = u.text;
  if (!u.parsed.is_null()) j["parsed"] = json::OrderedJson::parse(u.parsed.dump());
  return j;
}

json::OrderedJson ToJson(const Truth& t) {
  json::OrderedJson j;
  j["version"] = kFormatVersion;
  if (!t.scenario.empty()) j["scenario"] = json::OrderedJson::parse(t.scenario.dump());
  auto& objs = j["objects"] = json::OrderedJson::array();
  for (const auto& o : t.objects)
    objs.push_back({{"id", o.id}, {"type", o.type}, {"colour", o.colour}, {"shape", o.shape}});
  auto& places = j["places"] = json::OrderedJson::array();
  for (const auto& p : t.places) places.push_back({{"id", p.id}, {"x", p.x}, {"y", p.y}});
  auto& events = j["events"] = json::OrderedJson::array();
  for (const auto& e : t.events) {
    json::OrderedJson ej{{"time", e.time}, {"action", e.action}, {"object", e.object}};
    if (!e.place.empty()) ej["place"] = e.place;
    events.push_back(std::move(ej));
  }
  auto& utts = j["utterances"] = json::OrderedJson::array();
  for (const auto& u : t.utterances) {
    json::OrderedJson uj{{"line", u.line}};
    if (!u.referent.empty()) uj["referent"] = u.referent;
    if (u.script_line != 0) uj["script_line"] = u.script_line;
    utts.push_back(std::move(uj));
  }
  auto& acts = j["expected_actions"] = json::OrderedJson::array();
  for (const auto& a : t.expected_actions) {
    json::OrderedJson aj{{"script_line", a.script_line}, {"time", a.time}, {"action", a.action}};
    if (!a.object.empty()) aj["object"] = a.object;
    if (!a.concept_name.empty()) aj["concept"] = a.concept_name;
    if (!a.value.empty()) aj["value"] = a.value;
    acts.push_back(std::move(aj));
  }
  auto& frames = j["frames"] = json::OrderedJson::array();
  for (const auto& f : t.frames) {
    json::OrderedJson fj{{"frame", f.frame}, {"pan", f.pan}, {"tilt", f.tilt}};
    auto& fo = fj["objects"] = json::OrderedJson::array();
    for (const auto& o : f.objects) {
      json::OrderedJson oj{{"object", o.object},
                           {"box", {o.box[0], o.box[1], o.box[2], o.box[3]}},
                           {"visible_fraction", o.visible_fraction},
                           {"touches_border", o.touches_border}};
      oj["mask_rle"] = o.mask_rle;
      fo.push_back(std::move(oj));
    }
    frames.push_back(std::move(fj));
  }
  return j;
}

std::vector<std::uint32_t> EncodeMaskRle(const std::vector<std::uint8_t>& mask) {
  std::vector<std::uint32_t> rle;
  std::size_t i = 0;
  while (i < mask.size()) {
    if (mask[i] == 0) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < mask.size() && mask[j] != 0) ++j;
    rle.push_back(static_cast<std::uint32_t>(i));
    rle.push_back(static_cast<std::uint32_t>(j - i));
    i = j;
  }
  return rle;
}

Result<std::vector<std::uint8_t>> DecodeMaskRle(const std::vector<std::uint32_t>& rle,
                                                std::size_t pixels) {
  if (rle.size() % 2 != 0) return InvalidData("mask_rle: expected (start, length) pairs");
  std::vector<std::uint8_t> mask(pixels, 0);
  std::size_t next_free = 0;
  for (std::size_t k = 0; k < rle.size(); k += 2) {
    const std::size_t start = rle[k];
    const std::size_t len = rle[k + 1];
    if (start < next_free)
      return InvalidData(fmt::format("mask_rle: run {} starts at {}, before the end of the "
                                     "previous run ({})", k / 2, start, next_free));
    if (len == 0 || start + len > pixels)
      return InvalidData(fmt::format("mask_rle: run {} [{}, +{}) leaves the {}-pixel image", k / 2,
                                     start, len, pixels));
    std::fill(mask.begin() + static_cast<std::ptrdiff_t>(start),
              mask.begin() + static_cast<std::ptrdiff_t>(start + len), std::uint8_t{1});
    next_free = start + len;
  }
  return mask;
}

}  // namespace curio::session
