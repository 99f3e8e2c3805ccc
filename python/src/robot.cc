// bigrasp.Robot and bigrasp.Chain: a robot profile (kinematics/robot_profile.h) with its URDF
// model, forward kinematics of any link, the profile's chains (arms L -> R through the Center of
// Arms, base B -> C, one arm C -> L / R), their Jacobians, the damped-least-squares IK with seeded
// random restarts (kinematics/ik.h) and Yoshikawa's manipulability (kinematics/manipulability.h).
// Frames: X_BK is link K in the URDF root frame B; a chain from A to B gives X_AB.
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "kinematics/chain.h"
#include "kinematics/ik.h"
#include "kinematics/manipulability.h"
#include "kinematics/robot_profile.h"
#include "python/src/bindings.h"

namespace bigrasp::python {
namespace {

using ProfilePtr = std::shared_ptr<const RobotProfile>;

py::array_t<double> VecArray(const VecX& v) {
  std::vector<double> d(v.data(), v.data() + v.size());
  return TakeArray(std::move(d), {static_cast<py::ssize_t>(v.size())});
}

Side SideOf(const std::string& s) {
  if (s == "left" || s == "L") return Side::kLeft;
  if (s == "right" || s == "R") return Side::kRight;
  ThrowArgument("side '" + s + "': expected 'left' or 'right'");
}

// A robot configuration from an array of num_q values or a joint map {name: value} (the stored
// grasp's `joints`: RobotProfile::ConfigurationFromJoints, fingers' mimic overrides kept).
VecX RobotQ(const RobotProfile& p, const py::handle& q, JointOverrides* overrides, const char* what) {
  if (py::isinstance<py::dict>(q)) {
    std::map<std::string, double> joints;
    for (const auto& [k, v] : q.cast<py::dict>()) joints[py::str(k)] = v.cast<double>();
    return p.ConfigurationFromJoints(joints, std::string("Robot.") + what, overrides);
  }
  return VectorFromPython(q, p.model().num_q(), what);
}

struct PyChain {
  ProfilePtr profile;  // keeps the model alive for the names
  Chain chain;
  std::string label;
};

py::dict IkResultDict(const IkResult& r, const VecX& q) {
  py::dict d;
  d["q"] = VecArray(q);
  d["status"] = IkStatusName(r.status);
  d["solved"] = r.ok();
  d["position_error"] = r.position_error;
  d["rotation_error"] = r.rotation_error;
  d["iterations"] = r.iterations;
  d["attempts"] = r.attempts;
  return d;
}

// The chain's 6 x dof geometric Jacobian at q (one workspace per call).
Mat6X JacobianAt(const Chain& chain, const VecX& q) {
  ChainWorkspace ws(chain);
  Mat6X J(6, chain.dof());
  ChainJacobian(chain, q, ws, &J);
  return J;
}

// SolveIk from q (the start, overwritten), seeded restarts, the GIL released while it runs.
py::dict SolveChainIk(const Chain& chain, const Pose& X_target, VecX q, uint64_t seed, const IkOptions& options) {
  IkResult r;
  {
    py::gil_scoped_release release;
    Rng rng(seed);
    ChainWorkspace ws(chain);
    r = SolveIk(chain, X_target, options, rng, ws, &q);
  }
  return IkResultDict(r, q);
}

}  // namespace

void RegisterRobot(py::module_& m) {
  py::class_<PyChain, std::shared_ptr<PyChain>>(
      m, "Chain",
      "A serial chain of the robot from frame A to frame B (kinematics/chain.h): forward() gives X_AB, "
      "jacobian() the 6 x dof geometric Jacobian of B in A (rows: linear then angular velocity), ik() the "
      "damped-least-squares IK with seeded random restarts.")
      .def_property_readonly("name", [](const PyChain& c) { return c.label; }, "Which chain: arms, base, left / right arm.")
      .def_property_readonly("dof", [](const PyChain& c) { return c.chain.dof(); }, "Number of chain variables.")
      .def_property_readonly("joint_names", [](const PyChain& c) { return c.chain.joint_names(); },
                             "Actuated joints of the chain, in chain order (nearest to A first).")
      .def_property_readonly("q_indices", [](const PyChain& c) { return c.chain.q_indices(); },
                             "For each chain variable: its index into the robot configuration q.")
      .def_property_readonly("lower", [](const PyChain& c) { return VecArray(c.chain.lower()); }, "Lower limits of the chain variables.")
      .def_property_readonly("upper", [](const PyChain& c) { return VecArray(c.chain.upper()); }, "Upper limits of the chain variables.")
      .def_property_readonly("from_link", [](const PyChain& c) { return c.chain.from_link(); }, "The link frame A is fixed to.")
      .def_property_readonly("to_link", [](const PyChain& c) { return c.chain.to_link(); }, "The link frame B is fixed to.")
      .def(
          "forward",
          [](const PyChain& c, const py::handle& q) {
            const VecX v = VectorFromPython(q, c.chain.dof(), "Chain.forward(q)");
            ChainWorkspace ws(c.chain);
            return PoseArray(ChainForward(c.chain, v, ws));
          },
          py::arg("q"), "X_AB (4 x 4) at chain configuration q (dof values, rad or m).")
      .def(
          "jacobian",
          [](const PyChain& c, const py::handle& q) {
            const Mat6X J = JacobianAt(c.chain, VectorFromPython(q, c.chain.dof(), "Chain.jacobian(q)"));
            std::vector<double> d(6 * J.cols());
            for (int r = 0; r < 6; ++r)
              for (int k = 0; k < J.cols(); ++k) d[r * J.cols() + k] = J(r, k);
            return TakeArray(std::move(d), {6, static_cast<py::ssize_t>(J.cols())});
          },
          py::arg("q"), "Geometric Jacobian of B relative to A, in A (6 x dof).")
      .def(
          "manipulability",
          [](const PyChain& c, const py::handle& q) {
            return YoshikawaManipulability(
                JacobianAt(c.chain, VectorFromPython(q, c.chain.dof(), "Chain.manipulability(q)")));
          },
          py::arg("q"), "Yoshikawa's manipulability sqrt(det(J J^T)) at q (paper eq. (1)).")
      .def(
          "ik",
          [](const PyChain& c, const py::handle& X_target, const py::object& q_start, uint64_t seed,
             double tol_position, double tol_rotation, int max_iterations, int max_attempts) {
            const Pose X = PoseFromPython(X_target, "Chain.ik(X_target)");
            VecX q = q_start.is_none() ? c.chain.MidQ() : VectorFromPython(q_start, c.chain.dof(), "Chain.ik(q_start)");
            if (tol_position <= 0 || tol_rotation <= 0 || max_iterations < 1 || max_attempts < 0)
              ThrowArgument("Chain.ik: tolerances must be > 0, max_iterations >= 1, max_attempts >= 0");
            IkOptions o;
            o.tol_position = tol_position;
            o.tol_rotation = tol_rotation;
            o.max_iterations = max_iterations;
            o.max_attempts = max_attempts;
            return SolveChainIk(c.chain, X, std::move(q), seed, o);
          },
          py::arg("X_target"), py::arg("q_start") = py::none(), py::arg("seed") = 1, py::arg("tol_position") = 1e-4,
          py::arg("tol_rotation") = 1e-3, py::arg("max_iterations") = 2000, py::arg("max_attempts") = 0,
          "Solves forward(q) == X_target (4 x 4 or x y z roll pitch yaw) from q_start (default: mid-range), "
          "restarting from seeded random configurations within the limits. Returns a dict: q, status "
          "('solved', 'no_convergence', ...), solved, position_error (m), rotation_error (rad), iterations, "
          "attempts. Deterministic in seed.")
      .def("__repr__", [](const PyChain& c) {
        return "<bigrasp.Chain " + c.label + ": " + c.chain.from_link() + " -> " + c.chain.to_link() + ", " +
               std::to_string(c.chain.dof()) + " DoF>";
      });

  py::class_<RobotProfile, std::shared_ptr<RobotProfile>>(
      m, "Robot",
      "A robot profile (JSON, schemas/robot_profile.schema.json) with its URDF: joints and limits, links, "
      "forward kinematics, the profile's chains, IK and manipulability. Robot(profile_path) loads and "
      "validates it (bigrasp.RobotError with the CLI's message otherwise).")
      .def(py::init([](const std::string& path) {
             py::gil_scoped_release release;
             return std::make_shared<RobotProfile>(RobotProfile::Load(path));
           }),
           py::arg("profile"))
      .def_property_readonly("name", &RobotProfile::name, "The profile's robot name.")
      .def_property_readonly("profile_path", &RobotProfile::profile_path, "The profile file (absolute).")
      .def_property_readonly("urdf_path", &RobotProfile::urdf_path, "The URDF file (absolute).")
      .def_property_readonly("warnings", &RobotProfile::warnings,
                             "Files outside the profile's folder, one line each (the CLI prints them as warnings).")
      .def_property_readonly("base_link", &RobotProfile::base_link, "The base frame B: the URDF's root link.")
      .def_property_readonly("center_of_arms_link", &RobotProfile::center_of_arms_link,
                             "The link of the Center of Arms C (the paper's frame between the arms).")
      .def_property_readonly("num_q", [](const RobotProfile& p) { return p.model().num_q(); },
                             "Number of actuated joints: the size of a robot configuration q.")
      .def_property_readonly("joint_names", [](const RobotProfile& p) { return p.model().q_names(); },
                             "The actuated joints in q order (URDF tree order; mimic joints are not in q).")
      .def_property_readonly("lower", [](const RobotProfile& p) { return VecArray(p.model().q_lower()); },
                             "Lower joint limits in q order (rad or m; continuous joints -pi).")
      .def_property_readonly("upper", [](const RobotProfile& p) { return VecArray(p.model().q_upper()); },
                             "Upper joint limits in q order (rad or m; continuous joints +pi).")
      .def_property_readonly(
          "link_names",
          [](const RobotProfile& p) {
            std::vector<std::string> names;
            for (const auto& l : p.model().links()) names.push_back(l.name);
            return names;
          },
          "Links in tree order (index 0 = the root link B); fk() returns their poses in this order.")
      .def(
          "hand_links", [](const RobotProfile& p, const std::string& side) { return p.hand(SideOf(side)).links; },
          py::arg("side"), "The links of the 'left' or 'right' hand (palm and fingers).")
      .def("zero_q", [](const RobotProfile& p) { return VecArray(p.model().ZeroQ()); },
           "The zero configuration clamped into the limits.")
      .def("open_hands_q", [](const RobotProfile& p) { return VecArray(p.OpenHandsQ()); },
           "zero_q() with both hands at their open values.")
      .def(
          "configuration",
          [](const RobotProfile& p, const std::map<std::string, double>& joints) {
            JointOverrides o;
            return VecArray(p.ConfigurationFromJoints(joints, "Robot.configuration", &o));
          },
          py::arg("joints"),
          "q from a joint map {name: value} (a stored grasp's joints): open_hands_q() with the named joints set.")
      .def(
          "fk",
          [](const RobotProfile& p, const py::handle& q, const py::object& link) -> py::object {
            JointOverrides overrides;
            const VecX v = RobotQ(p, q, &overrides, "fk(q)");
            std::vector<Pose> X_BK;
            p.model().ForwardKinematics(v, overrides, &X_BK);
            if (!link.is_none()) {
              const std::string name = link.cast<std::string>();
              const int k = p.model().FindLink(name);
              if (k < 0) ThrowArgument("Robot.fk: robot '" + p.name() + "' has no link named '" + name + "'");
              return PoseArray(X_BK[k]);
            }
            std::vector<double> d(16 * X_BK.size());
            for (size_t k = 0; k < X_BK.size(); ++k) {
              const Eigen::Matrix4d M = X_BK[k].matrix();
              for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) d[16 * k + 4 * r + c] = M(r, c);
            }
            return TakeArray(std::move(d), {static_cast<py::ssize_t>(X_BK.size()), 4, 4});
          },
          py::arg("q"), py::arg("link") = py::none(),
          "Forward kinematics at q (num_q values, or a joint map {name: value} such as a grasp's joints): "
          "X_BK of `link` (4 x 4), or of every link (num_links x 4 x 4, in link_names order).")
      .def(
          "grasp_frame",
          [](const RobotProfile& p, const py::handle& q, const std::string& side) {
            JointOverrides overrides;
            const VecX v = RobotQ(p, q, &overrides, "grasp_frame(q)");
            return PoseArray(p.X_BG(SideOf(side), p.model().ForwardKinematics(v, overrides)));
          },
          py::arg("q"), py::arg("side"), "X_BG: the 'left' or 'right' grasp frame in the base frame B at q.")
      .def_property_readonly(
          "arms_chain",
          [](const std::shared_ptr<RobotProfile>& p) {
            return std::make_shared<PyChain>(PyChain{p, p->ArmsChain(), "arms (L -> R)"});
          },
          "The chain from the left grasp frame L through the Center of Arms to the right grasp frame R.")
      .def_property_readonly(
          "base_chain",
          [](const std::shared_ptr<RobotProfile>& p) {
            return std::make_shared<PyChain>(PyChain{p, p->BaseChain(), "base (B -> C)"});
          },
          "The robot pose chain from the base B to the Center of Arms C.")
      .def(
          "arm_chain",
          [](const std::shared_ptr<RobotProfile>& p, const std::string& side) {
            const Side s = SideOf(side);
            return std::make_shared<PyChain>(
                PyChain{p, p->ArmChain(s), std::string(SideName(s)) + " arm (C -> " + (s == Side::kLeft ? "L" : "R") + ")"});
          },
          py::arg("side"), "The chain from the Center of Arms C to the 'left' or 'right' grasp frame.")
      .def(
          "ik_arms",
          [](const std::shared_ptr<RobotProfile>& p, const py::handle& X_LR, const py::object& q_start, uint64_t seed) {
            const Chain chain = p->ArmsChain();
            const Pose X = PoseFromPython(X_LR, "Robot.ik_arms(X_LR)");
            VecX q = q_start.is_none() ? chain.MidQ() : VectorFromPython(q_start, chain.dof(), "Robot.ik_arms(q_start)");
            return SolveChainIk(chain, X, std::move(q), seed, IkOptions{});
          },
          py::arg("X_LR"), py::arg("q_start") = py::none(), py::arg("seed") = 1,
          "IK of the arms chain: joint values (arms_chain.joint_names order) placing the right grasp frame at "
          "X_LR in the left one (the planner's IK, default options). Same dict as Chain.ik.")
      .def(
          "manipulability",
          [](const RobotProfile& p, const py::handle& q, const std::string& side) {
            JointOverrides overrides;
            const VecX v = RobotQ(p, q, &overrides, "manipulability(q)");
            const Chain chain = p.ArmChain(SideOf(side));
            return YoshikawaManipulability(JacobianAt(chain, chain.FromRobotQ(v)));
          },
          py::arg("q"), py::arg("side"),
          "Yoshikawa's manipulability of the 'left' or 'right' arm (C -> grasp frame) at robot configuration q: "
          "what the database stores as manip_left / manip_right.")
      .def("check", &RobotProfile::Check, "The consistency problems `bigrasp robot info` reports (empty = fine).")
      .def("__repr__", [](const RobotProfile& p) {
        return "<bigrasp.Robot '" + p.name() + "': " + std::to_string(p.model().num_q()) + " joints, " +
               std::to_string(p.model().num_links()) + " links, arms chain " + std::to_string(p.ArmsChain().dof()) +
               " DoF, profile '" + p.profile_path() + "'>";
      });
}

}  // namespace bigrasp::python
