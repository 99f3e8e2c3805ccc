// How an object's plan ends, one enum end to end: PlanObject's result, the MPI wire's report, rank
// 0's counts, the CLI's exit status (docs/distributed.md). The database stores the statuses of
// db::ObjectStatus; kNotStarted is never stored (nothing was written for the object).
#pragma once

#include <string>

#include "core/error.h"

namespace bigrasp::pipeline {

enum class ObjectOutcome {
  kDone,         ///< the grasps asked for are stored
  kExhausted,    ///< budget ran out or fewer than 2 candidates (reason)
  kFailed,       ///< an error (a broken mesh): the object's row says 'failed' with the error
  kInterrupted,  ///< `stop` was set; resumable
  kNotStarted,   ///< `stop` was set before the object was registered (nothing written)
};

/// "done", "exhausted", "failed", "interrupted", "not started".
inline const char* ObjectOutcomeName(ObjectOutcome o) {
  switch (o) {
    case ObjectOutcome::kDone: return "done";
    case ObjectOutcome::kExhausted: return "exhausted";
    case ObjectOutcome::kFailed: return "failed";
    case ObjectOutcome::kInterrupted: return "interrupted";
    case ObjectOutcome::kNotStarted: return "not started";
  }
  return "?";
}

/// Inverse of ObjectOutcomeName; throws Error on any other name (a damaged message).
inline ObjectOutcome ObjectOutcomeFromName(const std::string& name) {
  for (ObjectOutcome o : {ObjectOutcome::kDone, ObjectOutcome::kExhausted, ObjectOutcome::kFailed,
                          ObjectOutcome::kInterrupted, ObjectOutcome::kNotStarted}) {
    if (name == ObjectOutcomeName(o)) return o;
  }
  Fail("unknown object outcome '", name, "'");
}

}  // namespace bigrasp::pipeline
