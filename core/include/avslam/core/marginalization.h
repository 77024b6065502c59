#pragma once
/// \file
/// Marginalisation by Schur complement, for sliding-window smoothers on Ceres
/// (Ceres has none built in).
///
/// Given the residual blocks that touch the parameter blocks to marginalise
/// (x_m), each is linearised at the current values through the blocks'
/// manifolds, so every Jacobian is taken with respect to the tangent space:
///   J_i = dr_i/dx_ambient * PlusJacobian(x),
/// robust losses are folded in with the same second-order correction Ceres
/// applies (Triggs et al. 2000, "Bundle adjustment - a modern synthesis",
/// sec. 4.3). The normal equations over [x_m, x_k] (x_k: the kept blocks those
/// residuals also touch)
///   H = sum J_i^T J_i,   b = sum J_i^T r_i
/// are reduced by the Schur complement
///   H* = H_kk - H_km H_mm^+ H_mk,   b* = b_k - H_km H_mm^+ b_m,
/// where H_mm^+ is H_mm^-1 by Cholesky when H_mm is well conditioned, else the
/// pseudo-inverse from an eigen-decomposition that drops
/// eigenvalues below `eigen_threshold * max eigenvalue` (default 1e-14: the blocks mix units, so information spans many decades) (robust to rank
/// deficiency, e.g. an unobservable yaw). H* is factored again into the
/// linearised prior r(x_k) = A dx + r0, dx = Minus(x_k, x_k0), with
/// A^T A = H* and A^T r0 = b*: by Cholesky H* = L L^T (A = L^T,
/// r0 = L^-1 b*) when it is well conditioned, else by H* = V S V^T with the
/// same threshold (A = sqrt(S) V^T, r0 = sqrt(S)^+ V^T b*); both on the
/// Jacobi-scaled matrix. Its cost 0.5 |r|^2 equals, up to a constant, the quadratic model
/// 0.5 dx^T H* dx + b*^T dx of what was marginalised (Sibley et al. 2010,
/// "Sliding window filter with application to planetary landing"; Leutenegger
/// et al. 2015, OKVIS, sec. 3.4). The linearisation point x_k0 is frozen:
/// the prior keeps first-estimate Jacobians (Huang et al. 2010, FEJ), which
/// keeps the window's unobservable directions unobservable.
///
/// core/ owns the algebra; the Ceres cost function that evaluates the prior is
/// avslam::MarginalizationPriorFactor (factors/marginalization_prior_factor.h).

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>

#include <Eigen/Core>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace avslam {

/// The result of one marginalisation: a linear Gaussian prior on kept blocks,
/// expressed in their tangent spaces at a frozen linearisation point.
struct LinearizedPrior {
  /// The kept parameter blocks (addresses in the caller's storage), in the
  /// column order of `sqrt_information`.
  std::vector<double*> blocks;
  std::vector<int> ambient_sizes;
  std::vector<int> tangent_sizes;
  /// Manifold of each block (nullptr = Euclidean). Not owned: must outlive the
  /// prior and every factor made from it.
  std::vector<const ceres::Manifold*> manifolds;
  /// Linearisation point x_k0 of each block (ambient values).
  std::vector<std::vector<double>> linearization_points;
  /// A (L^T or sqrt(S) V^T, see above): rank x (sum of tangent sizes).
  Eigen::MatrixXd sqrt_information;
  /// r0 (L^-1 b* or sqrt(S)^+ V^T b*): rank.
  Eigen::VectorXd residual0;
  /// H* and b* themselves (tangent space), for inspection and tests.
  Eigen::MatrixXd information;
  Eigen::VectorXd gradient;

  int TangentDim() const;
  int Rank() const { return static_cast<int>(residual0.size()); }
  bool empty() const { return blocks.empty() || residual0.size() == 0; }
  /// Tangent offset of block i in the columns of sqrt_information.
  int TangentOffset(int i) const;
  /// Index of a block in `blocks`, or -1.
  int IndexOf(const double* block) const;
};

/// Options of a marginalisation.
struct MarginalizationOptions {
  /// Relative eigenvalue threshold for both pseudo-inverses.
  double eigen_threshold = 1e-14;
  /// Skip (and count in Marginalizer::NumSkipped) residual blocks that fail
  /// to evaluate or evaluate to non-finite values, instead of failing.
  /// Sliding windows use this for a landmark that moved behind a camera.
  bool skip_failed_residuals = false;
};

/// Collects residual blocks and computes the Schur-complement prior.
/// Typical use: `AddFromProblem(problem, {pose0, vel0, bias0})`, then
/// `Marginalize(&prior)`, then remove the blocks from the problem and add
/// `MarginalizationPriorFactor` built from `prior`.
class Marginalizer {
 public:
  explicit Marginalizer(MarginalizationOptions options = {}) : options_(options) {}

  /// Declares the manifold (nullptr = Euclidean) and ambient size of a block.
  /// Blocks seen in AddResidualBlock without a declaration are Euclidean with
  /// the size given by the cost function.
  void SetManifold(double* block, const ceres::Manifold* manifold);
  /// Adds one residual block: cost function, optional loss (both not owned;
  /// they must live until Marginalize returns) and its parameter blocks.
  void AddResidualBlock(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                        const std::vector<double*>& blocks);
  /// Marks a block to be marginalised out.
  void MarkMarginalized(double* block);
  /// Copies from a ceres::Problem every residual block touching any of
  /// `marginalize` (with their losses and the blocks' manifolds) and marks
  /// them. Constant blocks of the problem are treated as constant (zero
  /// Jacobian) here too.
  void AddFromProblem(const ceres::Problem& problem, const std::vector<double*>& marginalize);

  /// Linearises, Schur-complements and factors. Returns false (and a reason in
  /// *error) if an evaluation fails or produces non-finite values. A result
  /// with no kept block is valid (an empty prior).
  bool Marginalize(LinearizedPrior* prior, std::string* error = nullptr) const;

  int NumResidualBlocks() const { return static_cast<int>(residuals_.size()); }
  /// Residual blocks skipped by the last Marginalize (skip_failed_residuals).
  int NumSkipped() const { return skipped_; }

 private:
  struct Residual {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    std::vector<double*> blocks;
  };
  struct BlockInfo {
    const ceres::Manifold* manifold = nullptr;
    int ambient = 0;
    bool declared = false;
    bool constant = false;
  };
  MarginalizationOptions options_;
  std::vector<Residual> residuals_;
  std::map<double*, BlockInfo> info_;
  std::set<double*> marginalized_;
  std::vector<double*> order_;  // first-seen order of blocks (deterministic columns)
  std::set<const double*> ordered_;  // the blocks in order_
  mutable int skipped_ = 0;
};

/// Ceres' robust-loss correction (Triggs et al. 2000, sec. 4.3): rescales a
/// residual r and its (tangent) Jacobian J so that the Gauss-Newton model of
/// rho(|r|^2)/2 matches to second order. No-op for a null loss.
void ApplyRobustLoss(const ceres::LossFunction* loss, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J);

/// rho(sq) of a loss (sq itself for a null loss): twice a residual's cost.
double RobustRho(const ceres::LossFunction* loss, double sq);

/// Pseudo-inverse of a symmetric positive semi-definite matrix by
/// eigen-decomposition, dropping eigenvalues below rel_threshold * max.
Eigen::MatrixXd PseudoInverseSymmetric(const Eigen::MatrixXd& A, double rel_threshold);

}  // namespace avslam
