#pragma once
/// \file
/// TangentCostFunction: an interface a ceres::CostFunction can add to give
/// its Jacobians in the tangent spaces of its parameter blocks directly,
///   J_tangent_i = J_ambient_i * PlusJacobian_i(x_i)   (num_residuals x tangent_i),
/// which is what a Gauss-Newton solver needs. A factor whose analytic
/// Jacobian is a tangent one (rotation columns w.r.t. the SO(3) increment)
/// otherwise lifts it to the ambient quaternion with MinusJacobian, only for
/// the solver to map it back with PlusJacobian: two small products per pose
/// block and residual that SchurSolver and Marginalizer skip through this
/// interface (MinusJacobian * PlusJacobian = I on unit quaternions, so both
/// routes give the same Jacobian up to rounding).
///
/// Ceres itself does not know this interface: under ceres::Solve the factor
/// is evaluated through CostFunction::Evaluate as usual.

#include <ceres/cost_function.h>
#include <ceres/manifold.h>

namespace avslam {

class TangentCostFunction {
 public:
  virtual ~TangentCostFunction() = default;
  /// As ceres::CostFunction::Evaluate, with jacobians[i] (if not null) the
  /// num_residuals x tangent-size row-major Jacobian of block i in the
  /// tangent space of the manifold TangentSpaceOf accepts for it.
  virtual bool EvaluateTangent(double const* const* parameters, double* residuals, double** jacobians) const = 0;
  /// Whether the tangent Jacobians of block i are taken in the tangent space
  /// of `manifold` (nullptr: a Euclidean block). A caller uses
  /// EvaluateTangent only if this holds for every variable block.
  virtual bool TangentSpaceOf(int block, const ceres::Manifold* manifold) const = 0;
  /// True if EvaluateTangent's Jacobians do not depend on the parameter
  /// values (first-estimate Jacobians, a residual linear in the tangent
  /// coordinates): a solver may then reuse J^T J between linearisations.
  virtual bool ConstantTangentJacobians() const { return false; }
};

/// `cost` as a TangentCostFunction if it is one and, for every block i with
/// variable(i), TangentSpaceOf(i, manifold(i)) holds; else nullptr (the
/// caller then maps ambient Jacobians through PlusJacobian).
template <typename Variable, typename ManifoldOf>
const TangentCostFunction* TangentRoute(const ceres::CostFunction* cost, int num_blocks, Variable variable,
                                        ManifoldOf manifold) {
  const auto* tc = dynamic_cast<const TangentCostFunction*>(cost);
  for (int i = 0; tc && i < num_blocks; ++i)
    if (variable(i) && !tc->TangentSpaceOf(i, manifold(i))) tc = nullptr;
  return tc;
}

}  // namespace avslam
