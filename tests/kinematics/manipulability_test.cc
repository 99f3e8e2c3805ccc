#include "kinematics/manipulability.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "core/rng.h"
#include "kinematics/ik.h"
#include "kinematics/test_util.h"

namespace bigrasp {
namespace {

TEST(ManipulabilityTest, DeterminantAndEigenvalueFormsAgree) {
  const Chain chain = testing::Armar3().ArmsChain();
  ChainWorkspace ws(chain);
  Mat6X J(6, chain.dof());
  for (int s = 0; s < 50; ++s) {
    Rng rng = Rng::ForStream(7, s);
    ChainJacobian(chain, RandomChainQ(chain, rng), ws, &J);
    const double m1 = YoshikawaManipulability(J);
    const double m2 = ManipulabilityFromEigenvalues(J);
    EXPECT_GT(m1, 0.0);
    EXPECT_NEAR(m1, m2, 1e-9 * std::max(1.0, m1));
    // Against the singular values: lambda_i = sigma_i^2.
    Eigen::JacobiSVD<MatX> svd(J);
    const VecX sv = svd.singularValues();
    EXPECT_NEAR(m1, sv.prod(), 1e-9 * std::max(1.0, m1));
    const double c = ConditionNumber(J);
    EXPECT_GE(c, 1.0);
    EXPECT_NEAR(c, std::pow(sv[0] / sv[5], 2), 1e-6 * c);
    EXPECT_NEAR(InverseConditionNumber(J), 1.0 / c, 1e-9);
  }
}

TEST(ManipulabilityTest, SingularAndKnownCases) {
  MatX J = MatX::Zero(6, 7);
  for (int i = 0; i < 5; ++i) J(i, i) = 1.0;  // rank 5
  EXPECT_EQ(YoshikawaManipulability(J), 0.0);
  EXPECT_EQ(ManipulabilityFromEigenvalues(J), 0.0);
  EXPECT_TRUE(std::isinf(ConditionNumber(J)));
  EXPECT_EQ(InverseConditionNumber(J), 0.0);
  J(5, 5) = 2.0;  // diag(1,1,1,1,1,2): JJ^T = diag(1,..,4)
  EXPECT_NEAR(YoshikawaManipulability(J), 2.0, 1e-12);
  EXPECT_NEAR(ConditionNumber(J), 4.0, 1e-12);
  const VecX ev = JJtEigenvalues(J);
  EXPECT_NEAR(ev[0], 4.0, 1e-12);
  EXPECT_NEAR(ev[5], 1.0, 1e-12);
  EXPECT_EQ(YoshikawaManipulability(MatX::Identity(6, 3)), 0.0);  // fewer columns than rows
}

}  // namespace
}  // namespace bigrasp
