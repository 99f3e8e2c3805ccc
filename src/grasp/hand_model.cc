#include "grasp/hand_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "core/error.h"
#include "core/rng.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "raycast/ray_scene.h"

namespace bigrasp {

TriangleMesh LinkCollisionMesh(const Link& link, const HandModelOptions& options) {
  TriangleMesh out;
  out.source = "collision of link '" + link.name + "'";
  for (const Shape& s : link.collision) {
    TriangleMesh m;
    switch (s.type) {
      case Shape::Type::kBox:
        m = MakeBox(s.box_size);
        break;
      case Shape::Type::kCylinder:
        m = MakeCylinder(s.radius, s.length, std::max(3, options.cylinder_segments));
        break;
      case Shape::Type::kSphere:
        m = MakeSphere(s.radius, std::max(0, options.sphere_subdivisions));
        break;
      case Shape::Type::kMesh: {
        m = LoadMesh(s.mesh_path);
        for (Vec3& v : m.vertices) v = v.cwiseProduct(s.mesh_scale);
        if (s.mesh_scale.prod() < 0) {
          for (auto& t : m.triangles) std::swap(t[1], t[2]);
        }
        break;
      }
    }
    out.Append(m, s.X_KS);
  }
  return out;
}

namespace {

// Deterministic area-weighted surface samples plus every vertex (with area-weighted vertex normals).
void SampleSurface(const TriangleMesh& mesh, double spacing, Rng* rng, std::vector<Vec3>* points,
                   std::vector<Vec3>* normals) {
  std::vector<Vec3> vertex_normal(mesh.vertices.size(), Vec3::Zero());
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
    const Vec3 n = mesh.FaceNormalScaled(t);
    for (int k = 0; k < 3; ++k) vertex_normal[mesh.triangles[t][k]] += n;
  }
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const double len = vertex_normal[i].norm();
    if (len <= 0) continue;
    points->push_back(mesh.vertices[i]);
    normals->push_back(vertex_normal[i] / len);
  }
  const double inv_area = 1.0 / (spacing * spacing);
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
    const Vec3 n2 = mesh.FaceNormalScaled(t);
    const double area = 0.5 * n2.norm();
    if (area <= 0) continue;
    const double expected = area * inv_area;
    const int count = static_cast<int>(std::floor(expected + rng->Uniform()));
    const Vec3 a = mesh.Corner(t, 0), b = mesh.Corner(t, 1), c = mesh.Corner(t, 2);
    for (int i = 0; i < count; ++i) {
      double u = rng->Uniform(), w = rng->Uniform();
      if (u + w > 1) {
        u = 1 - u;
        w = 1 - w;
      }
      points->push_back(a + u * (b - a) + w * (c - a));
      normals->push_back(n2.normalized());
    }
  }
}

// Bounding sphere (centre of the box, farthest point) of points[begin, end).
void Sphere(const std::vector<Vec3>& points, size_t begin, size_t end, Vec3* centre, double* radius) {
  Eigen::AlignedBox3d box;
  for (size_t i = begin; i < end; ++i) box.extend(points[i]);
  *centre = box.center();
  *radius = 0.0;
  for (size_t i = begin; i < end; ++i) *radius = std::max(*radius, (points[i] - *centre).norm());
}

// Normal cone (axis, cos and sin of the half-angle) of normals[begin, end).
void NormalCone(const std::vector<Vec3>& normals, size_t begin, size_t end, Vec3* axis, double* cos_half,
                double* sin_half) {
  Vec3 sum = Vec3::Zero();
  for (size_t i = begin; i < end; ++i) sum += normals[i];
  *axis = sum.norm() > 1e-12 ? Vec3(sum.normalized()) : Vec3(normals[begin]);
  double c = 1.0;
  for (size_t i = begin; i < end; ++i) c = std::min(c, axis->dot(normals[i]));
  c = std::max(-1.0, c - 1e-9);
  *cos_half = c;
  *sin_half = std::sqrt(std::max(0.0, 1.0 - c * c));
}

// Dominant-axis bucket of a unit normal: 0..5 for +x, -x, +y, -y, +z, -z.
int NormalBucket(const Vec3& n) {
  int axis;
  n.cwiseAbs().maxCoeff(&axis);
  return 2 * axis + (n[axis] < 0 ? 1 : 0);
}

// Builds HandLink's culling hierarchy (see hand_model.h) and reorders its samples.
void GroupSamples(double group_cell, double cluster_cell, HandLink* hl) {
  const size_t n = hl->samples_K.size();
  hl->sample_groups.clear();
  hl->sample_clusters.clear();
  hl->sample_centre_K = Vec3::Zero();
  hl->sample_radius = 0.0;
  if (n == 0) return;
  using Cell = std::array<int64_t, 4>;  // cell x, y, z and the normal bucket
  auto cell_of = [](const Vec3& p, const Vec3& normal, double size) {
    const Vec3 c = (p / size).array().floor();
    return Cell{static_cast<int64_t>(c.x()), static_cast<int64_t>(c.y()), static_cast<int64_t>(c.z()),
                NormalBucket(normal)};
  };
  std::vector<std::pair<std::pair<Cell, Cell>, int>> key(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3& p = hl->samples_K[i];
    const Vec3& nm = hl->sample_normals_K[i];
    key[i] = {{cell_of(p, nm, cluster_cell), cell_of(p, nm, group_cell)}, static_cast<int>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<Vec3> p(n), nrm(n);
  for (size_t i = 0; i < n; ++i) {
    p[i] = hl->samples_K[key[i].second];
    nrm[i] = hl->sample_normals_K[key[i].second];
  }
  hl->samples_K = std::move(p);
  hl->sample_normals_K = std::move(nrm);
  // The link sphere holds the samples and every mesh vertex (SampleSurface skips vertices whose
  // face normals cancel, e.g. of double-sided meshes), hence the whole mesh.
  {
    std::vector<Vec3> all = hl->samples_K;
    all.insert(all.end(), hl->mesh_K.vertices.begin(), hl->mesh_K.vertices.end());
    Sphere(all, 0, all.size(), &hl->sample_centre_K, &hl->sample_radius);
  }
  for (size_t b = 0; b < n;) {  // clusters
    size_t e = b + 1;
    while (e < n && key[e].first.first == key[b].first.first) ++e;
    HandLink::SampleCluster cl;
    Sphere(hl->samples_K, b, e, &cl.centre_K, &cl.radius);
    NormalCone(hl->sample_normals_K, b, e, &cl.normal_K, &cl.cone_cos, &cl.cone_sin);
    cl.begin = static_cast<int>(hl->sample_groups.size());
    for (size_t gb = b; gb < e;) {  // groups inside
      size_t ge = gb + 1;
      while (ge < e && key[ge].first.second == key[gb].first.second) ++ge;
      HandLink::SampleGroup g;
      Sphere(hl->samples_K, gb, ge, &g.centre_K, &g.radius);
      NormalCone(hl->sample_normals_K, gb, ge, &g.normal_K, &g.cone_cos, &g.cone_sin);
      g.begin = static_cast<int>(gb);
      g.end = static_cast<int>(ge);
      hl->sample_groups.push_back(g);
      gb = ge;
    }
    cl.end = static_cast<int>(hl->sample_groups.size());
    hl->sample_clusters.push_back(cl);
    b = e;
  }
  // Mesh spheres: the samples of each cluster cell (all normal buckets), then every triangle to the
  // sphere nearest its centroid, which grows to hold it.
  std::map<std::array<int64_t, 3>, std::vector<int>> by_cell;
  for (size_t i = 0; i < n; ++i) {
    const Cell c = key[i].first.first;
    by_cell[{c[0], c[1], c[2]}].push_back(static_cast<int>(i));
  }
  hl->mesh_spheres.clear();
  for (const auto& [cell, members] : by_cell) {
    std::vector<Vec3> pts;
    for (int i : members) pts.push_back(hl->samples_K[i]);
    HandLink::MeshSphere ms;
    Sphere(pts, 0, pts.size(), &ms.centre_K, &ms.radius);
    hl->mesh_spheres.push_back(ms);
  }
  const TriangleMesh& m = hl->mesh_K;
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    const Vec3 c = (m.Corner(t, 0) + m.Corner(t, 1) + m.Corner(t, 2)) / 3.0;
    HandLink::MeshSphere* best = &hl->mesh_spheres[0];
    for (HandLink::MeshSphere& ms : hl->mesh_spheres) {
      if ((ms.centre_K - c).squaredNorm() < (best->centre_K - c).squaredNorm()) best = &ms;
    }
    for (int k = 0; k < 3; ++k) best->radius = std::max(best->radius, (m.Corner(t, k) - best->centre_K).norm());
  }
}

// HandLink::speed_bound of a moving link whose ancestors are already in `links`: one term per
// revolute hand joint on its path (FingerDrive rates; see hand_model.h).
void SetSpeedBound(const std::vector<HandLink>& links, const std::vector<HandJoint>& joints, HandLink* hl) {
  hl->speed_bound.clear();
  hl->speed_bounded = true;
  double offsets = 0.0;  // joint offsets between the current joint's origin and the link's K origin
  const HandLink* b = hl;
  while (b->parent >= 0) {
    if (b->hand_joint >= 0) {
      if (b->prismatic) {
        hl->speed_bound.clear();
        hl->speed_bounded = false;
        return;
      }
      const HandJoint& hj = joints[b->hand_joint];
      const double m = std::abs(hj.multiplier);
      hl->speed_bound.push_back({b->hand_joint, hj.driver, m, m * offsets});
    }
    offsets += b->X_PJ.translation().norm();
    b = &links[b->parent];
  }
}

}  // namespace

HandModel HandModel::Build(const RobotProfile& profile, Side side, const HandModelOptions& options) {
  const RobotModel& model = profile.model();
  const HandSpec& hand = profile.hand(side);
  const std::string what = "build hand model '" + profile.name() + "' " + SideName(side) + ": ";
  HandModel hm;
  hm.side_ = side;
  hm.robot_name_ = profile.name();
  hm.num_fingers_ = static_cast<int>(hand.fingers.size());
  for (const FingerSpec& fs : hand.fingers) {
    hm.couplings_.push_back(fs.coupling);
    hm.finger_names_.push_back(fs.name);
  }

  std::map<int, int> finger_joint_of_q;  // robot q index -> finger joint index
  for (size_t f = 0; f < hand.fingers.size(); ++f) {
    const FingerSpec& fs = hand.fingers[f];
    std::vector<int> ids;
    for (size_t i = 0; i < fs.joints.size(); ++i) {
      HandFingerJoint fj;
      fj.name = fs.joints[i];
      fj.finger = static_cast<int>(f);
      fj.joint = model.JointIndex(fs.joints[i]);
      fj.q_index = fs.q_indices.at(i);
      fj.prismatic = model.joint(fj.joint).type == JointType::kPrismatic;
      fj.open = fs.open.at(i);
      fj.closed = fs.closed.at(i);
      ids.push_back(static_cast<int>(hm.finger_joints_.size()));
      finger_joint_of_q[fj.q_index] = ids.back();
      hm.finger_joints_.push_back(fj);
    }
    hm.fingers_.push_back(ids);
  }
  if (hm.finger_joints_.size() > 64) Fail(what, hm.finger_joints_.size(), " finger joints; at most 64 supported");
  const int nf = static_cast<int>(hm.finger_joints_.size());
  hm.open_.resize(nf);
  hm.closed_.resize(nf);
  for (int i = 0; i < nf; ++i) {
    hm.open_[i] = hm.finger_joints_[i].open;
    hm.closed_[i] = hm.finger_joints_[i].closed;
  }

  // Ancestors of the grasp link (itself included).
  const int grasp = hand.grasp_link_index;
  std::set<int> grasp_ancestors;
  for (int k = grasp; k >= 0; k = model.link(k).parent_link) grasp_ancestors.insert(k);
  // Relevant links: every link on a path grasp link -> hand link.
  std::set<int> relevant;
  std::set<int> profile_links(hand.link_indices.begin(), hand.link_indices.end());
  for (int k : hand.link_indices) {
    for (int l : model.LinkPath(grasp, k)) relevant.insert(l);
  }
  // The grasp link must not move relative to the topmost relevant ancestor.
  for (int k = grasp; k >= 0; k = model.link(k).parent_link) {
    int top = -1;
    for (int l : relevant) {
      if (grasp_ancestors.count(l) && (top < 0 || l < top)) top = l;
    }
    if (k == top) break;
    const Link& lk = model.link(k);
    if (lk.parent_joint >= 0 && model.joint(lk.parent_joint).moves()) {
      Fail(what, "grasp link '", hand.grasp_link, "' moves with joint '", model.joint(lk.parent_joint).name,
           "' relative to the hand links; the grasp frame must be fixed to the palm");
    }
  }

  const VecX q0 = profile.OpenHandsQ();
  const std::set<int> held_q(hand.held_q_indices.begin(), hand.held_q_indices.end());
  const std::vector<Pose> X_BK = model.ForwardKinematics(q0);
  const Pose X_GB = (X_BK[grasp] * hand.X_KG).inverse();

  std::map<int, int> hand_index_of_link;
  Rng rng = Rng::ForStream(options.seed, static_cast<uint64_t>(side));
  for (int k : relevant) {  // std::set iterates in increasing link index = tree order
    const Link& lk = model.link(k);
    HandLink hl;
    hl.name = lk.name;
    hl.link = k;
    hl.in_profile = profile_links.count(k) > 0;
    const bool up = grasp_ancestors.count(k) > 0;
    int parent_hand = -1;
    if (!up) {
      auto it = hand_index_of_link.find(lk.parent_link);
      BIGRASP_CHECK(it != hand_index_of_link.end(), "hand link parent missing");
      parent_hand = it->second;
    }
    const Joint* joint = lk.parent_joint >= 0 ? &model.joint(lk.parent_joint) : nullptr;
    const bool parent_moving = parent_hand >= 0 && hm.links_[parent_hand].parent >= 0;
    // A held joint (profile held_joints) and its mimic followers stay at their OpenHandsQ value.
    const bool held = joint && joint->moves() && held_q.count(joint->q_index) > 0;
    const bool joint_moves = !up && joint && joint->moves() && !held;
    if (joint_moves) {
      auto it = finger_joint_of_q.find(joint->q_index);
      if (it == finger_joint_of_q.end()) {
        Fail(what, "hand link '", lk.name, "' moves with joint '", joint->name,
             "', which is not a finger joint of this hand");
      }
      HandJoint hj;
      hj.name = joint->name;
      hj.joint = lk.parent_joint;
      hj.driver = it->second;
      hj.finger = hm.finger_joints_[hj.driver].finger;
      hj.link = static_cast<int>(hm.links_.size());
      hj.mimic = joint->is_mimic;
      hj.prismatic = joint->type == JointType::kPrismatic;
      hj.multiplier = joint->multiplier;
      hj.offset = joint->offset;
      hj.lower = joint->lower;
      hj.upper = joint->upper;
      const double at_open = hj.multiplier * hm.open_[hj.driver] + hj.offset;
      hj.clamped = joint->type != JointType::kContinuous && at_open >= hj.lower - 1e-9 && at_open <= hj.upper + 1e-9;
      hl.hand_joint = static_cast<int>(hm.hand_joints_.size());
      if (hm.hand_joints_.size() >= 64) Fail(what, "more than 64 moving hand joints; at most 64 supported");
      hm.hand_joints_.push_back(hj);
    }
    if (joint_moves || parent_moving) {
      hl.parent = parent_hand;
      hl.X_PJ = joint->X_PJ;
      if (held) hl.X_PJ = joint->X_PJ * JointMotion(joint->type, joint->axis_J, joint->multiplier * q0[joint->q_index] + joint->offset);
      hl.axis_J = joint->axis_J;
      hl.prismatic = joint->type == JointType::kPrismatic;
      hl.moved_by = hm.links_[parent_hand].moved_by;
      hl.path_joints = hm.links_[parent_hand].path_joints;
      if (hl.hand_joint >= 0) {
        hl.moved_by |= uint64_t{1} << hm.hand_joints_[hl.hand_joint].driver;
        hl.path_joints |= uint64_t{1} << hl.hand_joint;
      }
      const int first_finger = hm.finger_joints_[__builtin_ctzll(hl.moved_by)].finger;
      for (int i = 0; i < nf; ++i) {
        if (((hl.moved_by >> i) & 1) && hm.finger_joints_[i].finger != first_finger) {
          Fail(what, "hand link '", lk.name, "' is moved by joints of two fingers ('",
               hand.fingers[first_finger].name, "' and '", hand.fingers[hm.finger_joints_[i].finger].name,
               "'); each moving link must belong to one finger");
        }
      }
    } else {
      hl.X_GK_static = X_GB * X_BK[k];
    }
    hl.mesh_K = LinkCollisionMesh(lk, options);
    for (const Vec3& v : hl.mesh_K.vertices) hl.bounding_radius = std::max(hl.bounding_radius, v.norm());
    if (hl.parent >= 0 && hl.mesh_K.NumTriangles() > 0) {
      SampleSurface(hl.mesh_K, options.sample_spacing, &rng, &hl.samples_K, &hl.sample_normals_K);
      GroupSamples(options.sample_group_cell, options.sample_cluster_cell, &hl);
      hl.scene_K = std::make_shared<RayScene>(hl.mesh_K);
      DistanceBoundOptions db;
      db.fine_cell = 0.001;
      db.fine_band = 0.006;
      db.coarse_cell = 0.005;
      db.coarse_band = 0.03;
      db.num_threads = 1;
      hl.distance_K = std::make_shared<DistanceBoundGrid>(hl.mesh_K, db);
    }
    if (hl.parent >= 0) SetSpeedBound(hm.links_, hm.hand_joints_, &hl);
    hand_index_of_link[k] = static_cast<int>(hm.links_.size());
    if (hl.mesh_K.NumTriangles() > 0) hm.collision_links_.push_back(static_cast<int>(hm.links_.size()));
    hm.links_.push_back(std::move(hl));
  }
  for (int li : hm.collision_links_) hm.touching_joints_ |= hm.links_[li].path_joints;
  hm.driven_.assign(nf, 0);
  for (int h = 0; h < hm.num_hand_joints(); ++h) hm.driven_[hm.hand_joints_[h].driver] |= uint64_t{1} << h;
  return hm;
}

double HandModel::HandJointValue(int h, const VecX& v) const {
  const HandJoint& hj = hand_joints_[h];
  const double value = hj.multiplier * v[hj.driver] + hj.offset;
  return hj.clamped ? std::clamp(value, hj.lower, hj.upper) : value;
}

VecX HandModel::JointValues(const VecX& v) const {
  BIGRASP_CHECK(v.size() == num_finger_joints(), "finger joint vector size");
  VecX q(num_hand_joints());
  for (int h = 0; h < num_hand_joints(); ++h) q[h] = HandJointValue(h, v);
  return q;
}

void HandModel::LinkPoses(const VecX& q_hand, std::vector<Pose>* X_GK) const {
  BIGRASP_CHECK(q_hand.size() == num_hand_joints(), "hand joint vector size ", q_hand.size(), ", expected ",
                num_hand_joints());
  if (X_GK->size() != links_.size()) X_GK->resize(links_.size());
  for (size_t i = 0; i < links_.size(); ++i) {
    const HandLink& l = links_[i];
    if (l.parent < 0) {
      (*X_GK)[i] = l.X_GK_static;
    } else if (l.hand_joint < 0) {
      (*X_GK)[i] = (*X_GK)[l.parent] * l.X_PJ;
    } else {
      (*X_GK)[i] = (*X_GK)[l.parent] * l.X_PJ *
                   JointMotion(l.prismatic ? JointType::kPrismatic : JointType::kRevolute, l.axis_J,
                               q_hand[l.hand_joint]);
    }
  }
}

void HandModel::LinkPosesAtFingers(const VecX& v, std::vector<Pose>* X_GK) const {
  LinkPoses(JointValues(v), X_GK);
}

void HandModel::SetRobotJoints(const VecX& q_hand, VecX* q_robot, JointOverrides* overrides) const {
  BIGRASP_CHECK(q_hand.size() == num_hand_joints(), "hand joint vector size");
  // Actuated joints first (their q entries are what the mimic joints would follow).
  for (int h = 0; h < num_hand_joints(); ++h) {
    if (!hand_joints_[h].mimic) (*q_robot)[finger_joints_[hand_joints_[h].driver].q_index] = q_hand[h];
  }
  // A finger joint whose own URDF joint is not in the hand (no link of it has geometry or is
  // listed) still has a q entry: its actuator value is not known here, keep what q_robot has.
  overrides->erase(std::remove_if(overrides->begin(), overrides->end(),
                                  [&](const JointOverride& o) {
                                    for (const HandJoint& hj : hand_joints_)
                                      if (hj.joint == o.joint) return true;
                                    return false;
                                  }),
                   overrides->end());
  for (int h = 0; h < num_hand_joints(); ++h) {
    const HandJoint& hj = hand_joints_[h];
    if (!hj.mimic) continue;
    const double follows = hj.multiplier * (*q_robot)[finger_joints_[hj.driver].q_index] + hj.offset;
    if (follows != q_hand[h]) overrides->push_back({hj.joint, q_hand[h]});
  }
}

void HandModel::SetRobotOpen(VecX* q_robot) const {
  for (int i = 0; i < num_finger_joints(); ++i) (*q_robot)[finger_joints_[i].q_index] = open_[i];
}

TriangleMesh HandModel::MeshInG(const VecX& q_hand) const {
  std::vector<Pose> X_GK;
  LinkPoses(q_hand, &X_GK);
  TriangleMesh out;
  out.source = robot_name_ + " hand";
  for (int i : collision_links_) out.Append(links_[i].mesh_K, X_GK[i]);
  return out;
}

int HandModel::num_samples() const {
  int n = 0;
  for (const HandLink& l : links_) n += static_cast<int>(l.samples_K.size());
  return n;
}

// ---- FingerDrive -------------------------------------------------------------------------------

void FingerDrive::Start(DriveState* s) const {
  const HandModel& h = *hand_;
  s->v = h.open();
  s->stopped = 0;
  s->q.resize(h.num_hand_joints());
  Evaluate(*s, s->v, &s->q);
  UpdateActive(s);
}

void FingerDrive::Evaluate(const DriveState& s, const VecX& v, VecX* q) const {
  const HandModel& h = *hand_;
  if (q->size() != h.num_hand_joints()) q->resize(h.num_hand_joints());
  for (int j = 0; j < h.num_hand_joints(); ++j) {
    if ((s.stopped >> j) & 1) {
      (*q)[j] = s.q[j];
    } else {
      (*q)[j] = h.HandJointValue(j, v);
    }
  }
}

uint64_t FingerDrive::MovingJoints(const DriveState& s) const {
  uint64_t out = 0;
  for (int i = 0; i < hand_->num_finger_joints(); ++i) {
    if ((s.active >> i) & 1) out |= hand_->driven_joints(i);
  }
  return out & ~s.stopped;
}

double FingerDrive::Rate(int h) const { return hand_->hand_joints()[h].multiplier; }

uint64_t FingerDrive::StopJoints(int link) const {
  const HandLink& l = hand_->links()[link];
  if (l.moved_by == 0) return 0;
  const int finger = hand_->finger_joints()[__builtin_ctzll(l.moved_by)].finger;
  if (hand_->coupling(finger) == FingerCoupling::kAdaptive) return l.path_joints;
  uint64_t out = 0;
  for (int i = 0; i < hand_->num_finger_joints(); ++i) {
    if ((l.moved_by >> i) & 1) out |= hand_->driven_joints(i);
  }
  return out;
}

void FingerDrive::StopOnContact(DriveState* s, int link) const {
  s->stopped |= StopJoints(link);
  UpdateActive(s);
}

void FingerDrive::UpdateActive(DriveState* s) const {
  const HandModel& h = *hand_;
  s->active = 0;
  for (int i = 0; i < h.num_finger_joints(); ++i) {
    if (s->v[i] == h.closed()[i]) continue;
    if ((h.driven_joints(i) & h.touching_joints() & ~s->stopped) == 0) continue;
    s->active |= uint64_t{1} << i;
  }
}

}  // namespace bigrasp
