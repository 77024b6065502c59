#pragma once
/// \file
/// SchurSolver: Levenberg-Marquardt for the sliding window, where a few dense
/// state blocks (keyframe poses, velocities, biases, calibration) meet many
/// small "point" blocks (landmark inverse depths) that each residual touches
/// at most one of. Writing the Gauss-Newton system with the point blocks
/// last,
///   [ H_cc  W   ] [dc]     [g_c]
///   [ W^T   H_pp] [dp] = - [g_p],   H_pp block diagonal,
/// the points are eliminated (Schur complement; Triggs et al., "Bundle
/// Adjustment: A Modern Synthesis", 2000, sec. 6.1):
///   (H_cc - W H_pp^-1 W^T) dc = -g_c + W H_pp^-1 g_p,
///   dp = H_pp^-1 (-g_p - W^T dc),
/// and the reduced system (about 150 unknowns for a 10-keyframe window) is
/// solved by dense Cholesky. That is the algebra of Ceres' DENSE_SCHUR; what
/// it saves is mostly in that algebra: Ceres 2.1 runs this window through its
/// generic SchurEliminator<-1,-1,-1> (3.1-3.4 ms of a 6.2 ms W4 solve, against
/// 0.3-0.5 ms of preprocessing), where the reprojection rows here use
/// fixed-size 2x6 kernels, larger residuals one product each, and a
/// per-thread workspace (docs/estimator.md).
///
/// The minimiser is Ceres' Levenberg-Marquardt trust region, step for step
/// (Ceres 2.1 documentation, "Solving Non-linear Least Squares":
/// Levenberg-Marquardt and the trust-region loop; Madsen, Nielsen &
/// Tingleff, "Methods for Non-Linear Least Squares Problems", 2004,
/// sec. 3.2): damping diag(J^T J) / radius with the diagonal clamped as Ceres
/// clamps it after Jacobi column scaling; the step quality
/// rho = actual / model decrease, accepted above min_relative_decrease;
/// radius / max(1/3, 1 - (2 rho - 1)^3) after an accepted step, radius /
/// 2, 4, 8, ... after rejected ones; the function, gradient and parameter
/// tolerances, iteration and wall-time limits with Ceres' meanings. So the
/// window reaches the same iterates as it did under ceres::Solve, up to
/// rounding (tests/estimator/schur_solver_test.cc compares both). One
/// difference in the work, not the steps: a candidate is evaluated once,
/// with its Jacobians (Ceres evaluates its cost, then, once accepted, its
/// Jacobians), into a second buffer, so an accepted step costs one
/// evaluation and a rejected one leaves the current linearisation intact.
///
/// Jacobians are taken in the blocks' tangent spaces (ambient Jacobian times
/// Manifold::PlusJacobian, or directly from a TangentCostFunction); robust losses get Ceres' Triggs correction
/// (ApplyRobustLoss, avslam/core/marginalization.h).

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>

#include <functional>

#include "avslam/core/tangent_cost_function.h"
#include <string>
#include <unordered_map>
#include <vector>

namespace avslam {

/// Options of a SchurSolver run: ceres::Solver::Options' names and defaults.
struct SchurSolverOptions {
  int max_iterations = 50;  ///< trust-region steps, successful or not
  double max_time_s = 1e6;  ///< wall clock
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  double initial_trust_region_radius = 1e4;
  double max_trust_region_radius = 1e16;
  double min_trust_region_radius = 1e-32;
  double min_relative_decrease = 1e-3;
  double min_lm_diagonal = 1e-6;
  double max_lm_diagonal = 1e32;
  int max_consecutive_invalid_steps = 5;
};

/// What a SchurSolver run did (costs are 0.5 sum rho(|r|^2) over the residuals
/// that touch a variable block, as Ceres' cost without its fixed part).
struct SchurSolverSummary {
  bool usable = false;  ///< the values are finite and no worse than at the start
  bool converged = false;
  /// Trust-region steps (successful + unsuccessful), as Ceres counts them: a
  /// step that ends the solve by the function or parameter tolerance (and is
  /// not taken) is not counted.
  int iterations = 0;
  int successful = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  std::string message;
};

/// See the file comment. Blocks and cost functions are not owned: the
/// problem (or whatever owns them) must outlive Solve.
class SchurSolver {
 public:
  /// Copies the structure of `problem`. `eliminate(x)` proposes the point
  /// blocks; those that share a residual with another proposed point (a
  /// marginalisation prior that kept landmarks) stay dense. Returns false
  /// (solver left empty; fall back to ceres::Solve) if a parameter block has
  /// bounds.
  bool FromProblem(const ceres::Problem& problem, const std::function<bool(const double*)>& eliminate);

  /// Optimises the blocks in place.
  SchurSolverSummary Solve(const SchurSolverOptions& options) const;

  /// 0.5 sum rho(|r|^2) at the current values (false if an evaluation fails).
  bool Cost(double* cost) const;

  int NumDenseColumns() const { return dense_cols_; }
  int NumPointBlocks() const { return static_cast<int>(points_.size()); }
  int NumResidualBlocks() const { return static_cast<int>(residuals_.size()); }
  /// Residual blocks evaluated through TangentCostFunction.
  int NumTangentResidualBlocks() const;
  void Clear();

 private:
  struct Block {
    double* x;
    int ambient, tangent;
    const ceres::Manifold* manifold;
    bool constant, point;
    int offset;  // dense: first column; point: index into points_; constant: -1
  };
  // A variable block's columns in a residual's local Jacobian.
  struct Seg {
    int lcol;     // first local column
    int tangent;  // columns
    int offset;   // first dense column, or -1 for the point block
    int wrow;     // first row in the point's W stack (dense segs of a residual with a point), else -1
  };
  struct Residual {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    // Set when the cost function gives tangent-space Jacobians for every
    // variable block (TangentCostFunction): evaluated through that.
    const TangentCostFunction* tangent_cost = nullptr;
    int rows;
    std::vector<int> blocks;  // indices into blocks_, in the cost function's order
    std::vector<Seg> segs;    // its variable blocks, in the same order
    int point = -1;           // index into points_ of its variable point block, or -1
    int pcol = -1;            // local column of the point block
    int tangent_cols = 0;     // variable tangent columns (its local Jacobian's width)
    int jac_offset = 0;       // start of its tangent Jacobian (rows x tangent_cols, column-major)
    int hconst_offset = -1;   // constant tangent Jacobian without a loss: start of its cached J^T J
    int res_offset = 0;
  };
  // A dense block that shares a residual with a point.
  struct Neighbour {
    int block;    // index into blocks_
    int offset;   // first dense column
    int tangent;  // columns
    int row;      // first row in the W stack
  };
  struct Point {
    int block;                          // index into blocks_
    int dim;                            // tangent size
    std::vector<Neighbour> neighbours;  // W = sum J_c^T J_p, stacked by neighbour
    int rows = 0;                       // rows of W
    int w_offset = 0;                   // start of W (rows x dim, column-major)
    int h_offset = 0, g_offset = 0;     // start of its H_pp (dim x dim) and of its g_p, D_p, dp
  };
  static constexpr int kMaxPointDim = 6;

  bool CostWith(double* cost, std::vector<const double*>* params, std::vector<double>* r) const;

  std::vector<Block> blocks_;
  std::unordered_map<const double*, int> index_;
  std::vector<Residual> residuals_;
  std::vector<Point> points_;
  int dense_cols_ = 0;
  int jac_size_ = 0, res_size_ = 0, w_size_ = 0, point_cols_ = 0, h_size_ = 0, max_cols_ = 0, hconst_size_ = 0;
};

}  // namespace avslam
