#include "grasp/wrench_space.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include <Eigen/Eigenvalues>

#include "core/error.h"
#include "grasp/wrench_epa.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace bigrasp {

namespace {
// Relative eigenvalue threshold of the point scatter below which the points are taken to span
// fewer than 6 dimensions (the hull would be flat: qhull's QH6154). sqrt of it is ~3e-7 of the
// point spread, far above rounding noise, far below the spread of real cone-edge wrenches.
constexpr double kFlatRelativeEigenvalue = 1e-13;
}  // namespace

struct WrenchSpaceWorkspace::Impl {
  qhT qh;
  std::vector<coordT> points;
  std::vector<Vec6> wrenches;
  char* message_buffer = nullptr;
  size_t message_size = 0;
  FILE* message_stream = nullptr;  // open_memstream: qhull writes here instead of stderr
  std::string last_message;
  EpaWorkspace epa;
  long long epa_count = 0;
  long long fallback_count = 0;

  Impl() { message_stream = open_memstream(&message_buffer, &message_size); }
  ~Impl() {
    if (message_stream) std::fclose(message_stream);
    std::free(message_buffer);
  }
};

WrenchSpaceWorkspace::WrenchSpaceWorkspace() : impl_(std::make_unique<Impl>()) {}
WrenchSpaceWorkspace::~WrenchSpaceWorkspace() = default;
WrenchSpaceWorkspace::WrenchSpaceWorkspace(WrenchSpaceWorkspace&&) noexcept = default;
WrenchSpaceWorkspace& WrenchSpaceWorkspace::operator=(WrenchSpaceWorkspace&&) noexcept = default;
const std::string& WrenchSpaceWorkspace::last_qhull_message() const { return impl_->last_message; }
long long WrenchSpaceWorkspace::expanding_polytope_count() const { return impl_->epa_count; }
long long WrenchSpaceWorkspace::fallback_count() const { return impl_->fallback_count; }

void TangentBasis(const Vec3& n, Vec3* t1, Vec3* t2) {
  int axis = 0;
  const Vec3 a = n.cwiseAbs();
  if (a.y() < a[axis]) axis = 1;
  if (a.z() < a[axis]) axis = 2;
  *t1 = Vec3::Unit(axis).cross(n).normalized();
  *t2 = n.cross(*t1);
}

void BuildContactWrenches(const std::vector<Contact>& contacts, const Vec3& c_O, double rho,
                          const WrenchSpaceOptions& options, std::vector<Vec6>* wrenches) {
  if (!(rho > 0.0) || !std::isfinite(rho)) Fail("wrench space: torque scale rho = ", rho, "; expected > 0");
  if (!(options.mu >= 0.0) || !std::isfinite(options.mu))
    Fail("wrench space: friction coefficient mu = ", options.mu, "; expected >= 0");
  if (options.cone_edges < 3) Fail("wrench space: cone_edges = ", options.cone_edges, "; expected >= 3");
  const double alpha = std::atan(options.mu);
  const double cos_a = std::cos(alpha), sin_a = std::sin(alpha);
  const int edges = options.mu == 0.0 ? 1 : options.cone_edges;
  const double inv_rho = 1.0 / rho;
  wrenches->reserve(wrenches->size() + contacts.size() * edges);
  // Edge directions in the tangent plane (cos, sin of theta_j), once per call; <= 64 edges kept on
  // the stack, more are computed per contact.
  constexpr int kTableEdges = 64;
  double cos_t[kTableEdges], sin_t[kTableEdges];
  const bool table = edges <= kTableEdges;
  if (table)
    for (int j = 0; j < edges; ++j) {
      const double theta = 2.0 * M_PI * j / edges;
      cos_t[j] = std::cos(theta);
      sin_t[j] = std::sin(theta);
    }
  for (size_t i = 0; i < contacts.size(); ++i) {
    const Contact& contact = contacts[i];
    const double norm = contact.n_O.norm();
    if (!(norm > 1e-12) || !std::isfinite(norm) || !contact.p_O.allFinite())
      Fail("wrench space: contact ", i, " has normal (", contact.n_O.transpose(), ") at (",
           contact.p_O.transpose(), "); expected a finite non-zero normal and point");
    const Vec3 n = contact.n_O / norm;
    Vec3 t1, t2;
    TangentBasis(n, &t1, &t2);
    const Vec3 r = (contact.p_O - c_O) * inv_rho;
    for (int j = 0; j < edges; ++j) {
      const double theta = 2.0 * M_PI * j / edges;
      const double c = table ? cos_t[j] : std::cos(theta), s = table ? sin_t[j] : std::sin(theta);
      const Vec3 f = -cos_a * n + sin_a * (c * t1 + s * t2);
      Vec6 w;
      w << f, r.cross(f);
      wrenches->push_back(w);
    }
  }
}

namespace {

struct QhullOutcome {
  bool ok = false;
  double min_distance = 0.0;  // smallest signed distance origin -> facet plane (positive = inside)
  int facets = 0;
  double volume = 0.0;
  bool joggled = false;  // the plain run failed on precision; this is the QJ run
};

QhullOutcome RunQhull(const std::vector<Vec6>& wrenches, bool volume, bool messages_to_stderr,
                      WrenchSpaceWorkspace::Impl* ws) {
  QhullOutcome out;
  const int n = static_cast<int>(wrenches.size());
  ws->points.resize(static_cast<size_t>(n) * 6);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 6; ++k) ws->points[6 * i + k] = wrenches[i][k];

  FILE* err = messages_to_stderr ? stderr : ws->message_stream;
  if (err == ws->message_stream && err) std::fseek(err, 0, SEEK_SET);
  qhT* qh = &ws->qh;
  qh_zero(qh, err);
  char command_volume[] = "qhull FA";  // FA: compute the total volume
  char command_plain[] = "qhull";
  char command_volume_joggle[] = "qhull FA QJ";
  char command_plain_joggle[] = "qhull QJ";
  char* command = volume ? command_volume : command_plain;
  int exitcode = qh_new_qhull(qh, 6, n, ws->points.data(), False, command, nullptr, err);
  if (exitcode != 0) {
    // A precision error of qhull's facet merging (e.g. QH6347 "wide merge" on contacts lying in two
    // parallel planes, a palm pressed on each face of a wheel) is not a property of the hull:
    // again with the input joggled (QJ: random perturbations of ~1e-11 relative, simplicial
    // facets, no merging), as qhull's manual advises.
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    if (err == ws->message_stream && err) std::fseek(err, 0, SEEK_SET);
    qh_zero(qh, err);
    command = volume ? command_volume_joggle : command_plain_joggle;
    exitcode = qh_new_qhull(qh, 6, n, ws->points.data(), False, command, nullptr, err);
    out.joggled = true;
  }
  if (exitcode == 0) {
    double min_distance = std::numeric_limits<double>::infinity();
    int facets = 0;
    facetT* facet;
    FORALLfacets {
      // Hyperplane: normal . x + offset = 0, unit outward normal; the origin's signed distance
      // to the plane (positive = inside) is -offset.
      min_distance = std::min(min_distance, -facet->offset);
      ++facets;
    }
    out.ok = facets > 0;
    out.min_distance = min_distance;
    out.facets = facets;
    out.volume = qh->hasAreaVolume ? qh->totvol : 0.0;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  ws->last_message.clear();
  if (err == ws->message_stream && err) {
    std::fflush(err);
    const long length = std::ftell(err);
    if (length > 0 && ws->message_buffer) ws->last_message.assign(ws->message_buffer, static_cast<size_t>(length));
  }
  return out;
}

}  // namespace

WrenchSpaceResult EvaluateWrenchHull(const std::vector<Vec6>& wrenches, const WrenchSpaceOptions& options,
                                     WrenchSpaceWorkspace* workspace) {
  thread_local WrenchSpaceWorkspace thread_workspace;
  if (!workspace) workspace = &thread_workspace;
  WrenchSpaceWorkspace::Impl& ws = *workspace->impl_;
  ws.last_message.clear();

  WrenchSpaceResult result;
  const int n = static_cast<int>(wrenches.size());
  result.num_wrenches = n;
  if (n < 7) return result;  // a 6D simplex needs 7 points

  // Flatness pre-check (both methods, so that they agree on degenerate sets): the scatter of the
  // points must have 6 non-negligible eigenvalues.
  Vec6 mean = Vec6::Zero();
  for (const Vec6& w : wrenches) mean += w;
  mean /= n;
  Mat6 scatter = Mat6::Zero();
  for (const Vec6& w : wrenches) scatter.noalias() += (w - mean) * (w - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat6> eig(scatter, Eigen::EigenvaluesOnly);
  const Vec6& ev = eig.eigenvalues();  // ascending
  if (!(ev[5] > 0.0) || ev[0] <= kFlatRelativeEigenvalue * ev[5]) return result;

  bool need_qhull_closure = options.method == WrenchMethod::kQhull;
  if (options.method == WrenchMethod::kExpandingPolytope) {
    ++ws.epa_count;
    const EpaResult epa = ComputeEpsilonExpandingPolytope(wrenches.data(), n, kForceClosureMargin, &ws.epa,
                                                          options.max_polytope_facets);
    result.num_facets = epa.facets_created;
    result.num_vertices = epa.vertices;
    // kNotForceClosure and kFlat leave the result at "not force closure".
    if (epa.status == EpaStatus::kForceClosure) {
      result.force_closure = true;
      result.epsilon = epa.epsilon;
    } else if (epa.status == EpaStatus::kFailed) {
      ++ws.fallback_count;
      result.num_vertices = 0;
      result.qhull_fallback = true;
      need_qhull_closure = true;
    }
  }
  if (!need_qhull_closure && !options.compute_volume) return result;

  const QhullOutcome hull = RunQhull(wrenches, options.compute_volume, options.qhull_messages_to_stderr, &ws);
  if (need_qhull_closure) {
    result.num_facets = hull.ok ? hull.facets : 0;
    result.force_closure = hull.ok && hull.min_distance > kForceClosureMargin;
    result.epsilon = result.force_closure ? hull.min_distance : 0.0;
  }
  if (hull.ok) result.volume = hull.volume;
  return result;
}

WrenchSpaceResult EvaluateGraspWrenchSpace(const std::vector<Contact>& contacts, const Vec3& c_O, double rho,
                                           const WrenchSpaceOptions& options, WrenchSpaceWorkspace* workspace) {
  thread_local WrenchSpaceWorkspace thread_workspace;
  if (!workspace) workspace = &thread_workspace;
  std::vector<Vec6>& wrenches = workspace->impl_->wrenches;  // keeps its capacity across calls
  wrenches.clear();
  BuildContactWrenches(contacts, c_O, rho, options, &wrenches);
  return EvaluateWrenchHull(wrenches, options, workspace);
}

}  // namespace bigrasp
