// The robot zoo: generated two-armed robots of the classes that public URDFs come in and that
// `robot init` must set up without flags (issue 25, docs/robot_setup.md "Rules"). Each is a URDF
// with primitive shapes (and for one an SRDF), written by the tests and benchmarks themselves:
//
//  - kHumanoidSrdf: a legged humanoid (pelvis root, two 6-DoF legs ending in feet and soles, a
//    2-DoF torso, a 2-DoF neck, two 7-DoF arms) with revolute two-finger grippers, and an SRDF whose
//    arm groups are joint lists and whose end effectors name the hands and the feet;
//  - kHumanoidRigid: the same body with rigid paddle hands (no finger joint) and no SRDF;
//  - kSlidingJaw: a dual-arm torso with parallel grippers whose jaws slide along the palm (one
//    prismatic jaw, its twin a <mimic multiplier="-1"> of it, WSG-50 style): the jaw tips stay at
//    the same distance from the palm's centre, so only the aperture tells open from closed;
//  - kGeometrylessLinks: a dual-arm torso whose upper arm and forearm overlap at the elbow and are
//    joined through a link without geometry (MoveIt's Adjacent rule), with a revolute gripper;
//  - kUnderactuated: a dual-arm torso with a three-finger underactuated hand: a spread (abduction)
//    joint turns two fingers about the palm normal, and each finger's phalanges follow a
//    geometry-less "drive" joint with limits of +-6.5 rad (more than 2 pi) through <mimic>.
//
// Frames: the humanoids' base_link is the pelvis (x forward, y left, z up; the soles 0.975 m
// below it); the dual-arm robots' base_link is the floor plate. A palm's z points away from the
// wrist. Metres, radians.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

namespace bigrasp::testing {

enum class ZooRobot { kHumanoidSrdf, kHumanoidRigid, kSlidingJaw, kGeometrylessLinks, kUnderactuated };

inline std::vector<ZooRobot> AllZooRobots() {
  return {ZooRobot::kHumanoidSrdf, ZooRobot::kHumanoidRigid, ZooRobot::kSlidingJaw, ZooRobot::kGeometrylessLinks,
          ZooRobot::kUnderactuated};
}

inline const char* ZooRobotName(ZooRobot r) {
  switch (r) {
    case ZooRobot::kHumanoidSrdf: return "zoo_humanoid_srdf";
    case ZooRobot::kHumanoidRigid: return "zoo_humanoid_rigid";
    case ZooRobot::kSlidingJaw: return "zoo_sliding_jaw";
    case ZooRobot::kGeometrylessLinks: return "zoo_geometryless_links";
    case ZooRobot::kUnderactuated: return "zoo_underactuated";
  }
  return "?";
}

struct ZooFiles {
  std::string urdf, srdf;  ///< srdf empty when the robot has none
};

namespace zoo {

inline std::string F(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.4f", v);
  return b;
}
inline std::string V(double x, double y, double z) { return F(x) + " " + F(y) + " " + F(z); }

inline std::string Box(const std::string& size, const std::string& xyz, const std::string& rpy = "0 0 0") {
  return "    <collision><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/><geometry><box size=\"" + size +
         "\"/></geometry></collision>\n";
}
inline std::string Cyl(double r, double len, const std::string& xyz, const std::string& rpy = "0 0 0") {
  return "    <collision><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/><geometry><cylinder radius=\"" + F(r) +
         "\" length=\"" + F(len) + "\"/></geometry></collision>\n";
}
inline std::string Sphere(double r, const std::string& xyz) {
  return "    <collision><origin xyz=\"" + xyz + "\"/><geometry><sphere radius=\"" + F(r) +
         "\"/></geometry></collision>\n";
}
inline std::string Link(const std::string& name, const std::string& body = "") {
  return "  <link name=\"" + name + "\">\n" + body + "  </link>\n";
}
struct J {
  J(std::string n, std::string t, std::string p, std::string c, std::string xyz_ = "0 0 0", std::string rpy_ = "0 0 0",
    std::string axis_ = "0 0 1", double lo = 0, double hi = 0, std::string mimic_ = "", double mult = 1)
      : name(std::move(n)), type(std::move(t)), parent(std::move(p)), child(std::move(c)), xyz(std::move(xyz_)),
        rpy(std::move(rpy_)), axis(std::move(axis_)), lower(lo), upper(hi), mimic(std::move(mimic_)), multiplier(mult) {}
  std::string name, type, parent, child, xyz, rpy, axis;
  double lower, upper;
  std::string mimic;
  double multiplier, offset = 0;
};
inline std::string Joint(const J& j) {
  std::ostringstream o;
  o << "  <joint name=\"" << j.name << "\" type=\"" << j.type << "\">\n    <parent link=\"" << j.parent
    << "\"/>\n    <child link=\"" << j.child << "\"/>\n    <origin xyz=\"" << j.xyz << "\" rpy=\"" << j.rpy << "\"/>\n";
  if (j.type != "fixed") {
    o << "    <axis xyz=\"" << j.axis << "\"/>\n    <limit lower=\"" << j.lower << "\" upper=\"" << j.upper
      << "\" effort=\"10\" velocity=\"1\"/>\n";
    if (!j.mimic.empty()) {
      o << "    <mimic joint=\"" << j.mimic << "\" multiplier=\"" << j.multiplier << "\" offset=\"" << j.offset
        << "\"/>\n";
    }
  }
  o << "  </joint>\n";
  return o.str();
}

// ---- hands: each builds `<p>palm` (z away from the wrist) and its fingers -----------------------

// Two revolute fingers (PR2 style): finger a actuated, finger b its <mimic>; both swing about the
// palm's x axis toward the palm's z axis. Open 0.5 rad, closed -0.2 (the pads 2 cm apart).
inline std::string RevoluteGripper(const std::string& p) {
  std::string o = Link(p + "palm", Box("0.06 0.09 0.04", "0 0 0.02"));
  for (int s : {1, -1}) {
    const std::string f = p + (s > 0 ? "finger_a" : "finger_b");
    o += Joint({f + "_joint", "revolute", p + "palm", f + "_link", V(0, 0.03 * s, 0.04), "0 0 0",
                s > 0 ? "-1 0 0" : "1 0 0", -0.2, 0.5, s > 0 ? "" : p + "finger_a_joint", 1.0});
    // A finger: a bar from the joint along z, a pad facing the other finger at its end.
    o += Link(f + "_link", Box("0.02 0.012 0.08", V(0, 0, 0.04)) + Box("0.018 0.006 0.03", V(0, -0.008 * s, 0.065)));
  }
  return o;
}

// Parallel jaws that slide along the palm's y axis (WSG-50 style): jaw a at y = +q (q in
// [0.008, 0.045], the master), jaw b at y = -q (its <mimic multiplier="-1">, the same axis). The
// housing reaches 0.12 m behind the palm face, so both jaw tips stay about 0.1 m from the palm's
// centre whatever the opening.
inline std::string SlidingJaw(const std::string& p) {
  std::string o = Link(p + "palm", Box("0.05 0.12 0.12", "0 0 -0.06"));
  o += Joint({p + "jaw_a_joint", "prismatic", p + "palm", p + "jaw_a_link", "0 0 0", "0 0 0", "0 1 0", 0.008, 0.045});
  o += Link(p + "jaw_a_link", Box("0.03 0.012 0.07", V(0, 0.006, 0.035)));
  o += Joint({p + "jaw_b_joint", "prismatic", p + "palm", p + "jaw_b_link", "0 0 0", "0 0 0", "0 1 0", -0.045, -0.008,
              p + "jaw_a_joint", -1.0});
  o += Link(p + "jaw_b_link", Box("0.03 0.012 0.07", V(0, -0.006, 0.035)));
  return o;
}

// Rigid mitten hand: a flat box fixed to the wrist, no joint. Its large faces are the palm link's
// +-y; at zero the one toward the body's midline (+y on the left, -y on the right: the palm joint
// turns y by pi) is the palm, and the box sits off-centre toward it so the palm stands 1.5 cm
// proud of the forearm.
inline std::string RigidHand(const std::string& p) {
  const double s = p == "l_" ? 1.0 : -1.0;
  return Link(p + "palm", Box("0.09 0.04 0.16", V(0, 0.015 * s, 0.08)));
}

// Three-finger underactuated hand (Barrett style, 6 + 4.5 cm phalanges). Fingers f1 (+x, +y) and f2 (+x, -y) sit on
// spread joints about the palm's z (f1's actuated, limits [0, 1.2]; f2's its mimic x -1), the thumb
// f3 (-x) on the palm. Each finger's proximal and distal joints follow its own drive joint (a
// geometry-less leaf of the palm, limits +-6.5 rad) at 0.25 and 0.2; the phalanx limits [0, 1.6]
// and [0, 1.3] clamp them, so only drive values in [0, 6.5] move the finger.
inline std::string UnderactuatedHand(const std::string& p) {
  std::string o = Link(p + "palm", Box("0.09 0.09 0.03", "0 0 0.015"));
  struct Fg {
    const char* n;
    double x, y;
    bool spread;
    const char* axis;  // closing axis: curls toward the palm's centre
  };
  const Fg fingers[3] = {{"f1", 0.03, 0.025, true, "0 -1 0"}, {"f2", 0.03, -0.025, true, "0 -1 0"},
                         {"f3", -0.03, 0.0, false, "0 1 0"}};
  for (const Fg& f : fingers) {
    const std::string n = p + f.n;
    std::string base = p + "palm";
    std::string prox_xyz = V(f.x, f.y, 0.03);
    if (f.spread) {
      const bool master = std::string(f.n) == "f1";
      o += Joint({n + "_spread_joint", "revolute", p + "palm", n + "_spread_link", V(f.x, f.y, 0.03), "0 0 0",
                  master ? "0 0 1" : "0 0 -1", master ? 0.0 : -1.2, master ? 1.2 : 0.0,
                  master ? "" : p + "f1_spread_joint", -1.0});
      o += Link(n + "_spread_link");
      base = n + "_spread_link";
      prox_xyz = "0 0 0";
    }
    o += Joint({n + "_drive_joint", "revolute", p + "palm", n + "_drive_link", V(f.x, f.y, 0.0), "0 0 0", "0 0 1", -6.5,
                6.5});
    o += Link(n + "_drive_link");
    o += Joint({n + "_prox_joint", "revolute", base, n + "_prox_link", prox_xyz, "0 0 0", f.axis, 0.0, 1.6,
                n + "_drive_joint", 0.25});
    o += Link(n + "_prox_link", Box("0.014 0.014 0.06", "0 0 0.03"));
    o += Joint({n + "_dist_joint", "revolute", n + "_prox_link", n + "_dist_link", "0 0 0.06", "0 0 0", f.axis, 0.0, 1.3,
                n + "_drive_joint", 0.2});
    o += Link(n + "_dist_link", Box("0.012 0.012 0.045", "0 0 0.0225"));
  }
  return o;
}

inline std::string Hand(ZooRobot r, const std::string& p) {
  switch (r) {
    case ZooRobot::kHumanoidRigid: return RigidHand(p);
    case ZooRobot::kSlidingJaw: return SlidingJaw(p);
    case ZooRobot::kUnderactuated: return UnderactuatedHand(p);
    default: return RevoluteGripper(p);
  }
}

// ---- humanoid body -------------------------------------------------------------------------------

// 7-DoF arm hanging from the chest at y = +-0.25 (left +y); at zero it points down (-z). The
// upper arm and the forearm overlap at the elbow and are joined through the geometry-less elbow
// link. Links `<p>shoulder_pitch_link` ... `<p>wrist`, then `<p>palm` (fixed; z down at zero).
inline std::string HumanoidArm(const std::string& p, double s) {
  std::string o;
  o += Joint({p + "shoulder_pitch_joint", "revolute", "chest", p + "shoulder_pitch_link", V(0, 0.25 * s, 0.35), "0 0 0",
              "0 1 0", -3.0, 1.2});
  o += Link(p + "shoulder_pitch_link");
  o += Joint({p + "shoulder_roll_joint", "revolute", p + "shoulder_pitch_link", p + "shoulder_roll_link", "0 0 0",
              "0 0 0", "1 0 0", s > 0 ? -0.2 : -2.5, s > 0 ? 2.5 : 0.2});
  o += Link(p + "shoulder_roll_link", Sphere(0.06, "0 0 0"));
  o += Joint({p + "shoulder_yaw_joint", "revolute", p + "shoulder_roll_link", p + "upper_arm_link", "0 0 0", "0 0 0",
              "0 0 1", -2.0, 2.0});
  o += Link(p + "upper_arm_link", Cyl(0.045, 0.24, "0 0 -0.17"));
  o += Joint({p + "elbow_joint", "revolute", p + "upper_arm_link", p + "elbow_link", "0 0 -0.28", "0 0 0", "0 1 0",
              -2.4, 0.0});
  o += Link(p + "elbow_link");
  o += Joint({p + "forearm_yaw_joint", "revolute", p + "elbow_link", p + "forearm_link", "0 0 0", "0 0 0", "0 0 1", -2.0,
              2.0});
  o += Link(p + "forearm_link", Cyl(0.04, 0.24, "0 0 -0.1"));
  o += Joint({p + "wrist_pitch_joint", "revolute", p + "forearm_link", p + "wrist_pitch_link", "0 0 -0.26", "0 0 0",
              "0 1 0", -1.5, 1.5});
  o += Link(p + "wrist_pitch_link");
  o += Joint({p + "wrist_roll_joint", "revolute", p + "wrist_pitch_link", p + "wrist", "0 0 0", "0 0 0", "1 0 0", -1.5,
              1.5});
  o += Link(p + "wrist", Cyl(0.03, 0.03, "0 0 -0.015"));
  o += Joint({p + "palm_joint", "fixed", p + "wrist", p + "palm", "0 0 -0.035", "3.1415927 0 0"});
  return o;
}

// 6-DoF leg from the pelvis at y = +-0.1 down to `<p>foot` and the fixed `<p>sole` 0.975 m below.
inline std::string Leg(const std::string& p, double s) {
  std::string o;
  o += Joint({p + "hip_yaw_joint", "revolute", "base_link", p + "hip_yaw_link", V(0, 0.1 * s, -0.1), "0 0 0", "0 0 1",
              -0.5, 0.5});
  o += Link(p + "hip_yaw_link");
  o += Joint({p + "hip_roll_joint", "revolute", p + "hip_yaw_link", p + "hip_roll_link", "0 0 0", "0 0 0", "1 0 0",
              -0.5, 0.5});
  o += Link(p + "hip_roll_link");
  o += Joint({p + "hip_pitch_joint", "revolute", p + "hip_roll_link", p + "thigh_link", "0 0 0", "0 0 0", "0 1 0", -2.0,
              0.7});
  o += Link(p + "thigh_link", Cyl(0.06, 0.32, "0 0 -0.2"));
  o += Joint({p + "knee_joint", "revolute", p + "thigh_link", p + "shin_link", "0 0 -0.4", "0 0 0", "0 1 0", 0.0, 2.5});
  o += Link(p + "shin_link", Cyl(0.05, 0.32, "0 0 -0.2"));
  o += Joint({p + "ankle_pitch_joint", "revolute", p + "shin_link", p + "ankle_link", "0 0 -0.4", "0 0 0", "0 1 0",
              -1.0, 1.0});
  o += Link(p + "ankle_link");
  o += Joint({p + "ankle_roll_joint", "revolute", p + "ankle_link", p + "foot", "0 0 0", "0 0 0", "1 0 0", -0.5, 0.5});
  o += Link(p + "foot", Box("0.22 0.1 0.05", "0.04 0 -0.05"));
  o += Joint({p + "sole_joint", "fixed", p + "foot", p + "sole", "0 0 -0.075"});
  o += Link(p + "sole");
  return o;
}

inline std::string HumanoidUrdf(ZooRobot r) {
  std::string u = "<?xml version=\"1.0\"?>\n<robot name=\"" + std::string(ZooRobotName(r)) + "\">\n";
  u += Link("base_link", Box("0.2 0.3 0.15", "0 0 0"));
  u += Joint({"torso_yaw_joint", "revolute", "base_link", "torso_yaw_link", "0 0 0.1", "0 0 0", "0 0 1", -1.0, 1.0});
  u += Link("torso_yaw_link");
  u += Joint({"torso_pitch_joint", "revolute", "torso_yaw_link", "chest", "0 0 0", "0 0 0", "0 1 0", -0.3, 0.8});
  u += Link("chest", Box("0.2 0.36 0.4", "0 0 0.25"));
  u += Joint({"neck_yaw_joint", "revolute", "chest", "neck_link", "0 0 0.5", "0 0 0", "0 0 1", -1.2, 1.2});
  u += Link("neck_link");
  u += Joint({"neck_pitch_joint", "revolute", "neck_link", "head", "0 0 0", "0 0 0", "0 1 0", -0.5, 0.8});
  u += Link("head", Sphere(0.1, "0 0 0.12"));
  for (int s : {1, -1}) {
    const std::string p = s > 0 ? "l_" : "r_";
    u += HumanoidArm(p, s) + Hand(r, p) + Leg(p + "leg_", s);
  }
  return u + "</robot>\n";
}

inline std::string HumanoidSrdf() {
  std::string s = "<?xml version=\"1.0\"?>\n<robot name=\"zoo_humanoid_srdf\">\n";
  const char* arm_joints[] = {"shoulder_pitch_joint", "shoulder_roll_joint", "shoulder_yaw_joint", "elbow_joint",
                              "forearm_yaw_joint",    "wrist_pitch_joint",   "wrist_roll_joint"};
  const char* leg_joints[] = {"hip_yaw_joint", "hip_roll_joint", "hip_pitch_joint", "knee_joint", "ankle_pitch_joint",
                              "ankle_roll_joint"};
  for (const char* p : {"l_", "r_"}) {
    s += "  <group name=\"" + std::string(p) + "arm\">\n";  // a joint list, no chain
    for (const char* j : arm_joints) s += "    <joint name=\"" + std::string(p) + j + "\"/>\n";
    s += "  </group>\n  <group name=\"" + std::string(p) + "leg\">\n";
    for (const char* j : leg_joints) s += "    <joint name=\"" + std::string(p) + "leg_" + j + "\"/>\n";
    s += "  </group>\n  <group name=\"" + std::string(p) + "gripper\">\n    <joint name=\"" + p +
         "finger_a_joint\"/>\n    <joint name=\"" + p + "finger_b_joint\"/>\n  </group>\n";
  }
  s += "  <group name=\"torso\"><chain base_link=\"base_link\" tip_link=\"chest\"/></group>\n";
  for (const char* p : {"l_", "r_"}) {
    const std::string P = p;
    s += "  <end_effector name=\"" + P + "hand\" parent_link=\"" + P + "palm\" group=\"" + P + "gripper\" parent_group=\"" +
         P + "arm\"/>\n";
    s += "  <end_effector name=\"" + P + "foot\" parent_link=\"" + P + "leg_sole\" group=\"" + P + "leg\"/>\n";
  }
  return s + "</robot>\n";
}

// ---- dual-arm torso ------------------------------------------------------------------------------

// 6-DoF arm from the chest at y = +-0.25 pointing forward (+x) at zero; shoulder yaw / pitch, upper
// arm roll, elbow, wrist pitch / roll. With `overlap`, the upper arm's and the forearm's cylinders
// both reach over the elbow (which sits on the geometry-less roll link between them).
inline std::string TorsoArm(const std::string& p, double s, bool overlap) {
  std::string o;
  o += Joint({p + "shoulder_yaw_joint", "revolute", "chest", p + "shoulder_link", V(0, 0.25 * s, 0.2), "0 0 0", "0 0 1",
              -2.5, 2.5});
  o += Link(p + "shoulder_link", Cyl(0.05, 0.1, "0 0 0"));
  o += Joint({p + "shoulder_pitch_joint", "revolute", p + "shoulder_link", p + "upper_link", "0 0 0", "0 0 0", "0 1 0",
              -2.0, 2.0});
  o += Link(p + "upper_link", overlap ? Cyl(0.04, 0.29, "0.165 0 0", "0 1.5707963 0")
                                      : Cyl(0.04, 0.22, "0.15 0 0", "0 1.5707963 0"));
  o += Joint({p + "upper_roll_joint", "revolute", p + "upper_link", p + "upper_roll_link", "0.3 0 0", "0 0 0", "1 0 0",
              -2.5, 2.5});
  o += Link(p + "upper_roll_link");
  o += Joint({p + "elbow_joint", "revolute", p + "upper_roll_link", p + "fore_link", "0 0 0", "0 0 0", "0 1 0", -2.4,
              0.2});
  o += Link(p + "fore_link", overlap ? Cyl(0.035, 0.27, "0.125 0 0", "0 1.5707963 0")
                                     : Cyl(0.035, 0.22, "0.15 0 0", "0 1.5707963 0"));
  o += Joint({p + "wrist_pitch_joint", "revolute", p + "fore_link", p + "wrist_pitch_link", "0.3 0 0", "0 0 0", "0 1 0",
              -2.0, 2.0});
  o += Link(p + "wrist_pitch_link");
  o += Joint({p + "wrist_roll_joint", "revolute", p + "wrist_pitch_link", p + "wrist", "0 0 0", "0 0 0", "1 0 0", -3.0,
              3.0});
  o += Link(p + "wrist", Cyl(0.03, 0.04, "0.02 0 0", "0 1.5707963 0"));
  o += Joint({p + "palm_joint", "fixed", p + "wrist", p + "palm", "0.05 0 0", "0 1.5707963 0"});
  return o;
}

inline std::string TorsoUrdf(ZooRobot r) {
  std::string u = "<?xml version=\"1.0\"?>\n<robot name=\"" + std::string(ZooRobotName(r)) + "\">\n";
  u += Link("base_link", Box("0.4 0.4 0.1", "0 0 0.05"));
  u += Joint({"torso_joint", "fixed", "base_link", "chest", "0 0 1.0"});
  u += Link("chest", Box("0.2 0.3 0.3", "0 0 0"));
  for (int s : {1, -1}) {
    const std::string p = s > 0 ? "left_" : "right_";
    u += TorsoArm(p, s, r == ZooRobot::kGeometrylessLinks) + Hand(r, p);
  }
  return u + "</robot>\n";
}

inline void Write(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::ofstream(tmp) << text;
  std::filesystem::rename(tmp, path);
}

}  // namespace zoo

/// Writes `<dir>/<name>.urdf` (and `<dir>/<name>.srdf`) for robot r; returns the paths.
inline ZooFiles WriteZooRobot(const std::string& dir, ZooRobot r) {
  std::filesystem::create_directories(dir);
  ZooFiles f;
  const std::string base = dir + "/" + ZooRobotName(r);
  f.urdf = base + ".urdf";
  const bool humanoid = r == ZooRobot::kHumanoidSrdf || r == ZooRobot::kHumanoidRigid;
  zoo::Write(f.urdf, humanoid ? zoo::HumanoidUrdf(r) : zoo::TorsoUrdf(r));
  if (r == ZooRobot::kHumanoidSrdf) {
    f.srdf = base + ".srdf";
    zoo::Write(f.srdf, zoo::HumanoidSrdf());
  }
  return f;
}

}  // namespace bigrasp::testing
