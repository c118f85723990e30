// SPDX-License-Identifier: MIT
#include "curio/agent/motivation.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

namespace curio::agent {
namespace {
constexpr std::array<std::pair<Mechanism, std::string_view>, 11> kMechanisms{{
    {Mechanism::kAttention, "attention"},
    {Mechanism::kTutorDriven, "tutor_driven"},
    {Mechanism::kAutonomous, "autonomous"},
    {Mechanism::kTutorAssisted, "tutor_assisted"},
    {Mechanism::kExploration, "exploration"},
    {Mechanism::kNonSituated, "non_situated"},
    {Mechanism::kAnswer, "answer"},
    {Mechanism::kAnswerVerbal, "answer_verbal"},
    {Mechanism::kAnswerPointing, "answer_pointing"},
    {Mechanism::kNone, "none"},
    {Mechanism::kViewCompletion, "view_completion"},
}};

bool IsOpen(MotiveStatus s) {
  return s != MotiveStatus::kCompleted && s != MotiveStatus::kImpossible;
}

Motive Make(MotiveKind kind, std::string key, double gain) {
  Motive m;
  m.kind = kind;
  m.key = std::move(key);
  m.gain = gain;
  return m;
}
}  // namespace

std::string_view MechanismName(Mechanism m) {
  for (const auto& [k, n] : kMechanisms)
    if (k == m) return n;
  return "none";
}

Result<Mechanism> ParseMechanism(std::string_view name) {
  for (const auto& [k, n] : kMechanisms)
    if (n == name) return k;
  return InvalidData("unknown mechanism \"" + std::string(name) + "\"");
}

std::string_view DriveName(Drive d) {
  switch (d) {
    case Drive::kInteraction: return "interaction";
    case Drive::kExtrospection: return "extrospection";
    case Drive::kIntrospection: return "introspection";
  }
  return "unknown";
}

std::string_view MotiveKindName(MotiveKind k) {
  switch (k) {
    case MotiveKind::kAnswerQuestion: return "answer_question";
    case MotiveKind::kTutorDrivenLearning: return "tutor_driven_learning";
    case MotiveKind::kAnalyseProtoObject: return "analyse_proto_object";
    case MotiveKind::kLearnObjectFeature: return "learn_object_feature";
    case MotiveKind::kExploreScene: return "explore_scene";
    case MotiveKind::kNonSituatedLearning: return "non_situated_learning";
    case MotiveKind::kCompleteTypeModel: return "complete_type_model";
  }
  return "unknown";
}

// Table 1: interaction drive = answering tutor's requests, situated tutor-driven learning;
// extrospection = attention, autonomous / tutor-assisted learning, exploration; introspection =
// non-situated tutor-assisted learning. Completing a type model is situated learning about an
// object in view, so it is extrospection too.
Drive DriveOf(MotiveKind k) {
  switch (k) {
    case MotiveKind::kAnswerQuestion:
    case MotiveKind::kTutorDrivenLearning: return Drive::kInteraction;
    case MotiveKind::kAnalyseProtoObject:
    case MotiveKind::kLearnObjectFeature:
    case MotiveKind::kExploreScene:
    case MotiveKind::kCompleteTypeModel: return Drive::kExtrospection;
    case MotiveKind::kNonSituatedLearning: return Drive::kIntrospection;
  }
  return Drive::kIntrospection;
}

std::string_view MotiveStatusName(MotiveStatus s) {
  switch (s) {
    case MotiveStatus::kUnsurfaced: return "unsurfaced";
    case MotiveStatus::kSurfaced: return "surfaced";
    case MotiveStatus::kPossible: return "possible";
    case MotiveStatus::kImpossible: return "impossible";
    case MotiveStatus::kActive: return "active";
    case MotiveStatus::kCompleted: return "completed";
  }
  return "unknown";
}

Status MotivationOptions::Validate() const {
  if (!(exploration_window >= 0.0) || !std::isfinite(exploration_window))
    return InvalidArgument(fmt::format("MotivationOptions::exploration_window = {:g}; must be >= 0",
                                       exploration_window));
  if (!(ask_uncertainty >= 0.0 && ask_uncertainty <= 1.0) ||
      !(autonomous_uncertainty >= 0.0 && autonomous_uncertainty <= 1.0))
    return InvalidArgument(fmt::format(
        "MotivationOptions::ask_uncertainty = {:g}, autonomous_uncertainty = {:g}; must be in [0, 1]",
        ask_uncertainty, autonomous_uncertainty));
  if (!(typicality >= 0.0 && typicality <= 1.0))
    return InvalidArgument(
        fmt::format("MotivationOptions::typicality = {:g}; must be in [0, 1]", typicality));
  if (!(request_cooldown >= 0.0))
    return InvalidArgument(fmt::format(
        "MotivationOptions::request_cooldown = {:g}; must be >= 0", request_cooldown));
  if (!(learn_min_gain >= 0.0))
    return InvalidArgument(
        fmt::format("MotivationOptions::learn_min_gain = {:g}; must be >= 0", learn_min_gain));
  if (max_tries < 1)
    return InvalidArgument(
        fmt::format("MotivationOptions::max_tries = {}; must be >= 1", max_tries));
  if (!(interaction_gain > 0.0))
    return InvalidArgument(
        fmt::format("MotivationOptions::interaction_gain = {:g}; must be > 0", interaction_gain));
  if (max_type_views < 0)
    return InvalidArgument(
        fmt::format("MotivationOptions::max_type_views = {}; must be >= 0", max_type_views));
  if (!(view_min_gain >= 0.0 && view_min_gain <= 1.0))
    return InvalidArgument(
        fmt::format("MotivationOptions::view_min_gain = {:g}; must be in [0, 1]", view_min_gain));
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
std::vector<Motive> GenerateAnswerMotives(const AgentBeliefs& b, const MotivationOptions& o) {
  std::vector<Motive> out;
  for (const auto& q : b.questions) {
    Motive m = Make(MotiveKind::kAnswerQuestion, "answer:" + q.id, o.interaction_gain);
    m.question = q.id;
    m.concept_name = q.concept_name;
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<Motive> GenerateTutorDrivenMotives(const AgentBeliefs& b, const MotivationOptions& o) {
  std::vector<Motive> out;
  std::set<std::string> seen;
  for (const auto& t : b.teachings) {
    if (t.solicited) continue;  // answers continue the tutor-assisted motive that asked
    const std::string key = "teach:" + t.object + ":" + t.concept_name;
    if (!seen.insert(key).second) continue;
    if (b.FindObject(t.object) == nullptr) continue;
    Motive m = Make(MotiveKind::kTutorDrivenLearning, key, o.interaction_gain);
    m.object = t.object;
    m.concept_name = t.concept_name;
    m.value = t.value;
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<Motive> GenerateAttentionMotives(const AgentBeliefs& b, const MotivationOptions&) {
  std::vector<Motive> out;
  for (const ObjectState* obj : b.Visible()) {
    if (obj->analysed) continue;
    // Gain: prefer the proto-object nearest to the current view direction.
    const double d = std::hypot(obj->direction.pan - b.view.pan, obj->direction.tilt - b.view.tilt);
    Motive m = Make(MotiveKind::kAnalyseProtoObject, "attend:" + obj->id, 1.0 / (1.0 + d));
    m.object = obj->id;
    out.push_back(std::move(m));
  }
  return out;
}

namespace {
// George's 'self_verified' rule (executeOperatorIKDEClsfr.m autonomous_update): ask when the
// normalised uncertainty is above ask_uncertainty *or "unknown" wins*. A new type is recognised
// as unknown with P = 0.99, a low uncertainty: without the second condition it fell in the
// no-question band and was never named (seed 1, 10 runs: 5 such objects). A novel percept
// (policy.h Novel: far outside its top value's spread) is asked about for the same reason.
bool QuestionWorthy(const Recognition& r, const MotivationOptions& o) {
  return r.uncertainty > o.ask_uncertainty || r.ranked.empty() || r.unknown > r.Top().second ||
         Novel(r, o.typicality);
}
}  // namespace

std::vector<Motive> GenerateLearningMotives(const AgentBeliefs& b, const MotivationOptions& o) {
  std::vector<Motive> out;
  std::set<std::string> taught;
  for (const auto& t : b.teachings)
    if (!t.solicited) taught.insert(t.object + ":" + t.concept_name);
  for (const ObjectState* obj : b.Visible()) {
    if (!obj->analysed) continue;
    auto open = [&](const std::string& c) {
      return !obj->learned.contains(c) && obj->features.contains(c) &&
             !taught.contains(obj->id + ":" + c);  // else the tutor-driven motive handles it
    };
    // The largest gain of another concept with a question-worthy gap (uncertainty above
    // ask_uncertainty, not corroborated); -1 when none.
    auto gap_gain = [&](const std::string& except) {
      double g = -1.0;
      for (const std::string& c : Concepts()) {
        auto rec = obj->recognition.find(c);
        if (c == except || !open(c) || rec == obj->recognition.end()) continue;
        if (QuestionWorthy(rec->second, o) && !rec->second.corroborated)
          g = std::max(g, rec->second.gain);
      }
      return g;
    };
    for (const std::string& c : Concepts()) {
      if (!open(c)) continue;
      auto rec = obj->recognition.find(c);
      double gain = rec == obj->recognition.end() ? 1.0 : rec->second.gain;
      // A type whose answer may corroborate the gaps of the other concepts (policy.h
      // Corroborate) is asked first: its gain includes theirs.
      const bool settles = rec != obj->recognition.end() && rec->second.settles &&
                           gap_gain(c) >= 0.0;
      if (settles) gain = std::max(gain, gap_gain(c));
      if (gain < o.learn_min_gain) continue;
      if (rec != obj->recognition.end() && !QuestionWorthy(rec->second, o) &&
          rec->second.uncertainty > o.autonomous_uncertainty && !rec->second.corroborated &&
          !settles)
        continue;  // no gap worth a question, not certain enough to learn alone
      Motive m = Make(MotiveKind::kLearnObjectFeature, "learn:" + obj->id + ":" + c, gain);
      m.object = obj->id;
      m.concept_name = c;
      out.push_back(std::move(m));
    }
  }
  return out;
}

std::vector<Motive> GenerateExplorationMotives(const AgentBeliefs& b, const MotivationOptions& o) {
  std::vector<Motive> out;
  if (b.unviewed.empty() || !b.awaiting.empty()) return out;
  if (b.now - b.last_activity < o.exploration_window) return out;
  out.push_back(Make(MotiveKind::kExploreScene, "explore", 1.0));
  return out;
}

std::vector<Motive> GenerateNonSituatedMotives(const AgentBeliefs& b, const MotivationOptions& o) {
  std::vector<Motive> out;
  if (!b.unviewed.empty() || !b.awaiting.empty() || b.models.empty()) return out;
  if (b.now - b.last_activity < o.exploration_window) return out;
  if (b.now - b.last_request < o.request_cooldown) return out;
  const ModelStatus* weakest = nullptr;
  for (const auto& m : b.models)
    if (weakest == nullptr || m.gain > weakest->gain) weakest = &m;
  Motive m = Make(MotiveKind::kNonSituatedLearning, "show", weakest->gain);
  m.concept_name = weakest->concept_name;
  m.value = weakest->value;
  out.push_back(std::move(m));
  return out;
}

std::vector<Motive> GenerateTypeModelMotives(const AgentBeliefs& b, const MotivationOptions& o) {
  std::vector<Motive> out;
  if (o.max_type_views <= 0) return out;
  for (const ObjectState* obj : b.Visible()) {
    if (!obj->analysed || !obj->type_model) continue;
    const TypeModelReport& r = *obj->type_model;
    if (r.views >= o.max_type_views || r.best_expected_gain < o.view_min_gain) continue;
    Motive m = Make(MotiveKind::kCompleteTypeModel,
                    fmt::format("view:{}:{}", obj->id, r.views),
                    r.best_expected_gain);
    m.object = obj->id;
    m.concept_name = "type";
    m.value = r.type;
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<Motive> GenerateMotives(const AgentBeliefs& b, const MotivationOptions& o) {
  std::vector<Motive> all;
  for (auto* gen : {&GenerateAnswerMotives,
                    &GenerateTutorDrivenMotives,
                    &GenerateAttentionMotives,
                    &GenerateLearningMotives,
                    &GenerateTypeModelMotives,
                    &GenerateExplorationMotives,
                    &GenerateNonSituatedMotives}) {
    auto part = (*gen)(b, o);
    for (auto& m : part) all.push_back(std::move(m));
  }
  return all;
}

// ---------------------------------------------------------------------------------------------
void MotiveManager::Update(const std::vector<Motive>& generated, double now) {
  std::set<std::string> keys;
  for (const Motive& g : generated) {
    keys.insert(g.key);
    Motive* existing = nullptr;
    bool blocked = false;
    for (auto& m : motives_) {
      if (m.key != g.key) continue;
      if (IsOpen(m.status)) existing = &m;
      if (m.status == MotiveStatus::kImpossible) blocked = true;
    }
    if (existing != nullptr) {
      existing->gain = g.gain;
      existing->value = g.value;
      existing->updated = now;
      continue;
    }
    if (blocked) continue;  // gave up on this goal; the generator must change its key to retry
    Motive m = g;
    m.id = next_id_++;
    m.status = MotiveStatus::kUnsurfaced;
    m.created = now;
    m.updated = now;
    motives_.push_back(std::move(m));
  }
  for (auto& m : motives_) {
    if (!IsOpen(m.status) || m.status == MotiveStatus::kActive) continue;
    if (!keys.contains(m.key)) {
      m.status = MotiveStatus::kCompleted;
      m.updated = now;
    }
  }
}

void MotiveManager::Filter() {
  int top = 3;
  for (const auto& m : motives_)
    if (IsOpen(m.status)) top = std::min(top, static_cast<int>(m.drive()));
  for (auto& m : motives_) {
    if (!IsOpen(m.status) || m.status == MotiveStatus::kActive) continue;
    const bool pass = static_cast<int>(m.drive()) == top;
    if (!pass) {
      m.status = MotiveStatus::kUnsurfaced;
    } else if (m.status == MotiveStatus::kUnsurfaced) {
      m.status = MotiveStatus::kSurfaced;
    }
  }
}

Motive* MotiveManager::Select(const std::function<Result<double>(const Motive&)>& plan_cost,
                              double now) {
  Filter();
  int top = 3;
  for (const auto& m : motives_)
    if (IsOpen(m.status)) top = std::min(top, static_cast<int>(m.drive()));
  if (Motive* active = Active()) {
    if (static_cast<int>(active->drive()) <= top) return active;  // same drive: others queue
    active->status = MotiveStatus::kSurfaced;                     // suspended by a higher drive
    active->updated = now;
    if (static_cast<int>(active->drive()) != top) active->status = MotiveStatus::kUnsurfaced;
  }
  Motive* best = nullptr;
  for (auto& m : motives_) {
    if (m.status != MotiveStatus::kSurfaced && m.status != MotiveStatus::kPossible) continue;
    if (static_cast<int>(m.drive()) != top) continue;
    Result<double> cost = plan_cost(m);
    m.updated = now;
    if (!cost.ok()) {
      m.status = MotiveStatus::kImpossible;
      continue;
    }
    m.status = MotiveStatus::kPossible;
    m.cost = *cost;
    if (m.drive() == Drive::kInteraction) {
      m.rank = -m.created;  // first come, first served
    } else {
      m.rank = m.gain / std::max(m.cost, 1e-9);
    }
    if (best == nullptr || m.rank > best->rank ||
        (m.rank == best->rank &&
         (m.created < best->created || (m.created == best->created && m.id < best->id))))
      best = &m;
  }
  if (best != nullptr) {
    best->status = MotiveStatus::kActive;
    best->updated = now;
  }
  return best;
}

void MotiveManager::Complete(std::uint64_t id, double now) {
  if (Motive* m = Find(id)) {
    m->status = MotiveStatus::kCompleted;
    m->updated = now;
  }
}

void MotiveManager::Fail(std::uint64_t id, double now) {
  if (Motive* m = Find(id)) {
    ++m->tries;
    m->updated = now;
    m->status =
        m->tries >= options_.max_tries ? MotiveStatus::kImpossible : MotiveStatus::kSurfaced;
  }
}

Motive* MotiveManager::Active() {
  for (auto& m : motives_)
    if (m.status == MotiveStatus::kActive) return &m;
  return nullptr;
}

Motive* MotiveManager::Find(std::uint64_t id) {
  for (auto& m : motives_)
    if (m.id == id) return &m;
  return nullptr;
}

std::size_t MotiveManager::Count(MotiveStatus s) const {
  return static_cast<std::size_t>(std::count_if(
      motives_.begin(), motives_.end(), [s](const Motive& m) { return m.status == s; }));
}

}  // namespace curio::agent
