// SPDX-License-Identifier: MIT
// `curio parse "text" ...`: the logical form and the recognised intention of tutor utterances
// (said in order, the dialogue context carried from one to the next).
// `curio say INTENTION-JSON`: the sentence that realises a robot intention.
#include <fmt/format.h>

#include <ostream>
#include <string>
#include <vector>

#include "curio/cli/app.h"
#include "curio/dialogue/dialogue.h"

namespace curio::cli {
namespace {

struct ParseCommandOptions {
  std::vector<std::string> utterances;
  std::string pending;  // JSON of the robot's pending question before the first utterance
  std::string rules;    // intention rules; empty = installed default
};

struct SayCommandOptions {
  std::string intention;
  std::string rules;
};

std::string Constraints(const std::vector<dialogue::Constraint>& cs) {
  std::string s;
  for (const auto& c : cs)
    s += fmt::format("{}{}={}", s.empty() ? "" : ", ", dialogue::ConceptSetName(c.set), c.value);
  return s;
}

void PrintIntention(std::ostream& out, const dialogue::Intention& in) {
  out << fmt::format("  logical form: {}\n", in.logical_form.ToString());
  out << fmt::format("  intention:    {} ({} / {}), rule {}, cost {:.2f}\n",
                     dialogue::IntentionKindName(in.kind), dialogue::IntentionTypeName(in.type),
                     dialogue::IntentionSubtypeName(in.subtype), in.rule, in.cost);
  if (in.feature) out << fmt::format("  feature:      {}\n", dialogue::ConceptSetName(*in.feature));
  if (!in.hypothesis.empty()) out << fmt::format("  hypothesis:   {}\n", in.hypothesis);
  if (!in.asserted.empty())
    out << fmt::format("  asserted:     {} (polarity {})\n", Constraints(in.asserted),
                       in.asserted_polarity.value_or(true) ? "positive" : "negative");
  else if (in.asserted_polarity)
    out << fmt::format("  polarity:     {}\n", *in.asserted_polarity ? "yes" : "no");
  if (!in.action.empty()) out << fmt::format("  action:       {}\n", in.action);
  out << fmt::format("  about:        {} [{}]{}{}\n", dialogue::DeixisName(in.about.deixis),
                     Constraints(in.about.constraints), in.anaphoric ? " (from context)" : "",
                     in.about_id.empty() ? "" : " = " + in.about_id);
  if (in.answers)
    out << fmt::format("  answers:      the robot's {} question about {}{}\n",
                       dialogue::QuestionKindName(in.answers->kind),
                       dialogue::ConceptSetName(in.answers->feature),
                       in.answers->hypothesis.empty() ? "" : " (" + in.answers->hypothesis + ")");
  if (!in.new_values.empty()) out << fmt::format("  new values:   {}\n", Constraints(in.new_values));
  for (const auto& a : in.assertions) out << fmt::format("  to check:     {}\n", a);
}

Result<dialogue::DialogueState> MakeState(const std::string& rules) {
  dialogue::DialogueOptions options;
  options.rules_path = rules;
  return dialogue::DialogueState::Create(options);
}

}  // namespace

void Register_dialogue(CLI::App& app, CommandRegistry& registry) {
  auto parse_opts = std::make_shared<ParseCommandOptions>();
  CLI::App* parse = registry.Add(
      app, "parse", "Parse tutor utterances into logical forms and recognise their intentions",
      [parse_opts](Context& ctx) -> Status {
        CURIO_ASSIGN_OR_RETURN(dialogue::DialogueState state, MakeState(parse_opts->rules));
        if (!parse_opts->pending.empty()) {
          CURIO_ASSIGN_OR_RETURN(json::Json j, json::Parse(parse_opts->pending, "--pending"));
          CURIO_ASSIGN_OR_RETURN(dialogue::PendingQuestion q,
                                 dialogue::PendingQuestionFromJson(j, "--pending"));
          state.SetPreviousReferent(q.about, q.about_id);
          state.SetPendingQuestion(q);
        }
        json::OrderedJson items = json::OrderedJson::array();
        Status first_error;
        int index = 0;
        for (const auto& text : parse_opts->utterances) {
          ++index;
          json::OrderedJson item{{"utterance", text}};
          std::ostream& out = ctx.out();
          out << fmt::format("\"{}\"\n", text);
          auto in = dialogue::Interpret(text, state);
          if (in.has_value()) {
            item["ok"] = true;
            item["intention"] = dialogue::ToJson(*in);
            PrintIntention(out, *in);
          } else {
            const Status located =
                in.error().WithLocation(Location{"<utterance " + std::to_string(index) + ">", 0, 0, ""});
            item["ok"] = false;
            item["error"] = in.error().message();
            auto lf = dialogue::ParseUtterance(text, state);
            if (lf.has_value()) item["logical_form"] = dialogue::ToJson(*lf);
            out << "  " << in.error().message() << "\n";
            if (parse_opts->utterances.size() == 1) return located;
            ctx.Warn(located);
          }
          items.push_back(std::move(item));
        }
        ctx.results()["utterances"] = std::move(items);
        ctx.results()["state"] = state.ToJson();
        return Status::Ok();
      });
  parse->add_option("utterances", parse_opts->utterances, "Tutor utterances, said in this order")
      ->required();
  registry.Bind(parse, "--pending", parse_opts->pending,
                "The robot's pending question before the first utterance, as JSON, e.g. "
                "{\"kind\":\"polar\",\"feature\":\"colour\",\"hypothesis\":\"red\"}");
  registry.Bind(parse, "--rules", parse_opts->rules,
                "Intention rules file (default: the installed dialogue/data/intentions.kb)");

  auto say_opts = std::make_shared<SayCommandOptions>();
  CLI::App* say = registry.Add(
      app, "say", "Realise a robot intention (JSON, see docs/dialogue.md) as a sentence",
      [say_opts](Context& ctx) -> Status {
        CURIO_ASSIGN_OR_RETURN(dialogue::DialogueState state, MakeState(say_opts->rules));
        CURIO_ASSIGN_OR_RETURN(json::Json j, json::Parse(say_opts->intention, "<intention>"));
        CURIO_ASSIGN_OR_RETURN(dialogue::RobotIntention in,
                               dialogue::RobotIntentionFromJson(j, "<intention>"));
        CURIO_ASSIGN_OR_RETURN(dialogue::Realisation r, dialogue::Realise(in, state));
        ctx.results()["intention"] = dialogue::ToJson(in);
        ctx.results()["realisation"] = dialogue::ToJson(r);
        std::ostream& out = ctx.out();
        if (r.point && in.target) out << fmt::format("(points at {}) ", in.target->id);
        out << r.text << "\n";
        return Status::Ok();
      });
  say->add_option("intention", say_opts->intention,
                  "Robot intention as JSON, e.g. {\"act\":\"askThisPolar\",\"feature\":\"colour\","
                  "\"value\":\"red\",\"target\":{\"id\":\"o1\"}}")
      ->required();
  registry.Bind(say, "--rules", say_opts->rules, "Intention rules file (default: installed)");
}

}  // namespace curio::cli
