#include "avslam/factors/marginalization_prior_factor.h"

#include <Eigen/Core>
#include <typeinfo>

#include "avslam/core/error.h"
#include "avslam/core/manifold.h"

namespace avslam {

MarginalizationPriorFactor::MarginalizationPriorFactor(std::shared_ptr<const LinearizedPrior> prior)
    : prior_(std::move(prior)) {
  AVSLAM_CHECK(prior_ && !prior_->empty()) << "empty marginalisation prior";
  set_num_residuals(prior_->Rank());
  for (int s : prior_->ambient_sizes) mutable_parameter_block_sizes()->push_back(s);
}

bool MarginalizationPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                          double** jacobians) const {
  return Compute(parameters, residuals, jacobians, false);
}

bool MarginalizationPriorFactor::EvaluateTangent(double const* const* parameters, double* residuals,
                                                 double** jacobians) const {
  return Compute(parameters, residuals, jacobians, true);
}

bool MarginalizationPriorFactor::TangentSpaceOf(int block, const ceres::Manifold* manifold) const {
  if (block < 0 || block >= static_cast<int>(prior_->manifolds.size())) return false;
  const ceres::Manifold* own = prior_->manifolds[block];
  if (!own || !manifold) return own == manifold;
  if (own == manifold) return true;
  // Another instance of the same stateless manifold has the same tangent
  // space (not so for a parametrised one, e.g. ceres::SubsetManifold).
  const bool stateless = dynamic_cast<const PoseManifold*>(own) || dynamic_cast<const SO3Manifold*>(own);
  return stateless && typeid(*own) == typeid(*manifold);
}

bool MarginalizationPriorFactor::Compute(double const* const* parameters, double* residuals, double** jacobians,
                                         bool tangent) const {
  const LinearizedPrior& p = *prior_;
  const int n = p.TangentDim();
  Eigen::VectorXd dx(n);
  int off = 0;
  for (size_t i = 0; i < p.blocks.size(); ++i) {
    const int t = p.tangent_sizes[i];
    const double* x0 = p.linearization_points[i].data();
    if (p.manifolds[i]) {
      if (!p.manifolds[i]->Minus(parameters[i], x0, dx.data() + off)) return false;
    } else {
      for (int k = 0; k < t; ++k) dx[off + k] = parameters[i][k] - x0[k];
    }
    off += t;
  }
  Eigen::Map<Eigen::VectorXd> r(residuals, p.Rank());
  r = p.sqrt_information * dx + p.residual0;
  if (!jacobians) return true;
  off = 0;
  for (size_t i = 0; i < p.blocks.size(); ++i) {
    const int t = p.tangent_sizes[i];
    const int a = p.ambient_sizes[i];
    if (jacobians[i]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[i], p.Rank(),
                                                                                           tangent ? t : a);
      if (p.manifolds[i] && !tangent) {
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(t, a);
        if (!p.manifolds[i]->MinusJacobian(parameters[i], M.data())) return false;
        J = p.sqrt_information.middleCols(off, t) * M;
      } else {
        J = p.sqrt_information.middleCols(off, t);
      }
    }
    off += t;
  }
  return true;
}

}  // namespace avslam
