#include "kinematics/manipulability.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace bigrasp {

double YoshikawaManipulability(const MatX& J) {
  if (J.cols() < J.rows()) return 0.0;
  const double d = (J * J.transpose()).determinant();
  return d > 0.0 ? std::sqrt(d) : 0.0;
}

VecX JJtEigenvalues(const MatX& J) {
  const MatX JJt = J * J.transpose();
  Eigen::SelfAdjointEigenSolver<MatX> es(JJt, Eigen::EigenvaluesOnly);
  VecX ev = es.eigenvalues().reverse();  // descending
  for (int i = 0; i < ev.size(); ++i) ev[i] = std::max(0.0, ev[i]);
  return ev;
}

double ManipulabilityFromEigenvalues(const MatX& J) {
  const VecX ev = JJtEigenvalues(J);
  double m = 1.0;
  for (int i = 0; i < ev.size(); ++i) m *= std::sqrt(ev[i]);
  return m;
}

double ConditionNumber(const MatX& J) {
  const VecX ev = JJtEigenvalues(J);
  if (ev.size() == 0) return std::numeric_limits<double>::infinity();
  const double lmin = ev[ev.size() - 1];
  if (!(lmin > 0.0)) return std::numeric_limits<double>::infinity();
  return ev[0] / lmin;
}

double InverseConditionNumber(const MatX& J) {
  const VecX ev = JJtEigenvalues(J);
  if (ev.size() == 0 || !(ev[0] > 0.0)) return 0.0;
  return ev[ev.size() - 1] / ev[0];
}

}  // namespace bigrasp
