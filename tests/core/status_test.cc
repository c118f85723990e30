// SPDX-License-Identifier: MIT
#include "curio/core/status.h"

#include <gtest/gtest.h>

namespace curio {
namespace {

TEST(Status, DefaultIsOk) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kOk);
  EXPECT_EQ(s.ToString(), "ok");
}

TEST(Status, MessageInCompilerFormatWithFullLocation) {
  Status s = InvalidData("expected number >= t_start (12.4), got 9.1",
                         {"session3/transcript.jsonl", 118, 14, "t_end"});
  EXPECT_EQ(s.ToString(),
            "session3/transcript.jsonl:118:14: field \"t_end\": expected number >= t_start (12.4), "
            "got 9.1");
}

TEST(Status, PartialLocationsOmitMissingParts) {
  EXPECT_EQ(InvalidData("bad", {"a.mln", 3, 0, ""}).ToString(), "a.mln:3: bad");
  EXPECT_EQ(InvalidData("bad", {"a.json", 0, 0, "x"}).ToString(), "a.json: field \"x\": bad");
  EXPECT_EQ(InvalidData("bad", {"", 0, 0, "x"}).ToString(), "field \"x\": bad");
  EXPECT_EQ(InvalidData("bad", {"", 7, 2, ""}).ToString(), "line 7:2: bad");
  EXPECT_EQ(NotFound("no such file").ToString(), "no such file");
}

TEST(Status, WithLocationFillsOnlyEmptyParts) {
  Status s = InvalidData("bad", {"", 4, 2, "w"});
  Status t = s.WithLocation({"model.mln", 99, 9, "other"});
  EXPECT_EQ(t.location(), (Location{"model.mln", 4, 2, "w"}));
  Status u = InvalidData("bad").WithLocation({"m.db", 5, 1, ""});
  EXPECT_EQ(u.ToString(), "m.db:5:1: bad");
}

TEST(Status, WithContextPrefixesMessage) {
  EXPECT_EQ(IoError("disk full").WithContext("writing out.json").message(),
            "writing out.json: disk full");
}

TEST(Status, FactoriesSetTheirCodes) {
  EXPECT_EQ(InvalidArgument("x").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(InvalidData("x").code(), StatusCode::kInvalidData);
  EXPECT_EQ(NotFound("x").code(), StatusCode::kNotFound);
  EXPECT_EQ(ResourceExhausted("x").code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(Unsupported("x").code(), StatusCode::kUnsupported);
  EXPECT_EQ(FailedPrecondition("x").code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(IoError("x").code(), StatusCode::kIoError);
  EXPECT_EQ(Cancelled("x").code(), StatusCode::kCancelled);
  EXPECT_EQ(DeadlineExceeded("x").code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(Internal("x").code(), StatusCode::kInternal);
  EXPECT_EQ(StatusCodeName(StatusCode::kInvalidData), "invalid data");
}

TEST(Status, EqualityComparesCodeMessageAndLocation) {
  EXPECT_EQ(InvalidData("a", {"f", 1, 2, "x"}), InvalidData("a", {"f", 1, 2, "x"}));
  EXPECT_NE(InvalidData("a", {"f", 1, 2, "x"}), InvalidData("a", {"f", 1, 3, "x"}));
  EXPECT_NE(InvalidData("a"), NotFound("a"));
}

TEST(Check, ThrowsInternalErrorWithFileLineAndMessage) {
  try {
    int x = 3;
    CURIO_CHECK(x == 4) << "x was " << x;
    FAIL() << "CURIO_CHECK did not throw";
  } catch (const InternalError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("status_test.cc"), std::string::npos) << what;
    EXPECT_NE(what.find("CURIO_CHECK(x == 4) failed: x was 3"), std::string::npos) << what;
    EXPECT_GT(e.line(), 0);
  }
}

TEST(Check, PassingCheckDoesNotEvaluateMessage) {
  int evaluated = 0;
  auto touch = [&]() { return ++evaluated; };
  CURIO_CHECK(true) << touch();
  EXPECT_EQ(evaluated, 0);
}

TEST(Check, MessageWithoutStreamHasNoTrailingColon) {
  try {
    CURIO_CHECK(1 + 1 == 3);
  } catch (const InternalError& e) {
    std::string what = e.what();
    EXPECT_EQ(what.substr(what.size() - 6), "failed") << what;
  }
}

Status Fails() { return InvalidData("inner"); }
Status Propagates() {
  CURIO_RETURN_IF_ERROR(Fails());
  return Internal("not reached");
}

TEST(Status, ReturnIfErrorPropagates) { EXPECT_EQ(Propagates(), InvalidData("inner")); }

}  // namespace
}  // namespace curio
