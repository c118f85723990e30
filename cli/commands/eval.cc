// SPDX-License-Identifier: MIT
// `curio eval table5`: closed-loop runs of the Table 4 script (session's simulator and scripted
// tutor) with the agent, judged by the independent checker (agent/checker.h) that reads only the
// action trace and the tutor's log; prints Table 5 beside the paper's numbers.
#include <fmt/format.h>

#include <algorithm>
#include <ostream>
#include <string>
#include <vector>

#include "curio/agent/agent.h"
#include "curio/agent/checker.h"
#include "curio/agent/kde_models.h"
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
      d.objects[1].xy = {-5.0, -5.0};  // off the table: only the held-out object is seen
      session::SimWorld w(d,
                          session::TutorOptions{},
                          session::SimWorldOptions{},
                          session::SensorModel{},
                          seed + m * 131 + static_cast<std::uint64_t>(v));
      CURIO_ASSIGN_OR_RETURN(agent::Observation obs, w.Observe());
      for (const agent::Percept& p : obs.percepts) {
        if (p.id != d.objects[0].id || !p.foveated) continue;
        for (const char* c : {"colour", "shape"}) {
          auto f = p.features.find(c);
          if (f == p.features.end()) continue;
          const std::string value = c == std::string("colour") ? cat[m].colour : cat[m].shape;
          CURIO_RETURN_IF_ERROR(models.Learn(c, f->second, value));
        }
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
}

}  // namespace curio::cli
