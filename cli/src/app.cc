// SPDX-License-Identifier: MIT
#include "curio/cli/app.h"

#include <fmt/format.h>
#include <unistd.h>

#include <exception>
#include <iostream>
#include <ostream>
#include <streambuf>

#include "curio/cli/exit_codes.h"
#include "curio/cli/progress_bar.h"
#include "curio/core/file.h"
#include "curio/core/log.h"
#include "curio/core/version.h"
#include "curio/core/json_text.h"

namespace curio::cli {
namespace {

constexpr int kSchemaVersion = 1;

class NullBuffer : public std::streambuf {
 protected:
  int overflow(int c) override { return c; }
};

class NullStream : public std::ostream {
 public:
  NullStream() : std::ostream(&buffer_) {}

 private:
  NullBuffer buffer_;
};

json::OrderedJson StatusJson(const Status& s) {
  json::OrderedJson j = json::OrderedJson::object();
  j["code"] = std::string(StatusCodeName(s.code()));
  j["message"] = s.message();
  if (!s.location().empty()) {
    j["file"] = s.location().file;
    j["line"] = s.location().line;
    j["column"] = s.location().column;
    j["field"] = s.location().field;
  }
  return j;
}

std::string CommandPath(const CLI::App* app) {
  std::string path;
  for (const CLI::App* a = app; a != nullptr && a->get_parent() != nullptr; a = a->get_parent()) {
    path = path.empty() ? a->get_name() : a->get_name() + " " + path;
  }
  return path;
}

const CLI::App* DeepestParsed(const CLI::App* app) {
  for (const CLI::App* sub : app->get_subcommands()) {
    if (sub->parsed()) return DeepestParsed(sub);
  }
  return app;
}

void ApplyVerbosity(const GlobalOptions& g) {
  if (g.quiet) {
    log::SetLevel(log::Level::kError);
  } else if (g.verbose >= 3) {
    log::SetLevel(log::Level::kTrace);
  } else if (g.verbose == 2) {
    log::SetLevel(log::Level::kDebug);
  } else if (g.verbose == 1) {
    log::SetLevel(log::Level::kInfo);
  } else {
    log::SetLevel(log::Level::kWarn);
  }
}

}  // namespace

Status GlobalOptions::Validate() const {
  if (threads < 1) {
    return InvalidArgument(fmt::format("GlobalOptions::threads = {}; must be >= 1", threads));
  }
  if (verbose > 0 && quiet) return InvalidArgument("-v and -q cannot be given together");
  return Status::Ok();
}

Context::Context(GlobalOptions global,
                 std::ostream& out,
                 std::ostream& err,
                 const std::atomic<bool>* interrupted)
    : global_(global),
      out_(out),
      err_(err),
      null_(std::make_unique<NullStream>()),
      interrupted_(interrupted) {}

std::ostream& Context::out() { return global_.json ? *null_ : out_; }

Status Context::AddInput(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(std::string hash, HashFile(path));
  json::OrderedJson entry = json::OrderedJson::object();
  entry["path"] = path;
  entry["hash"] = hash;
  inputs_.push_back(std::move(entry));
  return Status::Ok();
}

void Context::Warn(const Status& warning) {
  log::Warn("cli", "{}", warning.ToString());
  warnings_.push_back(warning);
}

ProgressFn Context::Progress(std::string label) {
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  if (!terminal && !global_.progress) {
    return [this](std::int64_t, std::int64_t, std::string_view) { return !interrupted(); };
  }
  auto bar = std::make_shared<ProgressBar>(err_, std::move(label), terminal);
  return [this, bar](std::int64_t done, std::int64_t total, std::string_view stage) {
    bar->Update(done, total, stage);
    if (total > 0 && done >= total) bar->Finish();
    return !interrupted();
  };
}

json::OrderedJson Context::Document(const std::string& command,
                                    const Status& status,
                                    int exit_code) const {
  json::OrderedJson doc = json::OrderedJson::object();
  doc["schema_version"] = kSchemaVersion;
  doc["tool"] = "curio";
  doc["version"] = std::string(Version());
  doc["git_hash"] = std::string(GitHash());
  doc["command"] = command;
  doc["seed"] = global_.seed;
  doc["options"] = options_;
  doc["inputs"] = inputs_;
  doc["results"] = results_;
  json::OrderedJson warnings = json::OrderedJson::array();
  for (const Status& w : warnings_) warnings.push_back(StatusJson(w));
  doc["warnings"] = warnings;
  json::OrderedJson st = StatusJson(status);
  st["exit_code"] = exit_code;
  doc["status"] = st;
  return doc;
}

CLI::App* CommandRegistry::Add(CLI::App& parent,
                               const std::string& name,
                               const std::string& description,
                               Runner run) {
  CLI::App* sub = parent.add_subcommand(name, description);
  if (run) {
    runners_.emplace_back(sub, std::move(run));
  } else {
    sub->require_subcommand(1);
  }
  return sub;
}

CLI::Option* CommandRegistry::BindFlag(CLI::App* app,
                                       const std::string& flag,
                                       bool& field,
                                       const std::string& help,
                                       const std::string& field_name) {
  CLI::Option* opt = app->add_flag(flag, field, help);
  Record(app, opt, field_name, [&field]() { return json::OrderedJson(field); });
  return opt;
}

void CommandRegistry::Record(CLI::App* app,
                             CLI::Option* opt,
                             const std::string& field_name,
                             std::function<json::OrderedJson()> value) {
  std::string name = field_name;
  if (name.empty()) {
    name = opt->get_name(false, true);  // the long name without dashes, or the positional name.
    while (!name.empty() && name.front() == '-') name.erase(name.begin());
    for (char& c : name)
      if (c == '-') c = '_';
  }
  bindings_.push_back({app, std::move(name), std::move(value)});
}

const Runner* CommandRegistry::Find(const CLI::App* app) const {
  for (const auto& [a, run] : runners_)
    if (a == app) return &run;
  return nullptr;
}

void CommandRegistry::ReportOptions(const CLI::App* app, json::OrderedJson& options) const {
  for (const Binding& b : bindings_) {
    for (const CLI::App* a = app; a != nullptr; a = a->get_parent()) {
      if (b.app == a) {
        options[b.name] = b.value();
        break;
      }
    }
  }
}

int RunMain(int argc,
            const char* const* argv,
            const RegisterFn& register_commands,
            std::ostream& out,
            std::ostream& err,
            const std::atomic<bool>* interrupted) {
  GlobalOptions global;
  CLI::App app{
      "curio: a robot learns what things are from a human tutor, and knows what it does "
      "not know.",
      "curio"};
  app.set_version_flag("--version", fmt::format("curio {} (git {})", Version(), GitHash()));
  app.require_subcommand(1);
  app.fallthrough();  // global flags may follow the subcommand name.
  app.add_flag("--json", global.json, "Print exactly one JSON document on stdout");
  app.add_flag("--progress", global.progress, "Show progress on stderr even when not a terminal");
  app.add_flag("-v,--verbose", global.verbose, "More log output on stderr (repeatable)");
  app.add_flag("-q,--quiet", global.quiet, "Only errors on stderr");
  app.add_option("--seed", global.seed, "Seed of every random choice")->capture_default_str();
  app.add_flag("--strict", global.strict, "Treat skipped records as a failure (exit 65)");
  app.add_option("--threads", global.threads, "Worker threads, where a command uses them")
      ->capture_default_str();

  CommandRegistry registry;
  std::string command_name;
  try {
    register_commands(app, registry);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help, --version
      app.exit(e, out, err);
      return kExitOk;
    }
    const std::vector<std::string> rest = app.remaining();
    if (!rest.empty() && app.get_subcommands().empty()) {
      err << "curio: unknown command '" << rest.front() << "'\n\n";
    } else {
      err << "curio: " << e.what() << "\n\n";
    }
    // Usage of the (sub)command that failed, so the user sees what it accepts.
    const CLI::App* deepest = DeepestParsed(&app);
    err << deepest->help();
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "curio: internal error while setting up commands: " << e.what() << "\n";
    return kExitSoftware;
  }

  const CLI::App* chosen = DeepestParsed(&app);
  command_name = CommandPath(chosen);
  Context ctx(global, out, err, interrupted);
  ApplyVerbosity(global);

  Status status;
  try {
    status = global.Validate();
    if (status.ok()) {
      registry.ReportOptions(chosen, ctx.options());
      const Runner* run = registry.Find(chosen);
      if (run == nullptr) {
        status = InvalidArgument(fmt::format("'{}' needs a subcommand", command_name));
      } else {
        status = (*run)(ctx);
      }
    }
  } catch (const InternalError& e) {
    status =
        Internal(fmt::format("internal error (a bug in curio, please report it): {}", e.what()));
  } catch (const std::bad_alloc&) {
    status = ResourceExhausted("out of memory");
  } catch (const std::exception& e) {
    status = Internal(fmt::format("internal error (uncaught exception): {}", e.what()));
  }

  const int code = ExitCodeFor(status, ctx.warnings(), global.strict);
  if (!status.ok()) {
    err << "curio " << command_name << ": " << status.ToString() << "\n";
    if (status.code() == StatusCode::kInvalidArgument) err << "\n" << chosen->help();
  } else if (code != kExitOk) {
    err << "curio " << command_name << ": finished with " << ctx.warnings() << " skipped record(s)"
        << (global.strict ? " (--strict)" : "") << "\n";
  }
  if (global.json) {
    out << json::Dump(ctx.Document(command_name, status, code), 2) << "\n";
  }
  out.flush();
  return code;
}

}  // namespace curio::cli
