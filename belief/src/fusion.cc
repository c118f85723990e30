// SPDX-License-Identifier: MIT
#include "curio/belief/fusion.h"

#include <algorithm>
#include <set>

#include <fmt/format.h>

#include "curio/belief/json_util.h"

namespace curio::belief {

Content SymbolMapping::Translate(const Content& modal) const {
  Content out;
  for (const auto& [mf, dist] : modal) {
    if (std::find(private_only.begin(), private_only.end(), mf) != private_only.end()) continue;
    auto fit = features.find(mf);
    const std::string af = fit == features.end() ? mf : fit->second;
    if (af.empty()) continue;
    Distribution mapped;
    double kept = 0.0;
    for (const auto& [mv, p] : dist) {
      auto vit = values.find({af, mv});
      const std::string av = vit == values.end() ? mv : vit->second;
      if (av.empty()) continue;
      mapped[av] += p;
      kept += p;
    }
    if (mapped.empty() || kept <= 0.0) continue;
    const double scale = Mass(dist) / kept;  // dropped symbols' mass goes to the rest.
    for (auto& [v, p] : mapped) p = std::min(1.0, p * scale);
    out[af] = std::move(mapped);
  }
  return out;
}

Result<SymbolMapping> SymbolMappingFromJson(const json::Json& j, const Location& where) {
  if (!j.is_object())
    return InvalidData(fmt::format("expected mapping object, got {}", json::TypeName(j)), where);
  SymbolMapping m;
  if (j.contains("features")) {
    const json::Json& f = j["features"];
    if (!f.is_object()) return InvalidData("expected object", At(where, "features"));
    for (const auto& item : f.items()) {
      const std::string& k = item.key();
      CURIO_ASSIGN_OR_RETURN(m.features[k], json::GetString(f, k, At(where, "features")));
    }
  }
  if (j.contains("values")) {
    const json::Json& vs = j["values"];
    Location at = At(where, "values");
    if (!vs.is_object()) return InvalidData("expected object", at);
    for (const auto& [feature, table] : vs.items()) {
      if (!table.is_object()) return InvalidData("expected object", At(at, feature));
      for (const auto& item : table.items()) {
        const std::string& mv = item.key();
        CURIO_ASSIGN_OR_RETURN(std::string value, json::GetString(table, mv, At(at, feature)));
        m.values[std::make_pair(feature, mv)] = value;
      }
    }
  }
  CURIO_ASSIGN_OR_RETURN(m.private_only, StringList(j, "private_only", where));
  return m;
}

json::OrderedJson ToJson(const SymbolMapping& m) {
  json::OrderedJson j;
  j["features"] = m.features;
  json::OrderedJson values = json::OrderedJson::object();
  for (const auto& [key, av] : m.values) values[key.first][key.second] = av;
  j["values"] = values;
  j["private_only"] = m.private_only;
  return j;
}

std::string_view FusionPolicyName(FusionPolicy p) {
  return p == FusionPolicy::kTrustTutor ? "trust-tutor" : "probabilistic";
}

Status FusionOptions::Validate() const {
  if (!(tutor_reliability > 0.0 && tutor_reliability <= 1.0))
    return InvalidArgument(fmt::format(
        "FusionOptions::tutor_reliability = {}; must be in (0, 1]", tutor_reliability));
  return Status::Ok();
}

Distribution FuseFeature(const FusionOptions& options, const Distribution& assumed,
                         const Distribution& verified) {
  if (options.policy == FusionPolicy::kTrustTutor) return verified;
  std::set<std::string> support;
  for (const auto& [v, p] : assumed) support.insert(v);
  for (const auto& [v, p] : verified) support.insert(v);
  const double r = options.tutor_reliability;
  const double floor = (1.0 - r) / static_cast<double>(support.size());
  // A value absent from the robot's distribution keeps a small share of the unassigned mass, so
  // a tutor naming a value the robot has never seen is not zeroed out.
  const double unassigned = std::max(0.0, 1.0 - Mass(assumed));
  const double robot_floor =
      std::max(unassigned / static_cast<double>(support.size()), 1e-6);
  Distribution out;
  double z = 0.0;
  for (const auto& v : support) {
    auto a = assumed.find(v);
    auto t = verified.find(v);
    const double pa = a == assumed.end() ? robot_floor : std::max(a->second, 1e-12);
    const double pt = r * (t == verified.end() ? 0.0 : t->second) + floor;
    out[v] = pa * pt;
    z += out[v];
  }
  for (auto& [v, p] : out) p /= z;
  return out;
}

Result<Belief> Merge(const FusionOptions& options, const Belief* assumed,
                     const std::vector<const Belief*>& verified_beliefs) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  if (assumed == nullptr && verified_beliefs.empty())
    return InvalidArgument("Merge needs an assumed or a verified belief");
  Belief m;
  m.category = Category::kMerged;
  const Belief& base = assumed != nullptr ? *assumed : *verified_beliefs.front();
  m.entity = base.entity;
  m.type = base.type;
  m.frame = base.frame;
  m.presence = base.presence;
  // Shared once the tutor's verified information is in; until then the robot's own view.
  m.status.holder = verified_beliefs.empty() ? Holder::kPrivate : Holder::kShared;
  m.status.agent = base.status.agent;
  std::set<std::string> ground;
  if (assumed != nullptr) ground.insert(assumed->status.agent);
  for (const Belief* v : verified_beliefs)
    ground.insert(v->status.common_ground.begin(), v->status.common_ground.end());
  if (!verified_beliefs.empty()) m.status.common_ground.assign(ground.begin(), ground.end());
  if (assumed != nullptr) {
    for (const auto& [f, d] : assumed->content) {
      m.content[f] = d;
      m.feature_sources[f].push_back(assumed->id);
    }
    m.ancestors.push_back(assumed->id);
  }
  for (const Belief* verified : verified_beliefs) {
    for (const auto& [f, d] : verified->content) {
      auto it = m.content.find(f);
      m.content[f] = it == m.content.end() ? d : FuseFeature(options, it->second, d);
      m.feature_sources[f].push_back(verified->id);
    }
    m.ancestors.push_back(verified->id);
  }
  return m;
}

}  // namespace curio::belief
