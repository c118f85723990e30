// SPDX-License-Identifier: MIT
// `curio info`: what this build contains (version, libraries, data folders).
#include <fmt/format.h>
#include <spdlog/version.h>

#include <CLI/Version.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>

#include "curio/cli/app.h"
#include "curio/core/version.h"

namespace curio::cli {

void Register_info(CLI::App& app, CommandRegistry& registry) {
  registry.Add(
      app,
      "info",
      "Show the version, the libraries built in and the data folders",
      [](Context& ctx) -> Status {
        const std::string fixtures = CURIO_FIXTURES_DIR;
        const bool have_fixtures = std::filesystem::is_directory(fixtures);
        json::OrderedJson libs = json::OrderedJson::array();
        for (const char* lib : {
#include "curio_libraries.inc"
             })
          libs.push_back(lib);
        auto& r = ctx.results();
        r["version"] = std::string(Version());
        r["git_hash"] = std::string(GitHash());
        r["compiler"] = std::string(CompilerId());
        r["build_type"] = std::string(BuildType());
        r["libraries"] = libs;
        r["fixtures_dir"] = fixtures;
        r["fixtures_present"] = have_fixtures;
        r["dependencies"] = {
            {"nlohmann_json",
             fmt::format("{}.{}.{}",
                         NLOHMANN_JSON_VERSION_MAJOR,
                         NLOHMANN_JSON_VERSION_MINOR,
                         NLOHMANN_JSON_VERSION_PATCH)},
            {"cli11", CLI11_VERSION},
            {"spdlog",
             fmt::format("{}.{}.{}", SPDLOG_VER_MAJOR, SPDLOG_VER_MINOR, SPDLOG_VER_PATCH)},
            {"fmt", fmt::format("{}", FMT_VERSION)}};
        std::ostream& out = ctx.out();
        out << fmt::format(
            "curio {} (git {}), {} build, {}\n", Version(), GitHash(), BuildType(), CompilerId());
        out << "libraries:";
        for (const auto& l : libs) out << ' ' << l.get<std::string>();
        out << "\nfixtures:  " << fixtures << (have_fixtures ? "" : " (absent)") << "\n";
        return Status::Ok();
      });
}

}  // namespace curio::cli
