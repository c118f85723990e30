// SPDX-License-Identifier: MIT
#include "curio/agent/george.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

namespace curio::agent {

extern const char* const kGeorgeDomainText;  // george_domain.cc, generated from the data file

std::string_view GeorgeDomainText() { return kGeorgeDomainText; }

Result<Domain> GeorgeDomain() { return ParseDomain(GeorgeDomainText(), "george.domain"); }

double LearnCost(const std::string& concept_name) { return concept_name == "type" ? 5.0 : 10.0; }

namespace {

// PDDL names are lower-case atoms without spaces: values such as "milk box" become "milk_box".
std::string Sym(const std::string& s) {
  std::string out;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    out.push_back(c == ' ' ? '_' : static_cast<char>(std::tolower(u)));
  }
  return out;
}

std::string Unsym(const std::string& s) {
  std::string out = s;
  std::replace(out.begin(), out.end(), '_', ' ');
  return out;
}

class ProblemBuilder {
 public:
  explicit ProblemBuilder(Problem& p) : p_(p) {}
  void Object(const std::string& name, const std::string& type) {
    if (names_.insert(name).second) p_.objects.push_back({name, type});
  }
  void Fact(std::string pred, std::vector<std::string> args) {
    GroundAtom a{std::move(pred), std::move(args)};
    if (facts_.insert(a.ToString()).second) p_.init.push_back(std::move(a));
  }
  void Goal(std::string pred, std::vector<std::string> args) {
    p_.goal_positive.push_back({std::move(pred), std::move(args)});
  }

 private:
  Problem& p_;
  std::set<std::string> names_;
  std::set<std::string> facts_;
};

void AddConcepts(ProblemBuilder& pb, Problem& p) {
  for (const std::string& c : Concepts()) {
    pb.Object(c, "concept");
    p.function_values["(learn-cost " + c + ")"] = LearnCost(c);
  }
}

void AddArm(ProblemBuilder& pb, const AgentBeliefs& b) {
  if (b.arm_resting) {
    pb.Fact("arm-resting", {});
  } else if (!b.pointed_at.empty() && b.FindObject(b.pointed_at) != nullptr) {
    pb.Object(Sym(b.pointed_at), "thing");
    pb.Fact("pointed-at", {Sym(b.pointed_at)});
  } else {
    pb.Fact("arm-resting", {});  // nothing known to point at: treat the arm as free
  }
}

// Recognition facts of one object for one concept (thresholds compiled into booleans).
void AddRecognition(ProblemBuilder& pb,
                    const ObjectState& o,
                    const std::string& c,
                    const Thresholds& t,
                    bool learning) {
  const std::string os = Sym(o.id);
  auto told = o.told.find(c);
  auto rec = o.recognition.find(c);
  const auto rejected_it = o.rejected.find(c);
  auto is_rejected = [&](const std::string& v) {
    return rejected_it != o.rejected.end() && rejected_it->second.contains(v);
  };
  if (told != o.told.end()) {
    pb.Object(Sym(told->second), "value");
    pb.Fact("certain-value", {os, c, Sym(told->second)});
    if (learning) pb.Fact("label-known", {os, c});
    return;
  }
  if (rec == o.recognition.end() || rec->second.ranked.empty()) {
    pb.Fact("unknown-value", {os, c});
    return;
  }
  auto [top, p] = rec->second.Top();
  if (is_rejected(top) || rec->second.unknown > p) {
    pb.Fact("unknown-value", {os, c});
    return;
  }
  pb.Object(Sym(top), "value");
  switch (AnswerCertainty(t, c, p)) {
    case Certainty::kCertain: pb.Fact("certain-value", {os, c, Sym(top)}); break;
    case Certainty::kBelief: pb.Fact("believed-value", {os, c, Sym(top)}); break;
    case Certainty::kUnknown: pb.Fact("unknown-value", {os, c}); break;
  }
  if (learning) {
    if (p >= t.Polar(c)) pb.Fact("polar-allowed", {os, c, Sym(top)});
    // A one-value model never labels alone, nor a one-sample value model unless another
    // concept corroborates it (policy.h AutonomousOk, Corroborate).
    if (AutonomousOk(rec->second, c, t)) pb.Fact("autonomous-ok", {os, c, Sym(top)});
  }
}

}  // namespace

Result<Problem> BuildProblem(const Motive& motive, const AgentBeliefs& b, const Thresholds& t) {
  Problem p;
  p.name = Sym(motive.key);
  ProblemBuilder pb(p);
  AddConcepts(pb, p);
  AddArm(pb, b);
  switch (motive.kind) {
    case MotiveKind::kAnalyseProtoObject: {
      const ObjectState* o = b.FindObject(motive.object);
      if (o == nullptr) return InvalidArgument("motive " + motive.key + ": unknown object");
      pb.Object(Sym(o->id), "thing");
      pb.Fact("proto-object", {Sym(o->id)});
      if (o->analysed) pb.Fact("analysed", {Sym(o->id)});
      pb.Goal("analysed", {Sym(o->id)});
      break;
    }
    case MotiveKind::kLearnObjectFeature:
    case MotiveKind::kTutorDrivenLearning: {
      const ObjectState* o = b.FindObject(motive.object);
      if (o == nullptr) return InvalidArgument("motive " + motive.key + ": unknown object");
      const std::string os = Sym(o->id);
      const std::string& c = motive.concept_name;
      pb.Object(os, "thing");
      if (o->analysed) pb.Fact("analysed", {os});
      // "This object" is unambiguous when it is the only object in view.
      const auto visible = b.Visible();
      if (visible.size() == 1 && visible.front()->id == o->id) pb.Fact("in-focus", {os});
      if (!b.arm_resting && b.pointed_at == o->id) pb.Fact("in-focus", {os});
      AddRecognition(pb, *o, c, t, /*learning=*/true);
      if (o->learned.contains(c)) pb.Fact("learned", {os, c});  // e.g. only the unlearning is left
      if (motive.kind == MotiveKind::kTutorDrivenLearning && !motive.value.empty()) {
        pb.Object(Sym(motive.value), "value");
        pb.Fact("label-known", {os, c});
      }
      auto rej = o->rejected.find(c);
      if (rej != o->rejected.end()) {
        for (const auto& v : rej->second) {
          if (o->unlearned.contains(c + "=" + v)) continue;
          pb.Object(Sym(v), "value");
          pb.Fact("rejected", {os, c, Sym(v)});
          pb.Goal("unlearned", {os, c, Sym(v)});
        }
      }
      pb.Goal("learned", {os, c});
      pb.Goal("arm-resting", {});
      break;
    }
    case MotiveKind::kAnswerQuestion: {
      const TutorQuestion* q = nullptr;
      for (const auto& qq : b.questions)
        if (qq.id == motive.question) q = &qq;
      if (q == nullptr) return InvalidArgument("motive " + motive.key + ": unknown question");
      const std::string qs = Sym(q->id);
      pb.Object(qs, "question");
      pb.Fact("asked-concept", {qs, q->concept_name});
      std::vector<const ObjectState*> candidates;
      for (const auto& [id, prob] : q->candidates) {
        if (q->excluded.contains(id)) continue;
        const ObjectState* o = b.FindObject(id);
        if (o == nullptr) continue;
        candidates.push_back(o);
      }
      // A description must single the object out among everything on the table (the tutor
      // hears it, not the robot's candidate list) and add to what the tutor said.
      std::vector<const ObjectState*> on_table;
      for (const auto& o : b.objects)
        if (o.analysed) on_table.push_back(&o);
      for (const ObjectState* o : candidates) {
        const std::string os = Sym(o->id);
        pb.Object(os, "thing");
        pb.Fact("candidate", {qs, os});
        if (o->analysed) pb.Fact("analysed", {os});
        AddRecognition(pb, *o, q->concept_name, t, /*learning=*/false);
        for (const Description& d :
             UniqueDescriptions(*o, on_table, q->concept_name, b.common_ground, t)) {
          if (std::any_of(q->referring.begin(), q->referring.end(), [&](const auto& r) {
                return r.first == d.concept_name;
              }))
            continue;
          pb.Object(Sym(d.value), "value");
          pb.Fact("describable", {os, d.concept_name, Sym(d.value)});
        }
      }
      if (!q->resolved.empty() && b.FindObject(q->resolved) != nullptr) {
        pb.Object(Sym(q->resolved), "thing");
        AddRecognition(pb, *b.FindObject(q->resolved), q->concept_name, t, false);
        pb.Fact("resolved", {qs, Sym(q->resolved)});
      } else if (candidates.size() == 1 && q->excluded.empty()) {
        // The only referent from the start is accepted; one left after the tutor denied the
        // others is verified too (a "no" may be wrong, and the tutor should see what is meant).
        pb.Fact("sole-candidate", {qs, Sym(candidates.front()->id)});
      }
      pb.Goal("answered", {qs});
      pb.Goal("arm-resting", {});
      break;
    }
    case MotiveKind::kExploreScene: {
      for (std::size_t i = 0; i < b.unviewed.size(); ++i) {
        const std::string w = fmt::format("view{}", i);
        pb.Object(w, "view");
        pb.Fact("unviewed", {w});
      }
      pb.Goal("scene-explored", {});
      pb.Goal("arm-resting", {});
      break;
    }
    case MotiveKind::kCompleteTypeModel: {
      const ObjectState* o = b.FindObject(motive.object);
      if (o == nullptr) return InvalidArgument("motive " + motive.key + ": unknown object");
      if (!o->type_model) return InvalidArgument("motive " + motive.key + ": no type model");
      const std::string os = Sym(o->id);
      pb.Object(os, "thing");
      if (o->analysed) pb.Fact("analysed", {os});
      const auto visible = b.Visible();
      if (visible.size() == 1 && visible.front()->id == o->id) pb.Fact("in-focus", {os});
      if (!b.arm_resting && b.pointed_at == o->id) pb.Fact("in-focus", {os});
      pb.Fact("type-model-gap", {os});
      if (o->view_shown) pb.Fact("side-shown", {os});
      // The key names the number of views the motive started from (GenerateTypeModelMotives):
      // a model with more views has learned the view it was for, and only the arm is left.
      if (motive.key != fmt::format("view:{}:{}", o->id, o->type_model->views))
        pb.Fact("view-learned", {os});
      pb.Goal("view-learned", {os});
      pb.Goal("arm-resting", {});
      break;
    }
    case MotiveKind::kNonSituatedLearning: {
      if (motive.concept_name.empty() || motive.value.empty())
        return InvalidArgument("motive " + motive.key + ": no model to improve");
      pb.Object(Sym(motive.value), "value");
      pb.Fact("model-weak", {motive.concept_name, Sym(motive.value)});
      pb.Goal("sample-requested", {motive.concept_name});
      pb.Goal("arm-resting", {});
      break;
    }
  }
  return p;
}

Mechanism PlanMechanism(const Motive& motive, const std::vector<GroundAction>& steps) {
  auto has = [&steps](std::string_view name) {
    return std::any_of(
        steps.begin(), steps.end(), [name](const GroundAction& a) { return a.name == name; });
  };
  switch (motive.kind) {
    case MotiveKind::kAnalyseProtoObject: return Mechanism::kAttention;
    case MotiveKind::kTutorDrivenLearning: return Mechanism::kTutorDriven;
    case MotiveKind::kLearnObjectFeature:
      if (has("ask-open") || has("ask-polar")) return Mechanism::kTutorAssisted;
      if (has("learn-autonomously")) return Mechanism::kAutonomous;
      return Mechanism::kTutorAssisted;  // label already given in answer to an earlier question
    case MotiveKind::kExploreScene: return Mechanism::kExploration;
    case MotiveKind::kNonSituatedLearning: return Mechanism::kNonSituated;
    case MotiveKind::kCompleteTypeModel: return Mechanism::kViewCompletion;
    case MotiveKind::kAnswerQuestion:
      if (has("point-to-object")) return Mechanism::kAnswerPointing;
      if (has("verify-reference-by-describing")) return Mechanism::kAnswerVerbal;
      return Mechanism::kAnswer;
  }
  return Mechanism::kNone;
}

std::string RealiseQuestionOpen(const std::string& c) {
  if (c == "type") return "What is this object?";
  return fmt::format("What {} is this object?", c);
}

namespace {
std::string Article(const std::string& v) {
  const bool vowel = !v.empty() && std::string("aeiou").find(v[0]) != std::string::npos;
  return vowel ? "an " + v : "a " + v;
}
}  // namespace

std::string RealiseQuestionPolar(const std::string& c, const std::string& v) {
  if (c == "type") return fmt::format("Is this {}?", Article(v));
  return fmt::format("Is this object {}?", v);
}

std::string RealiseAnswer(const std::string& c, const std::string& v, Certainty certainty) {
  if (certainty == Certainty::kUnknown || v.empty()) return "I don't know.";
  const std::string what = c == "type" ? Article(v) : v;
  return certainty == Certainty::kCertain ? fmt::format("It is {}.", what)
                                          : fmt::format("I think it is {}.", what);
}

std::string RealiseVerifyValue(const std::string& c, const std::string& v) {
  if (c == "type") return fmt::format("Do you mean the {}?", v);
  return fmt::format("Do you mean the {} one?", v);
}

std::string RealiseAskForObject(const std::string& c, const std::string& v) {
  if (c == "type") return fmt::format("Please, show me {}.", Article(v));
  return fmt::format("Please, show me something {}.", v);
}

std::string RealiseAskToShow(double turn_rad) {
  // A turn of more than 135 degrees shows the far side; a smaller one the side now on the
  // robot's left (counter-clockwise turn seen from above) or right.
  constexpr double kFarSide = 0.75 * std::numbers::pi;
  if (std::abs(turn_rad) >= kFarSide) return "Please show me its other side.";
  return turn_rad > 0 ? "Please show me its left side." : "Please show me its right side.";
}

Result<Step> StepFor(const GroundAction& a, const AgentBeliefs& b, const Thresholds& t) {
  Step s;
  RobotAction& r = s.action;
  auto object = [&](std::size_t i) -> Result<const ObjectState*> {
    if (i >= a.args.size()) return InvalidArgument("step " + a.ToString() + " lacks an argument");
    for (const auto& o : b.objects)
      if (Sym(o.id) == a.args[i]) return &o;
    return InvalidArgument("step " + a.ToString() + ": unknown object '" + a.args[i] + "'");
  };
  auto set_object = [&](const ObjectState* o) {
    r.object = o->id;
    r.position = o->position;
    r.view = o->direction;
  };
  const std::string& n = a.name;
  s.has_action = true;
  if (n == "analyse-proto-object") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(0));
    r.kind = ActionKind::kAttend;
    set_object(o);
  } else if (n == "ask-open") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(0));
    r.kind = ActionKind::kAskThisOpen;
    set_object(o);
    r.concept_name = a.args[1];
    r.utterance = RealiseQuestionOpen(r.concept_name);
    s.awaits_answer = true;
  } else if (n == "ask-polar") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(0));
    r.kind = ActionKind::kAskThisPolar;
    set_object(o);
    r.concept_name = a.args[1];
    r.value = Unsym(a.args[2]);
    r.utterance = RealiseQuestionPolar(r.concept_name, r.value);
    s.awaits_answer = true;
  } else if (n == "learn-from-label" || n == "learn-autonomously") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(0));
    r.kind = ActionKind::kUpdate;
    set_object(o);
    r.concept_name = a.args[1];
    if (n == "learn-autonomously") {
      r.value = Unsym(a.args[2]);
    } else {
      auto told = o->told.find(r.concept_name);
      if (told != o->told.end()) r.value = told->second;
      for (const auto& te : b.teachings)
        if (te.object == o->id && te.concept_name == r.concept_name) r.value = te.value;
      if (r.value.empty())
        return InvalidArgument("step " + a.ToString() + ": no label known for " + o->id);
    }
  } else if (n == "unlearn") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(0));
    r.kind = ActionKind::kUnlearn;
    set_object(o);
    r.concept_name = a.args[1];
    r.value = Unsym(a.args[2]);
  } else if (n == "accept-sole-candidate") {
    s.has_action = false;
  } else if (n == "verify-reference-by-describing") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(1));
    r.kind = ActionKind::kAskIfValue;
    set_object(o);
    r.concept_name = a.args[2];
    r.value = Unsym(a.args[3]);
    r.utterance = RealiseVerifyValue(r.concept_name, r.value);
    s.awaits_answer = true;
  } else if (n == "point-to-object") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(0));
    r.kind = ActionKind::kPoint;
    set_object(o);
  } else if (n == "verify-reference-after-pointing") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(1));
    r.kind = ActionKind::kAskIfPoint;
    set_object(o);
    r.utterance = "Do you mean this one?";
    s.awaits_answer = true;
  } else if (n == "retract-arm") {
    r.kind = ActionKind::kRetractArm;
  } else if (n == "answer-certain" || n == "answer-belief" || n == "answer-dont-know") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(1));
    r.kind = ActionKind::kAnswerValue;
    set_object(o);
    r.concept_name = a.args[2];
    Certainty c = Certainty::kUnknown;
    if (n == "answer-certain") c = Certainty::kCertain;
    if (n == "answer-belief") c = Certainty::kBelief;
    if (c != Certainty::kUnknown) r.value = Unsym(a.args[3]);
    r.certainty = std::string(CertaintyName(c));
    r.utterance = RealiseAnswer(r.concept_name, r.value, c);
  } else if (n == "look-around") {
    r.kind = ActionKind::kLookAround;
    // args[0] is "view<i>": index into the unviewed list.
    const std::string& w = a.args.at(0);
    std::size_t i = 0;
    if (w.size() > 4) i = static_cast<std::size_t>(std::stoul(w.substr(4)));
    if (i >= b.unviewed.size()) return InvalidArgument("step " + a.ToString() + ": no such view");
    r.view = b.unviewed[i];
  } else if (n == "ask-for-object") {
    r.kind = ActionKind::kAskForObject;
    r.concept_name = a.args[0];
    r.value = Unsym(a.args[1]);
    r.utterance = RealiseAskForObject(r.concept_name, r.value);
  } else if (n == "ask-to-show" || n == "learn-view") {
    CURIO_ASSIGN_OR_RETURN(const ObjectState* o, object(0));
    if (!o->type_model)
      return InvalidArgument("step " + a.ToString() + ": " + o->id + " has no type model");
    set_object(o);
    r.concept_name = "type";
    r.value = o->type_model->type;
    if (n == "ask-to-show") {
      r.kind = ActionKind::kAskToShow;
      r.side = o->type_model->best_side;
      r.turn_rad = o->type_model->best_turn_rad;
      r.utterance = RealiseAskToShow(r.turn_rad);
    } else {
      r.kind = ActionKind::kLearnView;
    }
  } else {
    return InvalidArgument("step " + a.ToString() + " has no robot action (unknown operator)");
  }
  (void)t;
  return s;
}

}  // namespace curio::agent
