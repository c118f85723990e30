// SPDX-License-Identifier: MIT
#include "curio/agent/trace.h"

#include <fmt/format.h>

#include <cmath>

#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/core/json_text.h"

namespace curio::agent {

std::string TraceLine(const TraceRecord& r) {
  json::OrderedJson j = json::OrderedJson::object();
  // Millisecond precision, formatted once: the same double always prints the same way.
  j["t"] = std::round(r.time * 1000.0) / 1000.0;
  j["kind"] = r.kind;
  if (r.kind == "tutor") {
    if (r.line != 0) j["line"] = r.line;
    j["text"] = r.text;
    return json::Dump(j);
  }
  if (!r.mechanism.empty()) j["mechanism"] = r.mechanism;
  j["action"] = r.action;
  json::OrderedJson args = json::OrderedJson::object();
  if (!r.object.empty()) args["object"] = r.object;
  if (!r.concept_name.empty()) args["concept"] = r.concept_name;
  if (!r.value.empty()) args["value"] = r.value;
  if (!r.certainty.empty()) args["certainty"] = r.certainty;
  // Rounded like the times, so the line does not depend on the last bits of the model's sums.
  if (r.completeness_before >= 0.0)
    args["completeness_before"] = std::round(r.completeness_before * 1e4) / 1e4;
  if (r.completeness_after >= 0.0)
    args["completeness_after"] = std::round(r.completeness_after * 1e4) / 1e4;
  j["args"] = args;
  j["outcome"] = r.outcome;
  if (!r.motive.empty()) j["motive"] = r.motive;
  if (!r.utterance.empty()) j["utterance"] = r.utterance;
  return json::Dump(j);
}

namespace {
Status OptionalString(const json::Json& obj,
                      std::string_view key,
                      const Location& where,
                      std::string& out) {
  if (!obj.contains(key)) return Status::Ok();
  CURIO_ASSIGN_OR_RETURN(out, json::GetString(obj, key, where));
  return Status::Ok();
}
}  // namespace

Result<std::vector<TraceRecord>> ParseTrace(std::string_view text, const std::string& file) {
  std::vector<TraceRecord> out;
  Status st = json::ForEachLine(text, file, [&](const json::Json& j, int line) -> Status {
    const Location where{file, line, 0, ""};
    if (!j.is_object()) return InvalidData("expected a JSON object per line", where);
    TraceRecord r;
    CURIO_ASSIGN_OR_RETURN(r.time, json::GetNumber(j, "t", where));
    if (!std::isfinite(r.time) || r.time < 0.0)
      return InvalidData("time must be a finite number >= 0", Location{file, line, 0, "t"});
    CURIO_ASSIGN_OR_RETURN(r.kind, json::GetString(j, "kind", where));
    if (r.kind == "tutor") {
      if (j.contains("line")) {
        CURIO_ASSIGN_OR_RETURN(r.line, json::GetInteger(j, "line", where));
      }
      CURIO_RETURN_IF_ERROR(OptionalString(j, "text", where, r.text));
    } else if (r.kind == "robot") {
      CURIO_ASSIGN_OR_RETURN(r.action, json::GetString(j, "action", where));
      if (!ParseActionKind(r.action).ok())
        return InvalidData("unknown robot action \"" + r.action + "\"",
                           Location{file, line, 0, "action"});
      CURIO_ASSIGN_OR_RETURN(r.outcome, json::GetString(j, "outcome", where));
      if (r.outcome != "succeeded" && r.outcome != "failed" && r.outcome != "not_reported")
        return InvalidData(
            "outcome must be succeeded, failed or not_reported, got \"" + r.outcome + "\"",
            Location{file, line, 0, "outcome"});
      CURIO_RETURN_IF_ERROR(OptionalString(j, "mechanism", where, r.mechanism));
      CURIO_RETURN_IF_ERROR(OptionalString(j, "motive", where, r.motive));
      CURIO_RETURN_IF_ERROR(OptionalString(j, "utterance", where, r.utterance));
      if (j.contains("args")) {
        const json::Json& a = j["args"];
        const Location aw{file, line, 0, "args"};
        if (!a.is_object()) return InvalidData("expected an object", aw);
        CURIO_RETURN_IF_ERROR(OptionalString(a, "object", aw, r.object));
        CURIO_RETURN_IF_ERROR(OptionalString(a, "concept", aw, r.concept_name));
        CURIO_RETURN_IF_ERROR(OptionalString(a, "value", aw, r.value));
        CURIO_RETURN_IF_ERROR(OptionalString(a, "certainty", aw, r.certainty));
        for (auto [key, field] : {std::pair{"completeness_before", &r.completeness_before},
                                  std::pair{"completeness_after", &r.completeness_after}}) {
          if (!a.contains(key)) continue;
          CURIO_ASSIGN_OR_RETURN(*field, json::GetNumber(a, key, aw));
          if (!(*field >= 0.0 && *field <= 1.0))
            return InvalidData(fmt::format("{} must be in [0, 1], got {:g}", key, *field),
                               Location{file, line, 0, std::string("args.") + key});
        }
      }
    } else {
      return InvalidData("kind must be \"robot\" or \"tutor\", got \"" + r.kind + "\"",
                         Location{file, line, 0, "kind"});
    }
    if (!out.empty() && r.time < out.back().time)
      return InvalidData(
          fmt::format("time {:g} is before the previous record's {:g}", r.time, out.back().time),
          Location{file, line, 0, "t"});
    out.push_back(std::move(r));
    return Status::Ok();
  });
  if (!st.ok()) return st;
  return out;
}

Result<std::vector<TraceRecord>> ReadTrace(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParseTrace(text, path);
}

}  // namespace curio::agent
