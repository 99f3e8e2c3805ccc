// A contact between a robot hand and the grasped object, in the object frame O.
#pragma once

#include "core/types.h"

namespace bigrasp {

/// One point contact of a hand on the object. All quantities are expressed in the object frame O
/// (metres). The contact model used by the wrench space is a frictional point contact (Coulomb
/// cone, see grasp/wrench_space.h).
struct Contact {
  Vec3 p_O = Vec3::Zero();  ///< contact point on the object surface, measured from O, in O [m]
  Vec3 n_O = Vec3::UnitZ();  ///< unit OUTWARD surface normal of the object at p_O, in O
  int hand = 0;              ///< 0 = left hand, 1 = right hand
  int link = -1;             ///< robot link index of the touching link, or -1 if unknown
};

}  // namespace bigrasp
