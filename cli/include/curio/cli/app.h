// SPDX-License-Identifier: MIT
#pragma once

// The curio command-line framework: subcommands register a Runner and bind their flags one-to-one
// onto Options fields; one top-level handler maps Status and exceptions to exit codes
// (STYLE.md §10) and, with --json, prints exactly one JSON document on stdout.

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdint>
#include <cctype>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "curio/core/json.h"
#include "curio/core/progress.h"
#include "curio/core/status.h"

namespace curio::cli {

/// Flags that every subcommand understands (given before or after the subcommand name).
struct GlobalOptions {
  bool json = false;       // one JSON document on stdout instead of human output.
  bool progress = false;   // progress on stderr even when stderr is not a terminal.
  int verbose = 0;         // -v info, -vv debug, -vvv trace.
  bool quiet = false;      // errors only.
  std::uint64_t seed = 0;  // every random choice derives from it.
  bool strict = false;     // skipped records become a failure (exit 65) instead of exit 1.
  int threads = 1;         // worker threads where a command can use them; >= 1.
  Status Validate() const;
};

/// What a running subcommand sees: the global flags, a stream for human output, the JSON result
/// document, inputs and located warnings.
class Context {
 public:
  Context(GlobalOptions global,
          std::ostream& out,
          std::ostream& err,
          const std::atomic<bool>* interrupted);

  const GlobalOptions& global() const { return global_; }
  bool json() const { return global_.json; }
  std::uint64_t seed() const { return global_.seed; }

  /// Human-readable output (stdout). With --json the text is discarded: stdout holds one document.
  std::ostream& out();
  std::ostream& err() { return err_; }

  /// The "results" member of the JSON document.
  json::OrderedJson& results() { return results_; }
  json::OrderedJson& options() { return options_; }
  /// Records an input file with its content hash; NotFound when it does not exist.
  Status AddInput(const std::string& path);
  /// A located, skipped-record warning: logged to stderr, listed in JSON, counted for exit code 1.
  void Warn(const Status& warning);
  int warnings() const { return static_cast<int>(warnings_.size()); }

  /// True once SIGINT arrived; long commands flush partial results and return Cancelled.
  bool interrupted() const { return interrupted_ != nullptr && interrupted_->load(); }
  /// A progress hook for Options::progress: draws a bar on stderr when stderr is a terminal or
  /// --progress was given, and requests cancellation after SIGINT.
  ProgressFn Progress(std::string label);

  json::OrderedJson Document(const std::string& command, const Status& status, int exit_code) const;

 private:
  GlobalOptions global_;
  std::ostream& out_;
  std::ostream& err_;
  std::unique_ptr<std::ostream> null_;
  const std::atomic<bool>* interrupted_;
  json::OrderedJson results_ = json::OrderedJson::object();
  json::OrderedJson options_ = json::OrderedJson::object();
  json::OrderedJson inputs_ = json::OrderedJson::array();
  std::vector<Status> warnings_;
};

using Runner = std::function<Status(Context&)>;

/// Holds the runner of each subcommand and the option binders that report values into JSON.
class CommandRegistry {
 public:
  /// Creates subcommand `name` under `parent`; `run` is called when it is the deepest one parsed.
  /// A subcommand without a runner (a group such as `curio kde`) requires one of its children.
  CLI::App* Add(CLI::App& parent,
                const std::string& name,
                const std::string& description,
                Runner run = nullptr);

  /// Binds `--flag` to an Options field; its final value is reported as options.<field_name>.
  template <typename T>
  CLI::Option* Bind(CLI::App* app,
                    const std::string& flag,
                    T& field,
                    const std::string& help,
                    const std::string& field_name = "") {
    CLI::Option* opt = app->add_option(flag, field, help)->capture_default_str();
    Record(app, opt, field_name, [&field]() { return json::OrderedJson(field); });
    return opt;
  }
  /// Binds a boolean flag (no value).
  CLI::Option* BindFlag(CLI::App* app,
                        const std::string& flag,
                        bool& field,
                        const std::string& help,
                        const std::string& field_name = "");
  /// Binds an enum field through its names; the name is reported in JSON.
  template <typename E>
  CLI::Option* BindEnum(CLI::App* app,
                        const std::string& flag,
                        E& field,
                        std::vector<std::pair<std::string, E>> names,
                        const std::string& help,
                        const std::string& field_name = "") {
    std::map<std::string, E> map(names.begin(), names.end());
    // The help and the error list the names only (CLI11's CheckedTransformer prints the enum's
    // values, which for a uint8_t enum are control characters). Names match case-insensitively.
    std::string listed;
    for (const auto& [n, v] : map) listed += (listed.empty() ? "" : "|") + n;
    auto lower = [](std::string t) {
      for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return t;
    };
    CLI::Validator names_only(
        [map, listed, lower](std::string& input) -> std::string {
          for (const auto& [n, v] : map)
            if (lower(n) == lower(input)) {
              input = std::to_string(static_cast<long long>(v));
              return "";
            }
          return "\"" + input + "\" is not one of {" + listed + "}";
        },
        "{" + listed + "}");
    CLI::Option* opt = app->add_option(flag, field, help)->transform(names_only);
    Record(app, opt, field_name, [&field, names]() {
      for (const auto& [n, v] : names)
        if (v == field) return json::OrderedJson(n);
      return json::OrderedJson(nullptr);
    });
    return opt;
  }

  const Runner* Find(const CLI::App* app) const;
  /// Writes the bound values of `app` and its parsed ancestors into `options`.
  void ReportOptions(const CLI::App* app, json::OrderedJson& options) const;

 private:
  void Record(CLI::App* app,
              CLI::Option* opt,
              const std::string& field_name,
              std::function<json::OrderedJson()> value);
  struct Binding {
    const CLI::App* app;
    std::string name;
    std::function<json::OrderedJson()> value;
  };
  std::vector<std::pair<const CLI::App*, Runner>> runners_;
  std::vector<Binding> bindings_;
};

/// Registers the subcommands of every library compiled in (generated list, see cli/CMakeLists).
using RegisterFn = std::function<void(CLI::App&, CommandRegistry&)>;

/// Parses argv, runs the chosen subcommand and returns the process exit code. Never throws.
int RunMain(int argc,
            const char* const* argv,
            const RegisterFn& register_commands,
            std::ostream& out,
            std::ostream& err,
            const std::atomic<bool>* interrupted = nullptr);

}  // namespace curio::cli
