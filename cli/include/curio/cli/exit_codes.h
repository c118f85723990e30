// SPDX-License-Identifier: MIT
#pragma once

#include "curio/core/status.h"

namespace curio::cli {

/// Exit codes of the curio binary (STYLE.md §10, BSD sysexits where one fits).
enum ExitCode : int {
  kExitOk = 0,
  kExitSkippedRecords = 1,  // finished, but records were skipped (non-strict mode)
  kExitUsage = 64,          // EX_USAGE
  kExitDataErr = 65,        // EX_DATAERR: input data invalid
  kExitNoInput = 66,        // EX_NOINPUT: input missing
  kExitSoftware = 70,       // EX_SOFTWARE: internal error
  kExitCantCreate = 73,     // EX_CANTCREAT: cannot write output
  kExitInterrupted = 130,   // 128 + SIGINT, after flushing partial results
};

/// The exit code for a finished command: its Status and how many records were skipped.
int ExitCodeFor(const Status& status, int skipped_records = 0, bool strict = false);

}  // namespace curio::cli
