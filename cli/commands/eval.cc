// SPDX-License-Identifier: MIT
// `curio eval table5`: closed-loop runs of the Table 4 script (session's simulator and scripted
// tutor) with the agent, judged by the independent checker (agent/checker.h) that reads only the
// action trace and the tutor's log; prints Table 5 beside the paper's numbers.
#include <fmt/format.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "curio/agent/agent.h"
#include "curio/agent/checker.h"
#include "curio/agent/kde_models.h"
#include "curio/agent/learning.h"
#include "curio/cli/app.h"
#include "curio/core/file.h"
#include "curio/core/rng.h"
#include "curio/core/timer.h"
#include "curio/session/tutor.h"
#include "curio/session/world.h"
#ifdef CURIO_AGENT_HAVE_DIALOGUE
#include "curio/agent/dialogue_interpreter.h"
#endif

namespace curio::cli {
namespace {

struct Table5Options {
  int runs = 10;
  double noise = 0.0;  // the tutor's answer-noise rate
  std::string out;     // optional folder for traces and truths
  int pretrain_views = 1;  // weak pre-training: views per held-out catalogue object (§4.2.1)
  Status Validate() const {
    if (runs < 1) return InvalidArgument(fmt::format("--runs = {}; must be >= 1", runs));
    if (pretrain_views < 0)
      return InvalidArgument(fmt::format("--pretrain-views = {}; must be >= 0", pretrain_views));
    if (!(noise >= 0.0 && noise <= 1.0))
      return InvalidArgument(fmt::format("--noise = {:g}; must be in [0, 1]", noise));
    return Status::Ok();
  }
};

agent::ScenarioTruth TruthOf(session::SimWorld& world, int run, std::uint64_t seed) {
  agent::ScenarioTruth t;
  t.run = run;
  t.seed = seed;
  const session::ScenarioDraw& d = world.tutor().draw();
  for (const auto& o : d.objects) {
    const session::ObjectModel& m = session::Catalogue().at(o.model);
    t.objects.push_back({o.id, m.colour, m.shape, m.type});
  }
  for (const session::TutorEvent& e : world.tutor_log()) {
    agent::TutorStep s;
    s.line = e.script_line;
    s.time = e.time;
    s.act = e.act;
    s.object = e.object;
    s.concept_name = e.concept_name;
    s.value = e.value;
    if (e.act == "answerPolar") s.polarity = e.text.rfind("No", 0) != 0;
    if (s.line < 1 || s.line > 30) continue;
    t.tutor.push_back(s);
  }
  std::stable_sort(
      t.tutor.begin(), t.tutor.end(), [](const agent::TutorStep& a, const agent::TutorStep& b) {
        return a.time < b.time;
      });
  return t;
}

// The names of the experiment's objects and colours (§4.2.1: George's lexicon knew them).
std::vector<std::pair<std::string, std::string>> ScenarioVocabulary() {
  std::vector<std::pair<std::string, std::string>> words;
  for (const auto& c : session::CatalogueColours()) words.push_back({"colour", c});
  for (const auto& m : session::Catalogue()) words.push_back({"type", m.type});
  return words;
}

// The features of `d.objects[0]` as the simulated camera sees it alone on the table (the other
// objects of `d` are off the table), foveated; NotFound when it is not foveated in that view.
Result<std::map<std::string, std::vector<double>>> LoneViewFeatures(session::ScenarioDraw d,
                                                                   std::uint64_t seed) {
  d.objects[1].xy = {-5.0, -5.0};  // off the table: only objects[0] is seen
  session::SimWorld w(
      d, session::TutorOptions{}, session::SimWorldOptions{}, session::SensorModel{}, seed);
  CURIO_ASSIGN_OR_RETURN(agent::Observation obs, w.Observe());
  for (const agent::Percept& p : obs.percepts)
    if (p.id == d.objects[0].id && p.foveated) return p.features;
  return NotFound(fmt::format("{} at ({:.2f}, {:.2f}) is not foveated in the first view",
                              session::Catalogue().at(d.objects[0].model).type,
                              d.objects[0].xy.x(),
                              d.objects[0].xy.y()));
}

std::string TrueValue(const session::ObjectModel& m, const std::string& c) {
  return c == "colour" ? m.colour : (c == "shape" ? m.shape : m.type);
}

// "Only weakly pre-trained models were loaded" (§4.2.1): the colour and shape models start from
// `views` foveated views of every catalogue object that is not one of the run's three, seen by the
// same simulated camera (one object on the table at a time, at the run's first place). Object
// types are not pre-trained: the run's objects are new to the robot.
Status Pretrain(agent::ConceptModels& models,
                const session::ScenarioDraw& run,
                int views,
                std::uint64_t seed) {
  const auto& cat = session::Catalogue();
  for (std::size_t m = 0; m < cat.size(); ++m) {
    if (std::any_of(run.objects.begin(), run.objects.end(), [&](const session::PlacedObject& o) {
          return o.model == m;
        }))
      continue;
    for (int v = 0; v < views; ++v) {
      session::ScenarioDraw d = run;
      d.objects[0].model = m;
      d.objects[0].yaw = -0.5 + static_cast<double>(v) / std::max(1, views);
      auto features = LoneViewFeatures(d, seed + m * 131 + static_cast<std::uint64_t>(v));
      if (!features.ok()) continue;
      for (const char* c : {"colour", "shape"}) {
        auto f = features->find(c);
        if (f != features->end()) CURIO_RETURN_IF_ERROR(models.Learn(c, f->second, TrueValue(cat[m], c)));
      }
    }
  }
  return Status::Ok();
}

Result<std::unique_ptr<agent::Interpreter>> MakeInterpreter() {
#ifdef CURIO_AGENT_HAVE_DIALOGUE
  CURIO_ASSIGN_OR_RETURN(auto d, agent::DialogueInterpreter::Create(ScenarioVocabulary()));
  return std::unique_ptr<agent::Interpreter>(std::move(d));
#else
  return Unsupported("curio was built without the dialogue library: no tutor interpreter");
#endif
}

Status RunTable5(Context& ctx, const Table5Options& opt) {
  CURIO_RETURN_IF_ERROR(opt.Validate());
  Timer timer;
  agent::Table5Report total = agent::EmptyTable5();
  json::OrderedJson runs = json::OrderedJson::array();
  ProgressFn progress = ctx.Progress("table5");
  for (int run = 0; run < opt.runs; ++run) {
    if (ctx.interrupted()) return Cancelled("interrupted");
    Rng rng = Rng(ctx.seed()).Stream(static_cast<std::uint64_t>(run));
    session::ScenarioDraw draw = session::DrawTable4(rng);
    session::TutorOptions tutor;
    tutor.answer_noise = opt.noise;
    session::SimWorldOptions wopt;
    const std::uint64_t run_seed = rng.Next();
    session::SimWorld world(draw, tutor, wopt, session::SensorModel{}, run_seed);
    CURIO_ASSIGN_OR_RETURN(auto interpreter, MakeInterpreter());
    auto models = std::make_unique<agent::KdeModels>();
    CURIO_RETURN_IF_ERROR(Pretrain(*models, draw, opt.pretrain_views, run_seed));
    CURIO_ASSIGN_OR_RETURN(
        agent::Agent a,
        agent::Agent::Create(agent::AgentOptions{}, std::move(models), std::move(interpreter)));
    std::vector<agent::TraceRecord> trace;
    std::string trace_text;
    int warnings = 0;
    CURIO_RETURN_IF_ERROR(a.Run(
        world,
        [&](const agent::TraceRecord& r) {
          trace.push_back(r);
          trace_text += agent::TraceLine(r) + "\n";
        },
        [&](const Status&) { ++warnings; }));
    const agent::ScenarioTruth truth = TruthOf(world, run, run_seed);
    agent::Table5Report rep = agent::CheckTable5(trace, truth);
    total.Add(rep);
    runs.push_back({{"run", run},
                    {"seed", run_seed},
                    {"expected", rep.TotalExpected()},
                    {"executed", rep.TotalExecuted()},
                    {"not_understood", warnings},
                    {"trace_hash", Fnv1a64Hex(trace_text)}});
    if (!opt.out.empty()) {
      const std::string dir = fmt::format("{}/run_{:03d}", opt.out, run);
      CURIO_RETURN_IF_ERROR(EnsureDirectory(dir));
      CURIO_RETURN_IF_ERROR(WriteFileAtomically(dir + "/trace.jsonl", trace_text));
      CURIO_RETURN_IF_ERROR(json::WriteAtomically(dir + "/truth.json", agent::ToJson(truth)));
    }
    if (progress && !progress(run + 1, opt.runs, "runs")) return Cancelled("interrupted");
  }
  const double seconds = timer.ElapsedSeconds();
  ctx.results()["table5"] = total.ToJson();
  ctx.results()["runs"] = runs;
  ctx.results()["seed"] = ctx.seed();
  std::ostream& out = ctx.out();
  out << fmt::format("Table 5 over {} closed-loop runs (seed {}, tutor noise {:g}):\n\n",
                     opt.runs,
                     ctx.seed(),
                     opt.noise);
  out << total.Markdown() << "\n";
  out << fmt::format(
      "answers with the true value: {} of {}\n", total.answers_correct, total.answers_given);
  for (const auto& row : total.rows)
    for (const auto& f : row.failures) out << "  failure: " << row.name << ": " << f << "\n";
  out << fmt::format("{:.1f} s\n", seconds);
  return Status::Ok();
}

// ---- `curio eval learning` ---------------------------------------------------------------------

struct LearningOptions {
  int runs = 5;
  int objects = 36;        // objects in each run's stream (the catalogue, shuffled, repeated)
  int heldout_views = 2;   // held-out views per catalogue object
  int bootstrap = 0;       // first objects of every run taught tutor-driven in every mode
  double noise = 0.0;      // the tutor's answer-noise rate
  double patience = 4.0;   // seconds the tutor waits for an idle robot before the next object
  double episode = 60.0;   // seconds at most per object
  double ask_uncertainty = 0.1;  // George's learner: ask above it, learn alone below 0.01
  double min_gain = 0.0;         // learning motives only above this situated information gain
  bool corroborate = false;      // cross-concept consistency (Thresholds::corroborate); George: off
  std::string modes = "tutor_driven,tutor_assisted,autonomous";
  std::string concepts = "colour,shape,type";  // concepts the robot perceives and is taught
  std::string csv;
  std::string svg;
  std::string out;  // optional folder for each run's and mode's trace.jsonl
  // "percept": the learners see agent::PerceptFeatureSpaces() (chroma hue, feature units) with
  // agent::PerceptLearnerOptions(); "raw": the percept's features and the learner's defaults
  // (as `eval table5` and `curio run`).
  std::string features = "percept";
  Status Validate() const {
    if (features != "percept" && features != "raw")
      return InvalidArgument(
          fmt::format("--features = \"{}\"; must be \"percept\" or \"raw\"", features));
    if (runs < 1) return InvalidArgument(fmt::format("--runs = {}; must be >= 1", runs));
    if (objects < 1) return InvalidArgument(fmt::format("--objects = {}; must be >= 1", objects));
    if (heldout_views < 1)
      return InvalidArgument(fmt::format("--heldout-views = {}; must be >= 1", heldout_views));
    if (bootstrap < 0 || bootstrap > objects)
      return InvalidArgument(
          fmt::format("--bootstrap = {}; must be in [0, --objects = {}]", bootstrap, objects));
    if (!(noise >= 0.0 && noise <= 1.0))
      return InvalidArgument(fmt::format("--noise = {:g}; must be in [0, 1]", noise));
    if (!(ask_uncertainty >= 0.0 && ask_uncertainty <= 1.0))
      return InvalidArgument(
          fmt::format("--ask-uncertainty = {:g}; must be in [0, 1]", ask_uncertainty));
    if (!(min_gain >= 0.0) || !std::isfinite(min_gain))
      return InvalidArgument(fmt::format("--min-gain = {:g}; must be >= 0", min_gain));
    if (!(patience > 0.0 && patience < episode))
      return InvalidArgument(fmt::format(
          "--patience = {:g}, --episode = {:g}; need 0 < patience < episode", patience, episode));
    return Status::Ok();
  }
};

struct StreamObject {
  std::size_t model = 0;
  Eigen::Vector2d xy{0.7, 0.0};
  double yaw = 0.0;
  std::uint64_t seed = 0;
};

// A catalogue object at a random place of the table with a random yaw.
StreamObject DrawPlacement(Rng& rng, std::size_t model) {
  const session::Table table = session::Table::Default();
  StreamObject o;
  o.model = model;
  const auto& p = table.places[static_cast<std::size_t>(rng.UniformInt(table.places.size()))];
  o.xy = {p.x, p.y};
  o.yaw = std::round(rng.Uniform(-0.6, 0.6) * 1000.0) / 1000.0;
  o.seed = rng.Next();
  return o;
}

// The scenario of one lone object (objects[0]); the others stay off the table.
session::ScenarioDraw LoneDraw(const StreamObject& s) {
  Rng rng(s.seed, 7);
  session::ScenarioDraw d = session::DrawTable4(rng);
  d.objects[0].model = s.model;
  d.objects[0].xy = s.xy;
  d.objects[0].yaw = s.yaw;
  for (std::size_t k = 1; k < 3; ++k) d.objects[k].xy = {-5.0, -5.0};
  return d;
}

// The held-out set: `views` views of every catalogue object at random places, fixed by `seed`.
Result<std::vector<agent::LabelledView>> HeldOutViews(int views,
                                                      const std::vector<std::string>& concepts,
                                                      std::uint64_t seed) {
  Rng rng = Rng(seed).Stream(0x4e1d0u);
  const auto& cat = session::Catalogue();
  std::vector<agent::LabelledView> out;
  for (std::size_t m = 0; m < cat.size(); ++m) {
    for (int v = 0; v < views; ++v) {
      const StreamObject s = DrawPlacement(rng, m);
      CURIO_ASSIGN_OR_RETURN(auto features, LoneViewFeatures(LoneDraw(s), s.seed));
      agent::LabelledView view;
      view.features = std::move(features);
      for (const std::string& c : concepts) view.truth[c] = TrueValue(cat[m], c);
      out.push_back(std::move(view));
    }
  }
  return out;
}

// The closed loop of the learning curves: the session simulator shows one object of the stream
// at a time (a SimWorld of that object alone: its renderer, camera and percepts), and a stream
// tutor replaces the Table 4 tutor (whose lines are not passed on): in tutor-driven mode it names
// the colour, shape and type of each object it puts down; in tutor-assisted mode it answers the
// robot's questions (open: the value; polar: "Yes." or "No. This is ..."); in autonomous mode it
// says nothing. The next object comes when the robot asks for one, has been idle for `patience`
// seconds, or after `episode` seconds. Objects get stream ids s01, s02, ... so that the robot
// meets each as a new object.
class StreamWorld : public agent::World {
 public:
  StreamWorld(std::vector<StreamObject> stream,
              agent::TeachingMode mode,
              int bootstrap,
              const LearningOptions& opt,
              std::vector<std::string> concepts,
              std::uint64_t seed)
      : stream_(std::move(stream)),
        mode_(mode),
        bootstrap_(bootstrap),
        opt_(opt),
        concepts_(std::move(concepts)),
        rng_(seed, 3) {}

  double Now() const override { return offset_ + (inner_ ? inner_->Now() : 0.0); }
  bool Finished() const override { return finished_; }
  bool ClosedLoop() const override { return true; }
  // Objects whose episode is over.
  int completed() const { return completed_; }
  std::int64_t utterances() const { return utterances_; }
  std::int64_t words() const { return words_; }

  Result<agent::Observation> Observe() override {
    if (finished_) return FailedPrecondition("the stream of objects has ended");
    if (inner_ == nullptr || EpisodeOver()) {
      if (inner_ != nullptr) ++completed_;
      if (static_cast<std::size_t>(completed_) >= stream_.size()) {
        finished_ = true;
        return FailedPrecondition("the stream of objects has ended");
      }
      Next();
    }
    CURIO_ASSIGN_OR_RETURN(agent::Observation obs, inner_->Observe());
    obs.time += offset_;
    for (agent::Percept& p : obs.percepts) {
      p.id = CurrentId();
      std::erase_if(p.features, [&](const auto& f) {
        return std::find(concepts_.begin(), concepts_.end(), f.first) == concepts_.end();
      });
    }
    obs.utterances.clear();  // the Table 4 tutor's lines do not belong to this experiment
    auto split = std::stable_partition(said_.begin(), said_.end(), [&](const auto& u) {
      return u.time <= obs.time + 1e-9;
    });
    for (auto it = said_.begin(); it != split; ++it) {
      ++utterances_;
      words_ += agent::WordCount(it->text);
      obs.utterances.push_back(*it);
    }
    said_.erase(said_.begin(), split);
    return obs;
  }

  Result<agent::ActionResult> Execute(const agent::RobotAction& action) override {
    using K = agent::ActionKind;
    const double now = Now();
    last_robot_ = now;
    if (action.kind == K::kAskForObject) asked_for_object_ = true;
    const bool current = action.object == CurrentId();
    if (!action.object.empty() && !current &&
        (action.kind == K::kAttend || action.kind == K::kPoint)) {
      // An object of an earlier episode: it is no longer on the table.
      agent::ActionResult r;
      r.outcome = agent::ActionOutcome::kFailed;
      r.message = fmt::format("\"{}\" is no longer on the table", action.object);
      return r;
    }
    agent::RobotAction inner = action;
    if (current) inner.object = "o1";
    CURIO_ASSIGN_OR_RETURN(agent::ActionResult r, inner_->Execute(inner));
    if (current && Teaching() == agent::TeachingMode::kTutorAssisted) Answer(action, now);
    return r;
  }

 private:
  std::string CurrentId() const { return fmt::format("s{:02d}", completed_ + 1); }
  const session::ObjectModel& Current() const {
    return session::Catalogue().at(stream_[static_cast<std::size_t>(completed_)].model);
  }
  agent::TeachingMode Teaching() const {
    return completed_ < bootstrap_ ? agent::TeachingMode::kTutorDriven : mode_;
  }
  std::string Noisy(const std::string& c, const std::string& v) {
    if (opt_.noise <= 0.0 || !rng_.Bernoulli(opt_.noise)) return v;
    std::vector<std::string> wrong;
    if (c == "colour") {
      wrong = session::CatalogueColours();
    } else if (c == "shape") {
      wrong = {"compact", "elongated"};
    } else {
      for (const auto& m : session::Catalogue()) wrong.push_back(m.type);
    }
    wrong.erase(std::remove(wrong.begin(), wrong.end(), v), wrong.end());
    return wrong[static_cast<std::size_t>(rng_.UniformInt(wrong.size()))];
  }
  void Say(double t, std::string text) { said_.push_back({t, std::move(text), 0}); }

  bool EpisodeOver() const {
    const double now = Now();
    if (asked_for_object_) return true;
    if (now - episode_start_ >= opt_.episode) return true;
    if (!said_.empty()) return false;
    return now - last_robot_ >= opt_.patience;
  }

  void Next() {
    offset_ = Now();
    const StreamObject& s = stream_[static_cast<std::size_t>(completed_)];
    inner_ = std::make_unique<session::SimWorld>(LoneDraw(s),
                                                 session::TutorOptions{},
                                                 session::SimWorldOptions{},
                                                 session::SensorModel{},
                                                 s.seed);
    episode_start_ = offset_;
    last_robot_ = offset_;
    asked_for_object_ = false;
    if (Teaching() == agent::TeachingMode::kTutorDriven) {
      // Puts the object down and names all its properties, one utterance per label.
      const session::ObjectModel& m = Current();
      for (const std::string& c : concepts_)
        Say(offset_ + 1.0, session::TellThisText(c, Noisy(c, TrueValue(m, c))));
    }
  }

  void Answer(const agent::RobotAction& a, double now) {
    using K = agent::ActionKind;
    const session::ObjectModel& m = Current();
    const double t = now + 1.0;
    if (a.kind == K::kAskThisOpen) {
      Say(t, session::AnswerOpenText(a.concept_name, Noisy(a.concept_name, TrueValue(m, a.concept_name))));
    } else if (a.kind == K::kAskThisPolar) {
      const std::string told = Noisy(a.concept_name, TrueValue(m, a.concept_name));
      Say(t, told == a.value ? "Yes." : "No. " + session::TellThisText(a.concept_name, told));
    }
  }

  std::vector<StreamObject> stream_;
  agent::TeachingMode mode_;
  int bootstrap_ = 0;
  LearningOptions opt_;
  std::vector<std::string> concepts_;
  Rng rng_;
  std::unique_ptr<session::SimWorld> inner_;
  double offset_ = 0.0;
  double episode_start_ = 0.0;
  double last_robot_ = 0.0;
  bool asked_for_object_ = false;
  bool finished_ = false;
  int completed_ = 0;
  std::int64_t utterances_ = 0;
  std::int64_t words_ = 0;
  std::vector<agent::TutorUtterance> said_;
};

std::vector<std::string> SplitList(const std::string& list) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    out.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

Result<std::vector<agent::TeachingMode>> ParseModes(const std::string& list) {
  std::vector<agent::TeachingMode> out;
  for (const std::string& name : SplitList(list)) {
    auto m = agent::ParseTeachingMode(name);
    if (!m.ok()) return m.error().WithContext("--modes");
    if (std::find(out.begin(), out.end(), *m) == out.end()) out.push_back(*m);
  }
  return out;
}

Result<std::vector<std::string>> ParseConcepts(const std::string& list) {
  std::vector<std::string> out;
  for (const std::string& c : SplitList(list)) {
    const auto& all = agent::Concepts();
    if (std::find(all.begin(), all.end(), c) == all.end())
      return InvalidArgument(fmt::format("--concepts: unknown concept \"{}\" (colour, shape, type)", c));
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

Result<agent::CurveRun> RunCurve(agent::TeachingMode mode,
                                 int run,
                                 const std::vector<StreamObject>& stream,
                                 const std::vector<agent::LabelledView>& heldout,
                                 const LearningOptions& opt,
                                 const std::vector<std::string>& concepts,
                                 std::uint64_t seed,
                                 Context& ctx,
                                 json::OrderedJson* stats,
                                 std::string* trace_text) {
  agent::CurveRun curve;
  curve.mode = mode;
  curve.run = run;
  curve.seed = seed;
  CURIO_ASSIGN_OR_RETURN(auto interpreter, MakeInterpreter());
  agent::AgentOptions aopt;
  aopt.views.clear();  // one object at a time, in view: nothing to explore
  aopt.ask_questions = mode != agent::TeachingMode::kAutonomous;
  aopt.motivation.ask_uncertainty = opt.ask_uncertainty;
  aopt.motivation.learn_min_gain = opt.min_gain;
  aopt.thresholds.corroborate = opt.corroborate;
  StreamWorld world(stream, mode, opt.bootstrap, opt, concepts, seed);
  const bool percept = opt.features == "percept";
  CURIO_ASSIGN_OR_RETURN(
      agent::Agent a,
      agent::Agent::Create(aopt,
                           percept ? std::make_unique<agent::KdeModels>(
                                         agent::PerceptLearnerOptions(),
                                         agent::PerceptFeatureSpaces())
                                   : std::make_unique<agent::KdeModels>(),
                           std::move(interpreter)));
  auto measure = [&]() -> Status {
    agent::CurvePoint p;
    p.objects = static_cast<int>(curve.points.size());
    p.utterances = world.utterances();
    p.words = world.words();
    CURIO_ASSIGN_OR_RETURN(p.accuracy, agent::RecognitionAccuracy(a.models(), heldout));
    curve.points.push_back(std::move(p));
    return Status::Ok();
  };
  CURIO_RETURN_IF_ERROR(measure());
  agent::TraceSink sink;
  if (trace_text != nullptr)
    sink = [trace_text](const agent::TraceRecord& r) { *trace_text += agent::TraceLine(r) + "\n"; };
  while (!world.Finished()) {
    if (ctx.interrupted()) return Cancelled("interrupted");
    Status s = a.Step(world, sink, nullptr);
    if (!s.ok() && !(s.code() == StatusCode::kFailedPrecondition && world.Finished())) return s;
    while (static_cast<int>(curve.points.size()) <= world.completed()) CURIO_RETURN_IF_ERROR(measure());
  }
  *stats = a.stats().ToJson();
  return curve;
}

Status RunLearning(Context& ctx, const LearningOptions& opt) {
  CURIO_RETURN_IF_ERROR(opt.Validate());
  CURIO_ASSIGN_OR_RETURN(std::vector<agent::TeachingMode> modes, ParseModes(opt.modes));
  CURIO_ASSIGN_OR_RETURN(std::vector<std::string> concepts, ParseConcepts(opt.concepts));
  Timer timer;
  CURIO_ASSIGN_OR_RETURN(std::vector<agent::LabelledView> heldout,
                         HeldOutViews(opt.heldout_views, concepts, ctx.seed()));
  ProgressFn progress = ctx.Progress("learning");
  const int total = opt.runs * static_cast<int>(modes.size());
  std::vector<agent::CurveRun> curves;
  json::OrderedJson runs = json::OrderedJson::array();
  for (int run = 0; run < opt.runs; ++run) {
    // One stream per run, the same for every mode (paired comparison).
    Rng rng = Rng(ctx.seed()).Stream(static_cast<std::uint64_t>(run));
    std::vector<std::size_t> order;
    std::vector<StreamObject> stream;
    while (static_cast<int>(stream.size()) < opt.objects) {
      if (order.empty()) {
        for (std::size_t m = 0; m < session::Catalogue().size(); ++m) order.push_back(m);
        rng.Shuffle(order);
      }
      stream.push_back(DrawPlacement(rng, order.back()));
      order.pop_back();
    }
    const std::uint64_t run_seed = rng.Next();
    for (agent::TeachingMode mode : modes) {
      json::OrderedJson stats;
      std::string trace_text;
      CURIO_ASSIGN_OR_RETURN(
          agent::CurveRun c,
          RunCurve(mode, run, stream, heldout, opt, concepts, run_seed, ctx, &stats,
                   opt.out.empty() ? nullptr : &trace_text));
      if (!opt.out.empty()) {
        const std::string dir =
            fmt::format("{}/run_{:03d}/{}", opt.out, run, agent::TeachingModeName(mode));
        CURIO_RETURN_IF_ERROR(EnsureDirectory(dir));
        CURIO_RETURN_IF_ERROR(WriteFileAtomically(dir + "/trace.jsonl", trace_text));
      }
      const agent::CurvePoint& last = c.points.back();
      runs.push_back({{"run", run},
                      {"mode", agent::TeachingModeName(mode)},
                      {"seed", run_seed},
                      {"utterances", last.utterances},
                      {"words", last.words},
                      {"accuracy", last.MeanAccuracy()},
                      {"accuracy_per_concept", last.accuracy},
                      {"agent", stats}});
      curves.push_back(std::move(c));
      if (progress && !progress(static_cast<long>(curves.size()), total, "runs"))
        return Cancelled("interrupted");
    }
  }
  CURIO_ASSIGN_OR_RETURN(std::vector<agent::ModeSummary> summary, agent::SummariseCurves(curves));
  if (!opt.csv.empty()) CURIO_RETURN_IF_ERROR(WriteFileAtomically(opt.csv, agent::CurvesCsv(summary)));
  if (!opt.svg.empty()) {
    CURIO_ASSIGN_OR_RETURN(
        std::string svg,
        agent::CurvesSvg(summary,
                         fmt::format("Learning curves: {} objects, {} runs, seed {}",
                                     opt.objects,
                                     opt.runs,
                                     ctx.seed())));
    CURIO_RETURN_IF_ERROR(WriteFileAtomically(opt.svg, svg));
  }
  const double seconds = timer.ElapsedSeconds();
  ctx.results()["modes"] = agent::ToJson(summary);
  ctx.results()["runs"] = runs;
  ctx.results()["heldout_views"] = heldout.size();
  json::OrderedJson reach = json::OrderedJson::array();
  std::ostream& out = ctx.out();
  out << fmt::format(
      "Learning curves over {} runs x {} objects (seed {}, tutor noise {:g}, {} held-out views):\n\n",
      opt.runs, opt.objects, ctx.seed(), opt.noise, heldout.size());
  out << "| mode | utterances | words | accuracy (median) | colour | shape | type |\n"
         "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& m : summary) {
    const agent::SummaryPoint& p = m.points.back();
    auto conc = [&](const char* c) {
      auto it = p.by_concept.find(c);
      return it == p.by_concept.end() ? 0.0 : it->second.median;
    };
    out << fmt::format("| {} | {:g} | {:g} | {:.3f} | {:.3f} | {:.3f} | {:.3f} |\n",
                       agent::TeachingModeName(m.mode), p.utterances.median, p.words.median,
                       p.accuracy.median, conc("colour"), conc("shape"), conc("type"));
  }
  out << "\nTutor utterances needed to reach a fraction of tutor-driven's final accuracy:\n";
  for (double f : {0.8, 0.9, 0.95, 1.0}) {
    for (const agent::EffortToReach& e :
         agent::EffortToReachTarget(summary, agent::TeachingMode::kTutorDriven, f)) {
      reach.push_back(agent::ToJson(e));
      out << fmt::format("  {:>3.0f}% ({:.3f}) {:<15} {}\n", 100.0 * f, e.target,
                         agent::TeachingModeName(e.mode),
                         e.utterances ? fmt::format("{:g} utterances after {} objects{}",
                                                    *e.utterances, *e.objects,
                                                    e.ratio ? fmt::format(" ({:.2f}x tutor-driven)", *e.ratio) : "")
                                      : std::string("not reached"));
    }
  }
  ctx.results()["effort_to_reach"] = reach;
  out << fmt::format("{:.1f} s\n", seconds);
  return Status::Ok();
}

}  // namespace

void Register_eval(CLI::App& app, CommandRegistry& registry) {
  CLI::App* g = registry.Add(app, "eval", "Evaluations of the agent (paper §4.2)");
  static Table5Options t5;
  CLI::App* t = registry.Add(*g,
                             "table5",
                             "Closed-loop runs of the Table 4 script, checked into Table 5",
                             [](Context& ctx) { return RunTable5(ctx, t5); });
  registry.Bind(t, "--runs", t5.runs, "number of runs (each draws objects, places, concepts)");
  registry.Bind(t, "--noise", t5.noise, "probability that a tutor answer is wrong");
  registry.Bind(t, "--out", t5.out, "folder for each run's trace.jsonl and truth.json");
  registry.Bind(t,
                "--pretrain-views",
                t5.pretrain_views,
                "weak pre-training: views of each held-out catalogue object (0: none)");
  static LearningOptions lo;
  CLI::App* l = registry.Add(*g,
                             "learning",
                             "Learning curves: held-out recognition accuracy versus tutor effort",
                             [](Context& ctx) { return RunLearning(ctx, lo); });
  registry.Bind(l, "--runs", lo.runs, "number of runs (each draws its own stream of objects)");
  registry.Bind(l, "--objects", lo.objects, "objects in each run's stream");
  registry.Bind(l, "--heldout-views", lo.heldout_views, "held-out views per catalogue object");
  registry.Bind(l, "--modes", lo.modes, "comma-separated: tutor_driven,tutor_assisted,autonomous");
  registry.Bind(l, "--concepts", lo.concepts, "comma-separated concepts perceived and taught");
  registry.Bind(l, "--bootstrap", lo.bootstrap,
                "first objects of every run taught tutor-driven in every mode");
  registry.Bind(l, "--noise", lo.noise, "probability that a tutor answer is wrong");
  registry.Bind(l, "--patience", lo.patience, "seconds an idle robot gets before the next object");
  registry.Bind(l, "--episode", lo.episode, "seconds at most per object");
  registry.Bind(l, "--ask-uncertainty", lo.ask_uncertainty,
                "ask only above this normalised uncertainty (George 0.1; 0: learn every concept)");
  registry.Bind(l, "--min-gain", lo.min_gain,
                "raise a learning motive only above this expected information gain of a label");
  registry.BindFlag(l, "--corroborate", lo.corroborate,
                    "learn alone what another concept of the object corroborates (curio's own)");
  registry.Bind(l, "--csv", lo.csv, "write the curves (median and mean per point) as CSV");
  registry.Bind(l, "--svg", lo.svg, "write the plot of accuracy versus utterances as SVG");
  registry.Bind(l, "--features", lo.features,
                "learners: percept (chroma hue, feature units, George's regulariser) or raw");
  registry.Bind(l, "--out", lo.out, "folder for each run's and mode's trace.jsonl");
}

}  // namespace curio::cli
