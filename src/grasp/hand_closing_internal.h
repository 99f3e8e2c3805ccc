// Private helpers of the hand closing (hand_closing.h), shared by its translation units: the
// closing object (hand_closing_object.cc), the fast closing (hand_closing_fast.cc), the reference
// closing (hand_closing_reference.cc), the canonical contact both closings compute
// (hand_closing_contact.cc) and the placed-hand checks (hand_closing_checks.cc). Not API.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "core/types.h"
#include "geometry/distance_bound.h"
#include "grasp/hand_closing.h"

namespace bigrasp::hand_closing_internal {

inline double StepFor(const HandFingerJoint& fj, double step_rad, double step_m) {
  return fj.prismatic ? step_m : step_rad;
}

// The canonical contact (a patch centre) is moved onto the object surface along its normal, found
// within this distance (m) either side.
constexpr double kContactProjection = 0.003;

// dist.LowerBound(p) > d (rigorous: d is rounded up to float).
inline bool Farther(const DistanceBoundGrid& dist, const Vec3& p, double d) {
  return dist.IsFartherThan(p, std::nextafter(static_cast<float>(d), std::numeric_limits<float>::infinity()));
}

// The canonical contact from the weighted entry points of the patch (both closings compute it
// this way): the heaviest lobe (single linkage at kLobeLink, hand_closing_contact.cc; ties: the lobe of the first entry),
// its weighted centroid and normal. *scratch is resized to the entry count. False when the
// weights or the normal vanish.
bool HeaviestLobe(const std::vector<HandClosingWorkspace::PatchEntry>& entries, std::vector<int>* scratch, Vec3* p,
                  Vec3* n);

}  // namespace bigrasp::hand_closing_internal
