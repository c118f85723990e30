// SPDX-License-Identifier: MIT
#include "curio/belief/reference.h"

#include <algorithm>

#include <fmt/format.h>

namespace curio::belief {

Scene SceneFromBeliefs(const BeliefStore& store,
                       const std::map<std::string, std::vector<std::string>>& features,
                       bool include_absent) {
  Scene scene;
  scene.features = features;
  for (const Belief* b : store.OfCategory(Category::kAssumed)) {
    if (b->type == kModelStatusType) continue;
    if (!include_absent && b->presence != Presence::kVisible) continue;
    SceneObject o;
    o.id = b->entity;
    for (const auto& [f, d] : b->content) {
      auto vocab = features.find(f);
      if (vocab == features.end()) continue;
      Distribution kept;
      for (const auto& [v, p] : d)
        if (std::find(vocab->second.begin(), vocab->second.end(), v) != vocab->second.end())
          kept[v] = p;
      if (!kept.empty()) o.posteriors[f] = std::move(kept);
    }
    scene.objects.push_back(std::move(o));
  }
  return scene;
}

Result<ReferringExpression> ExpressionFromAttributed(const Belief& attributed) {
  if (attributed.category != Category::kAttributed)
    return InvalidArgument(fmt::format("belief \"{}\" is {}, not attributed", attributed.id,
                                       CategoryName(attributed.category)));
  if (attributed.referring_features.empty())
    return InvalidArgument(
        fmt::format("attributed belief \"{}\" has no referring part", attributed.id));
  ReferringExpression e;
  for (const std::string& f : attributed.referring_features) {
    auto top = TopValue(attributed.content.at(f));
    if (!top) return InvalidArgument(fmt::format("referring feature \"{}\" of \"{}\" is empty", f,
                                                 attributed.id));
    e.constraints.push_back({f, top->first});
    e.text += fmt::format("{}{}={}", e.text.empty() ? "" : ",", f, top->first);
  }
  return e;
}

Result<BindingResult> ResolveReference(
    BeliefStore& store, const Binder& binder, const std::string& attributed_id,
    const std::map<std::string, std::vector<std::string>>& features) {
  const Belief* attributed = store.Find(attributed_id);
  if (attributed == nullptr)
    return NotFound(fmt::format("no attributed belief \"{}\"", attributed_id));
  CURIO_ASSIGN_OR_RETURN(ReferringExpression e, ExpressionFromAttributed(*attributed));
  const Scene scene = SceneFromBeliefs(store, features);
  CURIO_ASSIGN_OR_RETURN(BindingResult r, binder.Bind(scene, e));
  BindingRecord record;
  record.attributed = attributed_id;
  for (const Candidate& c : r.ranked) record.candidates.emplace_back(c.object, c.probability);
  record.referent = r.outcome == Outcome::kResolved ? r.referent : "";
  record.ambiguous = r.outcome == Outcome::kAmbiguous;
  CURIO_RETURN_IF_ERROR(store.Resolve(attributed_id, record));
  return r;
}

}  // namespace curio::belief
