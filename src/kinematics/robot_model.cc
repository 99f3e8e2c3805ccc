#include "kinematics/robot_model.h"

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/hash.h"

namespace bigrasp {

namespace fs = std::filesystem;

namespace {
// urdfdom reports parse problems through console_bridge (on stderr, several lines). While a URDF
// is parsed they are captured instead, and the first error goes into the one-line Error.
class CapturedUrdfLog : public console_bridge::OutputHandler {
 public:
  CapturedUrdfLog() { console_bridge::useOutputHandler(this); }
  ~CapturedUrdfLog() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};
}  // namespace

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kFixed:
      return "fixed";
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "?";
}

const char* ShapeTypeName(Shape::Type type) {
  switch (type) {
    case Shape::Type::kBox:
      return "box";
    case Shape::Type::kCylinder:
      return "cylinder";
    case Shape::Type::kSphere:
      return "sphere";
    case Shape::Type::kMesh:
      return "mesh";
  }
  return "?";
}

Pose JointMotion(JointType type, const Vec3& axis, double value) {
  Pose M = Pose::Identity();
  if (type == JointType::kRevolute || type == JointType::kContinuous) {
    M.linear() = Eigen::AngleAxisd(value, axis).toRotationMatrix();
  } else if (type == JointType::kPrismatic) {
    M.translation() = axis * value;
  }
  return M;
}

namespace {

Pose ToPose(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Pose X = Pose::Identity();
  X.linear() = Quat(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  return X;
}

std::vector<std::string> SplitPath(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ':')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// The joint graph of a URDF, checked on its XML before urdfdom builds its tree. urdfdom holds the
// tree by shared_ptr from parent to child links and never frees a cycle: a link with two parent
// joints, or a joint loop, leaks the parsed model, and when urdfdom then fails (e.g. "two root
// links", tests/data/fuzz_regressions/robot/) the model is gone before it can be cut. Throws for
// either shape; leaves everything else (XML errors, missing elements) to urdfdom's own messages.
void CheckUrdfJointGraph(const std::string& xml, const std::string& display) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) return;
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return;
  std::set<std::string> links;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    if (const char* name = l->Attribute("name")) links.insert(name);
  }
  std::map<std::string, std::pair<std::string, std::string>> joints;  // name -> (parent, child), sorted
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* parent_link = parent ? parent->Attribute("link") : nullptr;
    const char* child_link = child ? child->Attribute("link") : nullptr;
    if (name && parent_link && child_link) joints.emplace(name, std::pair{parent_link, child_link});
  }
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint
  std::map<std::string, std::string> parent_link_of;   // child link -> parent link
  for (const auto& [name, ends] : joints) {
    auto [it, inserted] = parent_joint_of.emplace(ends.second, name);
    if (!inserted) {
      Fail("load urdf '", display, "': link '", ends.second, "' is the child of two joints, '", it->second, "' and '",
           name,
           "' (a kinematic loop or a link with two parents); a URDF must be a tree: every link but the root has "
           "one parent joint");
    }
    parent_link_of.emplace(ends.second, ends.first);
  }
  std::vector<std::string> roots;
  for (const auto& l : links) {
    if (parent_link_of.count(l) == 0) roots.push_back(l);
  }
  // Each link has at most one parent now: a link whose parent chain never ends is on, or hangs
  // from, a loop (a joint whose parent is its own child, two links each the other's parent).
  for (const auto& l : links) {
    std::set<std::string> seen = {l};
    for (auto it = parent_link_of.find(l); it != parent_link_of.end(); it = parent_link_of.find(it->second)) {
      if (!seen.insert(it->second).second) {
        Fail("load urdf '", display, "': link '", l, "' is not connected to ",
             roots.size() == 1 ? "the root link '" + roots[0] + "'" : std::string("a root link"),
             " (its joints form a loop, e.g. a joint whose parent is its own child); a URDF must be a tree");
      }
    }
  }
}

}  // namespace

/// Builds a RobotModel from a parsed urdfdom model (friend of RobotModel).
class RobotModelBuilder {
 public:
  RobotModelBuilder(const std::string& urdf_path, const std::vector<std::string>& package_paths,
                    const RobotModel::LoadOptions& options)
      : urdf_path_(urdf_path), package_paths_(package_paths), options_(options) {
    if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
      for (const auto& p : SplitPath(env)) package_paths_.push_back(p);
    }
  }

  RobotModel Build() {
    const std::string display = urdf_path_;
    std::error_code ec;
    if (!fs::is_regular_file(urdf_path_, ec)) {
      Fail("load urdf '", display, "': file not found");
    }
    const std::string xml = ReadFile(urdf_path_);
    CheckUrdfJointGraph(xml, display);
    urdf::ModelInterfaceSharedPtr urdf;
    std::string urdfdom_error;
    try {
      CapturedUrdfLog log;
      urdf = urdf::parseURDF(xml);
      urdfdom_error = log.first_error;
    } catch (const std::exception& e) {
      Fail("load urdf '", display, "': malformed URDF (", e.what(), ")");
    }
    for (char& c : urdfdom_error) c = c == '\n' || c == '\r' ? ' ' : c;
    if (!urdf) {
      Fail("load urdf '", display, "': malformed URDF (",
           urdfdom_error.empty() ? std::string("urdfdom could not parse it") : "urdfdom: " + urdfdom_error, ")");
    }
    // urdfdom holds its tree by shared_ptr from parent to child links, so a joint loop (a link that
    // is its own ancestor) is a reference cycle that leaks the whole parsed model: cut the child
    // references when Build returns or throws (RobotModel keeps copies, not urdfdom's objects).
    struct CutUrdfTree {
      const urdf::ModelInterface& model;
      ~CutUrdfTree() {
        for (const auto& entry : model.links_) {
          if (entry.second) entry.second->child_links.clear();
        }
      }
    } cut_tree{*urdf};
    auto root = urdf->getRoot();
    if (!root) Fail("load urdf '", display, "': malformed URDF (no root link)");
    // Every link must hang from the root (CheckUrdfJointGraph refuses the loops that would leave
    // links outside urdfdom's tree; this is the check on the tree urdfdom built).
    {
      std::set<const urdf::Link*> reached = {root.get()};
      std::vector<const urdf::Link*> todo = {root.get()};
      while (!todo.empty()) {
        const urdf::Link* link = todo.back();
        todo.pop_back();
        for (const auto& child : link->child_links) {
          if (child && reached.insert(child.get()).second) todo.push_back(child.get());
        }
      }
      for (const auto& [name, link] : urdf->links_) {
        if (link && reached.count(link.get()) == 0) {
          Fail("load urdf '", display, "': link '", name, "' is not connected to the root link '", root->name,
               "' (its joints form a loop, e.g. a joint whose parent is its own child); a URDF must be a tree");
        }
      }
    }

    if (options_.lenient) DropBadMimics(*urdf, display);
    model_.name_ = urdf->getName();
    model_.urdf_path_ = fs::absolute(urdf_path_).lexically_normal().string();
    base_dir_ = fs::path(model_.urdf_path_).parent_path();
    AddTree(*root, urdf->links_.size());

    // Resolve mimic joints now that every joint has been created.
    for (size_t j = 0; j < model_.joints_.size(); ++j) {
      auto it = mimic_master_.find(static_cast<int>(j));
      if (it == mimic_master_.end()) continue;
      Joint& joint = model_.joints_[j];
      int master = model_.FindJoint(it->second);
      double mult = joint.multiplier, off = joint.offset;
      int guard = 0;
      // Follow mimic-of-mimic to the actuated root.
      while (master >= 0 && mimic_master_.count(master) && guard++ < 100) {
        const Joint& m = model_.joints_[master];
        off = mult * m.offset + off;
        mult = mult * m.multiplier;
        master = model_.FindJoint(mimic_master_.at(master));
      }
      if (master < 0) {
        Fail("load urdf '", display, "': mimic joint '", joint.name, "' follows joint '", it->second,
             "' which does not exist");
      }
      if (!model_.joints_[master].moves() || guard >= 100) {
        Fail("load urdf '", display, "': mimic joint '", joint.name, "' follows joint '", it->second,
             "' which is fixed or cyclic");
      }
      joint.multiplier = mult;
      joint.offset = off;
      joint.q_index = model_.joints_[master].q_index;
    }
    const int n = static_cast<int>(model_.q_joints_.size());
    model_.q_lower_.resize(n);
    model_.q_upper_.resize(n);
    for (int i = 0; i < n; ++i) {
      const Joint& joint = model_.joints_[model_.q_joints_[i]];
      model_.q_lower_[i] = joint.lower;
      model_.q_upper_[i] = joint.upper;
    }
    return std::move(model_);
  }

 private:
  // LoadOptions::lenient: drops every <mimic> whose master does not exist, is fixed, or lies on a
  // mimic cycle (the joint then moves on its own), with one line each in options_.skipped.
  void DropBadMimics(urdf::ModelInterface& urdf, const std::string& display) {
    for (auto& [name, uj] : urdf.joints_) {
      if (!uj || !uj->mimic) continue;
      std::string why;
      std::set<std::string> seen{name};
      std::string master = uj->mimic->joint_name;
      while (why.empty()) {
        auto it = urdf.joints_.find(master);
        if (it == urdf.joints_.end() || !it->second) {
          why = "names a joint that does not exist";
        } else if (it->second->type == urdf::Joint::FIXED) {
          why = "names a fixed joint";
        } else if (!it->second->mimic) {
          break;
        } else if (!seen.insert(master).second) {
          why = "is part of a mimic cycle";
        } else {
          master = it->second->mimic->joint_name;
        }
      }
      if (why.empty()) continue;
      if (options_.skipped) {
        options_.skipped->push_back("urdf '" + display + "': joint '" + name + "': <mimic joint='" +
                                    uj->mimic->joint_name + "'> " + why + ": mimic dropped (the joint moves on its own)");
      }
      dropped_.push_back(name);
    }
    for (const std::string& name : dropped_) urdf.joints_[name]->mimic.reset();
  }

  std::string ResolveMesh(const std::string& filename, const std::string& link_name) {
    fs::path resolved;
    std::error_code ec;
    const std::string kPackage = "package://";
    const std::string kFile = "file://";
    if (filename.rfind(kPackage, 0) == 0) {
      const std::string rest = filename.substr(kPackage.size());
      const auto slash = rest.find('/');
      const std::string pkg = rest.substr(0, slash);
      const std::string rel = slash == std::string::npos ? "" : rest.substr(slash + 1);
      for (const auto& dir : package_paths_) {
        fs::path base(dir);
        if (base.is_relative()) base = base_dir_ / base;
        if (fs::is_regular_file(base / pkg / rel, ec)) {
          resolved = base / pkg / rel;
          break;
        }
        if (base.filename() == pkg && fs::is_regular_file(base / rel, ec)) {
          resolved = base / rel;
          break;
        }
      }
      if (resolved.empty()) {
        Fail("load urdf '", urdf_path_, "': link '", link_name, "': mesh '", filename,
             "' not found (package '", pkg, "' searched in ", package_paths_.size(),
             " package path(s): profile package_paths and ROS_PACKAGE_PATH)");
      }
    } else {
      fs::path p = filename.rfind(kFile, 0) == 0 ? fs::path(filename.substr(kFile.size()))
                                                  : fs::path(filename);
      if (p.is_relative()) p = base_dir_ / p;
      if (!fs::is_regular_file(p, ec)) {
        Fail("load urdf '", urdf_path_, "': link '", link_name, "': mesh '", filename,
             "' not found (looked for '", p.lexically_normal().string(), "')");
      }
      resolved = p;
    }
    return fs::absolute(resolved).lexically_normal().string();
  }

  std::vector<Shape> Shapes(const urdf::Link& link, bool collision) {
    std::vector<Shape> out;
    auto add = [&](const urdf::GeometrySharedPtr& g, const urdf::Pose& origin) {
      if (!g) return;
      Shape s;
      s.X_KS = ToPose(origin);
      switch (g->type) {
        case urdf::Geometry::SPHERE:
          s.type = Shape::Type::kSphere;
          s.radius = static_cast<const urdf::Sphere&>(*g).radius;
          break;
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*g);
          s.type = Shape::Type::kBox;
          s.box_size = Vec3(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = static_cast<const urdf::Cylinder&>(*g);
          s.type = Shape::Type::kCylinder;
          s.radius = c.radius;
          s.length = c.length;
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& m = static_cast<const urdf::Mesh&>(*g);
          s.type = Shape::Type::kMesh;
          s.mesh_path = ResolveMesh(m.filename, link.name);
          s.mesh_scale = Vec3(m.scale.x, m.scale.y, m.scale.z);
          break;
        }
      }
      out.push_back(std::move(s));
    };
    if (collision) {
      for (const auto& c : link.collision_array) {
        if (c) add(c->geometry, c->origin);
      }
      if (link.collision_array.empty() && link.collision) add(link.collision->geometry, link.collision->origin);
    } else {
      for (const auto& v : link.visual_array) {
        if (v) add(v->geometry, v->origin);
      }
      if (link.visual_array.empty() && link.visual) add(link.visual->geometry, link.visual->origin);
    }
    return out;
  }

  // Depth first from the root, each link's joints in file order, each joint followed by its
  // child's subtree (the link and joint indices of the model), with an explicit stack: a 10,000-link
  // chain must not overflow the call stack. max_links (the URDF's link count) guards against a cycle
  // urdfdom left in its tree.
  void AddTree(const urdf::Link& root, size_t max_links) {
    struct Frame {
      const urdf::Link* ulink;
      int index;
      size_t next_joint;
    };
    std::vector<Frame> stack;
    stack.push_back({&root, AddLink(root, -1), 0});
    while (!stack.empty()) {
      Frame& f = stack.back();
      if (f.next_joint == f.ulink->child_joints.size()) {
        stack.pop_back();
        continue;
      }
      const urdf::Link* ulink = f.ulink;
      const urdf::JointSharedPtr& uj = ulink->child_joints[f.next_joint++];
      const int jindex = AddJoint(*uj, f.index);
      auto child = ulink->child_links.end();
      for (auto it = ulink->child_links.begin(); it != ulink->child_links.end(); ++it) {
        if ((*it)->name == uj->child_link_name) child = it;
      }
      BIGRASP_CHECK(child != ulink->child_links.end(), "urdfdom child link missing: ", uj->child_link_name);
      if (model_.links_.size() >= max_links) {
        Fail("load urdf '", urdf_path_, "': the tree below the root has more links than the file's ", max_links,
             " (a kinematic loop through joint '", uj->name, "')");
      }
      stack.push_back({child->get(), AddLink(**child, jindex), 0});
    }
  }

  // Appends the link (its shapes, its parent joint's child index); returns its index.
  int AddLink(const urdf::Link& ulink, int parent_joint) {
    const int index = static_cast<int>(model_.links_.size());
    Link link;
    link.name = ulink.name;
    link.parent_joint = parent_joint;
    link.parent_link = parent_joint >= 0 ? model_.joints_[parent_joint].parent_link : -1;
    link.collision = Shapes(ulink, true);
    link.visual = Shapes(ulink, false);
    model_.links_.push_back(std::move(link));
    model_.link_by_name_[ulink.name] = index;
    if (parent_joint >= 0) model_.joints_[parent_joint].child_link = index;
    return index;
  }

  // Appends the joint uj of link parent_index (type, axis, limits, mimic); returns its index.
  int AddJoint(const urdf::Joint& uj_ref, int parent_index) {
    const urdf::Joint* uj = &uj_ref;
    Joint joint;
    joint.name = uj->name;
    joint.parent_link = parent_index;
    joint.X_PJ = ToPose(uj->parent_to_joint_origin_transform);
    Vec3 axis(uj->axis.x, uj->axis.y, uj->axis.z);
    switch (uj->type) {
      case urdf::Joint::FIXED:
        joint.type = JointType::kFixed;
        break;
      case urdf::Joint::REVOLUTE:
        joint.type = JointType::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        joint.type = JointType::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        joint.type = JointType::kPrismatic;
        break;
      default:
        Fail("load urdf '", urdf_path_, "': joint '", uj->name,
             "' has an unsupported type (floating/planar); use fixed, revolute, continuous or "
             "prismatic joints");
    }
    if (joint.moves()) {
      if (!(axis.norm() > 1e-12) || !axis.allFinite()) {
        Fail("load urdf '", urdf_path_, "': joint '", uj->name, "' has a zero axis");
      }
      joint.axis_J = axis.normalized();
      if (joint.type == JointType::kContinuous) {
        joint.lower = -kContinuousLimit;
        joint.upper = kContinuousLimit;
      } else if (uj->limits) {
        joint.lower = uj->limits->lower;
        joint.upper = uj->limits->upper;
      }
      if (!(joint.lower <= joint.upper)) {
        Fail("load urdf '", urdf_path_, "': joint '", uj->name, "' has lower limit ", joint.lower,
             " > upper limit ", joint.upper);
      }
      if (uj->mimic) {
        joint.is_mimic = true;
        joint.multiplier = uj->mimic->multiplier;
        joint.offset = uj->mimic->offset;
      }
    }
    const int jindex = static_cast<int>(model_.joints_.size());
    if (joint.actuated()) {
      joint.q_index = static_cast<int>(model_.q_joints_.size());
      model_.q_joints_.push_back(jindex);
      model_.q_names_.push_back(joint.name);
    }
    if (joint.is_mimic) mimic_master_[jindex] = uj->mimic->joint_name;
    model_.joint_by_name_[joint.name] = jindex;
    model_.joints_.push_back(std::move(joint));
    model_.links_[parent_index].child_joints.push_back(jindex);
    return jindex;
  }

  std::string urdf_path_;
  std::vector<std::string> package_paths_;
  RobotModel::LoadOptions options_;
  std::vector<std::string> dropped_;
  fs::path base_dir_;
  RobotModel model_;
  std::unordered_map<int, std::string> mimic_master_;
};

RobotModel RobotModel::LoadUrdf(const std::string& urdf_path,
                                const std::vector<std::string>& package_paths) {
  return LoadUrdf(urdf_path, package_paths, LoadOptions{});
}

RobotModel RobotModel::LoadUrdf(const std::string& urdf_path, const std::vector<std::string>& package_paths,
                                const LoadOptions& options) {
  RobotModelBuilder builder(urdf_path, package_paths, options);
  return builder.Build();
}

int RobotModel::FindLink(const std::string& name) const {
  auto it = link_by_name_.find(name);
  return it == link_by_name_.end() ? -1 : it->second;
}

int RobotModel::FindJoint(const std::string& name) const {
  auto it = joint_by_name_.find(name);
  return it == joint_by_name_.end() ? -1 : it->second;
}

int RobotModel::LinkIndex(const std::string& name) const {
  const int i = FindLink(name);
  if (i < 0) Fail("robot '", urdf_path_, "': no link named '", name, "'");
  return i;
}

int RobotModel::JointIndex(const std::string& name) const {
  const int i = FindJoint(name);
  if (i < 0) Fail("robot '", urdf_path_, "': no joint named '", name, "'");
  return i;
}

int RobotModel::QIndex(const std::string& joint_name) const {
  const Joint& j = joints_[JointIndex(joint_name)];
  if (!j.actuated()) {
    Fail("robot '", urdf_path_, "': joint '", joint_name, "' is ",
         j.is_mimic ? "a mimic joint" : "fixed", ", not an actuated joint");
  }
  return j.q_index;
}

VecX RobotModel::ZeroQ() const {
  VecX q = VecX::Zero(num_q());
  for (int i = 0; i < num_q(); ++i) q[i] = std::clamp(0.0, q_lower_[i], q_upper_[i]);
  return q;
}

VecX RobotModel::MidQ() const { return 0.5 * (q_lower_ + q_upper_); }

bool RobotModel::WithinLimits(const VecX& q, double tol) const {
  if (q.size() != num_q()) return false;
  for (int i = 0; i < num_q(); ++i) {
    if (!(q[i] >= q_lower_[i] - tol && q[i] <= q_upper_[i] + tol)) return false;
  }
  return true;
}

double RobotModel::JointValue(int joint, const VecX& q) const {
  const Joint& j = joints_[joint];
  if (!j.moves()) return 0.0;
  return j.multiplier * q[j.q_index] + j.offset;
}

void RobotModel::ForwardKinematics(const VecX& q, std::vector<Pose>* X_BK) const {
  BIGRASP_CHECK(q.size() == num_q(), "ForwardKinematics: q has size ", q.size(), ", expected ",
                num_q());
  if (static_cast<int>(X_BK->size()) != num_links()) X_BK->resize(num_links());
  (*X_BK)[0] = Pose::Identity();
  for (int k = 1; k < num_links(); ++k) {
    const Joint& j = joints_[links_[k].parent_joint];
    const Pose& X_BP = (*X_BK)[j.parent_link];
    if (j.moves()) {
      (*X_BK)[k] = X_BP * j.X_PJ * JointMotion(j.type, j.axis_J, j.multiplier * q[j.q_index] + j.offset);
    } else {
      (*X_BK)[k] = X_BP * j.X_PJ;
    }
  }
}

void RobotModel::ForwardKinematics(const VecX& q, const JointOverrides& overrides, std::vector<Pose>* X_BK) const {
  if (overrides.empty()) return ForwardKinematics(q, X_BK);
  BIGRASP_CHECK(q.size() == num_q(), "ForwardKinematics: q has size ", q.size(), ", expected ",
                num_q());
  if (static_cast<int>(X_BK->size()) != num_links()) X_BK->resize(num_links());
  for (const JointOverride& o : overrides) {
    if (o.joint < 0 || o.joint >= num_joints() || !joints_[o.joint].moves())
      Fail("robot '", name_, "': joint override of joint index ", o.joint, ", which is not a moving joint");
  }
  (*X_BK)[0] = Pose::Identity();
  for (int k = 1; k < num_links(); ++k) {
    const int ji = links_[k].parent_joint;
    const Joint& j = joints_[ji];
    const Pose& X_BP = (*X_BK)[j.parent_link];
    if (j.moves()) {
      double value = j.multiplier * q[j.q_index] + j.offset;
      for (const JointOverride& o : overrides) {
        if (o.joint == ji) value = o.value;
      }
      (*X_BK)[k] = X_BP * j.X_PJ * JointMotion(j.type, j.axis_J, value);
    } else {
      (*X_BK)[k] = X_BP * j.X_PJ;
    }
  }
}

std::vector<Pose> RobotModel::ForwardKinematics(const VecX& q) const {
  std::vector<Pose> X_BK;
  ForwardKinematics(q, &X_BK);
  return X_BK;
}

std::vector<Pose> RobotModel::ForwardKinematics(const VecX& q, const JointOverrides& overrides) const {
  std::vector<Pose> X_BK;
  ForwardKinematics(q, overrides, &X_BK);
  return X_BK;
}

bool RobotModel::AreAdjacent(int a, int b) const {
  return links_.at(a).parent_link == b || links_.at(b).parent_link == a;
}

std::vector<int> RobotModel::LinkPath(int from_link, int to_link) const {
  std::vector<int> up, down;
  int a = from_link, b = to_link;
  // Links are in tree order, so the deeper index can step up until both meet.
  while (a != b) {
    if (a > b) {
      up.push_back(a);
      a = links_[a].parent_link;
    } else {
      down.push_back(b);
      b = links_[b].parent_link;
    }
  }
  up.push_back(a);
  up.insert(up.end(), down.rbegin(), down.rend());
  return up;
}

}  // namespace bigrasp
