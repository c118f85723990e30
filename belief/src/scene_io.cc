// SPDX-License-Identifier: MIT
#include "curio/belief/scene_io.h"

#include <fmt/format.h>

#include "curio/belief/json_util.h"
#include "curio/core/text.h"

namespace curio::belief {
namespace {

Status CheckSchema(const json::Json& j, const Location& where, std::string_view expected) {
  if (j.contains("schema")) {
    CURIO_ASSIGN_OR_RETURN(std::string schema, json::GetString(j, "schema", where));
    if (schema != expected)
      return InvalidData(fmt::format("schema \"{}\" is not \"{}\"", schema, expected),
                         At(where, "schema"));
  }
  if (j.contains("schema_version")) {
    CURIO_ASSIGN_OR_RETURN(std::int64_t v, json::GetInteger(j, "schema_version", where));
    if (v != 1)
      return Unsupported(fmt::format("schema_version {} is not supported (this build reads 1)", v),
                         At(where, "schema_version"));
  }
  return Status::Ok();
}

Result<Trapezoid> TrapezoidFromJson(const json::Json& j, const Location& where) {
  if (!j.is_array() || j.size() != 4)
    return InvalidData("expected [a, b, c, d] (a trapezoidal fuzzy set)", where);
  double x[4];
  for (std::size_t i = 0; i < 4; ++i) {
    if (!j[i].is_number())
      return InvalidData(fmt::format("expected number, got {}", json::TypeName(j[i])),
                         At(where, fmt::format("[{}]", i)));
    x[i] = j[i].get<double>();
  }
  auto t = Trapezoid::Make(x[0], x[1], x[2], x[3]);
  if (!t.ok()) return t.status().WithLocation(where);
  return *t;
}

json::OrderedJson TrapezoidJson(const Trapezoid& t) { return {t.a, t.b, t.c, t.d}; }

}  // namespace

Result<Scene> SceneFromJson(const json::Json& j, const std::string& file) {
  Location where{file, 0, 0, ""};
  if (!j.is_object())
    return InvalidData(fmt::format("expected a scene object, got {}", json::TypeName(j)), where);
  CURIO_RETURN_IF_ERROR(CheckSchema(j, where, "curio.scene"));
  Scene scene;
  CURIO_ASSIGN_OR_RETURN(const json::Json* features, json::Member(j, "features", where));
  if (!features->is_object())
    return InvalidData(fmt::format("expected object of feature -> [values], got {}",
                                   json::TypeName(*features)),
                       At(where, "features"));
  for (const auto& [f, values] : features->items()) {
    CURIO_ASSIGN_OR_RETURN(scene.features[f], StringList(*features, f, At(where, "features")));
    if (!values.is_array() || values.empty())
      return InvalidData("a feature needs a non-empty array of values",
                         At(At(where, "features"), f));
  }
  CURIO_ASSIGN_OR_RETURN(const json::Json* objects, json::Member(j, "objects", where));
  if (!objects->is_array())
    return InvalidData(fmt::format("expected array, got {}", json::TypeName(*objects)),
                       At(where, "objects"));
  for (std::size_t i = 0; i < objects->size(); ++i) {
    const json::Json& oj = (*objects)[i];
    Location at = At(where, fmt::format("objects[{}]", i));
    if (!oj.is_object())
      return InvalidData(fmt::format("expected object, got {}", json::TypeName(oj)), at);
    SceneObject o;
    CURIO_ASSIGN_OR_RETURN(o.id, json::GetString(oj, "id", at));
    CURIO_ASSIGN_OR_RETURN(const json::Json* post, json::Member(oj, "posteriors", at));
    CURIO_ASSIGN_OR_RETURN(o.posteriors, ContentFromJson(*post, At(at, "posteriors")));
    if (oj.contains("measurements")) {
      const json::Json& m = oj["measurements"];
      if (!m.is_object()) return InvalidData("expected object", At(at, "measurements"));
      for (const auto& [f, t] : m.items()) {
        CURIO_ASSIGN_OR_RETURN(o.measurements[f],
                               TrapezoidFromJson(t, At(At(at, "measurements"), f)));
      }
    }
    scene.objects.push_back(std::move(o));
  }
  if (j.contains("symbols")) {
    const json::Json& s = j["symbols"];
    if (!s.is_object()) return InvalidData("expected object", At(where, "symbols"));
    for (const auto& [f, sets] : s.items()) {
      if (!sets.is_object()) return InvalidData("expected object", At(At(where, "symbols"), f));
      for (const auto& [v, t] : sets.items()) {
        CURIO_ASSIGN_OR_RETURN(scene.symbols[f][v],
                               TrapezoidFromJson(t, At(At(At(where, "symbols"), f), v)));
      }
    }
  }
  for (const SceneObject& o : scene.objects)
    for (const auto& [f, t] : o.measurements)
      if (!scene.features.contains(f))
        return InvalidData(fmt::format("measurement of unknown feature \"{}\"", f),
                           At(At(where, "objects"), o.id));
  CURIO_RETURN_IF_ERROR(ValidateScene(scene, where));
  return scene;
}

Result<ReferringExpression> ExpressionFromJson(const json::Json& j, const Scene& scene,
                                               const std::string& file) {
  Location where{file, 0, 0, ""};
  if (!j.is_object())
    return InvalidData(fmt::format("expected an expression object, got {}", json::TypeName(j)),
                       where);
  CURIO_RETURN_IF_ERROR(CheckSchema(j, where, "curio.expression"));
  ReferringExpression e;
  CURIO_ASSIGN_OR_RETURN(e.text, OptionalString(j, "text", where, ""));
  CURIO_ASSIGN_OR_RETURN(const json::Json* cs, json::Member(j, "constraints", where));
  if (!cs->is_array())
    return InvalidData(fmt::format("expected array, got {}", json::TypeName(*cs)),
                       At(where, "constraints"));
  for (std::size_t i = 0; i < cs->size(); ++i) {
    Location at = At(where, fmt::format("constraints[{}]", i));
    const json::Json& cj = (*cs)[i];
    if (!cj.is_object())
      return InvalidData(fmt::format("expected object, got {}", json::TypeName(cj)), at);
    Constraint c;
    CURIO_ASSIGN_OR_RETURN(c.feature, json::GetString(cj, "feature", at));
    CURIO_ASSIGN_OR_RETURN(c.value, json::GetString(cj, "value", at));
    e.constraints.push_back(std::move(c));
  }
  CURIO_RETURN_IF_ERROR(ValidateExpression(scene, e, where));
  return e;
}

Result<ReferringExpression> ExpressionFromText(std::string_view spec, const Scene& scene) {
  ReferringExpression e;
  e.text = std::string(spec);
  for (std::string_view part : text::Split(spec, ',')) {
    part = text::Trim(part);
    if (part.empty()) continue;
    auto eq = part.find('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == part.size())
      return InvalidArgument(
          fmt::format("--ref \"{}\": expected feature=value[,feature=value...]", text::Printable(spec)));
    e.constraints.push_back({std::string(text::Trim(part.substr(0, eq))),
                             std::string(text::Trim(part.substr(eq + 1)))});
  }
  Status s = ValidateExpression(scene, e, {"--ref", 0, 0, ""});
  if (!s.ok()) return Status(StatusCode::kInvalidArgument, s.message(), s.location());
  return e;
}

json::OrderedJson ToJson(const Scene& scene) {
  json::OrderedJson j;
  j["schema"] = "curio.scene";
  j["schema_version"] = 1;
  j["features"] = scene.features;
  json::OrderedJson objs = json::OrderedJson::array();
  for (const SceneObject& o : scene.objects) {
    json::OrderedJson oj;
    oj["id"] = o.id;
    oj["posteriors"] = o.posteriors;
    if (!o.measurements.empty()) {
      json::OrderedJson m = json::OrderedJson::object();
      for (const auto& [f, t] : o.measurements) m[f] = TrapezoidJson(t);
      oj["measurements"] = m;
    }
    objs.push_back(oj);
  }
  j["objects"] = objs;
  if (!scene.symbols.empty()) {
    json::OrderedJson s = json::OrderedJson::object();
    for (const auto& [f, sets] : scene.symbols)
      for (const auto& [v, t] : sets) s[f][v] = TrapezoidJson(t);
    j["symbols"] = s;
  }
  return j;
}

json::OrderedJson ToJson(const BindingResult& r) {
  json::OrderedJson j;
  j["binder"] = r.summary.binder;
  j["inference"] = r.summary.inference;
  if (r.summary.samples > 0) j["samples"] = r.summary.samples;
  j["outcome"] = std::string(OutcomeName(r.outcome));
  j["referent"] = r.referent;
  j["ambiguous_candidates"] = r.ambiguous_candidates;
  json::OrderedJson cands = json::OrderedJson::array();
  for (const Candidate& c : r.ranked)
    cands.push_back({{"object", c.object}, {"probability", c.probability}, {"score", c.score}});
  j["candidates"] = cands;
  return j;
}

}  // namespace curio::belief
