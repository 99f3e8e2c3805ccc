// Generated two-armed test robots with coupled hands, written by the tests themselves (URDF with
// primitive shapes + a bigrasp profile): an underactuated three-finger hand (one actuated joint,
// every other phalanx a <mimic> of it) and a parallel-jaw gripper (prismatic jaw + mimic twin).
//
// Body: base_link (root) -> torso (fixed, 1 m up) -> chest = the Center of Arms; each arm has six
// revolute joints (shoulder yaw / pitch / roll, elbow, wrist pitch / roll) of 0.3 m segments and
// ends in `<side>_wrist`; the hand's palm `<side>_palm` is fixed to it. Left arm on +y.
// Hand frame (palm link P): the fingers point along +z (the approach), the grasp frame G is P
// moved by kGraspDepth along z; revolute fingers wrap about y.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

namespace bigrasp::testing {

enum class TestHand {
  kUnderactuated3,  ///< 3 fingers x 3 phalanges, one actuated joint (right finger base), 8 mimics
  kParallelJaw,     ///< two prismatic jaws, the second a mimic of the first
};

struct TestHandGeometry {
  static constexpr double kPalmHalf = 0.05;   ///< palm box half-size in x and y (m)
  static constexpr double kPalmThick = 0.02;  ///< along z
  static constexpr double kFingerX = 0.045;   ///< finger bases at x = +-kFingerX
  static constexpr double kFingerY = 0.025;   ///< the two right fingers at y = +-kFingerY
  static constexpr double kPhalanx = 0.035;   ///< phalanx length (m)
  static constexpr double kPhalanxW = 0.012;  ///< phalanx width / thickness
  static constexpr double kGraspDepth = 0.055;  ///< grasp frame above the palm frame (m)
  static constexpr double kJawTravel = 0.04;  ///< parallel jaw stroke (m), jaws at x = +-kJawX open
  static constexpr double kJawX = 0.05;
  static constexpr double kJawLength = 0.06;
};

namespace detail {

inline std::string Box(double x, double y, double z, const std::string& xyz) {
  std::ostringstream o;
  o << "    <collision><origin xyz=\"" << xyz << "\" rpy=\"0 0 0\"/><geometry><box size=\"" << x << " " << y << " "
    << z << "\"/></geometry></collision>\n";
  return o.str();
}
inline std::string Cyl(double r, double l, const std::string& xyz, const std::string& rpy = "0 0 0") {
  std::ostringstream o;
  o << "    <collision><origin xyz=\"" << xyz << "\" rpy=\"" << rpy << "\"/><geometry><cylinder radius=\"" << r
    << "\" length=\"" << l << "\"/></geometry></collision>\n";
  return o.str();
}
inline std::string Link(const std::string& name, const std::string& body = "") {
  return "  <link name=\"" + name + "\">\n" + body + "  </link>\n";
}
inline std::string JointXml(const std::string& name, const std::string& type, const std::string& parent,
                            const std::string& child, const std::string& xyz, const std::string& rpy,
                            const std::string& axis, double lower, double upper, const std::string& mimic = "",
                            double multiplier = 1.0) {
  std::ostringstream o;
  o << "  <joint name=\"" << name << "\" type=\"" << type << "\">\n    <parent link=\"" << parent
    << "\"/>\n    <child link=\"" << child << "\"/>\n    <origin xyz=\"" << xyz << "\" rpy=\"" << rpy << "\"/>\n";
  if (type != "fixed") {
    o << "    <axis xyz=\"" << axis << "\"/>\n    <limit lower=\"" << lower << "\" upper=\"" << upper
      << "\" effort=\"10\" velocity=\"1\"/>\n";
    if (!mimic.empty()) o << "    <mimic joint=\"" << mimic << "\" multiplier=\"" << multiplier << "\" offset=\"0\"/>\n";
  }
  o << "  </joint>\n";
  return o.str();
}

// One arm (6 revolute joints) from the chest to `<s>_wrist`, mounted at y = +-0.25.
inline std::string Arm(const std::string& s, double y_sign) {
  std::ostringstream o;
  const std::string p = s + "_";
  const double y = 0.25 * y_sign;
  char xyz[64];
  std::snprintf(xyz, sizeof(xyz), "0 %.3f 0.2", y);
  o << JointXml(p + "shoulder_yaw", "revolute", "chest", p + "shoulder_link", xyz, "0 0 0", "0 0 1", -2.5, 2.5);
  o << Link(p + "shoulder_link", Cyl(0.05, 0.1, "0 0 0"));
  o << JointXml(p + "shoulder_pitch", "revolute", p + "shoulder_link", p + "upper_link", "0 0 0", "0 0 0", "0 1 0",
                -2.0, 2.0);
  o << Link(p + "upper_link", Cyl(0.04, 0.22, "0.15 0 0", "0 1.5707963 0"));
  o << JointXml(p + "shoulder_roll", "revolute", p + "upper_link", p + "upper_roll_link", "0.3 0 0", "0 0 0",
                "1 0 0", -2.5, 2.5);
  o << Link(p + "upper_roll_link");
  o << JointXml(p + "elbow", "revolute", p + "upper_roll_link", p + "fore_link", "0 0 0", "0 0 0", "0 1 0", -2.4,
                0.2);
  o << Link(p + "fore_link", Cyl(0.035, 0.22, "0.15 0 0", "0 1.5707963 0"));
  o << JointXml(p + "wrist_pitch", "revolute", p + "fore_link", p + "wrist_pitch_link", "0.3 0 0", "0 0 0",
                "0 1 0", -2.0, 2.0);
  o << Link(p + "wrist_pitch_link");
  o << JointXml(p + "wrist_roll", "revolute", p + "wrist_pitch_link", p + "wrist", "0 0 0", "0 0 0", "1 0 0", -3.0,
                3.0);
  // The wrist frame's x axis points along the forearm; the palm's z (approach) continues it.
  o << Link(p + "wrist", Cyl(0.03, 0.04, "0.02 0 0", "0 1.5707963 0"));
  o << JointXml(p + "palm_mount", "fixed", p + "wrist", p + "palm", "0.05 0 0", "0 1.5707963 0", "", 0, 0);
  return o.str();
}

inline std::string UnderactuatedHand(const std::string& s) {
  using G = TestHandGeometry;
  std::ostringstream o;
  const std::string p = s + "_";
  o << Link(p + "palm", Box(2 * G::kPalmHalf, 2 * G::kPalmHalf, G::kPalmThick, "0 0 0"));
  // Fingers: right_a (+x, +y), right_b (+x, -y), thumb (-x, 0). Right fingers wrap toward -x
  // (axis -y), the thumb toward +x (axis +y).
  struct F {
    const char* name;
    double x, y;
    const char* axis;
  };
  const F fingers[3] = {{"fa", G::kFingerX, G::kFingerY, "0 -1 0"},
                        {"fb", G::kFingerX, -G::kFingerY, "0 -1 0"},
                        {"th", -G::kFingerX, 0.0, "0 1 0"}};
  const std::string master = p + "fa_j0";
  const double ratio[3] = {1.0, 0.9, 0.8};  // proximal, middle, distal mimic ratios
  for (const F& f : fingers) {
    std::string parent = p + "palm";
    for (int k = 0; k < 3; ++k) {
      const std::string link = p + f.name + "_" + std::to_string(k);
      const std::string joint = p + f.name + "_j" + std::to_string(k);
      char xyz[64];
      if (k == 0) {
        std::snprintf(xyz, sizeof(xyz), "%.4f %.4f %.4f", f.x, f.y, G::kPalmThick / 2);
      } else {
        std::snprintf(xyz, sizeof(xyz), "0 0 %.4f", G::kPhalanx);
      }
      const bool actuated = joint == master;
      o << JointXml(joint, "revolute", parent, link, xyz, "0 0 0", f.axis, 0.0, 1.7, actuated ? "" : master,
                    ratio[k]);
      char c[64];
      std::snprintf(c, sizeof(c), "0 0 %.4f", G::kPhalanx / 2);
      o << Link(link, Box(G::kPhalanxW, G::kPhalanxW, G::kPhalanx * 0.96, c));
      parent = link;
    }
  }
  return o.str();
}

inline std::string ParallelJawHand(const std::string& s) {
  using G = TestHandGeometry;
  std::ostringstream o;
  const std::string p = s + "_";
  o << Link(p + "palm", Box(2 * G::kPalmHalf + 0.02, 0.04, G::kPalmThick, "0 0 0"));
  char xyz[64], c[64];
  std::snprintf(c, sizeof(c), "0 0 %.4f", G::kJawLength / 2);
  std::snprintf(xyz, sizeof(xyz), "%.4f 0 %.4f", G::kJawX, G::kPalmThick / 2);
  o << JointXml(p + "jaw_a", "prismatic", p + "palm", p + "jaw_a_link", xyz, "0 0 0", "-1 0 0", 0.0, G::kJawTravel);
  o << Link(p + "jaw_a_link", Box(0.01, 0.03, G::kJawLength, c));
  std::snprintf(xyz, sizeof(xyz), "%.4f 0 %.4f", -G::kJawX, G::kPalmThick / 2);
  o << JointXml(p + "jaw_b", "prismatic", p + "palm", p + "jaw_b_link", xyz, "0 0 0", "1 0 0", 0.0, G::kJawTravel,
                p + "jaw_a", 1.0);
  o << Link(p + "jaw_b_link", Box(0.01, 0.03, G::kJawLength, c));
  return o.str();
}

}  // namespace detail

namespace detail {
// Writes a file atomically (temporary file, then rename): tests of one binary run as parallel
// processes under ctest and may write the same robot at the same time.
inline void WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::ofstream(tmp) << text;
  std::filesystem::rename(tmp, path);
}
}  // namespace detail

/// Writes `<dir>/<name>.urdf` and `<dir>/<name>.json` (profile; `coupling` written only when
/// `rigid`) and returns the profile path.
inline std::string WriteTestRobot(const std::string& dir, TestHand hand, bool rigid = false) {
  using G = TestHandGeometry;
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const std::string name = hand == TestHand::kUnderactuated3 ? "test_underactuated" : "test_parallel_jaw";
  std::ostringstream u;
  u << "<?xml version=\"1.0\"?>\n<robot name=\"" << name << "\">\n";
  u << detail::Link("base_link", detail::Box(0.4, 0.4, 0.1, "0 0 0.05"));
  u << detail::JointXml("torso_joint", "fixed", "base_link", "chest", "0 0 1.0", "0 0 0", "", 0, 0);
  u << detail::Link("chest", detail::Box(0.2, 0.3, 0.3, "0 0 0"));
  for (const char* s : {"left", "right"}) {
    u << detail::Arm(s, std::string(s) == "left" ? 1.0 : -1.0);
    u << (hand == TestHand::kUnderactuated3 ? detail::UnderactuatedHand(s) : detail::ParallelJawHand(s));
  }
  u << "</robot>\n";
  detail::WriteFileAtomically(dir + "/" + name + ".urdf", u.str());

  std::ostringstream j;
  j << "{\n  \"name\": \"" << name << "\",\n  \"urdf\": \"" << name << ".urdf\",\n"
    << "  \"base_link\": \"base_link\",\n  \"center_of_arms_link\": \"chest\",\n  \"arms\": {\n";
  for (const char* s : {"left", "right"}) {
    j << "    \"" << s << "\": {\"root_link\": \"" << s << "_shoulder_link\", \"tip_link\": \"" << s << "_wrist\"}"
      << (std::string(s) == "left" ? ",\n" : "\n");
  }
  j << "  },\n  \"hands\": {\n";
  const std::string coupling = rigid ? ", \"coupling\": \"rigid\"" : "";
  for (const char* s : {"left", "right"}) {
    const std::string p = std::string(s) + "_";
    j << "    \"" << s << "\": {\n      \"grasp_frame\": {\"link\": \"" << p << "palm\", \"xyz\": [0, 0, "
      << G::kGraspDepth << "], \"rpy\": [0, 0, 0]},\n";
    if (hand == TestHand::kUnderactuated3) {
      j << "      \"fingers\": [{\"name\": \"all\", \"joints\": [\"" << p << "fa_j0\"], \"open\": [0.0], "
        << "\"closed\": [1.7]" << coupling << "}],\n      \"links\": [\"" << p << "palm\"";
      for (const char* f : {"fa", "fb", "th"})
        for (int k = 0; k < 3; ++k) j << ", \"" << p << f << "_" << k << "\"";
      j << "],\n      \"max_grasp_radius\": 0.04\n    }";
    } else {
      j << "      \"fingers\": [{\"name\": \"jaws\", \"joints\": [\"" << p << "jaw_a\"], \"open\": [0.0], "
        << "\"closed\": [" << G::kJawTravel << "]" << coupling << "}],\n      \"links\": [\"" << p << "palm\", \""
        << p << "jaw_a_link\", \"" << p << "jaw_b_link\"],\n      \"max_grasp_radius\": 0.04\n    }";
    }
    j << (std::string(s) == "left" ? ",\n" : "\n");
  }
  // The elbow's segments overlap (adjacent through the geometry-free roll link).
  j << "  },\n  \"collision\": {\"ignore_adjacent\": true, \"ignore_pairs\": [[\"left_upper_link\", "
       "\"left_fore_link\"], [\"right_upper_link\", \"right_fore_link\"]]}\n}\n";
  const std::string profile = dir + "/" + name + (rigid ? "_rigid" : "") + ".json";
  detail::WriteFileAtomically(profile, j.str());
  return profile;
}

}  // namespace bigrasp::testing
