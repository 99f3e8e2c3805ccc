// The physics check of a stored bimanual grasp in MuJoCo (docs/physics.md).
//
// Model (one per robot and object, built once; shared read-only by threads): both hands, each a
// free body at its grasp frame G welded (equality, relpose set explicitly to the identity) to a
// mocap body at the stored grasp frame, its links from the URDF with one geom per <collision>
// shape (boxes, cylinders and spheres natively; meshes as their convex hull, MuJoCo 2.2's rule),
// its hand joints as hinge/slide joints within their URDF limits, driven by position actuators
// with a force limit (docs/physics.md, "Fingers"); the object as a free body of mass and inertia
// from its mesh at `density`, colliding through its convex pieces (physics/convex_pieces.h). The
// arms are NOT simulated: each hand is held by its weld alone. Gravity is off.
//
// Coupling (the hand model's, grasp/hand_model.h): an adaptive finger gets one actuator per hand
// joint (mimic followers included), each tracking multiplier * v + offset of its driver's ramp, so
// a branch that touches stops while the others close on; a rigid finger gets one actuator on the
// first hand joint of each finger joint and joint equalities (MuJoCo polycoef) tie its followers.
//
// Protocol (PhysicsProtocol): the open hands at the stored frames (a start with the object
// penetrating a hand by more than max_start_penetration fails with reason "penetrating start");
// the object is held in place while the finger targets ramp from open to closed over close_s and
// the fingers settle (stall) for up to settle_s; then, for each of the 6 directions +-x, +-y, +-z
// of O (each from the same closed state), the object is released and pushed by mass * accel for
// push_s. The grasp holds when in every direction the object's centre of mass moves less than
// hold_m and it turns less than hold_rad (maximum over the push, relative to the closed state).
// A direction stops early once the object is farther than drop_m (a drop).
//
// Frames: O (object, = MuJoCo's world frame at the start), G (grasp frame), K (link). SI units.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "db/records.h"
#include "geometry/mesh.h"
#include "kinematics/robot_profile.h"
#include "physics/convex_pieces.h"

namespace bigrasp {

/// What a check does (stored with every verdict as JSON, physics.params).
struct PhysicsProtocol {
  std::string name = "dexgraspbench";
  double accel = 10.0;          ///< push = object mass * accel (N), m/s^2
  double push_s = 2.0;          ///< push duration per direction (s)
  double close_s = 0.2;         ///< finger target ramp from open to closed (s)
  double settle_s = 0.4;        ///< at most this long after the ramp for the fingers to stall (s)
  double stall_speed = 0.02;    ///< a finger stalls below this joint speed (rad/s or m/s)
  double hold_m = 0.05;         ///< holds: moves less (m) ...
  double hold_rad = 15.0 * M_PI / 180.0;  ///< ... and turns less (rad) in every direction
  double strict_m = 0.01;       ///< the strict reading (reported, not the verdict)
  double strict_rad = 5.0 * M_PI / 180.0;
  double drop_m = 0.10;         ///< a direction stops once the object moved this far (m)
  double max_start_penetration = 0.01;  ///< open hand into the object at the start (m)
  /// Both hands moved this far away from the object before closing (m; 0 = at the stored frames),
  /// back along their approach axis (-z of G; protocol "hands-off-5cm").
  double hands_offset = 0.0;
  /// A palm hand (grasps.*_kind 'palm') keeps its stored fingers and its weld target lies this far
  /// past the stored frame along the approach axis (the arms' squeeze), m.
  double palm_press = 0.005;
  /// A direction ends early once the object is at rest under the push: after rest_after_s, its
  /// speed below rest_speed (m/s; 0 = never end early: protocol "dexgraspbench-full") and its
  /// angular speed below rest_angular_speed (rad/s) for rest_window_s. (Free-joint velocities:
  /// the body origin's linear velocity and the angular velocity.)
  double rest_after_s = 0.2;
  double rest_speed = 0.001;
  double rest_angular_speed = 0.01;
  double rest_window_s = 0.1;

  /// "dexgraspbench" (the defaults above), "dexgraspbench-full" (no early end at rest) or
  /// "hands-off-5cm" (hands_offset 0.05: the negative control). Throws Error listing the names for another one.
  static PhysicsProtocol Named(const std::string& name);
  std::string Json() const;
};

/// The simulated world's parameters (stored in the verdicts' params too).
struct PhysicsModelOptions {
  /// Object density (kg/m^3): mass = density * enclosed volume. 200: the bulk density of a YCB
  /// cracker box (0.411 kg in 2.0 L), a packaged object; solid wood is ~500, water 1000.
  double density = 200.0;
  /// If > 0: the object's mass (kg) whatever its volume (the density follows): DexGraspBench's
  /// convention (0.1 kg for every object).
  double mass = 0.0;
  double mu = 0.5;             ///< sliding friction (the run's wrench mu)
  double torsional = 0.005;    ///< torsional friction (m), condim 4
  double timestep = 0.004;     ///< s (integrator Euler: MuJoCo integrates joint damping implicitly)
  /// The squeeze: every finger joint pushes with at most finger_force (N) at the farthest point of
  /// the links it moves: a revolute joint's torque limit is finger_force times that reach (so a
  /// proximal joint is as strong at the fingertip as the distal one: the finger closes as a unit,
  /// as the planner closes it, and does not kink), a prismatic joint's force limit is finger_force.
  double finger_force = 20.0;
  double revolute_gain_span = 0.05;   ///< full force at this position error (rad) ...
  double prismatic_gain_span = 0.005; ///< ... (m)
  double drive_omega = 150.0;   ///< armature = kp / omega^2 (rad/s): the drive's natural frequency
  double drive_damping_ratio = 1.0;  ///< joint damping = ratio * 2 sqrt(kp * armature)
  /// kg of each hand's root body (every moving link 0.05 kg): MuJoCo's weld is a soft constraint whose
  /// stiffness scales with the welded mass, about hand_mass / weld_timeconst^2 (5 kg, 8 ms: ~8e4 N/m,
  /// 1.3 mm under 100 N; an arm's end-effector stiffness is of that order).
  double hand_mass = 5.0;
  double contact_timeconst = 0.01;   ///< solref of contacts (s, damping ratio 1): 5 steps
  double weld_timeconst = 0.008;
  std::string Json() const;
};

/// The verdict of one grasp under one protocol.
struct PhysicsVerdict {
  bool holds = false;
  bool holds_strict = false;     ///< under strict_m / strict_rad
  double slip_m = 0.0;           ///< worst centre-of-mass displacement over the directions (m)
  double slip_rad = 0.0;         ///< worst rotation (rad)
  std::string worst_direction;   ///< "+x", "-x", ..., or "" when the start failed
  double sim_s = 0.0;            ///< simulated seconds
  double wall_s = 0.0;           ///< wall-clock seconds (not stored)
  std::string reason;            ///< why it does not hold, in words ("" when it holds)
  /// Hand joint values after the closing (before the push), per hand (0 left, 1 right), in the
  /// hand model's hand joint order; and the stored ones (from the grasp's joints).
  std::array<std::vector<double>, 2> closed_q, stored_q;
  std::array<std::vector<std::string>, 2> hand_joint_names;
  double start_penetration = 0.0;  ///< deepest hand-object contact at the start (m, >= 0)
  std::array<int, 2> contacts_closed{};  ///< hand-object contacts of each hand after the closing
};

/// A recorded moment of a simulation (GraspPhysics::Check with frames): the object's pose and each
/// hand's root pose and hand joint values, in O (the world frame of the simulation).
struct PhysicsFrame {
  std::string label;  ///< e.g. "open", "closed", "push -z 0.50 s"
  Pose X_O_object = Pose::Identity();  ///< the object frame now, in the start's O
  std::array<Pose, 2> X_O_hand = {Pose::Identity(), Pose::Identity()};  ///< grasp frames G now
  std::array<VecX, 2> q_hand;          ///< hand joint values (HandModel order)
};

class HandModel;
/// Both hand models (left, right) of a robot: built once (HandModel::Build) and shared by the
/// physics models of every object.
using PhysicsHands = std::array<std::shared_ptr<const HandModel>, 2>;
PhysicsHands BuildPhysicsHands(const RobotProfile& profile);

class GraspPhysics {
 public:
  /// object_O: the repaired object mesh as the run loaded it; object: its row (centre of mass).
  /// Throws Error naming the problem if the hands cannot be built or MuJoCo refuses the model.
  GraspPhysics(const RobotProfile& profile, const TriangleMesh& object_O, const ConvexPieces& pieces,
               const db::ObjectRecord& object, const PhysicsModelOptions& model, const PhysicsProtocol& protocol);
  /// The same with hand models built before (BuildPhysicsHands of the same profile).
  GraspPhysics(const RobotProfile& profile, const PhysicsHands& hands, const TriangleMesh& object_O,
               const ConvexPieces& pieces, const db::ObjectRecord& object, const PhysicsModelOptions& model,
               const PhysicsProtocol& protocol);
  ~GraspPhysics();
  GraspPhysics(GraspPhysics&&) noexcept;

  /// One simulation; const and thread-safe (each call uses its own MuJoCo data).
  /// With `frames`: also the open start, the closed hands and four moments of the push along the
  /// worst direction (0.25, 0.5, 1 and 2 s, or where that push ended).
  PhysicsVerdict Check(const db::GraspRecord& grasp, std::vector<PhysicsFrame>* frames = nullptr) const;
  /// The hand models the physics model was built from (left, right).
  const PhysicsHands& hands() const;

  /// The MJCF text of the model (for debugging: `bigrasp validate --write-mjcf`).
  const std::string& mjcf() const;
  /// {"protocol": ..., "model": ..., "pieces": key, "object_mass": kg} (physics.params).
  std::string ParamsJson() const;
  double object_mass() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp
