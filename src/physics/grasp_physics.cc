#include "physics/grasp_physics.h"

#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/strings.h"
#include "geometry/convex_hull.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "grasp/hand_model.h"

namespace bigrasp {
namespace {

[[noreturn]] void MujocoError(const char* msg) { throw std::runtime_error(std::string("MuJoCo: ") + msg); }
void MujocoWarning(const char*) {}  // counted in mjData::warning; reported per grasp

void InstallHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = MujocoError;
    mju_user_warning = MujocoWarning;
  });
}

std::string Num(double v) { return StrPrintf("%.9g", v); }
std::string Vec(const Vec3& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }
std::string PosQuat(const Pose& X) {
  const Eigen::Quaterniond q(X.linear());
  return "pos=\"" + Vec(X.translation()) + "\" quat=\"" + Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " +
         Num(q.z()) + "\"";
}

// Mass properties of a closed mesh about the origin (divergence theorem over origin tetrahedra):
// volume, first moments, second moments.
struct MeshMass {
  double volume = 0;
  Vec3 first = Vec3::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of p p^T
};
MeshMass IntegrateMesh(const TriangleMesh& m) {
  MeshMass r;
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    const Vec3 a = m.Corner(t, 0), b = m.Corner(t, 1), c = m.Corner(t, 2);
    const double v = a.dot(b.cross(c)) / 6.0;
    r.volume += v;
    r.first += v * (a + b + c) / 4.0;
    // integral of p p^T over the tetrahedron (0, a, b, c) = v/20 (sum x x^T + (sum x)(sum x)^T)
    const Vec3 s = a + b + c;
    r.second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  return r;
}

const char* kDirections[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

struct Actuator {
  int hand = 0;        // 0 left, 1 right
  int hand_joint = -1; // HandModel hand joint driven
  int driver = -1;     // finger joint
  double multiplier = 1, offset = 0, lower = 0, upper = 0;
  double span = 0;  // position error of the full force (rad or m)
  bool clamped = false;
};

struct HandInfo {
  std::shared_ptr<const HandModel> model;
  std::vector<int> joint_ids;  // MuJoCo joint id per hand joint
  int root_body = -1, mocap_body = -1, mocap_index = -1;
  int root_joint = -1;
  std::vector<int> geoms;      // MuJoCo geom ids of this hand (filled after compile)
};

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using DataPtr = std::unique_ptr<mjData, MjDataDeleter>;

}  // namespace

PhysicsProtocol PhysicsProtocol::Named(const std::string& name) {
  PhysicsProtocol p;
  if (name == "dexgraspbench") return p;
  if (name == "dexgraspbench-full") {
    p.name = name;
    p.rest_speed = 0.0;  // every direction pushes for the whole push_s
    return p;
  }
  if (name == "hands-off-5cm") {
    p.name = name;
    p.hands_offset = 0.05;
    return p;
  }
  Fail("unknown physics protocol '", name, "' (known: dexgraspbench, dexgraspbench-full, hands-off-5cm)");
}

std::string PhysicsProtocol::Json() const {
  nlohmann::ordered_json j = {{"name", name},           {"accel", accel},       {"push_s", push_s},
                              {"close_s", close_s},     {"settle_s", settle_s}, {"stall_speed", stall_speed},
                              {"hold_m", hold_m},       {"hold_rad", hold_rad}, {"strict_m", strict_m},
                              {"strict_rad", strict_rad}, {"drop_m", drop_m},
                              {"max_start_penetration", max_start_penetration}, {"hands_offset", hands_offset},
                              {"palm_press", palm_press}, {"rest_after_s", rest_after_s},
                              {"rest_speed", rest_speed}, {"rest_angular_speed", rest_angular_speed},
                              {"rest_window_s", rest_window_s}};
  return j.dump();
}

std::string PhysicsModelOptions::Json() const {
  nlohmann::ordered_json j = {{"engine", "mujoco " + std::string(mj_versionString())},
                              {"density", density},
                              {"mass", mass},
                              {"mu", mu},
                              {"torsional", torsional},
                              {"condim", 4},
                              {"cone", "elliptic"},
                              {"impratio", 10},
                              {"noslip_iterations", 2},
                              {"integrator", "Euler (joint damping implicit)"},
                              {"njmax", 1000},
                              {"nconmax", 300},
                              {"timestep", timestep},
                              {"finger_force", finger_force},
                              {"revolute_gain_span", revolute_gain_span},
                              {"prismatic_gain_span", prismatic_gain_span},
                              {"drive_omega", drive_omega},
                              {"drive_damping_ratio", drive_damping_ratio},
                              {"hand_mass", hand_mass},
                              {"contact_solref", {contact_timeconst, 1.0}},
                              {"contact_solimp", {0.95, 0.99, 0.001}},
                              {"weld_solref", {weld_timeconst, 1.0}}};
  return j.dump();
}

struct GraspPhysics::Impl {
  PhysicsHands hand_models;
  PhysicsModelOptions options;
  PhysicsProtocol protocol;
  std::string pieces_key;
  std::string xml;
  std::unique_ptr<mjModel, MjModelDeleter> model;
  std::array<HandInfo, 2> hands;
  std::vector<Actuator> actuators;
  int object_body = -1, object_joint = -1;
  double mass = 0;
  Vec3 p_OM_O = Vec3::Zero();

  std::string BuildXml(const RobotProfile& profile, const TriangleMesh& object_O, const ConvexPieces& pieces,
                       const db::ObjectRecord& object);
  void AddHand(const RobotProfile& profile, int h, std::ostringstream& assets, std::ostringstream& bodies,
               std::ostringstream& equality, std::ostringstream& act);
};

namespace {

// A mesh shape's collision vertices: the hull vertices (at most 128) of the scaled file.
std::vector<Vec3> ShapeHullVertices(const Shape& s) {
  TriangleMesh m = LoadMesh(s.mesh_path);
  for (Vec3& v : m.vertices) v = v.cwiseProduct(s.mesh_scale);
  const TriangleMesh hull = ConvexHullMesh(m.vertices, s.mesh_path);
  return FarthestPointSubset(hull.vertices, 128);
}

std::string VertexList(const std::vector<Vec3>& v) {
  std::string s;
  for (const Vec3& p : v) {
    if (!s.empty()) s += ' ';
    s += Vec(p);
  }
  return s;
}

}  // namespace

void GraspPhysics::Impl::AddHand(const RobotProfile& profile, int h, std::ostringstream& assets,
                                 std::ostringstream& bodies, std::ostringstream& equality, std::ostringstream& act) {
  HandInfo& info = hands[h];
  const HandModel& hand = *info.model;
  const std::string pre = h == 0 ? "L_" : "R_";
  const RobotModel& robot = profile.model();
  // Children of each hand link (moving or fixed links under a parent link).
  std::vector<std::vector<int>> children(hand.num_links());
  std::vector<int> roots;
  for (int i = 0; i < hand.num_links(); ++i) {
    const HandLink& l = hand.links()[i];
    if (l.parent < 0) {
      roots.push_back(i);
    } else {
      children[l.parent].push_back(i);
    }
  }
  int mesh_count = 0;
  auto geoms = [&](const HandLink& l, const Pose& X_BK, std::ostringstream& out) {
    for (const Shape& s : robot.links()[l.link].collision) {
      const Pose X = X_BK * s.X_KS;
      const std::string common = " " + PosQuat(X) + " contype=\"2\" conaffinity=\"1\"";
      switch (s.type) {
        case Shape::Type::kBox:
          out << "<geom type=\"box\" size=\"" << Vec(0.5 * s.box_size) << "\"" << common << "/>\n";
          break;
        case Shape::Type::kCylinder:
          out << "<geom type=\"cylinder\" size=\"" << Num(s.radius) << " " << Num(0.5 * s.length) << "\"" << common
              << "/>\n";
          break;
        case Shape::Type::kSphere:
          out << "<geom type=\"sphere\" size=\"" << Num(s.radius) << "\"" << common << "/>\n";
          break;
        case Shape::Type::kMesh: {
          const std::string name = pre + "m" + std::to_string(mesh_count++);
          std::vector<Vec3> v;
          try {
            v = ShapeHullVertices(s);
          } catch (const Error& e) {
            continue;  // a flat collision mesh has no volume to collide with
          }
          assets << "<mesh name=\"" << name << "\" vertex=\"" << VertexList(v) << "\"/>\n";
          out << "<geom type=\"mesh\" mesh=\"" << name << "\"" << common << "/>\n";
          break;
        }
      }
    }
  };
  // Per hand joint: the force limit (finger_force at the farthest collision vertex it moves).
  std::vector<double> joint_force(hand.num_hand_joints(), options.finger_force);
  {
    std::vector<Pose> X_GK;
    hand.LinkPoses(hand.JointValues(hand.open()), &X_GK);
    for (int j = 0; j < hand.num_hand_joints(); ++j) {
      const HandJoint& hj = hand.hand_joints()[j];
      if (hj.prismatic) continue;
      const Vec3 o = X_GK[hj.link].translation();
      double reach = 0.0;
      for (int k = 0; k < hand.num_links(); ++k) {
        const HandLink& l = hand.links()[k];
        if (!(l.path_joints >> j & 1)) continue;
        for (const Vec3& v : l.mesh_K.vertices) reach = std::max(reach, (X_GK[k] * v - o).norm());
      }
      joint_force[j] = options.finger_force * std::max(reach, 0.01);
    }
  }
  const double hm = options.hand_mass;
  bodies << "<body name=\"" << pre << "mocap\" mocap=\"true\"/>\n";
  bodies << "<body name=\"" << pre << "hand\">\n<freejoint name=\"" << pre << "free\"/>\n";
  bodies << "<inertial pos=\"0 0 0\" mass=\"" << Num(hm) << "\" diaginertia=\"" << Num(hm * 0.004) << " "
         << Num(hm * 0.004) << " " << Num(hm * 0.004) << "\"/>\n";
  // Recursive body writer for moving links.
  std::function<void(int, const Pose&)> write_body = [&](int i, const Pose& X_parent_J) {
    const HandLink& l = hand.links()[i];
    bodies << "<body name=\"" << pre << "link_" << l.name << "\" " << PosQuat(X_parent_J) << ">\n";
    if (l.hand_joint >= 0) {
      const HandJoint& hj = hand.hand_joints()[l.hand_joint];
      const bool prismatic = hj.prismatic;
      const double force = joint_force[l.hand_joint];
      const double span = prismatic ? options.prismatic_gain_span : options.revolute_gain_span;
      const double kp = force / span;
      const double armature = kp / (options.drive_omega * options.drive_omega);
      bodies << "<joint name=\"" << pre << "j_" << hj.name << "\" type=\"" << (prismatic ? "slide" : "hinge")
             << "\" axis=\"" << Vec(l.axis_J) << "\" armature=\"" << Num(armature)
             << "\" damping=\"" << Num(options.drive_damping_ratio * 2.0 * std::sqrt(kp * armature)) << "\"";
      if (hj.clamped) bodies << " limited=\"true\" range=\"" << Num(hj.lower) << " " << Num(hj.upper) << "\"";
      bodies << "/>\n";
    }
    bodies << "<inertial pos=\"0 0 0\" mass=\"0.05\" diaginertia=\"2e-5 2e-5 2e-5\"/>\n";
    geoms(l, Pose::Identity(), bodies);
    for (int c : children[i]) write_body(c, hand.links()[c].X_PJ);
    bodies << "</body>\n";
  };
  for (int r : roots) {
    const HandLink& l = hand.links()[r];
    geoms(l, l.X_GK_static, bodies);
  }
  for (int r : roots)
    for (int c : children[r]) write_body(c, hand.links()[r].X_GK_static * hand.links()[c].X_PJ);
  bodies << "</body>\n";
  equality << "<weld body1=\"" << pre << "mocap\" body2=\"" << pre << "hand\" relpose=\"0 0 0 1 0 0 0\" solref=\""
           << Num(options.weld_timeconst) << " 1\"/>\n";
  // Actuators by coupling.
  for (int f = 0; f < hand.num_fingers(); ++f) {
    for (int i : hand.finger(f)) {
      std::vector<int> driven;
      for (int j = 0; j < hand.num_hand_joints(); ++j)
        if (hand.driven_joints(i) >> j & 1) driven.push_back(j);
      if (driven.empty()) continue;
      std::vector<int> with_actuator = driven;
      if (hand.coupling(f) == FingerCoupling::kRigid && driven.size() > 1) {
        int leader = driven.front();
        for (int j : driven)
          if (!hand.hand_joints()[j].mimic) leader = j;
        const HandJoint& L = hand.hand_joints()[leader];
        for (int j : driven) {
          if (j == leader) continue;
          const HandJoint& F = hand.hand_joints()[j];
          const double c1 = F.multiplier / L.multiplier;
          const double c0 = F.offset - c1 * L.offset;
          equality << "<joint joint1=\"" << pre << "j_" << F.name << "\" joint2=\"" << pre << "j_" << L.name
                   << "\" polycoef=\"" << Num(c0) << " " << Num(c1) << " 0 0 0\" solref=\""
                   << Num(options.contact_timeconst) << " 1\"/>\n";
        }
        with_actuator = {leader};
      }
      for (int j : with_actuator) {
        const HandJoint& hj = hand.hand_joints()[j];
        const double force = joint_force[j];
        const double span = hj.prismatic ? options.prismatic_gain_span : options.revolute_gain_span;
        act << "<position name=\"" << pre << "a_" << hj.name << "\" joint=\"" << pre << "j_" << hj.name << "\" kp=\""
            << Num(force / span) << "\" forcelimited=\"true\" forcerange=\"" << Num(-force) << " " << Num(force)
            << "\"/>\n";
        Actuator a;
        a.hand = h;
        a.hand_joint = j;
        a.driver = hj.driver;
        a.multiplier = hj.multiplier;
        a.offset = hj.offset;
        a.lower = hj.lower;
        a.upper = hj.upper;
        a.clamped = hj.clamped;
        a.span = span;
        actuators.push_back(a);
      }
    }
  }
}

std::string GraspPhysics::Impl::BuildXml(const RobotProfile& profile, const TriangleMesh& object_O,
                                         const ConvexPieces& pieces, const db::ObjectRecord& object) {
  // Object mass properties from the mesh (closed: enclosed volume; open or flat: a 2 mm shell).
  const MeshMass mm = IntegrateMesh(object_O);
  p_OM_O = object.p_OM_O;
  Eigen::Matrix3d I_M;  // inertia about the centre of mass, O axes
  if (mm.volume > 1e-9) {
    const double density = options.mass > 0 ? options.mass / mm.volume : options.density;
    mass = density * mm.volume;
    const Eigen::Matrix3d C = density * mm.second - mass * p_OM_O * p_OM_O.transpose();
    I_M = Eigen::Matrix3d::Identity() * C.trace() - C;
  } else {
    double area = 0;
    for (size_t t = 0; t < object_O.NumTriangles(); ++t) area += 0.5 * object_O.FaceNormalScaled(t).norm();
    mass = options.mass > 0 ? options.mass : options.density * area * 0.002;
    const Vec3 e = object_O.Bounds().sizes();
    I_M = (mass / 12.0 * Vec3(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(), e.x() * e.x() + e.y() * e.y()))
              .asDiagonal();
  }
  // Keep the inertia valid (triangle inequality, positive) for MuJoCo's compiler.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I_M);
  if (es.eigenvalues().minCoeff() < 1e-9 * std::max(1e-12, es.eigenvalues().maxCoeff())) {
    const double s = std::max(1e-9, I_M.trace() / 3.0);
    I_M = Eigen::Matrix3d::Identity() * s;
  }
  std::ostringstream assets, bodies, equality, act;
  for (size_t i = 0; i < pieces.hulls_O.size(); ++i)
    assets << "<mesh name=\"obj" << i << "\" vertex=\"" << VertexList(pieces.hulls_O[i]) << "\"/>\n";
  bodies << "<body name=\"object\">\n<freejoint name=\"object\"/>\n<inertial pos=\"" << Vec(p_OM_O) << "\" mass=\""
         << Num(mass) << "\" fullinertia=\"" << Num(I_M(0, 0)) << " " << Num(I_M(1, 1)) << " " << Num(I_M(2, 2)) << " "
         << Num(I_M(0, 1)) << " " << Num(I_M(0, 2)) << " " << Num(I_M(1, 2)) << "\"/>\n";
  for (size_t i = 0; i < pieces.hulls_O.size(); ++i)
    bodies << "<geom type=\"mesh\" mesh=\"obj" << i << "\" contype=\"1\" conaffinity=\"2\"/>\n";
  bodies << "</body>\n";
  AddHand(profile, 0, assets, bodies, equality, act);
  AddHand(profile, 1, assets, bodies, equality, act);
  std::ostringstream x;
  x << "<mujoco model=\"bigrasp-validate\">\n<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "<option timestep=\"" << Num(options.timestep)
    << "\" integrator=\"Euler\" cone=\"elliptic\" impratio=\"10\" noslip_iterations=\"2\" gravity=\"0 0 0\"/>\n"
    << "<size njmax=\"1000\" nconmax=\"300\" nstack=\"1000000\"/>\n"
    << "<default><geom condim=\"4\" friction=\"" << Num(options.mu) << " " << Num(options.torsional)
    << " 0.0001\" solref=\"" << Num(options.contact_timeconst) << " 1\" solimp=\"0.95 0.99 0.001\"/></default>\n"
    << "<asset>\n" << assets.str() << "</asset>\n<worldbody>\n" << bodies.str() << "</worldbody>\n<equality>\n"
    << equality.str() << "</equality>\n<actuator>\n" << act.str() << "</actuator>\n</mujoco>\n";
  return x.str();
}

PhysicsHands BuildPhysicsHands(const RobotProfile& profile) {
  return {std::make_shared<const HandModel>(HandModel::Build(profile, Side::kLeft)),
          std::make_shared<const HandModel>(HandModel::Build(profile, Side::kRight))};
}

GraspPhysics::GraspPhysics(const RobotProfile& profile, const TriangleMesh& object_O, const ConvexPieces& pieces,
                           const db::ObjectRecord& object, const PhysicsModelOptions& model,
                           const PhysicsProtocol& protocol)
    : GraspPhysics(profile, BuildPhysicsHands(profile), object_O, pieces, object, model, protocol) {}

GraspPhysics::GraspPhysics(const RobotProfile& profile, const PhysicsHands& hands, const TriangleMesh& object_O,
                           const ConvexPieces& pieces, const db::ObjectRecord& object,
                           const PhysicsModelOptions& model, const PhysicsProtocol& protocol)
    : impl_(std::make_unique<Impl>()) {
  InstallHandlers();
  Impl& I = *impl_;
  for (int h = 0; h < 2; ++h) {
    if (!hands[h] || hands[h]->side() != (h == 0 ? Side::kLeft : Side::kRight))
      Fail("physics model: the ", h == 0 ? "left" : "right", " hand model is missing or of the other side");
    I.hands[h].model = hands[h];
  }
  I.hand_models = hands;
  I.options = model;
  I.protocol = protocol;
  I.pieces_key = pieces.key;
  I.xml = I.BuildXml(profile, object_O, pieces, object);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* fname = "bigrasp_validate.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), fname, static_cast<int>(I.xml.size())) != 0) Fail("MuJoCo: cannot make the model file");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), fname)], I.xml.data(), I.xml.size());
  char err[2000] = "";
  mjModel* m = nullptr;
  try {
    m = mj_loadXML(fname, vfs.get(), err, sizeof err);
  } catch (const std::runtime_error& e) {
    mj_deleteVFS(vfs.get());
    Fail("physics model of '", object.name, "' with robot '", profile.name(), "': ", e.what());
  }
  mj_deleteVFS(vfs.get());
  if (m == nullptr) Fail("physics model of '", object.name, "' with robot '", profile.name(), "': MuJoCo: ", err);
  I.model.reset(m);
  I.object_body = mj_name2id(m, mjOBJ_BODY, "object");
  I.object_joint = mj_name2id(m, mjOBJ_JOINT, "object");
  for (int h = 0; h < 2; ++h) {
    HandInfo& info = I.hands[h];
    const std::string pre = h == 0 ? "L_" : "R_";
    info.root_body = mj_name2id(m, mjOBJ_BODY, (pre + "hand").c_str());
    info.mocap_body = mj_name2id(m, mjOBJ_BODY, (pre + "mocap").c_str());
    info.mocap_index = m->body_mocapid[info.mocap_body];
    info.root_joint = mj_name2id(m, mjOBJ_JOINT, (pre + "free").c_str());
    for (const HandJoint& hj : info.model->hand_joints())
      info.joint_ids.push_back(mj_name2id(m, mjOBJ_JOINT, (pre + "j_" + hj.name).c_str()));
  }
}

GraspPhysics::~GraspPhysics() = default;
GraspPhysics::GraspPhysics(GraspPhysics&&) noexcept = default;

const std::string& GraspPhysics::mjcf() const { return impl_->xml; }
const PhysicsHands& GraspPhysics::hands() const { return impl_->hand_models; }
double GraspPhysics::object_mass() const { return impl_->mass; }

std::string GraspPhysics::ParamsJson() const {
  nlohmann::ordered_json j = {{"protocol", nlohmann::json::parse(impl_->protocol.Json())},
                              {"model", nlohmann::json::parse(impl_->options.Json())},
                              {"pieces", impl_->pieces_key},
                              {"object_mass", impl_->mass}};
  return j.dump();
}

PhysicsVerdict GraspPhysics::Check(const db::GraspRecord& grasp, std::vector<PhysicsFrame>* frames) const {
  const auto t0 = std::chrono::steady_clock::now();
  const Impl& I = *impl_;
  const mjModel* m = I.model.get();
  const PhysicsProtocol& P = I.protocol;
  PhysicsVerdict v;
  DataPtr d(mj_makeData(m));
  // Hand frames and finger values.
  std::array<Pose, 2> X_OG = {grasp.X_OL.ToPose(), grasp.X_OR.ToPose()};
  std::array<VecX, 2> v_open, v_closed;
  for (int h = 0; h < 2; ++h) {
    const HandModel& hand = *I.hands[h].model;
    v_open[h] = hand.open();
    v_closed[h] = hand.closed();
    v.hand_joint_names[h].clear();
    v.stored_q[h].clear();
    for (const HandJoint& hj : hand.hand_joints()) {
      v.hand_joint_names[h].push_back(hj.name);
      double q;
      auto it = grasp.joints.find(hj.name);
      if (it != grasp.joints.end()) {
        q = it->second;
      } else {
        auto jt = grasp.joints.find(hand.finger_joints()[hj.driver].name);
        const double fv = jt == grasp.joints.end() ? hand.open()[hj.driver] : jt->second;
        q = hj.multiplier * fv + hj.offset;
        if (hj.clamped) q = std::clamp(q, hj.lower, hj.upper);
      }
      v.stored_q[h].push_back(q);
    }
    // The negative control: the hand backed off along its approach axis (z of G, into the object).
    if (P.hands_offset > 0) X_OG[h].translation() -= P.hands_offset * X_OG[h].linear().col(2);
  }
  // A palm hand keeps its stored (open) fingers and its weld target lies palm_press past the
  // surface along the approach axis: the arms' squeeze (the planner's palm grasps press, they do
  // not close).
  const std::array<bool, 2> palm = {grasp.left_kind == db::CandidateKind::kPalm,
                                    grasp.right_kind == db::CandidateKind::kPalm};
  std::array<Pose, 2> X_OM = X_OG;  // mocap (weld target) poses
  for (int h = 0; h < 2; ++h) {
    if (palm[h]) X_OM[h].translation() += P.palm_press * X_OG[h].linear().col(2);
  }
  // Finger targets: from the open hand toward the stored closed value plus the gain span (so that
  // an actuator that stalls at the stored value pushes with its full force limit), within limits.
  std::array<VecX, 2> q_open, q_full;
  for (int h = 0; h < 2; ++h) {
    q_open[h] = I.hands[h].model->JointValues(v_open[h]);
    q_full[h] = I.hands[h].model->JointValues(v_closed[h]);
  }
  auto target = [&](const Actuator& a, double s) {
    const double stored = v.stored_q[a.hand][a.hand_joint];
    if (palm[a.hand]) return stored;
    const double open = q_open[a.hand][a.hand_joint], full = q_full[a.hand][a.hand_joint];
    const double dir = full > open ? 1.0 : full < open ? -1.0 : 0.0;
    double goal = stored + dir * a.span;
    if (a.clamped) goal = std::clamp(goal, a.lower, a.upper);
    return open + s * (goal - open);
  };
  // Initial state: open hands at the (offset) stored frames.
  mj_resetData(m, d.get());
  for (int h = 0; h < 2; ++h) {
    const HandInfo& info = I.hands[h];
    const Eigen::Quaterniond q(X_OG[h].linear());
    const Vec3 p = X_OG[h].translation(), pm = X_OM[h].translation();
    double* mp = d->mocap_pos + 3 * info.mocap_index;
    double* mq = d->mocap_quat + 4 * info.mocap_index;
    double* qp = d->qpos + m->jnt_qposadr[info.root_joint];
    for (int k = 0; k < 3; ++k) {
      mp[k] = pm[k];
      qp[k] = p[k];
    }
    mq[0] = qp[3] = q.w();
    mq[1] = qp[4] = q.x();
    mq[2] = qp[5] = q.y();
    mq[3] = qp[6] = q.z();
    for (size_t j = 0; j < info.joint_ids.size(); ++j)
      d->qpos[m->jnt_qposadr[info.joint_ids[j]]] = palm[h] ? v.stored_q[h][j] : q_open[h][j];
  }
  const int obj_q = m->jnt_qposadr[I.object_joint];
  const int obj_v = m->jnt_dofadr[I.object_joint];
  double obj_q0[7];
  std::memcpy(obj_q0, d->qpos + obj_q, sizeof obj_q0);
  for (size_t a = 0; a < I.actuators.size(); ++a) d->ctrl[a] = target(I.actuators[a], 0.0);
  try {
    mj_forward(m, d.get());
  } catch (const std::runtime_error& e) {
    v.reason = e.what();
    return v;
  }
  auto body_pose = [&](const mjData* dd, int b) {
    Pose X = Pose::Identity();
    X.linear() = Eigen::Quaterniond(dd->xquat[4 * b], dd->xquat[4 * b + 1], dd->xquat[4 * b + 2], dd->xquat[4 * b + 3])
                     .normalized()
                     .toRotationMatrix();
    X.translation() = Vec3(dd->xpos[3 * b], dd->xpos[3 * b + 1], dd->xpos[3 * b + 2]);
    return X;
  };
  auto frame = [&](const mjData* dd, const std::string& label) {
    PhysicsFrame f;
    f.label = label;
    f.X_O_object = body_pose(dd, I.object_body);
    for (int h = 0; h < 2; ++h) {
      f.X_O_hand[h] = body_pose(dd, I.hands[h].root_body);
      f.q_hand[h].resize(static_cast<Eigen::Index>(I.hands[h].joint_ids.size()));
      for (size_t j = 0; j < I.hands[h].joint_ids.size(); ++j)
        f.q_hand[h][static_cast<Eigen::Index>(j)] = dd->qpos[m->jnt_qposadr[I.hands[h].joint_ids[j]]];
    }
    return f;
  };
  if (frames) frames->push_back(frame(d.get(), "open"));
  auto is_hand_object = [&](const mjContact& c) {
    const int b1 = m->body_rootid[m->geom_bodyid[c.geom1]], b2 = m->body_rootid[m->geom_bodyid[c.geom2]];
    const int ob = m->body_rootid[I.object_body];
    return (b1 == ob) != (b2 == ob);
  };
  for (int i = 0; i < d->ncon; ++i)
    if (is_hand_object(d->contact[i])) v.start_penetration = std::max(v.start_penetration, -d->contact[i].dist);
  if (v.start_penetration > P.max_start_penetration) {
    v.reason = StrPrintf("penetrating start: an open hand is %.1f mm inside the object's convex pieces (limit %.0f mm)",
                         1e3 * v.start_penetration, 1e3 * P.max_start_penetration);
    v.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return v;
  }
  auto warnings = [&](const mjData* dd) -> std::string {
    if (dd->warning[mjWARN_CONTACTFULL].number > 0) return "MuJoCo: contact buffer full";
    if (dd->warning[mjWARN_CNSTRFULL].number > 0) return "MuJoCo: constraint buffer full";
    if (dd->warning[mjWARN_BADQACC].number > 0) return "MuJoCo: unstable simulation (bad acceleration)";
    return "";
  };
  // Closing with the object held in place.
  const double dt = m->opt.timestep;
  const int ramp_steps = static_cast<int>(std::ceil(P.close_s / dt));
  const int settle_steps = static_cast<int>(std::ceil(P.settle_s / dt));
  int steps = 0;
  try {
    int still = 0;
    for (int s = 0; s < ramp_steps + settle_steps; ++s) {
      const double frac = std::min(1.0, static_cast<double>(s + 1) / ramp_steps);
      for (size_t a = 0; a < I.actuators.size(); ++a) d->ctrl[a] = target(I.actuators[a], frac);
      mj_step(m, d.get());
      ++steps;
      std::memcpy(d->qpos + obj_q, obj_q0, sizeof obj_q0);
      for (int k = 0; k < 6; ++k) d->qvel[obj_v + k] = 0.0;
      if (s >= ramp_steps) {
        double vmax = 0;
        for (int h = 0; h < 2; ++h)
          for (int id : I.hands[h].joint_ids) vmax = std::max(vmax, std::abs(d->qvel[m->jnt_dofadr[id]]));
        still = vmax < P.stall_speed ? still + 1 : 0;
        if (still * dt >= 0.02) break;
      }
    }
    mj_forward(m, d.get());
  } catch (const std::runtime_error& e) {
    v.reason = e.what();
    return v;
  }
  if (std::string w = warnings(d.get()); !w.empty()) {
    v.reason = w + " while closing";
    v.sim_s = steps * dt;
    return v;
  }
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (!is_hand_object(c) || c.dist > 1e-4) continue;
    const int other = m->body_rootid[m->geom_bodyid[c.geom1]] == m->body_rootid[I.object_body] ? c.geom2 : c.geom1;
    v.contacts_closed[m->body_rootid[m->geom_bodyid[other]] == I.hands[0].root_body ? 0 : 1]++;
  }
  for (int h = 0; h < 2; ++h) {
    v.closed_q[h].clear();
    for (int id : I.hands[h].joint_ids) v.closed_q[h].push_back(d->qpos[m->jnt_qposadr[id]]);
  }
  if (frames) frames->push_back(frame(d.get(), "closed"));
  DataPtr closed(mj_makeData(m));
  mj_copyData(closed.get(), m, d.get());
  const Vec3 c0(d->xipos[3 * I.object_body], d->xipos[3 * I.object_body + 1], d->xipos[3 * I.object_body + 2]);
  const Eigen::Quaterniond q0(d->xquat[4 * I.object_body], d->xquat[4 * I.object_body + 1],
                              d->xquat[4 * I.object_body + 2], d->xquat[4 * I.object_body + 3]);
  const int push_steps = static_cast<int>(std::ceil(P.push_s / dt));
  v.holds = v.holds_strict = true;
  double worst_score = -1;
  std::string fail_dirs;
  std::vector<PhysicsFrame> worst_frames;
  for (int dir = 0; dir < 6; ++dir) {
    mj_copyData(d.get(), m, closed.get());
    Vec3 f = Vec3::Zero();
    f[dir / 2] = (dir % 2 == 0 ? 1.0 : -1.0) * I.mass * P.accel;
    double* xf = d->xfrc_applied + 6 * I.object_body;
    for (int k = 0; k < 3; ++k) xf[k] = f[k];
    double max_m = 0, max_rad = 0;
    int at_rest = 0;
    std::vector<PhysicsFrame> dir_frames;
    const double record_at[4] = {0.25, 0.5, 1.0, 2.0};
    size_t next_record = 0;
    try {
      for (int s = 0; s < push_steps; ++s) {
        mj_step(m, d.get());
        ++steps;
        const Vec3 c(d->xipos[3 * I.object_body], d->xipos[3 * I.object_body + 1], d->xipos[3 * I.object_body + 2]);
        const Eigen::Quaterniond q(d->xquat[4 * I.object_body], d->xquat[4 * I.object_body + 1],
                                   d->xquat[4 * I.object_body + 2], d->xquat[4 * I.object_body + 3]);
        max_m = std::max(max_m, (c - c0).norm());
        max_rad = std::max(max_rad, q0.angularDistance(q));
        if (frames && next_record < 4 && (s + 1) * dt >= record_at[next_record] - 1e-9) {
          dir_frames.push_back(frame(d.get(), StrPrintf("push %s %.2f s", kDirections[dir], (s + 1) * dt)));
          ++next_record;
        }
        if (max_m > P.drop_m) break;
        // At rest under the constant push (and the hands still): equilibrium, the rest of push_s
        // would not move it.
        if (P.rest_speed > 0 && (s + 1) * dt >= P.rest_after_s) {
          const double* qv = d->qvel + obj_v;
          const double lin = Vec3(qv[0], qv[1], qv[2]).norm(), ang = Vec3(qv[3], qv[4], qv[5]).norm();
          at_rest = lin < P.rest_speed && ang < P.rest_angular_speed ? at_rest + 1 : 0;
          if (at_rest * dt >= P.rest_window_s) break;
        }
      }
    } catch (const std::runtime_error& e) {
      v.holds = v.holds_strict = false;
      v.reason = std::string(e.what()) + " while pushing " + kDirections[dir];
      v.worst_direction = kDirections[dir];
      break;
    }
    if (std::string w = warnings(d.get()); !w.empty()) {
      v.holds = v.holds_strict = false;
      v.reason = w + " while pushing " + kDirections[dir];
      v.worst_direction = kDirections[dir];
      break;
    }
    const bool ok = max_m < P.hold_m && max_rad < P.hold_rad;
    if (!ok) {
      v.holds = false;
      fail_dirs += (fail_dirs.empty() ? "" : ", ") + std::string(kDirections[dir]);
    }
    if (!(max_m < P.strict_m && max_rad < P.strict_rad)) v.holds_strict = false;
    // Worst direction: by the larger of the two slips relative to their thresholds.
    const double score = std::max(max_m / P.hold_m, max_rad / P.hold_rad);
    if (frames && next_record < 4)  // the push ended early (a drop or at rest): its last moment
      dir_frames.push_back(frame(d.get(), StrPrintf("push %s %.2f s (end)", kDirections[dir], d->time - closed->time)));
    if (score > worst_score) {
      worst_score = score;
      v.worst_direction = kDirections[dir];
      worst_frames = std::move(dir_frames);
    }
    v.slip_m = std::max(v.slip_m, max_m);
    v.slip_rad = std::max(v.slip_rad, max_rad);
  }
  if (frames) frames->insert(frames->end(), worst_frames.begin(), worst_frames.end());
  if (v.reason.empty() && !v.holds)
    v.reason = StrPrintf("slips when pushed along %s (worst %.1f mm, %.1f deg)", fail_dirs.c_str(), 1e3 * v.slip_m,
                         v.slip_rad * 180.0 / M_PI);
  v.sim_s = steps * dt;
  v.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return v;
}

}  // namespace bigrasp
