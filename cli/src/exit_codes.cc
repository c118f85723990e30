// SPDX-License-Identifier: MIT
#include "curio/cli/exit_codes.h"

namespace curio::cli {

int ExitCodeFor(const Status& status, int skipped_records, bool strict) {
  switch (status.code()) {
    case StatusCode::kOk:
      if (skipped_records > 0) return strict ? kExitDataErr : kExitSkippedRecords;
      return kExitOk;
    case StatusCode::kInvalidArgument: return kExitUsage;
    case StatusCode::kInvalidData:
    case StatusCode::kResourceExhausted:
    case StatusCode::kUnsupported:
    case StatusCode::kFailedPrecondition:
    case StatusCode::kDeadlineExceeded: return kExitDataErr;
    case StatusCode::kNotFound: return kExitNoInput;
    case StatusCode::kIoError: return kExitCantCreate;
    case StatusCode::kCancelled: return kExitInterrupted;
    case StatusCode::kInternal: return kExitSoftware;
  }
  return kExitSoftware;
}

}  // namespace curio::cli
