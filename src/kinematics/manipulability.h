// Manipulability measures of a Jacobian J (m x n, typically 6 x n from ChainJacobian), following
// Vahrenkamp et al. 2011, Sec. II-B. Units: J mixes m/rad (linear rows) and 1 (angular rows); pass a
// row-scaled J if another weighting is wanted. Eigenvalues are those of the m x m matrix J J^T,
// lambda_1 >= ... >= lambda_m >= 0.
#pragma once

#include "core/types.h"

namespace bigrasp {

/// Yoshikawa's index, eq. (1): sqrt(det(J J^T)). 0 at singular configurations (and when n < m).
double YoshikawaManipulability(const MatX& J);

/// Eq. (2): product of sqrt(lambda_i) over the eigenvalues of J J^T. Equal to eq. (1) in exact
/// arithmetic; computed from the eigenvalues (negative round-off eigenvalues count as 0).
double ManipulabilityFromEigenvalues(const MatX& J);

/// Eq. (3): condition number lambda_1 / lambda_m (largest over smallest eigenvalue of J J^T),
/// >= 1, +infinity at a singularity. (The paper's text calls it "the ratio of the smallest to the
/// largest"; its formula is largest over smallest, which is what this returns. Its inverse
/// lambda_m / lambda_1 in [0, 1] is InverseConditionNumber.)
double ConditionNumber(const MatX& J);
double InverseConditionNumber(const MatX& J);

/// Eigenvalues of J J^T in descending order (size m).
VecX JJtEigenvalues(const MatX& J);

}  // namespace bigrasp
