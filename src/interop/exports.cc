// BimanGrasp (.npz) and MoveIt (YAML) exports, and what every export shares (the objects to write,
// file names, the hands' joints). The HDF5 export is acronym_h5.cc.
#include "interop/exports.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/error.h"
#include "core/pose.h"
#include "interop/export_internal.h"
#include "interop/npz.h"

namespace bigrasp::interop {

std::string SafeFileStem(const std::string& name, int64_t id, std::vector<std::string>* taken) {
  std::string s;
  for (char c : name) {
    if (s.size() >= 80) break;
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
    s += ok && static_cast<unsigned char>(c) < 0x80 ? c : '_';
  }
  if (s.empty() || s[0] == '.') s = "object" + s;
  auto lower = [](std::string v) {
    for (char& c : v) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return v;
  };
  // Case-insensitive: the page may be copied to a case-insensitive file system.
  if (std::find(taken->begin(), taken->end(), lower(s)) != taken->end()) s += "-" + std::to_string(id);
  taken->push_back(lower(s));
  return s;
}

std::vector<std::string> HandJointNames(const RobotProfile& profile, Side side) {
  const RobotModel& m = profile.model();
  const std::set<int> links(profile.hand(side).link_indices.begin(), profile.hand(side).link_indices.end());
  std::vector<std::string> out;
  for (const Joint& j : m.joints()) {
    if (j.moves() && links.count(j.child_link)) out.push_back(j.name);
  }
  return out;
}

int HandRootLink(const RobotProfile& profile, Side side) {
  const RobotModel& m = profile.model();
  const std::vector<int>& links = profile.hand(side).link_indices;
  const std::set<int> in(links.begin(), links.end());
  int root = -1;
  for (int k : links) {  // the hand link whose parent is not a hand link; the first in tree order
    if (!in.count(m.link(k).parent_link) && (root < 0 || k < root)) root = k;
  }
  BIGRASP_CHECK(root >= 0, "hand ", SideName(side), " of '", profile.name(), "' has no links");
  return root;
}

namespace detail {

std::vector<ObjectColumns> ReadObjects(const db::GraspDb& db, const ExportOptions& o, const std::string& dir) {
  std::vector<db::ObjectRecord> objects;
  if (o.object) {
    const auto obj = db.FindObject(*o.object);
    if (!obj) Fail("export grasp db '", db.path(), "': no object named '", *o.object, "'");
    objects.push_back(*obj);
  } else {
    objects = db.ListObjects();
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) Fail("export grasp db '", db.path(), "': cannot create the folder '", dir, "'");
  std::vector<ObjectColumns> out;
  std::vector<std::string> stems;
  for (const db::ObjectRecord& obj : objects) {
    db::ColumnFilter f;
    f.object_id = obj.id;
    f.protocol = o.protocol;
    db::GraspColumns c = db.ReadColumns(f);
    if (c.n == 0) continue;
    out.push_back(ObjectColumns{obj, std::move(c), SafeFileStem(obj.name, obj.id, &stems)});
  }
  return out;
}

Pose PoseAt(const std::vector<double>& m, int64_t i) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) M(r, k) = m[16 * i + 4 * r + k];
  Pose X = Pose::Identity();
  X.linear() = M.topLeftCorner<3, 3>();
  X.translation() = M.topRightCorner<3, 1>();
  return X;
}

std::map<std::string, double> JointMap(const db::GraspColumns& c, int64_t i) {
  std::map<std::string, double> out;
  const size_t n = c.joint_names.size();
  for (size_t k = 0; k < n; ++k) out.emplace(c.joint_names[k], c.joints[i * n + k]);
  return out;
}

}  // namespace detail

using detail::JointMap;
using detail::ObjectColumns;
using detail::PoseAt;

std::vector<ExportedFile> ExportBimanGrasp(const db::GraspDb& db, const RobotProfile& profile, const std::string& dir,
                                           const ExportOptions& o) {
  const std::vector<std::string> hand_names[2] = {HandJointNames(profile, Side::kLeft),
                                                  HandJointNames(profile, Side::kRight)};
  const std::vector<std::string> arm_names = profile.ArmsChain().joint_names();
  std::vector<ExportedFile> files;
  for (ObjectColumns& oc : detail::ReadObjects(db, o, dir)) {
    const db::GraspColumns& c = oc.columns;
    const int64_t n = c.n;
    std::map<std::string, size_t> col;
    for (size_t k = 0; k < c.joint_names.size(); ++k) col[c.joint_names[k]] = k;
    auto value = [&](int64_t i, const std::string& name) {
      const auto it = col.find(name);
      if (it == col.end())
        Fail("export grasp db '", db.path(), "': object '", oc.object.name, "': the stored grasps have no joint '", name,
             "' of robot '", profile.name(), "' (planned with another robot? pass its profile)");
      return c.joints[i * c.joint_names.size() + it->second];
    };
    std::vector<NpyArray> arrays;
    const char* sides[2] = {"left", "right"};
    // Each grasp's link poses (FK of its stored joints): the hands' root links in O.
    const RobotModel& model = profile.model();
    std::vector<std::vector<Pose>> X_BK(n);
    for (int64_t i = 0; i < n; ++i) {
      JointOverrides overrides;
      const VecX q = profile.ConfigurationFromJoints(JointMap(c, i), "export grasp db '" + db.path() + "'", &overrides);
      model.ForwardKinematics(q, overrides, &X_BK[i]);
    }
    for (int s = 0; s < 2; ++s) {
      const Side side = s == 0 ? Side::kLeft : Side::kRight;
      const std::vector<double>& X = s == 0 ? c.X_OL : c.X_OR;
      const int root = HandRootLink(profile, side);
      std::vector<std::string> names = {"WRJTx", "WRJTy", "WRJTz", "WRJRx", "WRJRy", "WRJRz"};
      names.insert(names.end(), hand_names[s].begin(), hand_names[s].end());
      std::vector<double> q, root_pose;
      q.reserve(n * names.size());
      for (int64_t i = 0; i < n; ++i) {
        // The hand's root link in O: X_OK = X_OG X_BG^-1 X_BK (DexGraspNet's qpos places the hand's
        // root; the grasp frame is hand_pose_*).
        const Pose X_OK = PoseAt(X, i) * profile.X_BG(side, X_BK[i]).inverse() * X_BK[i][root];
        const Vec3 t = X_OK.translation(), rpy = RpyFromRotation(X_OK.linear());
        q.insert(q.end(), {t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z()});
        for (const std::string& j : hand_names[s]) q.push_back(value(i, j));
        const Eigen::Matrix4d M = X_OK.matrix();
        for (int r = 0; r < 4; ++r)
          for (int k = 0; k < 4; ++k) root_pose.push_back(M(r, k));
      }
      arrays.push_back(NpyF64(std::string("qpos_") + sides[s], q, {n, static_cast<int64_t>(names.size())}));
      arrays.push_back(NpyStrings(std::string("qpos_") + sides[s] + "_names", names));
      arrays.push_back(NpyF64(std::string("hand_pose_") + sides[s], X, {n, 4, 4}));
      arrays.push_back(NpyF64(std::string("root_pose_") + sides[s], root_pose, {n, 4, 4}));
      arrays.push_back(NpyStrings(std::string("root_link_") + sides[s], {model.link(root).name}));
    }
    std::vector<double> arms;
    arms.reserve(n * arm_names.size());
    for (int64_t i = 0; i < n; ++i)
      for (const std::string& j : arm_names) arms.push_back(value(i, j));
    arrays.push_back(NpyF64("arm_joints", arms, {n, static_cast<int64_t>(arm_names.size())}));
    arrays.push_back(NpyStrings("arm_joint_names", arm_names));
    arrays.push_back(NpyF64("center_of_arms", c.X_OC, {n, 4, 4}));
    arrays.push_back(NpyF64("scale", std::vector<double>(n, oc.object.scale), {n}));
    arrays.push_back(NpyF64("epsilon", c.epsilon, {n}));
    arrays.push_back(NpyI8("holds", c.holds, {n}));
    arrays.push_back(NpyI64("grasp_id", c.id, {n}));
    arrays.push_back(NpyStrings("object_code", {oc.object.name}));
    arrays.push_back(NpyStrings("object_mesh", {oc.object.mesh_path}));
    const std::string path = (std::filesystem::path(dir) / (oc.stem + ".npz")).string();
    WriteNpz(path, arrays);
    files.push_back({oc.object.name, path, n});
  }
  return files;
}

namespace {

void EmitPose(YAML::Emitter& y, const std::string& frame, const Pose& X) {
  const Quat q(X.linear());
  const Vec3 p = X.translation();
  y << YAML::BeginMap << YAML::Key << "header" << YAML::Value << YAML::BeginMap << YAML::Key << "frame_id"
    << YAML::Value << frame << YAML::EndMap;
  y << YAML::Key << "pose" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x" << YAML::Value
    << p.x() << YAML::Key << "y" << YAML::Value << p.y() << YAML::Key << "z" << YAML::Value << p.z() << YAML::EndMap;
  y << YAML::Key << "orientation" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x" << YAML::Value
    << q.x() << YAML::Key << "y" << YAML::Value << q.y() << YAML::Key << "z" << YAML::Value << q.z() << YAML::Key << "w"
    << YAML::Value << q.w() << YAML::EndMap;
  y << YAML::EndMap << YAML::EndMap;
}

void EmitPosture(YAML::Emitter& y, const std::vector<std::string>& names, const std::vector<double>& values) {
  y << YAML::BeginMap << YAML::Key << "header" << YAML::Value << YAML::BeginMap << YAML::Key << "frame_id"
    << YAML::Value << "" << YAML::EndMap;
  y << YAML::Key << "joint_names" << YAML::Value << YAML::Flow << names;
  y << YAML::Key << "points" << YAML::Value << YAML::BeginSeq << YAML::BeginMap << YAML::Key << "positions"
    << YAML::Value << YAML::Flow << values << YAML::Key << "time_from_start" << YAML::Value << YAML::Flow
    << YAML::BeginMap << YAML::Key << "secs" << YAML::Value << 1 << YAML::Key << "nsecs" << YAML::Value << 0
    << YAML::EndMap << YAML::EndMap << YAML::EndSeq << YAML::EndMap;
}

void EmitTranslation(YAML::Emitter& y, const std::string& frame, const Vec3& v, double desired, double min) {
  y << YAML::BeginMap << YAML::Key << "direction" << YAML::Value << YAML::BeginMap << YAML::Key << "header"
    << YAML::Value << YAML::BeginMap << YAML::Key << "frame_id" << YAML::Value << frame << YAML::EndMap << YAML::Key
    << "vector" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x" << YAML::Value << v.x() << YAML::Key
    << "y" << YAML::Value << v.y() << YAML::Key << "z" << YAML::Value << v.z() << YAML::EndMap << YAML::EndMap;
  y << YAML::Key << "desired_distance" << YAML::Value << desired << YAML::Key << "min_distance" << YAML::Value << min
    << YAML::EndMap;
}

}  // namespace

std::vector<ExportedFile> ExportMoveit(const db::GraspDb& db, const RobotProfile& profile, const std::string& dir,
                                       const ExportOptions& o) {
  const RobotModel& model = profile.model();
  const Chain arms = profile.ArmsChain();
  const std::vector<std::string> hand_names[2] = {HandJointNames(profile, Side::kLeft),
                                                  HandJointNames(profile, Side::kRight)};
  // The open hands: what OpenHandsQ gives every hand joint (mimic joints by their formula).
  const VecX q_open = profile.OpenHandsQ();
  std::vector<double> open[2];
  for (int s = 0; s < 2; ++s)
    for (const std::string& j : hand_names[s]) open[s].push_back(model.JointValue(model.JointIndex(j), q_open));
  std::vector<ExportedFile> files;
  for (ObjectColumns& oc : detail::ReadObjects(db, o, dir)) {
    const db::GraspColumns& c = oc.columns;
    YAML::Emitter y;
    y.SetDoublePrecision(17);
    for (int64_t i = 0; i < c.n; ++i) {
      const std::map<std::string, double> joints = JointMap(c, i);
      JointOverrides overrides;
      const VecX q = profile.ConfigurationFromJoints(joints, "export grasp db '" + db.path() + "'", &overrides);
      const std::vector<Pose> X_BK = model.ForwardKinematics(q, overrides);
      y << YAML::BeginDoc << YAML::BeginMap;
      y << YAML::Key << "grasp_id" << YAML::Value << c.id[i];
      y << YAML::Key << "object" << YAML::Value << oc.object.name;
      y << YAML::Key << "robot" << YAML::Value << profile.name();
      y << YAML::Key << "grasps" << YAML::Value << YAML::BeginSeq;
      Pose X_BTip[2];
      for (int s = 0; s < 2; ++s) {
        const Side side = s == 0 ? Side::kLeft : Side::kRight;
        const std::string& tip = profile.arm(side).tip_link;
        const int tip_index = model.LinkIndex(tip);
        const Pose X_BG = profile.X_BG(side, X_BK);
        X_BTip[s] = X_BK[tip_index];
        const Pose X_GTip = X_BG.inverse() * X_BTip[s];
        const Pose X_OTip = PoseAt(s == 0 ? c.X_OL : c.X_OR, i) * X_GTip;
        const Vec3 approach_Tip = X_GTip.linear().transpose() * Vec3::UnitZ();  // the grasp frame's z, in the tip frame
        std::vector<double> closed;
        for (const std::string& j : hand_names[s]) {
          const auto it = joints.find(j);
          closed.push_back(it != joints.end() ? it->second : model.JointValue(model.JointIndex(j), q));
        }
        y << YAML::BeginMap;
        y << YAML::Key << "id" << YAML::Value << oc.object.name + "_" + std::to_string(c.id[i]) + "_" + SideName(side);
        y << YAML::Key << "pre_grasp_posture" << YAML::Value;
        EmitPosture(y, hand_names[s], open[s]);
        y << YAML::Key << "grasp_posture" << YAML::Value;
        EmitPosture(y, hand_names[s], closed);
        y << YAML::Key << "grasp_pose" << YAML::Value;
        EmitPose(y, oc.object.name, X_OTip);
        y << YAML::Key << "grasp_quality" << YAML::Value << c.epsilon[i];
        y << YAML::Key << "pre_grasp_approach" << YAML::Value;
        EmitTranslation(y, tip, approach_Tip, o.approach_distance, o.approach_min_distance);
        y << YAML::Key << "post_grasp_retreat" << YAML::Value;
        EmitTranslation(y, tip, -approach_Tip, o.approach_distance, o.approach_min_distance);
        y << YAML::Key << "post_place_retreat" << YAML::Value;
        EmitTranslation(y, tip, -approach_Tip, o.approach_distance, o.approach_min_distance);
        y << YAML::Key << "max_contact_force" << YAML::Value << 0.0;
        y << YAML::Key << "allowed_touch_objects" << YAML::Value << YAML::Flow << std::vector<std::string>{oc.object.name};
        y << YAML::EndMap;
      }
      y << YAML::EndSeq;
      std::vector<double> arm_q;
      for (const std::string& j : arms.joint_names()) arm_q.push_back(q[model.QIndex(j)]);
      y << YAML::Key << "arms" << YAML::Value << YAML::BeginMap << YAML::Key << "joint_names" << YAML::Value
        << YAML::Flow << arms.joint_names() << YAML::Key << "positions" << YAML::Value << YAML::Flow << arm_q
        << YAML::EndMap;
      if (o.X_BO) {
        // Where the tips are for the object at X_BO: X_B'Tip = X_BO X_OTip (B' = the robot's base frame).
        y << YAML::Key << "grasp_poses_in_base" << YAML::Value << YAML::BeginMap;
        for (int s = 0; s < 2; ++s) {
          const Side side = s == 0 ? Side::kLeft : Side::kRight;
          const Pose X_GTip = profile.X_BG(side, X_BK).inverse() * X_BTip[s];
          y << YAML::Key << SideName(side) << YAML::Value;
          EmitPose(y, profile.base_link(), *o.X_BO * PoseAt(s == 0 ? c.X_OL : c.X_OR, i) * X_GTip);
        }
        y << YAML::EndMap;
      }
      y << YAML::EndMap;
    }
    if (!y.good()) throw InternalError(StrCat("yaml emitter: ", y.GetLastError()));
    const std::string path = (std::filesystem::path(dir) / (oc.stem + ".yaml")).string();
    std::ofstream f(path, std::ios::trunc);
    if (!f) Fail("export grasp db '", db.path(), "': cannot write '", path, "'");
    f << y.c_str() << "\n";
    f.close();
    if (!f) Fail("export grasp db '", db.path(), "': write '", path, "' failed (disk full?)");
    files.push_back({oc.object.name, path, c.n});
  }
  return files;
}

}  // namespace bigrasp::interop
