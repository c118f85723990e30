// SPDX-License-Identifier: MIT
#include "curio/cli/app.h"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <vector>

#include "curio/cli/exit_codes.h"

namespace curio::cli {
namespace {

struct Outcome {
  int code;
  std::string out;
  std::string err;
};

struct DemoOptions {
  int max_planes = 8;
  double threshold_m = 0.01;
  bool fast = false;
  enum class Mode { kExact, kMcSat } mode = Mode::kExact;
};

// A registry with commands that end in each way a real command can.
Outcome RunCurio(std::vector<std::string> args, DemoOptions* seen = nullptr) {
  std::vector<const char*> argv = {"curio"};
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  auto options = std::make_shared<DemoOptions>();
  auto register_all = [&](CLI::App& app, CommandRegistry& reg) {
    reg.Add(app, "ok", "succeeds", [](Context& ctx) {
      ctx.out() << "human text\n";
      ctx.results()["answer"] = 42;
      return Status::Ok();
    });
    reg.Add(app, "latin1", "echoes bytes that are not UTF-8", [](Context& ctx) {
      ctx.results()["utterance"] = std::string("caf\xe9 \xff");
      return Status::Ok();
    });
    reg.Add(app, "bad-data", "fails on data", [](Context&) {
      return InvalidData("broken", {"in.pcd", 3, 1, "rgb"});
    });
    reg.Add(
        app, "missing", "input missing", [](Context&) { return NotFound("x.pcd: no such file"); });
    reg.Add(app, "cannot-write", "", [](Context&) { return IoError("out/: read-only"); });
    reg.Add(app, "bad-option", "", [](Context&) {
      return InvalidArgument("PlanePopoutOptions::max_planes = 0; must be >= 1");
    });
    reg.Add(app, "bug", "", [](Context&) -> Status {
      CURIO_CHECK(false) << "invariant broken";
      return Status::Ok();
    });
    reg.Add(app, "throws", "", [](Context&) -> Status { throw std::runtime_error("boom"); });
    reg.Add(
        app, "interrupted", "", [](Context&) { return Cancelled("interrupted after 3 frames"); });
    reg.Add(app, "skips", "", [](Context& ctx) {
      ctx.Warn(InvalidData("corrupt frame skipped", {"rec/frame_0003.png", 0, 0, ""}));
      return Status::Ok();
    });
    CLI::App* group = reg.Add(app, "group", "has children");
    CLI::App* leaf = reg.Add(*group, "leaf", "", [options, seen](Context&) {
      if (seen != nullptr) *seen = *options;
      return Status::Ok();
    });
    reg.Bind(leaf, "--max-planes", options->max_planes, "planes");
    reg.Bind(leaf, "--threshold-m", options->threshold_m, "metres");
    reg.BindFlag(leaf, "--fast", options->fast, "go fast");
    reg.BindEnum(leaf,
                 "--method",
                 options->mode,
                 {{"exact", DemoOptions::Mode::kExact}, {"mcsat", DemoOptions::Mode::kMcSat}},
                 "inference method",
                 "mode");
  };
  int code = RunMain(static_cast<int>(argv.size()), argv.data(), register_all, out, err);
  return {code, out.str(), err.str()};
}

TEST(ExitCodes, MappingOfEveryStatusCode) {
  EXPECT_EQ(ExitCodeFor(Status::Ok()), 0);
  EXPECT_EQ(ExitCodeFor(Status::Ok(), 2), 1);
  EXPECT_EQ(ExitCodeFor(Status::Ok(), 2, true), 65);
  EXPECT_EQ(ExitCodeFor(InvalidArgument("x")), 64);
  EXPECT_EQ(ExitCodeFor(InvalidData("x")), 65);
  EXPECT_EQ(ExitCodeFor(ResourceExhausted("x")), 65);
  EXPECT_EQ(ExitCodeFor(Unsupported("x")), 65);
  EXPECT_EQ(ExitCodeFor(FailedPrecondition("x")), 65);
  EXPECT_EQ(ExitCodeFor(NotFound("x")), 66);
  EXPECT_EQ(ExitCodeFor(Internal("x")), 70);
  EXPECT_EQ(ExitCodeFor(IoError("x")), 73);
  EXPECT_EQ(ExitCodeFor(Cancelled("x")), 130);
}

TEST(RunMain, EachOutcomeGivesItsExitCode) {
  EXPECT_EQ(RunCurio({"ok"}).code, 0);
  EXPECT_EQ(RunCurio({"bad-data"}).code, 65);
  EXPECT_EQ(RunCurio({"missing"}).code, 66);
  EXPECT_EQ(RunCurio({"cannot-write"}).code, 73);
  EXPECT_EQ(RunCurio({"bad-option"}).code, 64);
  EXPECT_EQ(RunCurio({"bug"}).code, 70);
  EXPECT_EQ(RunCurio({"throws"}).code, 70);
  EXPECT_EQ(RunCurio({"interrupted"}).code, 130);
  EXPECT_EQ(RunCurio({"skips"}).code, 1);
  EXPECT_EQ(RunCurio({"skips", "--strict"}).code, 65);
}

TEST(RunMain, UsageErrorsExit64WithUsageOnStderr) {
  for (auto args : std::vector<std::vector<std::string>>{{"no-such-command"},
                                                         {},
                                                         {"group"},
                                                         {"group", "leaf", "--max-planes", "many"},
                                                         {"ok", "--unknown-flag"},
                                                         {"--threads", "0", "ok"}}) {
    Outcome o = RunCurio(args);
    EXPECT_EQ(o.code, 64) << ::testing::PrintToString(args);
    EXPECT_EQ(o.out, "") << ::testing::PrintToString(args);
    EXPECT_FALSE(o.err.empty());
  }
  EXPECT_NE(RunCurio({"no-such-command"}).err.find("Usage"), std::string::npos);
}

TEST(RunMain, ErrorMessageIsLocatedOnStderr) {
  Outcome o = RunCurio({"bad-data"});
  EXPECT_NE(o.err.find("in.pcd:3:1: field \"rgb\": broken"), std::string::npos) << o.err;
  Outcome bug = RunCurio({"bug"});
  EXPECT_NE(bug.err.find("invariant broken"), std::string::npos) << bug.err;
}

TEST(RunMain, HelpAndVersionExitZeroOnStdout) {
  Outcome help = RunCurio({"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("bad-data"), std::string::npos);
  Outcome version = RunCurio({"--version"});
  EXPECT_EQ(version.code, 0);
  EXPECT_NE(version.out.find("curio "), std::string::npos);
  EXPECT_NE(version.out.find("git "), std::string::npos);
}

TEST(RunMain, JsonIsExactlyOneDocument) {
  for (auto args : std::vector<std::vector<std::string>>{{"--json", "ok"}, {"ok", "--json"}}) {
    Outcome o = RunCurio(args);
    ASSERT_EQ(o.code, 0);
    json::Json doc = json::Json::parse(o.out);  // throws on trailing text
    EXPECT_EQ(doc["schema_version"], 1);
    EXPECT_EQ(doc["command"], "ok");
    EXPECT_EQ(doc["results"]["answer"], 42);
    EXPECT_EQ(doc["status"]["exit_code"], 0);
    EXPECT_EQ(o.out.find("human text"), std::string::npos) << "human output leaked into --json";
  }
}

TEST(RunMain, JsonWithBytesThatAreNotUtf8IsStillOneValidDocument) {
  // nlohmann's dump throws at such bytes (type_error 316): `curio --json parse` with a Latin-1
  // utterance ended in std::terminate. They become U+FFFD.
  Outcome o = RunCurio({"--json", "latin1"});
  ASSERT_EQ(o.code, 0) << o.err;
  json::Json doc = json::Json::parse(o.out);
  EXPECT_EQ(doc["results"]["utterance"], "caf\xef\xbf\xbd \xef\xbf\xbd");
}

TEST(RunMain, JsonOnErrorStillOneDocumentWithLocatedStatus) {
  Outcome o = RunCurio({"--json", "bad-data"});
  EXPECT_EQ(o.code, 65);
  json::Json doc = json::Json::parse(o.out);
  EXPECT_EQ(doc["status"]["code"], "invalid data");
  EXPECT_EQ(doc["status"]["file"], "in.pcd");
  EXPECT_EQ(doc["status"]["line"], 3);
  EXPECT_EQ(doc["status"]["exit_code"], 65);
  Outcome w = RunCurio({"--json", "skips"});
  json::Json wdoc = json::Json::parse(w.out);
  ASSERT_EQ(wdoc["warnings"].size(), 1u);
  EXPECT_EQ(wdoc["warnings"][0]["file"], "rec/frame_0003.png");
}

TEST(RunMain, BoundFlagsReachOptionsAndJson) {
  DemoOptions seen;
  Outcome o = RunCurio({"--json",
                        "--seed",
                        "17",
                        "group",
                        "leaf",
                        "--max-planes",
                        "3",
                        "--fast",
                        "--method",
                        "mcsat"},
                       &seen);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(seen.max_planes, 3);
  EXPECT_TRUE(seen.fast);
  EXPECT_EQ(seen.mode, DemoOptions::Mode::kMcSat);
  json::Json doc = json::Json::parse(o.out);
  EXPECT_EQ(doc["command"], "group leaf");
  EXPECT_EQ(doc["seed"], 17);
  EXPECT_EQ(doc["options"]["max_planes"], 3);
  EXPECT_EQ(doc["options"]["threshold_m"], 0.01);
  EXPECT_EQ(doc["options"]["fast"], true);
  EXPECT_EQ(doc["options"]["mode"], "mcsat");
}

}  // namespace
}  // namespace curio::cli
