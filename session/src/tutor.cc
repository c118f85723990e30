// SPDX-License-Identifier: MIT
// The scripted tutor of Table 4 (paper §4.2) and its drawing of the run variables (§4.2.1).
#include "curio/session/tutor.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace curio::session {
namespace {

const char* kConcepts[3] = {"colour", "shape", "type"};

const ObjectModel& ModelOf(const PlacedObject& o) { return Catalogue().at(o.model); }

std::string ModelValue(const ObjectModel& m, const std::string& c) {
  if (c == "colour") return m.colour;
  if (c == "shape") return m.shape;
  return m.type;
}

std::vector<std::string> Vocabulary(const std::string& c) {
  if (c == "colour") return CatalogueColours();
  if (c == "shape") return {"compact", "elongated"};
  std::vector<std::string> types;
  for (const auto& m : Catalogue()) types.push_back(m.type);
  return types;
}

/// The concept a value belongs to ("" when no concept has it).
std::string ConceptOf(const std::string& value) {
  for (const char* c : kConcepts) {
    const auto v = Vocabulary(c);
    if (std::find(v.begin(), v.end(), value) != v.end()) return c;
  }
  return "";
}

std::string Article(const std::string& noun) {
  return (!noun.empty() && std::string("aeiou").find(noun[0]) != std::string::npos) ? "an" : "a";
}

/// Recomputes the referring values of the questions from the current models.
void FillQuestionValues(ScenarioDraw& d) {
  for (auto& q : d.questions) {
    q.ref_concept = "colour";
    q.ref_value = d.Value(q.referent, "colour");
    q.disambiguator = q.script_line == 22 ? d.Value(q.referent, "type") : "";
  }
}

}  // namespace

std::string ScenarioDraw::Value(const std::string& id, const std::string& c) const {
  const PlacedObject* o = Object(id);
  return o == nullptr ? std::string() : ModelValue(ModelOf(*o), c);
}

const PlacedObject* ScenarioDraw::Object(const std::string& id) const {
  for (const auto& o : objects)
    if (o.id == id) return &o;
  return nullptr;
}

json::Json ScenarioDraw::ToJson() const {
  json::Json j;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& o = objects[i];
    j["objects"].push_back({{"id", o.id}, {"type", ModelOf(o).type}, {"place", places[i]},
                            {"yaw", o.yaw}});
  }
  j["learn_concept"] = learn_concept;
  j["request_concept"] = request_concept;
  for (const auto& q : questions)
    j["questions"].push_back({{"script_line", q.script_line},
                              {"referent", q.referent},
                              {"concept", q.concept_name},
                              {"ref_value", q.ref_value},
                              {"disambiguator", q.disambiguator}});
  return j;
}

ScenarioDraw DrawTable4(Rng& rng) {
  const auto& cat = Catalogue();
  // The ambiguous pair: two objects of one colour and one shape (groups with >= 2 members).
  std::map<std::pair<std::string, std::string>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < cat.size(); ++i) groups[{cat[i].colour, cat[i].shape}].push_back(i);
  std::vector<std::vector<std::size_t>> pairs;
  for (auto& [key, members] : groups)
    if (members.size() >= 2) pairs.push_back(members);
  auto& group = pairs[static_cast<std::size_t>(rng.UniformInt(pairs.size()))];
  std::vector<std::size_t> g = group;
  rng.Shuffle(g);
  const std::size_t a = g[0], b = g[1];
  std::vector<std::size_t> others;
  for (std::size_t i = 0; i < cat.size(); ++i)
    if (cat[i].colour != cat[a].colour) others.push_back(i);
  const std::size_t c = others[static_cast<std::size_t>(rng.UniformInt(others.size()))];
  std::vector<std::size_t> models = {a, b, c};
  rng.Shuffle(models);

  // Places: p1 and p2 in different columns at least 0.9 m apart (never in one view), p3 any
  // remaining place.
  const Table table = Table::Default();
  std::vector<std::pair<std::size_t, std::size_t>> far;
  for (std::size_t i = 0; i < table.places.size(); ++i)
    for (std::size_t j = 0; j < table.places.size(); ++j)
      if (i != j && std::abs(table.places[i].y - table.places[j].y) >= 0.89) far.push_back({i, j});
  const auto [i1, i2] = far[static_cast<std::size_t>(rng.UniformInt(far.size()))];
  std::vector<std::size_t> rest;
  for (std::size_t i = 0; i < table.places.size(); ++i)
    if (i != i1 && i != i2) rest.push_back(i);
  const std::size_t i3 = rest[static_cast<std::size_t>(rng.UniformInt(rest.size()))];
  const std::size_t place_index[3] = {i1, i2, i3};

  ScenarioDraw d;
  for (std::size_t k = 0; k < 3; ++k) {
    const Place& p = table.places[place_index[k]];
    d.places[k] = p.id;
    d.objects[k].id = fmt::format("o{}", k + 1);
    d.objects[k].model = models[k];
    d.objects[k].xy = {p.x, p.y};
    d.objects[k].yaw = std::round(rng.Uniform(-0.6, 0.6) * 1000.0) / 1000.0;
    d.learn_concept[k] = kConcepts[rng.UniformInt(3)];
  }
  d.request_concept = rng.Bernoulli(0.5) ? "colour" : "shape";
  // Questions: line 20 about the object with a colour of its own; 22 and 26 about the pair.
  std::string unique_id, pair_ids[2];
  int np = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    if (models[k] == c)
      unique_id = d.objects[k].id;
    else
      pair_ids[np++] = d.objects[k].id;
  }
  const bool first = rng.Bernoulli(0.5);
  d.questions[0] = {20, unique_id, rng.Bernoulli(0.5) ? "shape" : "type", "", "", ""};
  d.questions[1] = {22, pair_ids[first ? 0 : 1], "shape", "", "", ""};
  d.questions[2] = {26, pair_ids[first ? 1 : 0], "type", "", "", ""};
  FillQuestionValues(d);
  return d;
}

// ---- texts (Tables 2 and 3 examples) ------------------------------------------------------------

std::string TellThisText(const std::string& c, const std::string& v) {
  if (c == "colour") return fmt::format("This is {} {} object.", Article(v), v);
  if (c == "shape") return fmt::format("This object is {}.", v);
  return fmt::format("This is {} {}.", Article(v), v);
}
std::string AnswerOpenText(const std::string& c, const std::string& v) {
  if (c == "type") return fmt::format("It is {} {}.", Article(v), v);
  return fmt::format("It is {}.", v);
}
std::string AskValueText(const std::string& c, const std::string& ref) {
  if (c == "type") return fmt::format("What is the {} object?", ref);
  return fmt::format("What {} is the {} object?", c, ref);
}
std::string AskThisOpenText(const std::string& c) {
  if (c == "type") return "What is this object?";
  return fmt::format("What {} is this object?", c);
}
std::string AskThisPolarText(const std::string& c, const std::string& v) {
  if (c == "type") return fmt::format("Is this {} {}?", Article(v), v);
  return fmt::format("Is this {}?", v);
}
std::string AskForObjectText(const std::string& c, const std::string& v) {
  if (c == "type") return fmt::format("Please, show me {} {}.", Article(v), v);
  return fmt::format("Please, show me something {}.", v);
}
std::string AnswerValueText(const std::string& c, const std::string& v) {
  return AnswerOpenText(c, v);
}
std::string AskIfValueText(const std::string& c, const std::string& v) {
  if (c == "type") return fmt::format("Do you mean the {}?", v);
  return fmt::format("Do you mean the {} one?", v);
}

// ---- the tutor ----------------------------------------------------------------------------------

Status TutorOptions::Validate() const {
  if (!(answer_noise >= 0.0 && answer_noise <= 1.0))
    return InvalidArgument(fmt::format("TutorOptions::answer_noise = {}; must be in [0, 1]", answer_noise));
  if (!(patience > 0.0))
    return InvalidArgument(fmt::format("TutorOptions::patience = {}; must be > 0", patience));
  if (!(response_delay >= 0.0))
    return InvalidArgument(fmt::format("TutorOptions::response_delay = {}; must be >= 0", response_delay));
  if (!(give_up > patience))
    return InvalidArgument(fmt::format("TutorOptions::give_up = {}; must be > patience ({})", give_up, patience));
  return Status::Ok();
}

Tutor::Tutor(ScenarioDraw draw, TutorOptions options, Rng rng)
    : draw_(std::move(draw)), options_(options), rng_(rng) {
  // Line 1: put(o1, p1), put(o2, p2).
  for (int k = 0; k < 2; ++k) {
    TutorEvent e;
    e.time = 0.0;
    e.script_line = 1;
    e.act = "put";
    e.object = draw_.objects[static_cast<std::size_t>(k)].id;
    e.place = draw_.places[static_cast<std::size_t>(k)];
    Emit(e);
    on_table_.push_back(e.object);
  }
}

void Tutor::Emit(TutorEvent e) {
  auto it = std::upper_bound(pending_.begin(), pending_.end(), e.time,
                             [](double t, const TutorEvent& x) { return t < x.time; });
  pending_.insert(it, std::move(e));
}

void Tutor::Say(double time, int line, const std::string& act, const std::string& object,
                const std::string& c, const std::string& value, const std::string& text) {
  TutorEvent e;
  e.time = time;
  e.script_line = line;
  e.act = act;
  e.object = object;
  e.concept_name = c;
  e.value = value;
  e.text = text;
  Emit(std::move(e));
}

int Tutor::LearnLine(const std::string& id) const {
  if (id == draw_.objects[0].id) return 4;
  if (id == draw_.objects[1].id) return 9;
  return 18;
}

bool Tutor::Learned(const std::string& id) const {
  return std::find(learned_.begin(), learned_.end(), id) != learned_.end();
}

std::string Tutor::Noisy(const std::string& c, const std::string& value) {
  if (options_.answer_noise <= 0.0 || !rng_.Bernoulli(options_.answer_noise)) return value;
  std::vector<std::string> wrong;
  for (const auto& v : Vocabulary(c))
    if (v != value) wrong.push_back(v);
  return wrong[static_cast<std::size_t>(rng_.UniformInt(wrong.size()))];
}

void Tutor::PutThird(double now, const std::string& c, const std::string& v) {
  PlacedObject& o3 = draw_.objects[2];
  if (!v.empty() && !c.empty() && ModelValue(ModelOf(o3), c) != v) {
    // Swap o3 for a catalogue object with the requested value that keeps the run's structure
    // (shares colour and shape with its partner, or keeps a colour of its own).
    const ObjectModel& m1 = ModelOf(draw_.objects[0]);
    const ObjectModel& m2 = ModelOf(draw_.objects[1]);
    const bool o3_in_pair = (ModelOf(o3).colour == m1.colour && ModelOf(o3).shape == m1.shape) ||
                            (ModelOf(o3).colour == m2.colour && ModelOf(o3).shape == m2.shape);
    const ObjectModel& partner =
        (ModelOf(o3).colour == m1.colour && ModelOf(o3).shape == m1.shape) ? m1 : m2;
    const std::string pair_colour = o3_in_pair ? partner.colour : m1.colour;
    const auto& cat = Catalogue();
    for (std::size_t i = 0; i < cat.size(); ++i) {
      if (i == draw_.objects[0].model || i == draw_.objects[1].model) continue;
      if (ModelValue(cat[i], c) != v) continue;
      const bool ok = o3_in_pair ? (cat[i].colour == partner.colour && cat[i].shape == partner.shape)
                                 : cat[i].colour != pair_colour;
      if (ok) {
        o3.model = i;
        FillQuestionValues(draw_);
        break;
      }
    }
  }
  TutorEvent e;
  e.time = now + options_.response_delay;
  e.script_line = 13;
  e.act = "put";
  e.object = o3.id;
  e.place = draw_.places[2];
  Emit(e);
  on_table_.push_back(o3.id);
  stage_ = Stage::kLearnThird;
  last_robot_ = now + options_.response_delay;
}

void Tutor::AskQuestions(double now) {
  stage_ = Stage::kQuestion;
  AskQuestion(now);
}

void Tutor::AskQuestion(double now) {
  ++question_;
  if (question_ >= 3) {
    stage_ = Stage::kDone;
    return;
  }
  const TutorQuestion& q = draw_.questions[static_cast<std::size_t>(question_)];
  Say(now + options_.response_delay, q.script_line, "askValue", q.referent, q.concept_name,
      q.ref_value, AskValueText(q.concept_name, q.ref_value));
  question_time_ = now + options_.response_delay;
  pointed_.clear();
}

void Tutor::OnRobotAction(const agent::RobotAction& a, double now) {
  using K = agent::ActionKind;
  last_robot_ = now;
  const double t = now + options_.response_delay;
  const std::string obj = a.object.empty() ? attended_ : a.object;
  switch (a.kind) {
    case K::kAttend:
      attended_ = a.object;
      if (stage_ == Stage::kLearnThird && a.object == draw_.objects[2].id && !third_told_) {
        // Line 15: tellThis(v) of the concept the robot asked for at line 12 (the run's request
        // concept when it asked for nothing in particular).
        const std::string c = requested_concept_.empty() ? draw_.request_concept : requested_concept_;
        const std::string v = Noisy(c, draw_.Value(a.object, c));
        Say(t, 15, "tellThis", a.object, c, v, TellThisText(c, v));
        third_told_ = true;
      } else if (third_learned_ && stage_ == Stage::kLearnThird) {
        AskQuestions(now);
      }
      break;
    case K::kAskThisOpen: {
      const std::string v = Noisy(a.concept_name, draw_.Value(obj, a.concept_name));
      if (!v.empty())
        Say(t, LearnLine(obj), "answerOpen", obj, a.concept_name, v,
            AnswerOpenText(a.concept_name, v));
      break;
    }
    case K::kAskThisPolar: {
      const std::string c = a.concept_name.empty() ? ConceptOf(a.value) : a.concept_name;
      const std::string truth = draw_.Value(obj, c);
      if (truth.empty()) break;
      std::string told = Noisy(c, truth);
      if (told == a.value)
        Say(t, LearnLine(obj), "answerPolar", obj, c, told, "Yes.");
      else
        Say(t, LearnLine(obj), "answerPolar", obj, c, told, "No. " + TellThisText(c, told));
      break;
    }
    case K::kUpdate: {
      if (std::find(on_table_.begin(), on_table_.end(), obj) == on_table_.end()) break;
      if (obj == draw_.objects[2].id) {
        // Lines 16 and 19 are done after two updates of o3; the questions (line 20) follow once
        // the robot turns away from o3 or pauses, so they do not cut into its learning.
        ++third_updates_;
        if (third_updates_ >= 2 && stage_ == Stage::kLearnThird && !third_learned_) {
          learned_.push_back(obj);
          third_learned_ = true;
        }
      } else if (!Learned(obj)) {
        learned_.push_back(obj);
        if (stage_ == Stage::kLearnFirst && Learned(draw_.objects[0].id) &&
            Learned(draw_.objects[1].id))
          stage_ = Stage::kWaitRequest;
      }
      break;
    }
    case K::kAskForObject:
      if (stage_ == Stage::kLearnFirst || stage_ == Stage::kWaitRequest) {
        requested_concept_ = a.concept_name.empty() ? ConceptOf(a.value) : a.concept_name;
        PutThird(now, requested_concept_, a.value);
      } else if (third_learned_ && stage_ == Stage::kLearnThird) {
        AskQuestions(now);
      }
      break;
    case K::kLookAround:
      if (third_learned_ && stage_ == Stage::kLearnThird) AskQuestions(now);
      break;
    case K::kAnswerValue:
      if (stage_ == Stage::kQuestion) {
        // A wrong answer about the object the tutor meant is corrected ("No. It is compact."),
        // as a tutor does; this is how wrong labels (the tutor's own noisy answers included) get
        // unlearned later.
        const TutorQuestion& q = draw_.questions[static_cast<std::size_t>(question_)];
        const std::string truth = draw_.Value(q.referent, q.concept_name);
        if (a.object == q.referent && a.concept_name == q.concept_name && !truth.empty() &&
            a.value != truth) {
          const int line = q.script_line == 20 ? 21 : (q.script_line == 22 ? 25 : 30);
          Say(t, line, "tellThis", q.referent, q.concept_name, truth,
              "No. " + AnswerOpenText(q.concept_name, truth));
        }
        AskQuestion(now + options_.response_delay);
      }
      break;
    case K::kPoint:
      pointed_ = a.object;
      break;
    case K::kAskIfValue:
    case K::kAskIfPoint: {
      if (stage_ != Stage::kQuestion) break;
      const TutorQuestion& q = draw_.questions[static_cast<std::size_t>(question_)];
      // The tutor judges what it sees and hears: the object pointed at, or the description
      // ("Do you mean the coke can?" is yes when the meant object is the only coke can on the
      // table), never the robot's internal object id.
      bool yes = false;
      if (a.kind == K::kAskIfPoint) {
        yes = pointed_ == q.referent;
      } else {
        const std::string c = a.concept_name.empty() ? ConceptOf(a.value) : a.concept_name;
        yes = !a.value.empty() && draw_.Value(q.referent, c) == a.value;
        for (const auto& id : on_table_)
          if (id != q.referent && draw_.Value(id, c) == a.value) yes = false;
      }
      if (options_.answer_noise > 0.0 && rng_.Bernoulli(options_.answer_noise)) yes = !yes;
      // Table 4's answerPolar lines: 24 for the verbal verification of line 22, 29 for line 26;
      // a verification the robot asks about line 20 is answered within line 21's exchange.
      const int answer_line = q.script_line == 20 ? 21 : (q.script_line == 22 ? 24 : 29);
      Say(t, answer_line, "answerPolar", q.referent, "",
          yes ? "yes" : "no", yes ? "Yes." : "No.");
      break;
    }
    default:
      break;
  }
}

void Tutor::Tick(double now) {
  if (stage_ == Stage::kDone) return;
  const double idle = now - last_robot_;
  if (idle < options_.patience) return;
  for (const auto& e : pending_)
    if (e.time > now - options_.patience) return;  // the tutor is still talking / waiting
  switch (stage_) {
    case Stage::kLearnFirst:
      // answer(o, c, v) := tellThis(v) when the robot neither asked nor learned.
      if (!attended_.empty() && !Learned(attended_) && attended_ != draw_.objects[2].id &&
          std::find(told_.begin(), told_.end(), attended_) == told_.end()) {
        const std::size_t k = attended_ == draw_.objects[0].id ? 0 : 1;
        const std::string c = draw_.learn_concept[k];
        const std::string v = Noisy(c, draw_.Value(attended_, c));
        Say(now, LearnLine(attended_), "tellThis", attended_, c, v, TellThisText(c, v));
        told_.push_back(attended_);
        last_robot_ = now;
      } else if (idle > options_.give_up) {
        stage_ = Stage::kWaitRequest;  // the robot does not get on; the script goes on
        last_robot_ = now;
      }
      break;
    case Stage::kWaitRequest:
      // The robot did not ask for an object: the tutor puts o3 anyway (line 13).
      if (idle > options_.give_up) PutThird(now, "", "");
      break;
    case Stage::kLearnThird:
      if (third_learned_) {
        AskQuestions(now);
      } else if (attended_ == draw_.objects[2].id && third_told_ && !told_third_again_) {
        const std::string c = draw_.learn_concept[2];
        const std::string v = Noisy(c, draw_.Value(attended_, c));
        Say(now, 18, "tellThis", attended_, c, v, TellThisText(c, v));
        told_third_again_ = true;
        last_robot_ = now;
      } else if (idle > options_.give_up) {
        stage_ = Stage::kQuestion;
        AskQuestion(now);
      }
      break;
    case Stage::kQuestion:
      if (now - question_time_ > options_.give_up) AskQuestion(now);
      break;
    case Stage::kDone:
      break;
  }
}

std::vector<TutorEvent> Tutor::TakeEvents(double now) {
  std::vector<TutorEvent> out;
  while (!pending_.empty() && pending_.front().time <= now + 1e-9) {
    out.push_back(std::move(pending_.front()));
    pending_.pop_front();
  }
  return out;
}

}  // namespace curio::session
