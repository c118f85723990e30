// SPDX-License-Identifier: MIT
#include "curio/belief/belief.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "curio/belief/json_util.h"

namespace curio::belief {

std::string_view CategoryName(Category c) {
  switch (c) {
    case Category::kPrivate: return "private";
    case Category::kAssumed: return "assumed";
    case Category::kAttributed: return "attributed";
    case Category::kVerified: return "verified";
    case Category::kMerged: return "merged";
  }
  return "?";
}

std::optional<Category> ParseCategory(std::string_view name) {
  for (Category c : kAllCategories)
    if (CategoryName(c) == name) return c;
  return std::nullopt;
}

std::string_view HolderName(Holder h) {
  switch (h) {
    case Holder::kPrivate: return "private";
    case Holder::kAttributed: return "attributed";
    case Holder::kShared: return "shared";
  }
  return "?";
}

std::optional<Holder> ParseHolder(std::string_view name) {
  for (Holder h : {Holder::kPrivate, Holder::kAttributed, Holder::kShared})
    if (HolderName(h) == name) return h;
  return std::nullopt;
}

std::string_view PresenceName(Presence p) {
  switch (p) {
    case Presence::kVisible: return "visible";
    case Presence::kWasVisible: return "was-visible";
    case Presence::kRemoved: return "removed";
  }
  return "?";
}

std::optional<Presence> ParsePresence(std::string_view name) {
  for (Presence p : {Presence::kVisible, Presence::kWasVisible, Presence::kRemoved})
    if (PresenceName(p) == name) return p;
  return std::nullopt;
}

std::optional<std::pair<std::string, double>> TopValue(const Distribution& d) {
  std::optional<std::pair<std::string, double>> best;
  for (const auto& [v, p] : d)
    if (!best || p > best->second) best = std::make_pair(v, p);
  return best;
}

double Mass(const Distribution& d) {
  double s = 0.0;
  for (const auto& [v, p] : d) s += p;
  return s;
}

std::vector<std::string> Belief::AssertedFeatures() const {
  std::vector<std::string> out;
  for (const auto& [f, d] : content)
    if (std::find(referring_features.begin(), referring_features.end(), f) ==
        referring_features.end())
      out.push_back(f);
  return out;
}

std::ostream& operator<<(std::ostream& os, const Belief& b) { return os << ToJson(b).dump(); }

json::OrderedJson ToJson(const Belief& b) {
  using J = json::OrderedJson;
  J j;
  j["id"] = b.id;
  j["entity"] = b.entity;
  j["type"] = b.type;
  j["category"] = std::string(CategoryName(b.category));
  J status;
  status["holder"] = std::string(HolderName(b.status.holder));
  status["agent"] = b.status.agent;
  status["attributed_to"] = b.status.attributed_to;
  status["common_ground"] = b.status.common_ground;
  j["status"] = status;
  j["frame"] = J{{"interval", J::array({b.frame.begin_s, b.frame.end_s})},
                 {"place", b.frame.place},
                 {"existence_probability", b.frame.existence_probability}};
  j["presence"] = std::string(PresenceName(b.presence));
  J content = J::object();
  for (const auto& [f, d] : b.content) {
    J dist = J::object();
    for (const auto& [v, p] : d) dist[v] = p;
    content[f] = dist;
  }
  j["content"] = content;
  if (b.category == Category::kAttributed) j["referring_features"] = b.referring_features;
  if (!b.feature_sources.empty()) j["feature_sources"] = b.feature_sources;
  if (!b.gains.empty()) j["gains"] = b.gains;
  if (!b.features.empty()) j["features"] = b.features;
  j["ancestors"] = b.ancestors;
  j["offspring"] = b.offspring;
  return j;
}

namespace {

Result<Distribution> ParseDistribution(const json::Json& j, const Location& where) {
  if (!j.is_object())
    return InvalidData(fmt::format("expected object of value -> probability, got {}",
                                   json::TypeName(j)),
                       where);
  Distribution d;
  for (const auto& [v, p] : j.items()) {
    CURIO_ASSIGN_OR_RETURN(double prob, json::GetNumber(j, v, where));
    d[v] = prob;
  }
  return d;
}

}  // namespace

Result<Content> ContentFromJson(const json::Json& j, const Location& where) {
  if (!j.is_object())
    return InvalidData(fmt::format("expected object of feature -> distribution, got {}",
                                   json::TypeName(j)),
                       where);
  Content c;
  for (const auto& [f, dist] : j.items()) {
    Location at = where;
    at.field = json::Field(where.field, f);
    CURIO_ASSIGN_OR_RETURN(c[f], ParseDistribution(dist, at));
  }
  return c;
}

Result<Belief> BeliefFromJson(const json::Json& j, const Location& where) {
  if (!j.is_object())
    return InvalidData(fmt::format("expected belief object, got {}", json::TypeName(j)), where);
  Belief b;
  CURIO_ASSIGN_OR_RETURN(b.id, json::GetString(j, "id", where));
  CURIO_ASSIGN_OR_RETURN(b.entity, OptionalString(j, "entity", where, ""));
  CURIO_ASSIGN_OR_RETURN(b.type, OptionalString(j, "type", where, std::string(kVisualObjectType)));
  CURIO_ASSIGN_OR_RETURN(std::string cat, json::GetString(j, "category", where));
  auto category = ParseCategory(cat);
  if (!category)
    return InvalidData(fmt::format("unknown category \"{}\"; expected private, assumed, "
                                   "attributed, verified or merged",
                                   cat),
                       At(where, "category"));
  b.category = *category;
  if (j.contains("status")) {
    const json::Json& s = j["status"];
    Location at = At(where, "status");
    if (!s.is_object()) return InvalidData("expected object", at);
    CURIO_ASSIGN_OR_RETURN(std::string holder, json::GetString(s, "holder", at));
    auto h = ParseHolder(holder);
    if (!h)
      return InvalidData(fmt::format("unknown holder \"{}\"; expected private, attributed or "
                                     "shared",
                                     holder),
                         At(at, "holder"));
    b.status.holder = *h;
    CURIO_ASSIGN_OR_RETURN(b.status.agent, OptionalString(s, "agent", at, "robot"));
    CURIO_ASSIGN_OR_RETURN(b.status.attributed_to, StringList(s, "attributed_to", at));
    CURIO_ASSIGN_OR_RETURN(b.status.common_ground, StringList(s, "common_ground", at));
  }
  if (j.contains("frame")) {
    const json::Json& f = j["frame"];
    Location at = At(where, "frame");
    if (!f.is_object()) return InvalidData("expected object", at);
    if (f.contains("interval")) {
      const json::Json& iv = f["interval"];
      if (!iv.is_array() || iv.size() != 2 || !iv[0].is_number() || !iv[1].is_number())
        return InvalidData("expected [begin_s, end_s]", At(at, "interval"));
      b.frame.begin_s = iv[0].get<double>();
      b.frame.end_s = iv[1].get<double>();
    }
    CURIO_ASSIGN_OR_RETURN(b.frame.place, OptionalString(f, "place", at, ""));
    if (f.contains("existence_probability")) {
      CURIO_ASSIGN_OR_RETURN(b.frame.existence_probability,
                             json::GetNumber(f, "existence_probability", at));
    }
  }
  CURIO_ASSIGN_OR_RETURN(std::string presence, OptionalString(j, "presence", where, "visible"));
  auto pr = ParsePresence(presence);
  if (!pr)
    return InvalidData(fmt::format("unknown presence \"{}\"; expected visible, was-visible or "
                                   "removed",
                                   presence),
                       At(where, "presence"));
  b.presence = *pr;
  if (j.contains("content")) {
    CURIO_ASSIGN_OR_RETURN(b.content, ContentFromJson(j["content"], At(where, "content")));
  }
  CURIO_ASSIGN_OR_RETURN(b.referring_features, StringList(j, "referring_features", where));
  if (j.contains("feature_sources")) {
    const json::Json& fs = j["feature_sources"];
    Location at = At(where, "feature_sources");
    if (!fs.is_object()) return InvalidData("expected object", at);
    for (const auto& [f, ids] : fs.items()) {
      CURIO_ASSIGN_OR_RETURN(b.feature_sources[f], StringList(fs, f, at));
    }
  }
  if (j.contains("gains")) {
    const json::Json& g = j["gains"];
    Location at = At(where, "gains");
    if (!g.is_object()) return InvalidData("expected object", at);
    for (const auto& [concept_name, values] : g.items()) {
      CURIO_ASSIGN_OR_RETURN(b.gains[concept_name],
                             ParseDistribution(values, At(at, concept_name)));
    }
  }
  if (j.contains("features")) {
    const json::Json& fv = j["features"];
    Location at = At(where, "features");
    if (!fv.is_object()) return InvalidData("expected object", at);
    for (const auto& [name, vec] : fv.items()) {
      if (!vec.is_array()) return InvalidData("expected array of numbers", At(at, name));
      std::vector<double> xs;
      for (std::size_t i = 0; i < vec.size(); ++i) {
        if (!vec[i].is_number())
          return InvalidData(fmt::format("expected number, got {}", json::TypeName(vec[i])),
                             At(At(at, name), fmt::format("[{}]", i)));
        xs.push_back(vec[i].get<double>());
      }
      b.features[name] = std::move(xs);
    }
  }
  CURIO_ASSIGN_OR_RETURN(b.ancestors, StringList(j, "ancestors", where));
  CURIO_ASSIGN_OR_RETURN(b.offspring, StringList(j, "offspring", where));
  CURIO_RETURN_IF_ERROR(ValidateBelief(b, where));
  return b;
}

Status ValidateDistribution(const Distribution& d, const Location& where) {
  for (const auto& [v, p] : d) {
    if (!(p >= 0.0 && p <= 1.0))
      return InvalidData(fmt::format("probability of \"{}\" is {}; must be in [0, 1]", v, p),
                         where);
  }
  const double mass = Mass(d);
  if (mass > 1.0 + 1e-6)
    return InvalidData(fmt::format("probabilities sum to {:.6g}; must be <= 1", mass), where);
  return Status::Ok();
}

Status ValidateBelief(const Belief& b, const Location& where) {
  if (b.id.empty()) return InvalidData("belief id is empty", At(where, "id"));
  for (const auto& [f, d] : b.content) {
    CURIO_RETURN_IF_ERROR(ValidateDistribution(d, At(At(where, "content"), f)));
  }
  const double e = b.frame.existence_probability;
  if (!(e >= 0.0 && e <= 1.0))
    return InvalidData(fmt::format("existence probability {} must be in [0, 1]", e),
                       At(At(where, "frame"), "existence_probability"));
  if (!(b.frame.begin_s <= b.frame.end_s))
    return InvalidData(fmt::format("interval [{}, {}]: begin must be <= end", b.frame.begin_s,
                                   b.frame.end_s),
                       At(At(where, "frame"), "interval"));
  for (const auto& f : b.referring_features)
    if (!b.content.contains(f))
      return InvalidData(fmt::format("referring feature \"{}\" is not in content", f),
                         At(where, "referring_features"));
  return Status::Ok();
}

}  // namespace curio::belief
