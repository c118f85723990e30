// SPDX-License-Identifier: MIT
#include "curio/belief/store.h"

#include <algorithm>
#include <set>

#include <fmt/format.h>

#include "curio/belief/json_util.h"

namespace curio::belief {
namespace {

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

void AddUnique(std::vector<std::string>& v, const std::string& x) {
  if (!Contains(v, x)) v.push_back(x);
}

bool Propagates(const Belief& b) { return b.type != kModelStatusType; }

}  // namespace

std::string_view ChangeKindName(ChangeKind k) {
  switch (k) {
    case ChangeKind::kAdded: return "added";
    case ChangeKind::kUpdated: return "updated";
    case ChangeKind::kDeleted: return "deleted";
  }
  return "?";
}

bool EventFilter::Matches(const ChangeEvent& e) const {
  return (!category || *category == e.category) && (!type || *type == e.type);
}

Status StoreOptions::Validate() const {
  CURIO_RETURN_IF_ERROR(fusion.Validate());
  if (robot.empty()) return InvalidArgument("StoreOptions::robot is empty; must name the robot");
  return Status::Ok();
}

BeliefStore::BeliefStore(StoreOptions options) : options_(std::move(options)) {
  CURIO_CHECK(options_.Validate().ok()) << options_.Validate().ToString();
}

Result<BeliefStore> BeliefStore::Create(StoreOptions options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  return BeliefStore(std::move(options));
}

std::string BeliefStore::NextId(Category c) {
  for (;;) {
    std::string id = fmt::format("{}-{}", CategoryName(c), ++counters_[c]);
    if (!beliefs_.contains(id)) return id;
  }
}

void BeliefStore::Emit(ChangeKind kind, const Belief& b) {
  ChangeEvent e{kind, b.id, b.category, b.type, ++sequence_};
  ++notifying_;
  // Copy: a listener may unsubscribe while we iterate.
  auto listeners = listeners_;
  for (const auto& [id, fl] : listeners)
    if (fl.first.Matches(e)) fl.second(e, *this);
  --notifying_;
}

void BeliefStore::Link(const std::string& ancestor, const std::string& offspring) {
  auto a = beliefs_.find(ancestor);
  auto o = beliefs_.find(offspring);
  if (a != beliefs_.end()) AddUnique(a->second.offspring, offspring);
  if (o != beliefs_.end()) AddUnique(o->second.ancestors, ancestor);
}

Status BeliefStore::Insert(Belief belief, ChangeKind kind) {
  if (notifying_ > 0)
    return FailedPrecondition("a belief store listener may not modify the store");
  CURIO_RETURN_IF_ERROR(ValidateBelief(belief, {"", 0, 0, belief.id}));
  const std::string id = belief.id;
  beliefs_[id] = std::move(belief);
  Emit(kind, beliefs_[id]);
  if (options_.propagate) CURIO_RETURN_IF_ERROR(PropagateFrom(beliefs_[id]));
  return Status::Ok();
}

Result<std::string> BeliefStore::Add(Belief belief) {
  if (notifying_ > 0)
    return FailedPrecondition("a belief store listener may not modify the store");
  if (belief.id.empty()) belief.id = NextId(belief.category);
  if (beliefs_.contains(belief.id))
    return InvalidArgument(fmt::format("belief \"{}\" already exists; use Update", belief.id));
  if (belief.entity.empty() && belief.category == Category::kPrivate) belief.entity = belief.id;
  const std::string id = belief.id;
  CURIO_RETURN_IF_ERROR(Insert(std::move(belief), ChangeKind::kAdded));
  return id;
}

Status BeliefStore::Update(Belief belief) {
  auto it = beliefs_.find(belief.id);
  if (it == beliefs_.end()) return NotFound(fmt::format("no belief \"{}\" to update", belief.id));
  if (it->second.category != belief.category)
    return InvalidArgument(fmt::format("belief \"{}\" is {}; an update may not change it to {}",
                                       belief.id, CategoryName(it->second.category),
                                       CategoryName(belief.category)));
  if (belief.entity.empty() && belief.category == Category::kPrivate) belief.entity = belief.id;
  // History is provenance: an update keeps the links the store made.
  for (const std::string& a : it->second.ancestors) AddUnique(belief.ancestors, a);
  for (const std::string& o : it->second.offspring) AddUnique(belief.offspring, o);
  return Insert(std::move(belief), ChangeKind::kUpdated);
}

Status BeliefStore::Delete(const std::string& id) {
  if (notifying_ > 0)
    return FailedPrecondition("a belief store listener may not modify the store");
  auto it = beliefs_.find(id);
  if (it == beliefs_.end()) return NotFound(fmt::format("no belief \"{}\" to delete", id));
  Belief gone = std::move(it->second);
  beliefs_.erase(it);
  Emit(ChangeKind::kDeleted, gone);
  if (!options_.propagate || !Propagates(gone)) return Status::Ok();
  // Derived beliefs whose every ancestor is gone go as well (private -> assumed, attributed ->
  // verified); merged beliefs are recomputed from what is left.
  if (gone.category == Category::kPrivate || gone.category == Category::kAttributed) {
    for (const std::string& child : gone.offspring) {
      auto c = beliefs_.find(child);
      if (c == beliefs_.end() || c->second.category == Category::kMerged) continue;
      bool orphan = std::none_of(c->second.ancestors.begin(), c->second.ancestors.end(),
                                 [&](const std::string& a) { return beliefs_.contains(a); });
      if (orphan) CURIO_RETURN_IF_ERROR(Delete(child));
    }
  }
  if (gone.category != Category::kMerged && !gone.entity.empty()) return Remerge(gone.entity);
  return Status::Ok();
}

Status BeliefStore::MarkLeftScene(const std::string& entity, double time_s, bool removed) {
  std::vector<Belief> todo;
  for (const auto& [id, b] : beliefs_)
    if (b.entity == entity) todo.push_back(b);
  if (todo.empty()) return NotFound(fmt::format("no beliefs about entity \"{}\"", entity));
  const Presence p = removed ? Presence::kRemoved : Presence::kWasVisible;
  for (Belief& b : todo) {
    // Private beliefs propagate to their assumed and merged offspring; the rest are updated
    // directly (derived ones may already carry the new presence).
    const Belief& now = beliefs_.at(b.id);
    if (now.presence == p && now.frame.end_s >= time_s) continue;
    b = now;
    b.presence = p;
    b.frame.end_s = std::max(b.frame.end_s, time_s);
    CURIO_RETURN_IF_ERROR(Update(std::move(b)));
  }
  return Status::Ok();
}

Status BeliefStore::Resolve(const std::string& attributed_id, const BindingRecord& binding) {
  auto it = beliefs_.find(attributed_id);
  if (it == beliefs_.end())
    return NotFound(fmt::format("no attributed belief \"{}\" to resolve", attributed_id));
  if (it->second.category != Category::kAttributed)
    return InvalidArgument(fmt::format("belief \"{}\" is {}, not attributed", attributed_id,
                                       CategoryName(it->second.category)));
  BindingRecord record = binding;
  record.attributed = attributed_id;
  auto r = std::find_if(bindings_.begin(), bindings_.end(),
                        [&](const BindingRecord& x) { return x.attributed == attributed_id; });
  if (r == bindings_.end()) {
    bindings_.push_back(record);
  } else {
    *r = record;
  }
  if (record.referent.empty()) return Status::Ok();
  Belief b = it->second;
  b.entity = record.referent;
  return Update(std::move(b));
}

Status BeliefStore::PropagateFrom(const Belief& b) {
  if (!Propagates(b)) return Status::Ok();
  switch (b.category) {
    case Category::kPrivate: return DeriveAssumed(b);
    case Category::kAttributed:
      if (b.entity.empty()) return Status::Ok();
      return DeriveVerified(b);
    case Category::kAssumed:
    case Category::kVerified:
      if (b.entity.empty()) return Status::Ok();
      return Remerge(b.entity);
    case Category::kMerged: return Status::Ok();
  }
  return Status::Ok();
}

Status BeliefStore::DeriveAssumed(const Belief& priv) {
  Belief a;
  const Belief* existing = nullptr;
  for (const std::string& child : priv.offspring) {
    auto c = beliefs_.find(child);
    if (c != beliefs_.end() && c->second.category == Category::kAssumed) existing = &c->second;
  }
  a.id = existing != nullptr ? existing->id : NextId(Category::kAssumed);
  a.entity = priv.entity;
  a.type = priv.type;
  a.category = Category::kAssumed;
  a.status = priv.status;
  a.frame = priv.frame;
  a.presence = priv.presence;
  a.content = options_.mapping.Translate(priv.content);
  if (existing != nullptr) {
    a.ancestors = existing->ancestors;
    a.offspring = existing->offspring;
  }
  AddUnique(a.ancestors, priv.id);
  const ChangeKind kind = existing != nullptr ? ChangeKind::kUpdated : ChangeKind::kAdded;
  const std::string id = a.id;
  CURIO_RETURN_IF_ERROR(Insert(std::move(a), kind));  // propagates on to the merged belief.
  Link(priv.id, id);
  return Status::Ok();
}

Status BeliefStore::DeriveVerified(const Belief& attributed) {
  const Belief* existing = nullptr;
  for (const std::string& child : attributed.offspring) {
    auto c = beliefs_.find(child);
    if (c != beliefs_.end() && c->second.category == Category::kVerified) existing = &c->second;
  }
  Belief v;
  v.id = existing != nullptr ? existing->id : NextId(Category::kVerified);
  v.entity = attributed.entity;
  v.type = attributed.type;
  v.category = Category::kVerified;
  v.status.holder = Holder::kShared;
  v.status.agent = options_.robot;
  std::set<std::string> ground{options_.robot};
  ground.insert(attributed.status.attributed_to.begin(), attributed.status.attributed_to.end());
  v.status.common_ground.assign(ground.begin(), ground.end());
  v.frame = attributed.frame;
  v.presence = attributed.presence;
  for (const std::string& f : attributed.referring_features)
    v.content[f] = attributed.content.at(f);
  if (existing != nullptr) {
    v.ancestors = existing->ancestors;
    v.offspring = existing->offspring;
    // A re-resolution to another entity leaves the old entity's merged belief to be recomputed.
    if (existing->entity != v.entity && !existing->entity.empty()) {
      const std::string old = existing->entity;
      const std::string id = v.id;
      AddUnique(v.ancestors, attributed.id);
      CURIO_RETURN_IF_ERROR(Insert(std::move(v), ChangeKind::kUpdated));
      Link(attributed.id, id);
      return Remerge(old);
    }
  }
  AddUnique(v.ancestors, attributed.id);
  const ChangeKind kind = existing != nullptr ? ChangeKind::kUpdated : ChangeKind::kAdded;
  const std::string id = v.id;
  CURIO_RETURN_IF_ERROR(Insert(std::move(v), kind));
  Link(attributed.id, id);
  return Status::Ok();
}

Status BeliefStore::Remerge(const std::string& entity) {
  const Belief* assumed = Get(entity, Category::kAssumed);
  std::vector<const Belief*> verified;
  for (const auto& [id, b] : beliefs_)
    if (b.entity == entity && b.category == Category::kVerified) verified.push_back(&b);
  const Belief* existing = Get(entity, Category::kMerged);
  if (assumed == nullptr && verified.empty()) {
    if (existing != nullptr) return Delete(existing->id);
    return Status::Ok();
  }
  CURIO_ASSIGN_OR_RETURN(Belief m, Merge(options_.fusion, assumed, verified));
  std::vector<std::string> sources = m.ancestors;
  if (existing != nullptr) {
    m.id = existing->id;
    m.offspring = existing->offspring;
    if (m == *existing) return Status::Ok();  // nothing changed: no event.
  } else {
    m.id = NextId(Category::kMerged);
  }
  const ChangeKind kind = existing != nullptr ? ChangeKind::kUpdated : ChangeKind::kAdded;
  const std::string id = m.id;
  CURIO_RETURN_IF_ERROR(Insert(std::move(m), kind));
  for (const std::string& s : sources) Link(s, id);
  return Status::Ok();
}

const Belief* BeliefStore::Find(const std::string& id) const {
  auto it = beliefs_.find(id);
  return it == beliefs_.end() ? nullptr : &it->second;
}

std::vector<const Belief*> BeliefStore::All() const {
  std::vector<const Belief*> out;
  for (const auto& [id, b] : beliefs_) out.push_back(&b);
  return out;
}

std::vector<const Belief*> BeliefStore::OfCategory(Category c) const {
  std::vector<const Belief*> out;
  for (const auto& [id, b] : beliefs_)
    if (b.category == c) out.push_back(&b);
  return out;
}

std::vector<const Belief*> BeliefStore::AboutEntity(const std::string& entity) const {
  std::vector<const Belief*> out;
  for (const auto& [id, b] : beliefs_)
    if (b.entity == entity) out.push_back(&b);
  return out;
}

const Belief* BeliefStore::Get(const std::string& entity, Category c) const {
  for (const auto& [id, b] : beliefs_)
    if (b.entity == entity && b.category == c) return &b;
  return nullptr;
}

BeliefStore::SubscriptionId BeliefStore::Subscribe(EventFilter filter, Listener listener) {
  const SubscriptionId id = next_subscription_++;
  listeners_.push_back({id, {std::move(filter), std::move(listener)}});
  return id;
}

void BeliefStore::Unsubscribe(SubscriptionId id) {
  std::erase_if(listeners_, [id](const auto& l) { return l.first == id; });
}

json::OrderedJson BeliefStore::Snapshot() const {
  json::OrderedJson j;
  j["schema"] = "curio.beliefs";
  j["schema_version"] = 1;
  json::OrderedJson beliefs = json::OrderedJson::array();
  for (const auto& [id, b] : beliefs_) beliefs.push_back(ToJson(b));
  j["beliefs"] = beliefs;
  json::OrderedJson bindings = json::OrderedJson::array();
  for (const BindingRecord& r : bindings_) {
    json::OrderedJson rj;
    rj["attributed"] = r.attributed;
    json::OrderedJson cands = json::OrderedJson::array();
    for (const auto& [e, p] : r.candidates) cands.push_back({{"entity", e}, {"probability", p}});
    rj["candidates"] = cands;
    rj["referent"] = r.referent;
    rj["ambiguous"] = r.ambiguous;
    bindings.push_back(rj);
  }
  j["bindings"] = bindings;
  return j;
}

Result<BeliefStore> BeliefStore::FromSnapshot(const json::Json& j, const std::string& file,
                                              StoreOptions options) {
  Location where{file, 0, 0, ""};
  if (!j.is_object())
    return InvalidData(fmt::format("expected a belief snapshot object, got {}", json::TypeName(j)),
                       where);
  CURIO_ASSIGN_OR_RETURN(std::string schema, json::GetString(j, "schema", where));
  if (schema != "curio.beliefs")
    return InvalidData(fmt::format("schema \"{}\" is not \"curio.beliefs\"", schema),
                       At(where, "schema"));
  CURIO_ASSIGN_OR_RETURN(std::int64_t version, json::GetInteger(j, "schema_version", where));
  if (version != 1)
    return Unsupported(fmt::format("schema_version {} is not supported (this build reads 1)",
                                   version),
                       At(where, "schema_version"));
  CURIO_RETURN_IF_ERROR(options.Validate());
  options.propagate = false;
  BeliefStore store(std::move(options));
  CURIO_ASSIGN_OR_RETURN(const json::Json* beliefs, json::Member(j, "beliefs", where));
  if (!beliefs->is_array()) return InvalidData("expected array", At(where, "beliefs"));
  for (std::size_t i = 0; i < beliefs->size(); ++i) {
    Location at = At(where, fmt::format("beliefs[{}]", i));
    CURIO_ASSIGN_OR_RETURN(Belief b, BeliefFromJson((*beliefs)[i], at));
    if (store.beliefs_.contains(b.id))
      return InvalidData(fmt::format("duplicate belief id \"{}\"", b.id), At(at, "id"));
    store.beliefs_[b.id] = std::move(b);
  }
  for (const auto& [id, b] : store.beliefs_)
    for (const auto& list : {b.ancestors, b.offspring})
      for (const std::string& other : list)
        if (!store.beliefs_.contains(other))
          return InvalidData(fmt::format("belief \"{}\" links to unknown belief \"{}\"", id, other),
                             At(where, "beliefs"));
  if (j.contains("bindings")) {
    const json::Json& bs = j["bindings"];
    if (!bs.is_array()) return InvalidData("expected array", At(where, "bindings"));
    for (std::size_t i = 0; i < bs.size(); ++i) {
      Location at = At(where, fmt::format("bindings[{}]", i));
      const json::Json& bj = bs[i];
      if (!bj.is_object()) return InvalidData("expected object", at);
      BindingRecord r;
      CURIO_ASSIGN_OR_RETURN(r.attributed, json::GetString(bj, "attributed", at));
      if (!store.beliefs_.contains(r.attributed))
        return InvalidData(fmt::format("unknown attributed belief \"{}\"", r.attributed),
                           At(at, "attributed"));
      CURIO_ASSIGN_OR_RETURN(r.referent, OptionalString(bj, "referent", at, ""));
      if (bj.contains("ambiguous")) {
        CURIO_ASSIGN_OR_RETURN(r.ambiguous, json::GetBool(bj, "ambiguous", at));
      }
      if (bj.contains("candidates")) {
        const json::Json& cs = bj["candidates"];
        if (!cs.is_array()) return InvalidData("expected array", At(at, "candidates"));
        for (std::size_t k = 0; k < cs.size(); ++k) {
          Location ck = At(at, fmt::format("candidates[{}]", k));
          if (!cs[k].is_object()) return InvalidData("expected object", ck);
          CURIO_ASSIGN_OR_RETURN(std::string e, json::GetString(cs[k], "entity", ck));
          CURIO_ASSIGN_OR_RETURN(double p, json::GetNumber(cs[k], "probability", ck));
          r.candidates.emplace_back(e, p);
        }
      }
      store.bindings_.push_back(std::move(r));
    }
  }
  return store;
}

}  // namespace curio::belief
