// SPDX-License-Identifier: MIT
// Recording generator: scripted tutor (Table 4) + scripted robot (its expected actions).
#include "curio/session/simulate.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "curio/session/writer.h"

namespace curio::session {

namespace fs = std::filesystem;
using agent::ActionKind;

Status SimulateOptions::Validate() const {
  if (scenario != "table4")
    return InvalidArgument(fmt::format("SimulateOptions::scenario = \"{}\"; must be \"table4\"", scenario));
  if (runs < 1) return InvalidArgument(fmt::format("SimulateOptions::runs = {}; must be >= 1", runs));
  if (!(brightness_range >= 0.0 && brightness_range <= 100.0))
    return InvalidArgument(fmt::format(
        "SimulateOptions::brightness_range = {}; must be in [0, 100]", brightness_range));
  if (!(polar_correct >= 0.0 && polar_correct <= 1.0))
    return InvalidArgument(
        fmt::format("SimulateOptions::polar_correct = {}; must be in [0, 1]", polar_correct));
  CURIO_RETURN_IF_ERROR(tutor.Validate());
  CURIO_RETURN_IF_ERROR(sensor.Validate());
  return world.Validate();
}

std::string SimulateSummary::Summary() const {
  return fmt::format("{} recording{}, {} frames, {} utterances, {} expected robot actions",
                     dirs.size(), dirs.size() == 1 ? "" : "s", frames, utterances,
                     expected_actions);
}

namespace {

/// Table 3 name of a robot action (as agent::ActionName, kept here so session needs only the
/// agent's header).
std::string Table3Name(ActionKind k) {
  switch (k) {
    case ActionKind::kAttend: return "attend";
    case ActionKind::kLookAround: return "lookAround";
    case ActionKind::kPoint: return "point";
    case ActionKind::kRetractArm: return "retractArm";
    case ActionKind::kAskThisOpen: return "askThisOpen";
    case ActionKind::kAskThisPolar: return "askThisPolar";
    case ActionKind::kAskForObject: return "askForObject";
    case ActionKind::kAnswerValue: return "answerValue";
    case ActionKind::kAskIfValue: return "askIfValue";
    case ActionKind::kAskIfPoint: return "askIfPoint";
    case ActionKind::kAcknowledge: return "acknowledge";
    case ActionKind::kUpdate: return "update";
    case ActionKind::kUnlearn: return "unlearn";
    case ActionKind::kSay: return "say";
    case ActionKind::kAskToShow: return "askToShow";
    case ActionKind::kLearnView: return "learnView";
  }
  return "say";
}

struct RobotLine {
  double time;
  std::string text;
  std::string object;
  int script_line;
  json::Json parsed;
};

/// Drives a SimWorld with the expected robot behaviour of Table 4 and records everything.
class ScriptedRun {
 public:
  ScriptedRun(SimWorld& world, RecordingWriter& writer, Rng rng, double polar_correct)
      : world_(world), writer_(writer), rng_(rng), polar_correct_(polar_correct) {}

  Status Run() {
    const ScenarioDraw& d = world_.tutor().draw();
    const std::string o1 = d.objects[0].id, o2 = d.objects[1].id, o3 = d.objects[2].id;
    CURIO_RETURN_IF_ERROR(Observe());
    CURIO_RETURN_IF_ERROR(Do(Act(ActionKind::kAttend, o1), 2));
    CURIO_RETURN_IF_ERROR(AnalyseAndLearn(o1, d.learn_concept[0], 3));
    CURIO_RETURN_IF_ERROR(LookAt(o2, 6));
    CURIO_RETURN_IF_ERROR(Do(Act(ActionKind::kAttend, o2), 7));
    CURIO_RETURN_IF_ERROR(AnalyseAndLearn(o2, d.learn_concept[1], 8));
    CURIO_RETURN_IF_ERROR(LookAt("", 11));
    // Line 12: askForObject(v) with the value of the object the tutor will show.
    {
      const std::string c = d.request_concept, v = d.Value(o3, c);
      agent::RobotAction a = Act(ActionKind::kAskForObject, "", c, v);
      a.utterance = AskForObjectText(c, v);
      CURIO_RETURN_IF_ERROR(Do(a, 12));
    }
    CURIO_RETURN_IF_ERROR(WaitFor([&] {
      return std::any_of(world_.scene().objects.begin(), world_.scene().objects.end(),
                         [&](const PlacedObject& o) { return o.id == o3; });
    }));
    CURIO_RETURN_IF_ERROR(Do(Act(ActionKind::kAttend, o3), 14));
    CURIO_RETURN_IF_ERROR(WaitForTutor(15));
    CURIO_RETURN_IF_ERROR(Do(Act(ActionKind::kUpdate, o3, last_.concept_name, last_.value), 16));
    CURIO_RETURN_IF_ERROR(AnalyseAndLearn(o3, d.learn_concept[2], 17));
    // Lines 20-30: the tutor's three questions.
    const ScenarioDraw& dd = world_.tutor().draw();  // o3 may have been swapped on request
    CURIO_RETURN_IF_ERROR(WaitForTutor(20));
    CURIO_RETURN_IF_ERROR(Answer(dd.questions[0], 21));
    CURIO_RETURN_IF_ERROR(WaitForTutor(22));
    {
      const TutorQuestion& q = dd.questions[1];
      agent::RobotAction a = Act(ActionKind::kAskIfValue, q.referent, "type", q.disambiguator);
      a.utterance = AskIfValueText("type", q.disambiguator);
      CURIO_RETURN_IF_ERROR(Do(a, 23));
      CURIO_RETURN_IF_ERROR(WaitForTutor(24));
      CURIO_RETURN_IF_ERROR(Answer(q, 25));
    }
    CURIO_RETURN_IF_ERROR(WaitForTutor(26));
    {
      const TutorQuestion& q = dd.questions[2];
      CURIO_RETURN_IF_ERROR(Do(Act(ActionKind::kPoint, q.referent), 27));
      agent::RobotAction a = Act(ActionKind::kAskIfPoint, q.referent);
      a.utterance = "Do you mean this one?";
      CURIO_RETURN_IF_ERROR(Do(a, 28));
      CURIO_RETURN_IF_ERROR(WaitForTutor(29));
      CURIO_RETURN_IF_ERROR(Answer(q, 30));
    }
    // Let the world deliver what is still pending.
    for (int i = 0; i < 4 && !world_.Finished(); ++i) CURIO_RETURN_IF_ERROR(Observe());
    return Status::Ok();
  }

  Truth MakeTruth() const {
    const ScenarioDraw& d = world_.tutor().draw();
    Truth t;
    for (const auto& o : d.objects) {
      const ObjectModel& m = Catalogue().at(o.model);
      t.objects.push_back({o.id, m.type, m.colour, m.shape});
    }
    for (const auto& p : world_.scene().table.places) t.places.push_back({p.id, p.x, p.y});
    t.expected_actions = expected_;
    t.frames = frames_;
    t.scenario = d.ToJson();
    // Transcript: tutor speech (from the tutor's log) and robot speech, in time order.
    struct Line {
      double time;
      int order;
      Utterance u;
      std::string referent;
      int script_line;
    };
    std::vector<Line> lines;
    int order = 0;
    for (const TutorEvent& e : world_.tutor_log()) {
      if (e.act == "put" || e.act == "remove") {
        t.events.push_back({e.time, e.act, e.object, e.place});
        continue;
      }
      json::Json parsed = {{"act", e.act}};
      if (!e.concept_name.empty()) parsed["concept"] = e.concept_name;
      if (!e.value.empty()) parsed["value"] = e.value;
      lines.push_back({e.time, order++, {e.time, "tutor", e.text, parsed}, e.object,
                       e.script_line});
    }
    for (const RobotLine& r : robot_lines_)
      lines.push_back({r.time, order++, {r.time, "robot", r.text, r.parsed}, r.object,
                       r.script_line});
    std::stable_sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) {
      return a.time < b.time || (a.time == b.time && a.order < b.order);
    });
    int n = 0;
    for (const Line& l : lines) {
      ++n;
      t.utterances.push_back({n, l.referent, l.script_line});
    }
    transcript_.clear();
    for (const Line& l : lines) transcript_.push_back(l.u);
    return t;
  }
  const std::vector<Utterance>& transcript() const { return transcript_; }

 private:
  static agent::RobotAction Act(ActionKind k, const std::string& object, const std::string& c = "",
                                const std::string& v = "") {
    agent::RobotAction a;
    a.kind = k;
    a.object = object;
    a.concept_name = c;
    a.value = v;
    return a;
  }

  Status Observe() {
    if (world_.Finished()) return Status::Ok();  // the tutor's script has ended
    CURIO_ASSIGN_OR_RETURN(agent::Observation obs, world_.Observe());
    if (obs.frame) {
      const RenderedFrame& f = *world_.last_frame();
      CURIO_RETURN_IF_ERROR(writer_.AddFrame(obs.time, f.color, f.depth, world_.camera().Pose()));
      FrameTruth ft = f.Truth(writer_.frame_count() - 1);
      ft.pan = std::round(obs.view.pan * 1e6) / 1e6;
      ft.tilt = std::round(obs.view.tilt * 1e6) / 1e6;
      frames_.push_back(std::move(ft));
    }
    heard_ += obs.utterances.size();
    return Status::Ok();
  }

  /// Observes until `done()` or the world ends (bounded).
  template <typename Fn>
  Status WaitFor(Fn done) {
    for (int i = 0; i < 400 && !done(); ++i) {
      if (world_.Finished()) return Internal("the simulated session ended while waiting");
      CURIO_RETURN_IF_ERROR(Observe());
    }
    if (!done()) return Internal("the scripted tutor did not react within 400 ticks");
    return Status::Ok();
  }

  /// Waits for the tutor's next utterance of script line `line`; remembers it in last_.
  Status WaitForTutor(int line) {
    const std::size_t seen = log_seen_;
    Status st = WaitFor([&] {
      const auto& log = world_.tutor_log();
      for (std::size_t i = seen; i < log.size(); ++i)
        if (log[i].script_line == line && !log[i].text.empty()) return true;
      return false;
    });
    CURIO_RETURN_IF_ERROR(st);
    const auto& log = world_.tutor_log();
    for (std::size_t i = seen; i < log.size(); ++i)
      if (log[i].script_line == line && !log[i].text.empty()) {
        last_ = log[i];
        log_seen_ = i + 1;
      }
    return Status::Ok();
  }

  Status Do(const agent::RobotAction& a, int line) {
    expected_.push_back({line, world_.Now(), Table3Name(a.kind), a.object,
                         a.concept_name, a.value});
    if (!a.utterance.empty()) {
      json::Json parsed = {{"act", Table3Name(a.kind)}};
      if (!a.concept_name.empty()) parsed["concept"] = a.concept_name;
      if (!a.value.empty()) parsed["value"] = a.value;
      robot_lines_.push_back({world_.Now(), a.utterance, a.object, line, parsed});
    }
    CURIO_ASSIGN_OR_RETURN(agent::ActionResult r, world_.Execute(a));
    (void)r;
    return Observe();
  }

  Status LookAt(const std::string& object, int line) {
    agent::RobotAction a = Act(ActionKind::kLookAround, "");
    const PlacedObject* o = world_.tutor().draw().Object(object);
    if (o != nullptr) {
      const PanTilt v = world_.camera().LookAt({o->xy.x(), o->xy.y(), 0.05});
      a.view = {v.pan, v.tilt};
    } else {
      a.view = {world_.camera().view.pan, world_.camera().view.tilt};  // the world sweeps
    }
    return Do(a, line);
  }

  /// analyseAsk(o) := askThisOpen(c) | askThisPolar(v) | /, then answer(o, c, v) and update.
  Status AnalyseAndLearn(const std::string& o, const std::string& c, int line) {
    const ScenarioDraw& d = world_.tutor().draw();
    const std::string truth = d.Value(o, c);
    const std::uint64_t choice = rng_.UniformInt(4);
    if (choice == 0) {  // askThisOpen(c)
      agent::RobotAction a = Act(ActionKind::kAskThisOpen, o, c);
      a.utterance = AskThisOpenText(c);
      CURIO_RETURN_IF_ERROR(Do(a, line));
      CURIO_RETURN_IF_ERROR(WaitForTutor(line + 1));
    } else if (choice == 1) {  // askThisPolar(v), right or wrong hypothesis
      std::string v = truth;
      if (!rng_.Bernoulli(polar_correct_)) {
        const std::vector<std::string> alts =
            c == "colour" ? CatalogueColours()
                          : (c == "shape" ? std::vector<std::string>{"compact", "elongated"}
                                          : std::vector<std::string>{});
        std::vector<std::string> wrong;
        for (const auto& x : alts)
          if (x != truth) wrong.push_back(x);
        if (c == "type")
          for (const auto& m : Catalogue())
            if (m.type != truth) wrong.push_back(m.type);
        v = wrong[static_cast<std::size_t>(rng_.UniformInt(wrong.size()))];
      }
      agent::RobotAction a = Act(ActionKind::kAskThisPolar, o, c, v);
      a.utterance = AskThisPolarText(c, v);
      CURIO_RETURN_IF_ERROR(Do(a, line));
      CURIO_RETURN_IF_ERROR(WaitForTutor(line + 1));
    } else if (choice == 2) {  // '/': autonomous update, the tutor stays silent
      return Do(Act(ActionKind::kUpdate, o, c, truth), line + 2);
    } else {  // '/': the robot waits; the tutor takes the initiative with tellThis(v)
      CURIO_RETURN_IF_ERROR(WaitForTutor(line + 1));
    }
    const std::string v = last_.value.empty() ? truth : last_.value;
    const std::string cc = last_.concept_name.empty() ? c : last_.concept_name;
    return Do(Act(ActionKind::kUpdate, o, cc, v), line + 2);
  }

  Status Answer(const TutorQuestion& q, int line) {
    const std::string v = world_.tutor().draw().Value(q.referent, q.concept_name);
    agent::RobotAction a = Act(ActionKind::kAnswerValue, q.referent, q.concept_name, v);
    a.certainty = "certain";
    a.utterance = AnswerValueText(q.concept_name, v);
    return Do(a, line);
  }

  SimWorld& world_;
  RecordingWriter& writer_;
  Rng rng_;
  double polar_correct_;
  std::vector<ExpectedAction> expected_;
  std::vector<FrameTruth> frames_;
  std::vector<RobotLine> robot_lines_;
  mutable std::vector<Utterance> transcript_;
  TutorEvent last_;
  std::size_t log_seen_ = 0;
  std::size_t heard_ = 0;
};

}  // namespace

Result<SimulateSummary> Simulate(const SimulateOptions& options, const std::string& out_dir,
                                 const ProgressFn& progress) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  SimulateSummary summary;
  const Rng root(options.seed);
  for (int run = 0; run < options.runs; ++run) {
    if (!ReportProgress(progress, run, options.runs, "simulate"))
      return Cancelled(fmt::format("interrupted after {} of {} runs", run, options.runs));
    Rng run_rng = root.Stream(static_cast<std::uint64_t>(run));
    ScenarioDraw draw = DrawTable4(run_rng);
    SimWorldOptions wopt = options.world;
    wopt.brightness += std::round(run_rng.Uniform(-options.brightness_range,
                                                  options.brightness_range));
    const std::uint64_t world_seed = run_rng.Next();
    SimWorld world(draw, options.tutor, wopt, options.sensor, world_seed);
    const std::string dir = (fs::path(out_dir) / fmt::format("run_{:03d}", run)).string();
    SensorInfo sensor;
    sensor.name = "simulated-kinect";
    sensor.intrinsics = world.camera().intrinsics;
    sensor.depth_scale = 0.001;
    WriterOptions wo;
    wo.overwrite = options.overwrite;
    CURIO_ASSIGN_OR_RETURN(RecordingWriter writer, RecordingWriter::Create(dir, sensor, wo));
    ScriptedRun scripted(world, writer, run_rng.Stream(7), options.polar_correct);
    CURIO_RETURN_IF_ERROR(scripted.Run().WithContext(fmt::format("run {}", run)));
    Truth truth = scripted.MakeTruth();
    truth.scenario["name"] = options.scenario;
    truth.scenario["run"] = run;
    truth.scenario["seed"] = options.seed;
    truth.scenario["brightness"] = wopt.brightness;
    for (const Utterance& u : scripted.transcript()) writer.AddUtterance(u);
    summary.frames += writer.frame_count();
    summary.utterances += static_cast<int>(scripted.transcript().size());
    summary.expected_actions += static_cast<int>(truth.expected_actions.size());
    writer.SetTruth(std::move(truth));
    writer.SetSource({{"generator", "curio simulate"},
                      {"scenario", options.scenario},
                      {"seed", options.seed},
                      {"run", run},
                      {"answer_noise", options.tutor.answer_noise}});
    CURIO_RETURN_IF_ERROR(writer.Finish());
    summary.dirs.push_back(dir);
  }
  ReportProgress(progress, options.runs, options.runs, "simulate");
  return summary;
}

}  // namespace curio::session
