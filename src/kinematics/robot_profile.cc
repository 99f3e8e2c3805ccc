#include "kinematics/robot_profile.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <cctype>

#include "core/error.h"
#include "core/hash.h"
#include "core/pose.h"

namespace bigrasp {

namespace fs = std::filesystem;
using json = nlohmann::json;

const char* SideName(Side side) { return side == Side::kLeft ? "left" : "right"; }
const char* FingerCouplingName(FingerCoupling coupling) {
  return coupling == FingerCoupling::kRigid ? "rigid" : "adaptive";
}

namespace {

class ProfileParser {
 public:
  explicit ProfileParser(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Bad(const std::string& what) const {
    Fail("load profile '", path_, "': ", what);
  }

  const json& Get(const json& obj, const char* key, const std::string& where) const {
    if (!obj.is_object()) Bad(where + " must be an object");
    auto it = obj.find(key);
    if (it == obj.end()) Bad("missing field '" + where + (where.empty() ? "" : ".") + key + "'");
    return *it;
  }
  std::string Str(const json& obj, const char* key, const std::string& where) const {
    const json& v = Get(obj, key, where);
    if (!v.is_string()) Bad("field '" + where + (where.empty() ? "" : ".") + key + "' must be a string");
    return v.get<std::string>();
  }
  double Num(const json& v, const std::string& name) const {
    if (!v.is_number()) Bad("field '" + name + "' must be a number");
    return v.get<double>();
  }
  Vec3 Vec(const json& obj, const char* key, const std::string& where) const {
    auto it = obj.find(key);
    if (it == obj.end()) return Vec3::Zero();
    if (!it->is_array() || it->size() != 3) Bad("field '" + where + "." + key + "' must be 3 numbers");
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = Num((*it)[i], where + "." + key);
    return v;
  }
  std::vector<std::string> StrList(const json& v, const std::string& name) const {
    if (!v.is_array()) Bad("field '" + name + "' must be an array of strings");
    std::vector<std::string> out;
    for (const auto& s : v) {
      if (!s.is_string()) Bad("field '" + name + "' must be an array of strings");
      out.push_back(s.get<std::string>());
    }
    return out;
  }
  // Rejects fields the schema does not know (catches typos such as "max_grasp_raduis").
  void OnlyKeys(const json& obj, std::initializer_list<const char*> allowed, const std::string& where) const {
    if (!obj.is_object()) Bad("field '" + where + "' must be an object");
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) Bad("unknown field '" + (where.empty() ? "" : where + ".") + it.key() + "'");
    }
  }
  std::vector<double> NumList(const json& v, const std::string& name) const {
    if (!v.is_array()) Bad("field '" + name + "' must be an array of numbers");
    std::vector<double> out;
    for (const auto& s : v) out.push_back(Num(s, name));
    return out;
  }

 private:
  std::string path_;
};

// Value of attribute `name` inside an element's attribute text, or "" if absent.
std::string Attribute(const std::string& attrs, const std::string& name) {
  size_t pos = 0;
  while ((pos = attrs.find(name, pos)) != std::string::npos) {
    const bool word_start = pos == 0 || std::isspace(static_cast<unsigned char>(attrs[pos - 1]));
    size_t k = pos + name.size();
    while (k < attrs.size() && std::isspace(static_cast<unsigned char>(attrs[k]))) ++k;
    if (word_start && k < attrs.size() && attrs[k] == '=') {
      ++k;
      while (k < attrs.size() && std::isspace(static_cast<unsigned char>(attrs[k]))) ++k;
      if (k < attrs.size() && (attrs[k] == '"' || attrs[k] == '\'')) {
        const size_t close = attrs.find(attrs[k], k + 1);
        if (close != std::string::npos) return attrs.substr(k + 1, close - k - 1);
      }
    }
    pos += name.size();
  }
  return "";
}

// Reads the disable_collisions pairs of an SRDF (attributes link1 / link2, in any order).
std::vector<std::pair<std::string, std::string>> ReadSrdfPairs(const std::string& srdf_path,
                                                               const std::string& profile_path) {
  const std::string xml = ReadFile(srdf_path);
  std::vector<std::pair<std::string, std::string>> out;
  const std::string tag = "<disable_collisions";
  size_t pos = 0;
  while ((pos = xml.find(tag, pos)) != std::string::npos) {
    const size_t end = xml.find('>', pos);
    if (end == std::string::npos) {
      Fail("load profile '", profile_path, "': srdf '", srdf_path, "': unterminated <disable_collisions>");
    }
    const std::string attrs = " " + xml.substr(pos + tag.size(), end - pos - tag.size());
    const std::string a = Attribute(attrs, "link1"), b = Attribute(attrs, "link2");
    if (a.empty() || b.empty()) {
      Fail("load profile '", profile_path, "': srdf '", srdf_path,
           "': <disable_collisions> without link1/link2 attributes");
    }
    out.emplace_back(a, b);
    pos = end;
  }
  return out;
}

}  // namespace

RobotProfile RobotProfile::Load(const std::string& profile_path) {
  ProfileParser p(profile_path);
  std::error_code ec;
  if (!fs::is_regular_file(profile_path, ec)) p.Bad("file not found");
  const std::string text = ReadFile(profile_path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    p.Bad(std::string("malformed JSON (") + e.what() + ")");
  }
  if (!j.is_object()) p.Bad("top level must be a JSON object");
  p.OnlyKeys(j, {"name", "urdf", "package_paths", "srdf", "base_link", "center_of_arms_link", "arms", "hands",
                 "collision", "lenient", "lenient_skipped"}, "");

  RobotProfile prof;
  prof.profile_path_ = fs::absolute(profile_path).lexically_normal().string();
  prof.profile_sha256_ = Sha256Hex(text);
  const fs::path dir = fs::path(prof.profile_path_).parent_path();
  prof.name_ = p.Str(j, "name", "");
  const std::string urdf_field = p.Str(j, "urdf", "");
  const fs::path urdf_path = (dir / urdf_field).lexically_normal();
  if (!fs::is_regular_file(urdf_path, ec)) {
    p.Bad("urdf '" + urdf_field + "' not found (looked for '" + urdf_path.string() + "')");
  }
  std::vector<std::string> package_paths;
  if (j.contains("package_paths")) {
    for (const auto& s : p.StrList(j["package_paths"], "package_paths")) {
      package_paths.push_back((dir / s).lexically_normal().string());
    }
  }
  if (j.contains("lenient")) {
    if (!j["lenient"].is_boolean()) p.Bad("field 'lenient' must be a boolean");
    prof.lenient_ = j["lenient"].get<bool>();
  }
  if (j.contains("lenient_skipped")) p.StrList(j["lenient_skipped"], "lenient_skipped");  // informational
  RobotModel::LoadOptions load;
  load.lenient = prof.lenient_;
  load.skipped = &prof.skipped_;
  prof.model_ = std::make_shared<const RobotModel>(RobotModel::LoadUrdf(urdf_path.string(), package_paths, load));
  prof.urdf_sha256_ = Sha256File(urdf_path.string());
  const RobotModel& model = *prof.model_;
  const std::string urdf_name = urdf_path.filename().string();

  auto need_link = [&](const std::string& what, const std::string& link) {
    const int i = model.FindLink(link);
    if (i < 0) p.Bad(what + " names link '" + link + "' which is not in '" + urdf_name + "'");
    return i;
  };

  prof.base_link_ = p.Str(j, "base_link", "");
  if (need_link("base_link", prof.base_link_) != model.root_link()) {
    p.Bad("base_link '" + prof.base_link_ + "' must be the URDF's root link '" +
          model.link(model.root_link()).name + "'");
  }
  prof.center_of_arms_link_ = p.Str(j, "center_of_arms_link", "");
  need_link("center_of_arms_link", prof.center_of_arms_link_);

  const json& arms = p.Get(j, "arms", "");
  const json& hands = p.Get(j, "hands", "");
  for (Side side : {Side::kLeft, Side::kRight}) {
    const std::string s = SideName(side);
    const json& arm = p.Get(arms, s.c_str(), "arms");
    p.OnlyKeys(arm, {"root_link", "tip_link"}, "arms." + s);
    ArmSpec& as = prof.arms_[static_cast<int>(side)];
    as.root_link = p.Str(arm, "root_link", "arms." + s);
    as.tip_link = p.Str(arm, "tip_link", "arms." + s);
    need_link("arm '" + s + "'", as.root_link);
    need_link("arm '" + s + "'", as.tip_link);

    const json& hand = p.Get(hands, s.c_str(), "hands");
    HandSpec& hs = prof.hands_[static_cast<int>(side)];
    const std::string where = "hands." + s;
    p.OnlyKeys(hand, {"grasp_frame", "fingers", "links", "max_grasp_radius", "held_joints"}, where);
    const json& gf = p.Get(hand, "grasp_frame", where);
    p.OnlyKeys(gf, {"link", "xyz", "rpy"}, where + ".grasp_frame");
    hs.grasp_link = p.Str(gf, "link", where + ".grasp_frame");
    hs.grasp_link_index = need_link("hand '" + s + "'", hs.grasp_link);
    hs.X_KG = PoseFromXyzRpy(p.Vec(gf, "xyz", where + ".grasp_frame"),
                             p.Vec(gf, "rpy", where + ".grasp_frame"));
    const json& fingers = p.Get(hand, "fingers", where);
    if (!fingers.is_array()) p.Bad("field '" + where + ".fingers' must be an array (empty for a palm-only hand)");
    for (const auto& f : fingers) {
      FingerSpec fs_;
      fs_.name = p.Str(f, "name", where + ".fingers[]");
      p.OnlyKeys(f, {"name", "joints", "open", "closed", "coupling"}, where + ".fingers." + fs_.name);
      const std::string fw = where + ".fingers." + fs_.name;
      if (f.contains("coupling")) {
        const std::string c = p.Str(f, "coupling", fw);
        if (c == "adaptive") {
          fs_.coupling = FingerCoupling::kAdaptive;
        } else if (c == "rigid") {
          fs_.coupling = FingerCoupling::kRigid;
        } else {
          p.Bad("field '" + fw + ".coupling' must be \"adaptive\" or \"rigid\" (got \"" + c + "\")");
        }
      }
      fs_.joints = p.StrList(p.Get(f, "joints", fw), fw + ".joints");
      fs_.open = p.NumList(p.Get(f, "open", fw), fw + ".open");
      fs_.closed = p.NumList(p.Get(f, "closed", fw), fw + ".closed");
      if (fs_.joints.empty()) p.Bad("hand '" + s + "' finger '" + fs_.name + "' has no joints");
      if (fs_.open.size() != fs_.joints.size() || fs_.closed.size() != fs_.joints.size()) {
        p.Bad("hand '" + s + "' finger '" + fs_.name +
              "': 'open' and 'closed' need one value per joint");
      }
      for (const auto& jn : fs_.joints) {
        const int ji = model.FindJoint(jn);
        if (ji < 0) {
          p.Bad("hand '" + s + "' finger '" + fs_.name + "' names joint '" + jn +
                "' which is not in '" + urdf_name + "'");
        }
        if (!model.joint(ji).actuated()) {
          p.Bad("hand '" + s + "' finger '" + fs_.name + "' names joint '" + jn +
                "' which is not actuated (fixed or mimic) in '" + urdf_name + "'");
        }
        fs_.q_indices.push_back(model.joint(ji).q_index);
      }
      hs.fingers.push_back(std::move(fs_));
    }
    if (hand.contains("held_joints")) {
      const json& held = hand["held_joints"];
      if (!held.is_object()) p.Bad("field '" + where + ".held_joints' must be an object {joint: value}");
      std::set<int> finger_q;
      for (const FingerSpec& f : hs.fingers) finger_q.insert(f.q_indices.begin(), f.q_indices.end());
      for (const auto& [jn, v] : held.items()) {
        const int ji = model.FindJoint(jn);
        if (ji < 0 || !model.joint(ji).actuated()) {
          p.Bad("hand '" + s + "' held_joints names joint '" + jn + "' which is " +
                (ji < 0 ? "not in '" + urdf_name + "'" : "not actuated (fixed or mimic) in '" + urdf_name + "'"));
        }
        if (!v.is_number()) p.Bad("field '" + where + ".held_joints." + jn + "' must be a number");
        if (finger_q.count(model.joint(ji).q_index)) {
          p.Bad("hand '" + s + "' held joint '" + jn + "' is also a finger joint");
        }
        hs.held.emplace_back(jn, v.get<double>());
        hs.held_q_indices.push_back(model.joint(ji).q_index);
      }
    }
    for (const auto& ln : p.StrList(p.Get(hand, "links", where), where + ".links")) {
      hs.links.push_back(ln);
      hs.link_indices.push_back(need_link("hand '" + s + "'", ln));
    }
    hs.max_grasp_radius = p.Num(p.Get(hand, "max_grasp_radius", where), where + ".max_grasp_radius");
    if (!(hs.max_grasp_radius > 0.0)) p.Bad("hand '" + s + "' max_grasp_radius must be > 0");
  }

  // Collision pairs.
  bool ignore_adjacent = true;
  std::vector<std::pair<std::string, std::string>> pairs;
  if (j.contains("collision")) {
    const json& c = j["collision"];
    p.OnlyKeys(c, {"ignore_adjacent", "ignore_pairs"}, "collision");
    if (c.contains("ignore_adjacent")) {
      if (!c["ignore_adjacent"].is_boolean()) p.Bad("field 'collision.ignore_adjacent' must be a boolean");
      ignore_adjacent = c["ignore_adjacent"].get<bool>();
    }
    if (c.contains("ignore_pairs")) {
      if (!c["ignore_pairs"].is_array()) p.Bad("field 'collision.ignore_pairs' must be an array");
      for (const auto& pr : c["ignore_pairs"]) {
        const auto v = p.StrList(pr, "collision.ignore_pairs[]");
        if (v.size() != 2) p.Bad("each entry of 'collision.ignore_pairs' must be 2 link names");
        pairs.emplace_back(v[0], v[1]);
      }
    }
  }
  if (j.contains("srdf")) {
    const std::string srdf_field = p.Str(j, "srdf", "");
    const fs::path srdf = (dir / srdf_field).lexically_normal();
    if (!fs::is_regular_file(srdf, ec)) {
      p.Bad("srdf '" + srdf_field + "' not found (looked for '" + srdf.string() + "')");
    }
    prof.srdf_path_ = srdf.string();
    for (auto& pr : ReadSrdfPairs(srdf.string(), profile_path)) {
      // lenient: an SRDF pair naming a link the URDF lacks is skipped, as MoveIt does.
      if (prof.lenient_ && (model.FindLink(pr.first) < 0 || model.FindLink(pr.second) < 0)) {
        prof.skipped_.push_back("srdf '" + srdf_field + "': <disable_collisions link1='" + pr.first + "' link2='" +
                                pr.second + "'> names a link that is not in the URDF: skipped");
        continue;
      }
      pairs.push_back(pr);
    }
  }
  if (ignore_adjacent) {
    for (int k = 1; k < model.num_links(); ++k) {
      const int par = model.link(k).parent_link;
      prof.ignored_pairs_.emplace(std::min(k, par), std::max(k, par));
    }
  }
  for (const auto& [a, b] : pairs) {
    const int ia = need_link("collision ignore pair", a);
    const int ib = need_link("collision ignore pair", b);
    if (ia != ib) prof.ignored_pairs_.emplace(std::min(ia, ib), std::max(ia, ib));
  }
  for (Side side : {Side::kLeft, Side::kRight}) {
    const int dof = prof.ArmChain(side).dof();
    if (dof > kMaxArmDof) {
      p.Bad("arm '" + std::string(SideName(side)) + "' (center of arms '" + prof.center_of_arms_link_ +
            "' to grasp link '" + prof.hand(side).grasp_link + "') has " + std::to_string(dof) +
            " DoF; at most " + std::to_string(kMaxArmDof) +
            " are supported (bigrasp plans for arms of 6-7 DoF; check arms." + SideName(side) + ".root_link)");
    }
  }

  // Files outside the profile's folder: allowed (a shared URDF, meshes of a ROS package), reported.
  const auto outside = [&](const fs::path& file) {
    const fs::path rel = file.lexically_normal().lexically_relative(dir);
    return rel.empty() || *rel.begin() == "..";
  };
  const std::string where = "profile '" + profile_path + "': ";
  const std::string folder = "' is outside the profile's folder '" + dir.string() + "'";
  if (outside(urdf_path)) prof.warnings_.push_back(where + "urdf '" + urdf_path.string() + folder);
  if (!prof.srdf_path_.empty() && outside(prof.srdf_path_)) {
    prof.warnings_.push_back(where + "srdf '" + prof.srdf_path_ + folder);
  }
  std::set<std::string> outside_meshes;
  for (int k = 0; k < model.num_links(); ++k) {
    for (const auto* shapes : {&model.link(k).collision, &model.link(k).visual}) {
      for (const Shape& s : *shapes) {
        if (s.type == Shape::Type::kMesh && outside(s.mesh_path)) outside_meshes.insert(s.mesh_path);
      }
    }
  }
  if (!outside_meshes.empty()) {
    prof.warnings_.push_back(where + std::to_string(outside_meshes.size()) + " URDF mesh file" +
                             (outside_meshes.size() > 1 ? "s (the first '" : " ('") + *outside_meshes.begin() +
                             "')" + (outside_meshes.size() > 1 ? " are" : " is") + " outside the profile's folder '" +
                             dir.string() + "'");
  }
  return prof;
}

bool RobotProfile::IsIgnoredPair(int a, int b) const {
  return ignored_pairs_.count({std::min(a, b), std::max(a, b)}) > 0;
}

Chain RobotProfile::ArmsChain() const {
  const HandSpec& l = hand(Side::kLeft);
  const HandSpec& r = hand(Side::kRight);
  return Chain::Between(*model_, l.grasp_link, l.X_KG, r.grasp_link, r.X_KG, OpenHandsQ());
}

Chain RobotProfile::BaseChain() const {
  return Chain::Between(*model_, base_link_, Pose::Identity(), center_of_arms_link_,
                        Pose::Identity(), OpenHandsQ());
}

Chain RobotProfile::ArmChain(Side side) const {
  const HandSpec& h = hand(side);
  return Chain::Between(*model_, center_of_arms_link_, Pose::Identity(), h.grasp_link, h.X_KG,
                        OpenHandsQ());
}

Pose RobotProfile::X_BG(Side side, const std::vector<Pose>& X_BK) const {
  const HandSpec& h = hand(side);
  return X_BK.at(h.grasp_link_index) * h.X_KG;
}

Pose RobotProfile::BaseInObject(const Pose& X_OL, const std::vector<Pose>& X_BK) const {
  return X_OL * X_BG(Side::kLeft, X_BK).inverse();
}

Pose RobotProfile::X_BG(Side side, const VecX& q) const {
  return X_BG(side, model_->ForwardKinematics(q));
}

VecX RobotProfile::OpenHandsQ() const {
  VecX q = model_->ZeroQ();
  for (Side side : {Side::kLeft, Side::kRight}) SetHandClosure(side, 0.0, &q);
  return q;
}

VecX RobotProfile::ConfigurationFromJoints(const std::map<std::string, double>& joints, const std::string& source,
                                           JointOverrides* overrides) const {
  VecX q = OpenHandsQ();
  std::vector<std::string> unknown;
  model_->SplitJointValues(joints, &q, overrides, &unknown);
  if (!unknown.empty())
    Fail(source, ": stored joint '", unknown.front(), "' is not a moving joint of robot '", name_, "'");
  return q;
}

void RobotProfile::SetHandClosure(Side side, double t, VecX* q) const {
  const HandSpec& h = hand(side);
  for (const auto& f : h.fingers) {
    for (size_t i = 0; i < f.joints.size(); ++i) {
      (*q)[f.q_indices[i]] = f.open[i] + t * (f.closed[i] - f.open[i]);
    }
  }
  for (size_t i = 0; i < h.held.size(); ++i) (*q)[h.held_q_indices[i]] = h.held[i].second;
}

std::vector<std::string> RobotProfile::Check() const {
  std::vector<std::string> problems;
  const RobotModel& m = *model_;
  for (int i = 0; i < m.num_q(); ++i) {
    if (!(m.q_lower()[i] <= m.q_upper()[i])) {
      problems.push_back("joint '" + m.q_names()[i] + "': lower limit > upper limit");
    }
  }
  const auto X_BK = m.ForwardKinematics(OpenHandsQ());
  for (int k = 0; k < m.num_links(); ++k) {
    if (!X_BK[k].matrix().allFinite()) problems.push_back("link '" + m.link(k).name + "': FK at zero not finite");
  }
  const Chain arms = ArmsChain();
  if (arms.dof() < 6) {
    problems.push_back("arms chain has " + std::to_string(arms.dof()) + " DoF; at least 6 needed");
  }
  for (Side side : {Side::kLeft, Side::kRight}) {
    if (ArmChain(side).dof() < 6) {
      problems.push_back(std::string(SideName(side)) + " arm chain has fewer than 6 DoF");
    }
    const HandSpec& h = hand(side);
    for (size_t i = 0; i < h.held.size(); ++i) {
      const double v = h.held[i].second;
      if (v < m.q_lower()[h.held_q_indices[i]] - 1e-9 || v > m.q_upper()[h.held_q_indices[i]] + 1e-9) {
        problems.push_back(std::string(SideName(side)) + " held joint '" + h.held[i].first +
                           "': value outside the joint limits");
      }
    }
    for (const auto& f : h.fingers) {
      for (size_t i = 0; i < f.joints.size(); ++i) {
        const double lo = m.q_lower()[f.q_indices[i]] - 1e-9, hi = m.q_upper()[f.q_indices[i]] + 1e-9;
        if (f.open[i] < lo || f.open[i] > hi || f.closed[i] < lo || f.closed[i] > hi) {
          problems.push_back(std::string(SideName(side)) + " finger '" + f.name + "' joint '" +
                             f.joints[i] + "': open/closed value outside the joint limits");
        }
      }
    }
  }
  return problems;
}

}  // namespace bigrasp
