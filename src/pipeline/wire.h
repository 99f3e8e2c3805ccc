// The messages of the MPI driver (pipeline/mpi_driver.h) as bytes: CBOR (nlohmann-json), which
// keeps every double bit-exact, so a grasp sent from a worker rank is stored exactly as the
// worker computed it. No MPI here: the encoding is tested on its own (tests/pipeline/wire_test.cc).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "db/records.h"
#include "pipeline/grasp_sink.h"
#include "pipeline/outcome.h"

namespace bigrasp::pipeline::wire {

using Bytes = std::vector<uint8_t>;

Bytes EncodeGrasps(const std::vector<db::GraspRecord>& grasps);
std::vector<db::GraspRecord> DecodeGrasps(const Bytes& bytes);

Bytes EncodeStats(const db::RunObjectStats& stats);
db::RunObjectStats DecodeStats(const Bytes& bytes);

Bytes EncodeBegin(const ObjectBegin& begin);
ObjectBegin DecodeBegin(const Bytes& bytes);

/// A Begin's answer: the resume state, or the error rank 0 met (then ok = false).
struct BeginReply {
  bool ok = true;
  std::string error;
  ResumeState state;
};
Bytes EncodeBeginReply(const BeginReply& reply);
BeginReply DecodeBeginReply(const Bytes& bytes);

Bytes EncodeFinish(const ObjectFinish& finish);
ObjectFinish DecodeFinish(const Bytes& bytes);

struct Failure {
  db::ObjectRecord object;
  std::string error;
};
Bytes EncodeFailure(const Failure& failure);
Failure DecodeFailure(const Bytes& bytes);

/// What a worker reports when an object is over (for rank 0's log and summary).
struct ObjectReport {
  std::string name;
  ObjectOutcome outcome = ObjectOutcome::kDone;  ///< on the wire by ObjectOutcomeName
  std::string reason;   ///< exhausted reason or error
  int64_t grasps = 0;
  double seconds = 0;
  double thread_seconds = 0;  ///< planning time of this session (sum over threads)
};
Bytes EncodeReport(const ObjectReport& report);
ObjectReport DecodeReport(const Bytes& bytes);

}  // namespace bigrasp::pipeline::wire
