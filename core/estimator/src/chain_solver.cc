#include "avslam/estimator/chain_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "avslam/core/error.h"
#include "avslam/core/marginalization.h"

namespace avslam {

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
}  // namespace

void ChainSolver::Clear() {
  blocks_.clear();
  index_.clear();
  residuals_.clear();
  stage_dims_.clear();
}

void ChainSolver::AddParameterBlock(double* x, int ambient_size, const ceres::Manifold* manifold, int stage,
                                    bool constant) {
  AVSLAM_CHECK(x != nullptr && stage >= 0 && ambient_size > 0);
  AVSLAM_CHECK(index_.count(x) == 0) << "parameter block added twice";
  AVSLAM_CHECK(!manifold || manifold->AmbientSize() == ambient_size) << "manifold size mismatch";
  if (static_cast<int>(stage_dims_.size()) <= stage) stage_dims_.resize(stage + 1, 0);
  Block b;
  b.x = x;
  b.ambient = ambient_size;
  b.tangent = manifold ? manifold->TangentSize() : ambient_size;
  b.manifold = manifold;
  b.stage = stage;
  b.constant = constant;
  b.offset = constant ? -1 : stage_dims_[stage];
  if (!constant) stage_dims_[stage] += b.tangent;
  index_[x] = static_cast<int>(blocks_.size());
  blocks_.push_back(b);
}

bool ChainSolver::AddResidualBlock(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                                   const std::vector<double*>& blocks) {
  AVSLAM_CHECK(cost != nullptr);
  AVSLAM_CHECK(cost->parameter_block_sizes().size() == blocks.size());
  Residual r;
  r.cost = cost;
  r.loss = loss;
  int lo = std::numeric_limits<int>::max(), hi = -1;
  for (size_t k = 0; k < blocks.size(); ++k) {
    auto it = index_.find(blocks[k]);
    AVSLAM_CHECK(it != index_.end()) << "undeclared parameter block";
    const Block& b = blocks_[it->second];
    AVSLAM_CHECK(b.ambient == cost->parameter_block_sizes()[k]) << "block size mismatch";
    r.blocks.push_back(it->second);
    if (!b.constant) {
      lo = std::min(lo, b.stage);
      hi = std::max(hi, b.stage);
    }
  }
  if (hi >= 0 && hi - lo > 1) return false;
  residuals_.push_back(std::move(r));
  return true;
}

bool ChainSolver::FromProblem(const ceres::Problem& problem, const std::map<const double*, int>& stage_of) {
  Clear();
  std::vector<double*> params;
  problem.GetParameterBlocks(&params);
  // Stage order, then the order the caller's map gives (address order is
  // arbitrary but fixed within a stage, which is all the algebra needs).
  std::vector<std::pair<int, double*>> staged;
  for (double* x : params) {
    auto it = stage_of.find(x);
    if (it == stage_of.end()) {
      Clear();
      return false;
    }
    staged.emplace_back(it->second, x);
  }
  std::stable_sort(staged.begin(), staged.end(),
                   [](const std::pair<int, double*>& a, const std::pair<int, double*>& b) { return a.first < b.first; });
  for (const auto& [stage, x] : staged)
    AddParameterBlock(x, problem.ParameterBlockSize(x), problem.GetManifold(x), stage,
                      problem.IsParameterBlockConstant(x));
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  std::vector<double*> blocks;
  for (ceres::ResidualBlockId id : ids) {
    problem.GetParameterBlocksForResidualBlock(id, &blocks);
    if (!AddResidualBlock(problem.GetCostFunctionForResidualBlock(id), problem.GetLossFunctionForResidualBlock(id),
                          blocks)) {
      Clear();
      return false;
    }
  }
  return true;
}

namespace {

// Workspace of one Solve: the block-tridiagonal system and scratch buffers.
template <typename MatN, typename VecN>
struct Workspace {
  std::vector<MatN, Eigen::aligned_allocator<MatN>> D, C, L, M;  // C[s] = H(s+1, s); M[s] = C[s-1] L[s-1]^-T
  std::vector<VecN, Eigen::aligned_allocator<VecN>> g, y, dx;
  std::vector<double> jac_ambient;          // row-major ambient Jacobians of one residual
  std::vector<double> plus_jac;             // PlusJacobian of every block, row-major
  std::vector<int> plus_offset;
  std::vector<double> saved;                // parameter values before a step
};

}  // namespace

bool ChainSolver::Cost(double* cost) const {
  double total = 0.0;
  std::vector<const double*> params;
  Eigen::VectorXd r;
  for (const Residual& res : residuals_) {
    params.clear();
    for (int b : res.blocks) params.push_back(blocks_[b].x);
    r.resize(res.cost->num_residuals());
    if (!res.cost->Evaluate(params.data(), r.data(), nullptr) || !r.allFinite()) return false;
    total += 0.5 * RobustRho(res.loss, r.squaredNorm());
  }
  *cost = total;
  return true;
}

template <int N>
ChainSolverSummary ChainSolver::SolveT(const ChainSolverOptions& options) const {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  constexpr int kCols = N == Eigen::Dynamic ? Eigen::Dynamic : 2 * N;
  constexpr int kMaxRows = N == Eigen::Dynamic ? Eigen::Dynamic : kFixedMaxRows;
  using JacT = Eigen::Matrix<double, Eigen::Dynamic, kCols, Eigen::ColMajor, kMaxRows, kCols>;
  using ResT = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxRows, 1>;
  ChainSolverSummary sum;
  const int S = NumStages();
  double cost = 0.0;
  if (!Cost(&cost)) {
    sum.message = "the initial values cannot be evaluated";
    return sum;
  }
  sum.initial_cost = sum.final_cost = cost;
  sum.usable = true;
  if (S == 0 || residuals_.empty()) {
    sum.converged = true;
    sum.message = "nothing to optimise";
    return sum;
  }
  Workspace<MatN, VecN> w;
  w.D.resize(S);
  w.C.resize(std::max(S - 1, 0));
  w.L.resize(S);
  w.M.resize(S);
  w.g.resize(S);
  w.y.resize(S);
  w.dx.resize(S);
  int max_ambient_jac = 0, max_rows = 0;
  for (const Residual& res : residuals_) {
    int a = 0;
    for (int b : res.blocks) a += blocks_[b].ambient;
    max_ambient_jac = std::max(max_ambient_jac, a * res.cost->num_residuals());
    max_rows = std::max(max_rows, res.cost->num_residuals());
  }
  w.jac_ambient.resize(max_ambient_jac);
  w.plus_offset.resize(blocks_.size());
  int plus_total = 0;
  int total_ambient = 0;
  for (size_t i = 0; i < blocks_.size(); ++i) {
    w.plus_offset[i] = plus_total;
    if (blocks_[i].manifold && !blocks_[i].constant) plus_total += blocks_[i].ambient * blocks_[i].tangent;
    total_ambient += blocks_[i].ambient;
  }
  w.plus_jac.resize(plus_total);
  w.saved.resize(total_ambient);

  double lambda = options.initial_lambda;
  std::vector<const double*> params;
  std::vector<double*> jac_ptrs;
  JacT J;
  ResT r;
  Eigen::Matrix<double, kCols, kCols> HT;
  Eigen::Matrix<double, kCols, 1> gT;

  for (int iter = 0; iter < options.max_iterations; ++iter) {
    // ---- Linearise: D, C, g at the current values.
    for (int s = 0; s < S; ++s) {
      w.D[s].setZero(stage_dims_[s], stage_dims_[s]);
      w.g[s].setZero(stage_dims_[s]);
      if (s + 1 < S) w.C[s].setZero(stage_dims_[s + 1], stage_dims_[s]);
    }
    for (size_t i = 0; i < blocks_.size(); ++i) {
      const Block& b = blocks_[i];
      if (b.manifold && !b.constant && !b.manifold->PlusJacobian(b.x, w.plus_jac.data() + w.plus_offset[i])) {
        sum.message = "PlusJacobian failed";
        sum.usable = false;
        return sum;
      }
    }
    bool eval_ok = true;
    for (const Residual& res : residuals_) {
      const int nr = res.cost->num_residuals();
      params.clear();
      jac_ptrs.clear();
      int off = 0;
      int lo = std::numeric_limits<int>::max(), hi = -1;
      for (int bi : res.blocks) {
        const Block& b = blocks_[bi];
        params.push_back(b.x);
        jac_ptrs.push_back(b.constant ? nullptr : w.jac_ambient.data() + off);
        off += nr * b.ambient;
        if (!b.constant) {
          lo = std::min(lo, b.stage);
          hi = std::max(hi, b.stage);
        }
      }
      r.resize(nr);
      if (hi < 0) continue;  // touches only constant blocks
      if (!res.cost->Evaluate(params.data(), r.data(), jac_ptrs.data()) || !r.allFinite()) {
        eval_ok = false;
        break;
      }
      // Tangent Jacobian of the residual on [stage lo | stage hi].
      const int n_lo = stage_dims_[lo], n_hi = hi > lo ? stage_dims_[hi] : 0;
      J.setZero(nr, N == Eigen::Dynamic ? n_lo + n_hi : kCols);
      for (size_t k = 0; k < res.blocks.size(); ++k) {
        const Block& b = blocks_[res.blocks[k]];
        if (b.constant) continue;
        const int col = (b.stage == lo ? 0 : n_lo) + b.offset;
        Eigen::Map<const RowMatrix> Jamb(jac_ptrs[k], nr, b.ambient);
        const double* Pd = w.plus_jac.data() + w.plus_offset[res.blocks[k]];
        if (b.manifold && b.ambient == 7 && b.tangent == 6) {
          J.middleCols(col, 6).noalias() =
              Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>>(jac_ptrs[k], nr, 7)
                  .lazyProduct(Eigen::Map<const Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>(Pd));
        } else if (b.manifold) {
          Eigen::Map<const RowMatrix> P(Pd, b.ambient, b.tangent);
          J.middleCols(col, b.tangent).noalias() = Jamb * P;
        } else {
          J.middleCols(col, b.tangent) = Jamb;
        }
      }
      if (!J.allFinite()) {
        eval_ok = false;
        break;
      }
      if (res.loss) {
        Eigen::MatrixXd Jd = J;
        Eigen::VectorXd rd = r;
        ApplyRobustLoss(res.loss, rd, Jd);
        J = Jd;
        r = rd;
      }
      bool done = false;
      if constexpr (N == 15) {
        if (nr == 15 && n_hi > 0) {
          // The IMU-factor shape: three fixed 15x15x15 products.
          const Eigen::Matrix<double, 15, 15> Jl = J.template block<15, 15>(0, 0);
          const Eigen::Matrix<double, 15, 15> Jh = J.template block<15, 15>(0, 15);
          const Eigen::Matrix<double, 15, 1> rf = r.template head<15>();
          w.D[lo].noalias() += Jl.transpose().lazyProduct(Jl);
          w.D[hi].noalias() += Jh.transpose().lazyProduct(Jh);
          w.C[lo].noalias() += Jh.transpose().lazyProduct(Jl);
          w.g[lo].noalias() += Jl.transpose() * rf;
          w.g[hi].noalias() += Jh.transpose() * rf;
          done = true;
        }
      }
      if (done) {
      } else if (N != Eigen::Dynamic && n_hi > 0) {
        // One symmetric rank-nr update of the 2N x 2N block, then scatter.
        HT.setZero();
        HT.template selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
        w.D[lo].template triangularView<Eigen::Lower>() += HT.topLeftCorner(n_lo, n_lo);
        w.D[hi].template triangularView<Eigen::Lower>() += HT.bottomRightCorner(n_hi, n_hi);
        w.C[lo] += HT.bottomLeftCorner(n_hi, n_lo);
        gT.noalias() = J.transpose() * r;
        w.g[lo] += gT.head(n_lo);
        w.g[hi] += gT.tail(n_hi);
      } else {
        const auto Jl = J.leftCols(n_lo);
        w.D[lo].template selfadjointView<Eigen::Lower>().rankUpdate(Jl.transpose());
        w.g[lo].noalias() += Jl.transpose() * r;
        if (n_hi > 0) {
          const auto Jh = J.middleCols(n_lo, n_hi);
          w.D[hi].template selfadjointView<Eigen::Lower>().rankUpdate(Jh.transpose());
          w.g[hi].noalias() += Jh.transpose() * r;
          w.C[lo].noalias() += Jh.transpose() * Jl;
        }
      }
    }
    if (!eval_ok) {
      sum.message = "a residual or Jacobian failed to evaluate";
      break;
    }
    for (int s = 0; s < S; ++s) w.D[s].template triangularView<Eigen::StrictlyUpper>() = w.D[s].transpose();
    sum.iterations = iter + 1;

    // ---- Damped solves until a step decreases the cost (or lambda is exhausted).
    bool accepted = false, first_solve = true, at_minimum = false;
    double new_cost = cost;
    while (!accepted) {
      bool factor_ok = true;
      for (int s = 0; s < S && factor_ok; ++s) {
        MatN A = w.D[s];
        A.diagonal().array() += lambda;
        if (s > 0) {
          // M_s = C_{s-1} L_{s-1}^-T  (n_s x n_{s-1})
          w.M[s] = w.L[s - 1].template triangularView<Eigen::Lower>().solve(w.C[s - 1].transpose()).transpose();
          A.noalias() -= w.M[s] * w.M[s].transpose();
        }
        Eigen::LLT<MatN> llt(A);
        if (llt.info() != Eigen::Success) factor_ok = false;
        w.L[s] = llt.matrixL();
      }
      double model_decrease = 0.0;
      if (factor_ok) {
        for (int s = 0; s < S; ++s) {
          VecN rhs = -w.g[s];
          if (s > 0) rhs.noalias() -= w.M[s] * w.y[s - 1];
          w.y[s] = w.L[s].template triangularView<Eigen::Lower>().solve(rhs);
        }
        for (int s = S - 1; s >= 0; --s) {
          VecN rhs = w.y[s];
          if (s + 1 < S) rhs.noalias() -= w.M[s + 1].transpose() * w.dx[s + 1];
          w.dx[s] = w.L[s].transpose().template triangularView<Eigen::Upper>().solve(rhs);
        }
        // (H + lambda I) dx = -g  =>  model decrease = 0.5 (-g.dx + lambda |dx|^2).
        for (int s = 0; s < S; ++s) model_decrease += 0.5 * (-w.g[s].dot(w.dx[s]) + lambda * w.dx[s].squaredNorm());
        factor_ok = std::isfinite(model_decrease);
        // The undamped-enough model predicts no useful decrease: already at
        // the minimum (to tolerance). Without this, a start at the optimum
        // (a new keyframe predicted exactly) would climb lambda to its limit.
        if (factor_ok && first_solve &&
            (model_decrease < options.relative_tolerance * cost || model_decrease < options.absolute_tolerance)) {
          at_minimum = true;
          break;
        }
      }
      first_solve = false;
      if (factor_ok) {
        // Try the step.
        int so = 0;
        for (const Block& b : blocks_) {
          std::copy(b.x, b.x + b.ambient, w.saved.begin() + so);
          so += b.ambient;
        }
        bool plus_ok = true;
        std::vector<double> xn;
        for (const Block& b : blocks_) {
          if (b.constant) continue;
          const double* d = w.dx[b.stage].data() + b.offset;
          if (b.manifold) {
            xn.resize(b.ambient);
            plus_ok = plus_ok && b.manifold->Plus(b.x, d, xn.data());
            std::copy(xn.begin(), xn.end(), b.x);
          } else {
            for (int k = 0; k < b.ambient; ++k) b.x[k] += d[k];
          }
        }
        double c = 0.0;
        if (plus_ok && Cost(&c) && c < cost) {
          accepted = true;
          new_cost = c;
        } else {
          so = 0;
          for (const Block& b : blocks_) {
            std::copy(w.saved.begin() + so, w.saved.begin() + so + b.ambient, b.x);
            so += b.ambient;
          }
        }
        (void)model_decrease;
      }
      if (accepted) {
        lambda = std::max(lambda / options.lambda_factor, 1e-20);
      } else {
        lambda *= options.lambda_factor;
        if (lambda > options.max_lambda) break;
      }
    }
    if (at_minimum) {
      sum.converged = true;
      sum.message = "predicted cost decrease below tolerance";
      break;
    }
    if (!accepted) {
      sum.converged = true;  // no decrease possible at any damping: a minimum to working precision
      sum.message = "no cost decrease at the largest damping";
      break;
    }
    ++sum.accepted;
    const double decrease = cost - new_cost;
    cost = new_cost;
    if (decrease < options.relative_tolerance * (cost + decrease) || decrease < options.absolute_tolerance) {
      sum.converged = true;
      sum.message = "cost decrease below tolerance";
      break;
    }
    if (iter + 1 == options.max_iterations) sum.message = "maximum number of iterations";
  }
  sum.final_cost = cost;
  return sum;
}


ChainSolverSummary ChainSolver::Solve(const ChainSolverOptions& options) const {
  // All stages 15-dimensional (keyframes with pose, velocity and bias) and no
  // residual taller than kFixedMaxRows: fixed-size kernels.
  bool fixed = !stage_dims_.empty();
  for (int d : stage_dims_) fixed = fixed && d == 15;
  for (const Residual& r : residuals_) fixed = fixed && r.cost->num_residuals() <= kFixedMaxRows;
  return fixed ? SolveT<15>(options) : SolveT<Eigen::Dynamic>(options);
}

}  // namespace avslam
