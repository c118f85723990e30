// SPDX-License-Identifier: MIT
#include "curio/agent/agent.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "curio/core/log.h"
#include "curio/core/text.h"

namespace curio::agent {

Status AgentOptions::Validate() const {
  CURIO_RETURN_IF_ERROR(thresholds.Validate());
  CURIO_RETURN_IF_ERROR(motivation.Validate());
  CURIO_RETURN_IF_ERROR(planner.Validate());
  if (!(answer_timeout > 0.0))
    return InvalidArgument(
        fmt::format("AgentOptions::answer_timeout = {:g}; must be > 0", answer_timeout));
  if (action_retries < 0)
    return InvalidArgument(
        fmt::format("AgentOptions::action_retries = {}; must be >= 0", action_retries));
  return Status::Ok();
}

std::string AgentStats::Summary() const {
  std::string s = fmt::format(
      "{} cycles, {} robot actions ({} failed), {} plans ({} replans), {} tutor utterances "
      "({} not understood), {} frames ({} missing), {} skipped records, {} samples learned, "
      "{} unlearned",
      cycles,
      actions,
      failed_actions,
      plans,
      replans,
      utterances,
      not_understood,
      frames,
      frames_missing,
      bad_records,
      learned,
      unlearned);
  for (const auto& [m, n] : by_mechanism) s += fmt::format("\n  {:<16} {}", m, n);
  return s;
}

json::OrderedJson AgentStats::ToJson() const {
  json::OrderedJson j = {{"cycles", cycles},
                         {"actions", actions},
                         {"failed_actions", failed_actions},
                         {"plans", plans},
                         {"replans", replans},
                         {"utterances", utterances},
                         {"not_understood", not_understood},
                         {"frames", frames},
                         {"frames_missing", frames_missing},
                         {"bad_records", bad_records},
                         {"learned", learned},
                         {"unlearned", unlearned}};
  j["by_mechanism"] = json::OrderedJson::object();
  for (const auto& [m, n] : by_mechanism) j["by_mechanism"][m] = n;
  return j;
}

Result<Agent> Agent::Create(AgentOptions options,
                            std::unique_ptr<ConceptModels> models,
                            std::unique_ptr<Interpreter> interpreter) {
  options.motivation.autonomous_uncertainty = options.thresholds.autonomous_uncertainty;
  options.motivation.typicality = options.thresholds.typicality;
  CURIO_RETURN_IF_ERROR(options.Validate());
  if (models == nullptr) return InvalidArgument("Agent::Create: no concept models");
  if (interpreter == nullptr) return InvalidArgument("Agent::Create: no interpreter");
  CURIO_ASSIGN_OR_RETURN(Domain domain, GeorgeDomain());
  if (!options.ask_questions) {
    auto& acts = domain.actions;
    acts.erase(std::remove_if(acts.begin(),
                              acts.end(),
                              [](const ActionSchema& a) {
                                return a.name == "ask-open" || a.name == "ask-polar" ||
                                       a.name == "ask-for-object";
                              }),
               acts.end());
  }
  return Agent(std::move(options), std::move(domain), std::move(models), std::move(interpreter));
}

Agent::Agent(AgentOptions options,
             Domain domain,
             std::unique_ptr<ConceptModels> models,
             std::unique_ptr<Interpreter> interpreter)
    : options_(std::move(options)),
      domain_(std::move(domain)),
      models_(std::move(models)),
      interpreter_(std::move(interpreter)),
      motives_(options_.motivation) {}

// ---------------------------------------------------------------------------------------------
// Perception: percepts update the objects; a new object restarts the exploration of all views.
void Agent::Recognise(ObjectState& o) {
  for (const auto& [c, x] : o.features) {
    auto r = models_->Recognise(c, x);
    if (r.ok()) o.recognition[c] = *r;
  }
  const Thresholds& t = options_.thresholds;
  Corroborate(o, LearnedTypeProfiles(beliefs_.objects, t, o.id), t);
}

void Agent::Perceive(const Observation& obs) {
  beliefs_.now = obs.time;
  beliefs_.view = obs.view;
  if (obs.frame) ++stats_.frames;
  if (obs.frame_missing) ++stats_.frames_missing;
  if (!obs.percepts_given) return;
  for (auto& o : beliefs_.objects) o.visible = false;
  bool new_object = false;
  for (const Percept& p : obs.percepts) {
    ObjectState* o = beliefs_.FindObject(p.id);
    if (o == nullptr) {
      beliefs_.objects.push_back(ObjectState{});
      o = &beliefs_.objects.back();
      o->id = p.id;
      new_object = true;
    }
    o->visible = true;
    o->position = p.position;
    o->direction = p.direction;
    o->size = p.size;
    o->last_seen = obs.time;
    // Features from the fovea are kept; peripheral ones only until a foveated view exists.
    if (o->analysed && (p.foveated || o->features.empty())) {
      o->features = p.features;
      Recognise(*o);
    }
  }
  std::sort(beliefs_.objects.begin(),
            beliefs_.objects.end(),
            [](const ObjectState& a, const ObjectState& b) { return a.id < b.id; });
  if (new_object || !started_) {
    beliefs_.unviewed.clear();
    for (const auto& v : options_.views)
      if (std::hypot(v.pan - obs.view.pan, v.tilt - obs.view.tilt) > 0.2)
        beliefs_.unviewed.push_back(v);
  }
  if (new_object) beliefs_.last_activity = obs.time;
  started_ = true;
}

namespace {
// The type the robot believes an object has: the tutor's word, else the value it learned.
std::string KnownType(const ObjectState& o) {
  if (auto t = o.told.find("type"); t != o.told.end()) return t->second;
  if (!o.learned.contains("type")) return "";
  auto r = o.recognition.find("type");
  return r == o.recognition.end() ? "" : r->second.Top().first;
}
}  // namespace

Status Agent::RefreshTypeModels(World& world) {
  TypeModels* models = options_.motivation.max_type_views > 0 ? world.type_models() : nullptr;
  if (models == nullptr) return Status::Ok();
  for (auto& o : beliefs_.objects) {
    if (!o.visible || !o.analysed) continue;
    const std::string type = KnownType(o);
    if (type.empty()) {
      o.type_model.reset();
      continue;
    }
    CURIO_ASSIGN_OR_RETURN(o.type_model, models->Report(o.id, type));
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// The tutor's intentions become beliefs: told / rejected values, questions with candidates.
std::string Agent::FocusObject() const {
  if (!beliefs_.arm_resting && !beliefs_.pointed_at.empty()) return beliefs_.pointed_at;
  if (pending_question_ && !pending_question_->object.empty()) return pending_question_->object;
  const auto visible = beliefs_.Visible();
  // The object nearest the centre of the view.
  const ObjectState* best = nullptr;
  double best_d = 1e9;
  for (const ObjectState* o : visible) {
    const double d =
        std::hypot(o->direction.pan - beliefs_.view.pan, o->direction.tilt - beliefs_.view.tilt);
    if (d < best_d) {
      best_d = d;
      best = o;
    }
  }
  return best == nullptr ? "" : best->id;
}

std::vector<std::pair<std::string, double>> Agent::Resolve(
    const std::vector<std::pair<std::string, std::string>>& referring) const {
  // Reference resolution over the objects the robot believes are on the table (in view or seen
  // before: the tutor's questions are about the whole scene). An object's value of a concept is
  // the tutor's word when it gave one, else its recognised top value (unless the tutor denied it).
  // The candidates are the objects whose values match every constraint; their weights are the
  // product of the posteriors of the named values (a told value counts 1). When no object matches
  // (recognition wrong or too weak), every object with a product above 0.05 remains a candidate.
  auto value_of = [](const ObjectState& o, const std::string& c) -> std::string {
    auto told = o.told.find(c);
    if (told != o.told.end()) return told->second;
    auto rec = o.recognition.find(c);
    if (rec == o.recognition.end()) return "";
    auto [top, p] = rec->second.Top();
    auto rej = o.rejected.find(c);
    if (rej != o.rejected.end() && rej->second.contains(top)) return "";
    return rec->second.unknown > p ? "" : top;
  };
  auto weight = [](const ObjectState& o, const std::string& c, const std::string& v) {
    auto told = o.told.find(c);
    if (told != o.told.end()) return told->second == v ? 1.0 : 0.0;
    auto rec = o.recognition.find(c);
    return rec == o.recognition.end() ? 0.0 : rec->second.P(v);
  };
  std::vector<std::pair<std::string, double>> out;
  for (bool exact : {true, false}) {
    double total = 0.0;
    for (const auto& o : beliefs_.objects) {
      if (!o.analysed) continue;
      double p = 1.0;
      bool match = true;
      for (const auto& [c, v] : referring) {
        match = match && value_of(o, c) == v;
        p *= weight(o, c, v);
      }
      if (exact ? match : p > 0.05) {
        out.push_back({o.id, std::max(p, 1e-6)});
        total += out.back().second;
      }
    }
    for (auto& [id, p] : out) p /= total;
    if (!out.empty()) break;
  }
  std::stable_sort(
      out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return out;
}

void Agent::ApplyAct(const TutorAct& act, const TutorUtterance& u) {
  using K = TutorAct::Kind;
  auto teach = [&](const std::string& object,
                   const std::string& c,
                   const std::string& v,
                   bool solicited,
                   const std::string& rejected) {
    ObjectState* o = beliefs_.FindObject(object);
    if (o == nullptr || c.empty() || v.empty()) return;
    o->told[c] = v;
    if (!rejected.empty()) o->rejected[c].insert(rejected);
    beliefs_.common_ground.insert(c + "=" + v);
    if (!solicited) {
      o->learned.erase(c);  // learn again with the tutor's label
      beliefs_.teachings.push_back({object, c, v, false, rejected, u.time});
    }
  };
  const std::optional<RobotAction> pending = pending_question_;
  auto answered = [&]() {
    pending_question_.reset();
    beliefs_.awaiting.clear();
  };
  switch (act.kind) {
    case K::kTeach: {
      std::string object = FocusObject();
      if (!act.deictic) {
        auto cands = Resolve(act.referring);
        if (!cands.empty()) object = cands.front().first;
      }
      for (const auto& [c, v] : act.referring) beliefs_.common_ground.insert(c + "=" + v);
      teach(object, act.concept_name, act.value, false, "");
      if (pending && pending->object == object) answered();
      break;
    }
    case K::kAnswerOpen:
    case K::kCorrect: {
      if (!pending && act.kind == K::kCorrect && last_answer_ &&
          (act.concept_name.empty() || act.concept_name == last_answer_->concept_name)) {
        // "No. It is compact." after the robot's answer: the answer's object has the told value
        // and not the answered one; the robot relearns it (unlearning the wrong label).
        teach(last_answer_->object, last_answer_->concept_name, act.value, false,
              last_answer_->value);
        last_answer_.reset();
        break;
      }
      if (!pending) break;
      const std::string c = act.concept_name.empty() ? pending->concept_name : act.concept_name;
      std::string rejected;
      if (act.kind == K::kCorrect && pending->kind == ActionKind::kAskThisPolar)
        rejected = pending->value;
      teach(pending->object, c, act.value, true, rejected);
      answered();
      break;
    }
    case K::kAnswerPolar: {
      if (!pending) break;
      if (pending->kind == ActionKind::kAskThisPolar) {
        if (act.polarity) {
          teach(pending->object, pending->concept_name, pending->value, true, "");
        } else if (ObjectState* o = beliefs_.FindObject(pending->object)) {
          o->rejected[pending->concept_name].insert(pending->value);
        }
      } else if (pending->kind == ActionKind::kAskIfValue ||
                 pending->kind == ActionKind::kAskIfPoint) {
        for (auto& q : beliefs_.questions) {
          if (q.id != pending_tutor_question_) continue;
          if (act.polarity) {
            q.resolved = pending->object;
            if (pending->kind == ActionKind::kAskIfValue)
              beliefs_.common_ground.insert(pending->concept_name + "=" + pending->value);
            // The tutor's description holds for the referent it confirmed ("the orange object"
            // is this one): a value the robot believed otherwise is corrected and relearned,
            // which is how a wrong label (a noisy answer) is recovered from later.
            if (const ObjectState* o = beliefs_.FindObject(pending->object)) {
              for (const auto& [c, v] : q.referring) {
                std::string believed;
                if (auto t = o->told.find(c); t != o->told.end()) {
                  believed = t->second;
                } else if (auto r = o->recognition.find(c); r != o->recognition.end()) {
                  believed = r->second.Top().first;
                }
                if (!believed.empty() && believed != v) teach(o->id, c, v, false, believed);
              }
            }
          } else {
            q.excluded.insert(pending->object);
            // Every candidate denied: the referent is an object the robot misrecognised, so the
            // other objects on the table become the candidates.
            const bool all_denied = std::all_of(
                q.candidates.begin(), q.candidates.end(), [&](const auto& c) {
                  return q.excluded.contains(c.first);
                });
            if (all_denied) {
              for (const auto& o : beliefs_.objects)
                if (o.analysed && !q.excluded.contains(o.id) &&
                    std::none_of(q.candidates.begin(), q.candidates.end(),
                                 [&](const auto& c) { return c.first == o.id; }))
                  q.candidates.push_back({o.id, 0.0});
              // Denied everything on the table: one of the answers was wrong; start over.
              if (std::all_of(q.candidates.begin(), q.candidates.end(), [&](const auto& c) {
                    return q.excluded.contains(c.first);
                  }))
                q.excluded.clear();
            }
          }
        }
      }
      answered();
      break;
    }
    case K::kAskOpen:
    case K::kAskPolar: {
      TutorQuestion q;
      q.id = fmt::format("q{}", next_question_++);
      q.time = u.time;
      q.line = u.line;
      q.concept_name = act.concept_name;
      q.hypothesis = act.kind == K::kAskPolar ? act.value : "";
      q.referring = act.referring;
      for (const auto& [c, v] : act.referring) beliefs_.common_ground.insert(c + "=" + v);
      if (act.deictic || act.referring.empty()) {
        const std::string f = FocusObject();
        if (!f.empty()) q.candidates = {{f, 1.0}};
      } else {
        q.candidates = Resolve(act.referring);
      }
      if (q.candidates.empty()) {
        // Nothing matches what the robot believes: the referent is one of the objects in view.
        const auto visible = beliefs_.Visible();
        for (const ObjectState* o : visible)
          q.candidates.push_back({o->id, 1.0 / static_cast<double>(visible.size())});
      }
      if (q.candidates.empty()) break;  // nothing it could be about: cannot answer
      beliefs_.questions.push_back(std::move(q));
      if (pending) answered();  // the tutor moved on instead of answering
      break;
    }
    case K::kOther: break;
  }
}

void Agent::Hear(const TutorUtterance& u, const TraceSink& trace, const WarningSink& warn) {
  ++stats_.utterances;
  beliefs_.last_activity = u.time;
  TraceRecord r;
  r.kind = "tutor";
  r.time = beliefs_.now;
  r.line = u.line;
  r.text = u.text;
  if (trace) trace(r);
  auto acts = interpreter_->Interpret(u.text, pending_question_);
  if (!acts.ok()) {
    ++stats_.not_understood;
    if (warn) warn(acts.error().WithContext(fmt::format("tutor line {} \"{}\"", u.line, u.text)));
    return;
  }
  for (const TutorAct& a : *acts) ApplyAct(a, u);
}

// ---------------------------------------------------------------------------------------------
// Planning and execution.
Result<Plan> Agent::PlanFor(const Motive& m) {
  CURIO_ASSIGN_OR_RETURN(Problem p, BuildProblem(m, beliefs_, options_.thresholds));
  CURIO_ASSIGN_OR_RETURN(GroundTask task, Ground(domain_, p));
  ++stats_.plans;
  return FindPlan(task, options_.planner);
}

void Agent::ApplyEffects(const RobotAction& a, const Motive& m) {
  ObjectState* o = a.object.empty() ? nullptr : beliefs_.FindObject(a.object);
  switch (a.kind) {
    case ActionKind::kAttend:
      if (o != nullptr) {
        o->analysed = true;
        beliefs_.view = o->direction;
      }
      break;
    case ActionKind::kLookAround: {
      beliefs_.view = a.view;
      auto& u = beliefs_.unviewed;
      u.erase(std::remove_if(u.begin(),
                             u.end(),
                             [&](const ViewDirection& v) {
                               return std::hypot(v.pan - a.view.pan, v.tilt - a.view.tilt) < 0.2;
                             }),
              u.end());
      break;
    }
    case ActionKind::kPoint:
      beliefs_.arm_resting = false;
      beliefs_.pointed_at = a.object;
      break;
    case ActionKind::kRetractArm:
      beliefs_.arm_resting = true;
      beliefs_.pointed_at.clear();
      break;
    case ActionKind::kAskThisOpen:
    case ActionKind::kAskThisPolar:
    case ActionKind::kAskIfValue:
    case ActionKind::kAskIfPoint:
      pending_question_ = a;
      pending_motive_ = m.id;
      pending_tutor_question_ = m.question;
      beliefs_.awaiting = std::string(ActionName(a.kind));
      beliefs_.awaiting_since = beliefs_.now;
      break;
    case ActionKind::kUpdate:
      if (o != nullptr) {
        auto f = o->features.find(a.concept_name);
        if (f != o->features.end() && models_->Learn(a.concept_name, f->second, a.value).ok())
          ++stats_.learned;
        o->learned.insert(a.concept_name);
        o->labels[a.concept_name] = a.value;
        auto& t = beliefs_.teachings;
        t.erase(std::remove_if(t.begin(),
                               t.end(),
                               [&](const TeachingEvent& e) {
                                 return e.object == o->id && e.concept_name == a.concept_name;
                               }),
                t.end());
        beliefs_.models = models_->Introspect();
        for (auto& other : beliefs_.objects)
          if (other.analysed) Recognise(other);
      }
      break;
    case ActionKind::kUnlearn:
      if (o != nullptr) {
        auto f = o->features.find(a.concept_name);
        if (f != o->features.end() && models_->Unlearn(a.concept_name, f->second, a.value).ok())
          ++stats_.unlearned;
        o->unlearned.insert(a.concept_name + "=" + a.value);
        if (auto l = o->labels.find(a.concept_name); l != o->labels.end() && l->second == a.value)
          o->labels.erase(l);
      }
      break;
    case ActionKind::kAnswerValue: {
      last_answer_ = a;
      auto& qs = beliefs_.questions;
      qs.erase(
          std::remove_if(
              qs.begin(), qs.end(), [&](const TutorQuestion& q) { return q.id == m.question; }),
          qs.end());
      break;
    }
    case ActionKind::kAskForObject:
      // The tutor will put an object somewhere: every other view is worth a look again.
      beliefs_.last_request = beliefs_.now;
      beliefs_.unviewed.clear();
      for (const auto& v : options_.views)
        if (std::hypot(v.pan - beliefs_.view.pan, v.tilt - beliefs_.view.tilt) > 0.2)
          beliefs_.unviewed.push_back(v);
      break;
    case ActionKind::kAskToShow:
      if (o != nullptr) o->view_shown = true;
      break;
    case ActionKind::kLearnView:
      if (o != nullptr) o->view_shown = false;
      break;
    case ActionKind::kAcknowledge:
    case ActionKind::kSay: break;
  }
}

Status Agent::Act(World& world, const TraceSink& trace) {
  // Waiting for the tutor's answer: act again only when it came or the patience ran out.
  if (pending_question_) {
    if (beliefs_.now - beliefs_.awaiting_since < options_.answer_timeout) return Status::Ok();
    pending_question_.reset();
    beliefs_.awaiting.clear();
    motives_.Fail(pending_motive_, beliefs_.now);
    plan_.clear();
    plan_motive_ = 0;
  }
  auto cost = [this](const Motive& m) -> Result<double> {
    CURIO_ASSIGN_OR_RETURN(Plan p, PlanFor(m));
    return p.cost;
  };
  Motive* m = motives_.Select(cost, beliefs_.now);
  if (m == nullptr) return Status::Ok();
  // Continual planning: plan afresh from the current beliefs whenever the motive changed, the
  // remaining plan no longer applies, or the previous step changed what is believed.
  CURIO_ASSIGN_OR_RETURN(Problem p, BuildProblem(*m, beliefs_, options_.thresholds));
  CURIO_ASSIGN_OR_RETURN(GroundTask task, Ground(domain_, p));
  bool valid = plan_motive_ == m->id && !plan_.empty();
  if (valid) {
    auto final_state = Simulate(task, plan_);
    valid = final_state.ok();
    if (valid) {
      for (auto f : task.goal_pos)
        valid = valid && std::binary_search(final_state->begin(), final_state->end(), f);
    }
    if (!valid) ++stats_.replans;
  }
  if (!valid) {
    auto plan = FindPlan(task, options_.planner);
    ++stats_.plans;
    if (!plan.ok()) {
      motives_.Fail(m->id, beliefs_.now);
      plan_.clear();
      plan_motive_ = 0;
      return Status::Ok();
    }
    plan_ = plan->steps;
    plan_motive_ = m->id;
    action_failures_ = 0;
    if (!mechanism_of_.contains(m->id)) mechanism_of_[m->id] = PlanMechanism(*m, plan_);
    if (plan_.empty()) {
      motives_.Complete(m->id, beliefs_.now);
      plan_motive_ = 0;
      return Status::Ok();
    }
  }
  // Steps without a robot action (accepting the sole referent) take effect immediately.
  while (!plan_.empty()) {
    CURIO_ASSIGN_OR_RETURN(agent::Step step, StepFor(plan_.front(), beliefs_, options_.thresholds));
    if (step.has_action) break;
    const GroundAction& internal = plan_.front();
    if (internal.name == "accept-sole-candidate" && internal.args.size() == 2)
      for (auto& q : beliefs_.questions)
        if (q.id == m->question)
          for (const auto& cand : q.candidates)
            if (text::ToLower(cand.first) == internal.args[1]) q.resolved = cand.first;
    plan_.erase(plan_.begin());
  }
  if (plan_.empty()) {
    motives_.Complete(m->id, beliefs_.now);
    plan_motive_ = 0;
    return Status::Ok();
  }
  CURIO_ASSIGN_OR_RETURN(agent::Step step, StepFor(plan_.front(), beliefs_, options_.thresholds));
  // A learned view changes the type model: its completeness before and after go into the trace.
  double completeness_before = -1.0, completeness_after = -1.0;
  ObjectState* viewed = step.action.kind == ActionKind::kLearnView
                            ? beliefs_.FindObject(step.action.object)
                            : nullptr;
  if (viewed != nullptr && viewed->type_model)
    completeness_before = viewed->type_model->completeness;
  CURIO_ASSIGN_OR_RETURN(ActionResult result, world.Execute(step.action));
  if (viewed != nullptr && result.outcome == ActionOutcome::kSucceeded &&
      world.type_models() != nullptr) {
    CURIO_ASSIGN_OR_RETURN(viewed->type_model,
                           world.type_models()->Report(viewed->id, step.action.value));
    if (viewed->type_model) completeness_after = viewed->type_model->completeness;
  }
  const Mechanism mech = mechanism_of_[m->id];
  ++stats_.actions;
  ++stats_.by_mechanism[std::string(MechanismName(mech))];
  TraceRecord r;
  r.time = beliefs_.now;
  r.mechanism = std::string(MechanismName(mech));
  r.action = std::string(ActionName(step.action.kind));
  r.object = step.action.object;
  r.concept_name = step.action.concept_name;
  r.value = step.action.value;
  r.certainty = step.action.certainty;
  r.outcome = std::string(OutcomeName(result.outcome));
  r.motive = m->key;
  r.utterance = step.action.utterance;
  r.completeness_before = completeness_before;
  r.completeness_after = completeness_after;
  if (trace) trace(r);
  beliefs_.now = world.Now();
  beliefs_.last_activity = beliefs_.now;
  if (result.outcome != ActionOutcome::kSucceeded) {
    ++stats_.failed_actions;
    if (viewed != nullptr) {
      // A refused view (it could not be registered) is refused again if retried: the motive
      // fails at once and its next try asks to be shown a side again from the object's new pose.
      viewed->view_shown = false;
      motives_.Fail(m->id, beliefs_.now);
      plan_.clear();
      plan_motive_ = 0;
      return Status::Ok();
    }
    if (++action_failures_ > options_.action_retries) {
      motives_.Fail(m->id, beliefs_.now);
      plan_.clear();
      plan_motive_ = 0;
    }
    return Status::Ok();
  }
  action_failures_ = 0;
  ApplyEffects(step.action, *m);
  plan_.erase(plan_.begin());
  if (plan_.empty() && !pending_question_) {
    motives_.Complete(m->id, beliefs_.now);
    plan_motive_ = 0;
  }
  return Status::Ok();
}

Status Agent::Step(World& world, const TraceSink& trace, const WarningSink& warn) {
  if (world.Finished()) return FailedPrecondition("finished");
  ++stats_.cycles;
  Result<Observation> obs = world.Observe();
  if (!obs.ok()) {
    if (obs.error().code() == StatusCode::kFailedPrecondition && world.Finished())
      return FailedPrecondition("finished");
    if (obs.error().code() != StatusCode::kInvalidData) return obs.error();
    ++stats_.bad_records;  // a malformed record: skipped, the next call continues after it
    if (warn) warn(obs.error());
    return Status::Ok();
  }
  Perceive(*obs);
  for (const TutorUtterance& u : obs->utterances) Hear(u, trace, warn);
  if (beliefs_.models.empty()) beliefs_.models = models_->Introspect();
  CURIO_RETURN_IF_ERROR(RefreshTypeModels(world));
  motives_.Update(GenerateMotives(beliefs_, options_.motivation), beliefs_.now);
  return Act(world, trace);
}

Status Agent::Run(World& world,
                  const TraceSink& trace,
                  const WarningSink& warn,
                  std::int64_t max_cycles,
                  const ProgressFn& progress) {
  for (std::int64_t i = 0; i < max_cycles; ++i) {
    Status s = Step(world, trace, warn);
    if (s.code() == StatusCode::kFailedPrecondition && world.Finished()) return Status::Ok();
    CURIO_RETURN_IF_ERROR(s);
    if (progress && (i % 16) == 0 && !progress(static_cast<long>(beliefs_.now), 0, "world seconds"))
      return Cancelled("interrupted");
  }
  return Status::Ok();
}

json::OrderedJson Agent::Snapshot() const {
  json::OrderedJson j = json::OrderedJson::object();
  j["schema"] = "curio.agent.beliefs";
  j["schema_version"] = 1;
  j["time"] = std::round(beliefs_.now * 1000.0) / 1000.0;
  j["view"] = {beliefs_.view.pan, beliefs_.view.tilt};
  j["arm_resting"] = beliefs_.arm_resting;
  j["objects"] = json::OrderedJson::array();
  for (const auto& o : beliefs_.objects) {
    json::OrderedJson e = {{"id", o.id},
                           {"visible", o.visible},
                           {"analysed", o.analysed},
                           {"position", {o.position.x, o.position.y, o.position.z}}};
    e["recognition"] = json::OrderedJson::object();
    for (const auto& [c, r] : o.recognition) {
      json::OrderedJson rc = json::OrderedJson::object();
      for (const auto& [v, p] : r.ranked) rc[v] = p;
      e["recognition"][c] = {{"values", rc}, {"unknown", r.unknown}, {"gain", r.gain}};
    }
    e["told"] = o.told;
    e["learned"] = o.learned;
    if (o.type_model)
      e["type_model"] = {{"type", o.type_model->type},
                         {"views", o.type_model->views},
                         {"completeness", o.type_model->completeness},
                         {"gaps", o.type_model->gaps.size()},
                         {"best_expected_gain", o.type_model->best_expected_gain}};
    j["objects"].push_back(e);
  }
  j["questions"] = json::OrderedJson::array();
  for (const auto& q : beliefs_.questions)
    j["questions"].push_back({{"id", q.id}, {"concept", q.concept_name}, {"resolved", q.resolved}});
  j["common_ground"] = beliefs_.common_ground;
  j["motives"] = json::OrderedJson::array();
  for (const auto& m : motives_.motives())
    j["motives"].push_back({{"id", m.id},
                            {"key", m.key},
                            {"kind", std::string(MotiveKindName(m.kind))},
                            {"drive", std::string(DriveName(m.drive()))},
                            {"status", std::string(MotiveStatusName(m.status))},
                            {"gain", m.gain},
                            {"cost", m.cost},
                            {"tries", m.tries}});
  return j;
}

}  // namespace curio::agent
