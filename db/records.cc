#include "db/records.h"

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/pose.h"

namespace bigrasp::db {

PoseRecord PoseRecord::FromPose(const Pose& X) {
  const auto a = PoseToXyzQuat(X);
  return PoseRecord{a[0], a[1], a[2], a[3], a[4], a[5], a[6]};
}

Pose PoseRecord::ToPose() const { return PoseFromXyzQuat(Vec3(x, y, z), qw, qx, qy, qz); }

bool PoseRecord::operator==(const PoseRecord& o) const {
  return x == o.x && y == o.y && z == o.z && qw == o.qw && qx == o.qx && qy == o.qy && qz == o.qz;
}

const char* ObjectStatusName(ObjectStatus s) {
  switch (s) {
    case ObjectStatus::kPending: return "pending";
    case ObjectStatus::kRunning: return "running";
    case ObjectStatus::kDone: return "done";
    case ObjectStatus::kFailed: return "failed";
    case ObjectStatus::kExhausted: return "exhausted";
    case ObjectStatus::kInterrupted: return "interrupted";
  }
  return "pending";
}

ObjectStatus ObjectStatusFromName(const std::string& name) {
  if (name == "pending") return ObjectStatus::kPending;
  if (name == "running") return ObjectStatus::kRunning;
  if (name == "done") return ObjectStatus::kDone;
  if (name == "failed") return ObjectStatus::kFailed;
  if (name == "exhausted") return ObjectStatus::kExhausted;
  if (name == "interrupted") return ObjectStatus::kInterrupted;
  Fail("object status '", name,
       "': unknown; expected pending, running, done, failed, exhausted or interrupted");
}

const char* CandidateKindName(CandidateKind k) { return k == CandidateKind::kPalm ? "palm" : "medial"; }

CandidateKind CandidateKindFromName(const std::string& name) {
  if (name == "medial") return CandidateKind::kMedial;
  if (name == "palm") return CandidateKind::kPalm;
  Fail("candidate kind '", name, "': unknown; expected medial or palm");
}

namespace {
double Ratio(double num, double den) {
  return den > 0 ? num / den : std::numeric_limits<double>::quiet_NaN();
}
}  // namespace

double RunObjectStats::TimePerValidGrasp() const {
  return Ratio(planning_time_s, static_cast<double>(valid_grasps));
}
double RunObjectStats::CandidatesPerValidGrasp() const {
  return Ratio(static_cast<double>(bimanual_candidates), static_cast<double>(valid_grasps));
}
double RunObjectStats::HypothesesPerValidGrasp() const {
  return Ratio(static_cast<double>(bimanual_hypotheses), static_cast<double>(valid_grasps));
}
double RunObjectStats::ClusterTimePerHypothesis() const {
  return Ratio(cluster_time_s, static_cast<double>(cluster_count));
}
double RunObjectStats::WrenchTimePerHypothesis() const {
  return Ratio(wrench_time_s, static_cast<double>(wrench_count));
}
double RunObjectStats::CollisionTimePerCheck() const {
  return Ratio(collision_time_s, static_cast<double>(collision_count));
}

bool ContactRecord::operator==(const ContactRecord& o) const {
  return hand == o.hand && link == o.link && p_OQ_O == o.p_OQ_O && n_O == o.n_O;
}

namespace {

// One contact's point and normal rounded to float32. Not inlined on purpose: GCC 12.2 at -O3
// vectorized the loop over the contacts in AsStored wrongly (the last contact's normal y and z kept
// their float64 values; -fno-tree-vectorize or this call boundary fixes it).
[[gnu::noinline]] void RoundToFloat32(ContactRecord* c) {
  for (int k = 0; k < 3; ++k) {
    c->p_OQ_O[k] = static_cast<double>(static_cast<float>(c->p_OQ_O[k]));
    c->n_O[k] = static_cast<double>(static_cast<float>(c->n_O[k]));
  }
}

}  // namespace

GraspRecord AsStored(GraspRecord g) {
  for (ContactRecord& c : g.contacts) RoundToFloat32(&c);
  return g;
}

bool GraspRecord::operator==(const GraspRecord& o) const {
  return id == o.id && run_id == o.run_id && object_id == o.object_id && attempt == o.attempt &&
         X_OL == o.X_OL && X_OR == o.X_OR && X_OC == o.X_OC && joints == o.joints &&
         epsilon == o.epsilon && gws_volume == o.gws_volume && manip_left == o.manip_left &&
         manip_right == o.manip_right && cluster_volume == o.cluster_volume &&
         cluster_extents == o.cluster_extents && left_candidate == o.left_candidate &&
         left_kind == o.left_kind && right_kind == o.right_kind && rest_pose == o.rest_pose &&
         right_candidate == o.right_candidate && contacts == o.contacts;
}

}  // namespace bigrasp::db
