#pragma once
/// \file
/// The linearised prior left by marginalisation (avslam/core/marginalization.h).
///
/// Residual (rank of the prior, dimensionless: already whitened):
///   r(x_1..x_K) = A [Minus(x_1, x_10); ...; Minus(x_K, x_K0)] + r0
/// with A (sqrt_information: L^T or sqrt(S) V^T) and r0 from LinearizedPrior, Minus the blocks' manifolds
/// (tangent spaces of avslam::PoseManifold etc.; Euclidean blocks subtract).
/// Frames and units are those of the kept blocks' tangent spaces.
///
/// Jacobians are first-estimate (Huang, Mourikis, Roumeliotis 2010, "On the
/// complexity and consistency of UKF-based SLAM"; FEJ as in OKVIS and
/// VINS-Mono): with respect to each block's tangent space the Jacobian is the
/// constant column block of A, whatever the current value. Ceres wants
/// ambient Jacobians, so the factor returns J_tangent * MinusJacobian(x), which
/// Ceres maps back through PlusJacobian(x) to exactly J_tangent
/// (MinusJacobian * PlusJacobian = I for avslam's manifolds). At x = x0 this is
/// the exact derivative; away from x0 it deliberately is not (that is FEJ).
/// Through TangentCostFunction (SchurSolver, Marginalizer) the constant
/// column blocks are given directly.

#include <ceres/cost_function.h>

#include <memory>

#include "avslam/core/marginalization.h"
#include "avslam/core/tangent_cost_function.h"

namespace avslam {

/// Ceres cost function of a LinearizedPrior; parameter blocks = prior.blocks.
class MarginalizationPriorFactor final : public ceres::CostFunction, public TangentCostFunction {
 public:
  explicit MarginalizationPriorFactor(std::shared_ptr<const LinearizedPrior> prior);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  /// The tangent Jacobians: the column blocks of A themselves.
  bool EvaluateTangent(double const* const* parameters, double* residuals, double** jacobians) const override;
  bool TangentSpaceOf(int block, const ceres::Manifold* manifold) const override;
  bool ConstantTangentJacobians() const override { return true; }
  const LinearizedPrior& prior() const { return *prior_; }

 private:
  bool Compute(double const* const* parameters, double* residuals, double** jacobians, bool tangent) const;
  std::shared_ptr<const LinearizedPrior> prior_;
};

}  // namespace avslam
