#include "avslam/estimator/schur_solver.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "avslam/core/error.h"
#include "avslam/core/marginalization.h"

namespace avslam {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MapM = Eigen::Map<Eigen::MatrixXd>;
using MapCM = Eigen::Map<const Eigen::MatrixXd>;
using MapV = Eigen::Map<Eigen::VectorXd>;
using MapCV = Eigen::Map<const Eigen::VectorXd>;

}  // namespace

void SchurSolver::Clear() {
  blocks_.clear();
  index_.clear();
  residuals_.clear();
  points_.clear();
  dense_cols_ = jac_size_ = res_size_ = w_size_ = point_cols_ = h_size_ = max_cols_ = hconst_size_ = 0;
}

bool SchurSolver::FromProblem(const ceres::Problem& problem, const std::function<bool(const double*)>& eliminate) {
  Clear();
  // Blocks in the order the residuals first use them (the build order):
  // Problem::GetParameterBlocks lists them by address, which would make the
  // column order, and so the round-off, follow the heap.
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  std::vector<std::vector<int>> rblocks(ids.size());
  std::vector<double*> rb;
  for (size_t i = 0; i < ids.size(); ++i) {
    problem.GetParameterBlocksForResidualBlock(ids[i], &rb);
    for (double* x : rb) {
      auto it = index_.find(x);
      if (it == index_.end()) {
        Block b;
        b.x = x;
        b.ambient = problem.ParameterBlockSize(x);
        b.manifold = problem.GetManifold(x);
        b.tangent = b.manifold ? b.manifold->TangentSize() : b.ambient;
        b.constant = problem.IsParameterBlockConstant(x) || b.tangent == 0;
        b.point = !b.constant && b.tangent <= kMaxPointDim && eliminate && eliminate(x);
        b.offset = -1;
        for (int k = 0; k < b.ambient; ++k) {
          if (problem.GetParameterLowerBound(x, k) > -std::numeric_limits<double>::max() ||
              problem.GetParameterUpperBound(x, k) < std::numeric_limits<double>::max()) {
            Clear();
            return false;
          }
        }
        it = index_.emplace(x, static_cast<int>(blocks_.size())).first;
        blocks_.push_back(b);
      }
      rblocks[i].push_back(it->second);
    }
  }
  // A residual on two candidate points (a marginalisation prior that kept
  // some landmarks) makes them all dense: then every residual touches at
  // most one point.
  for (const std::vector<int>& bl : rblocks) {
    int n = 0;
    for (int bi : bl) n += blocks_[bi].point ? 1 : 0;
    if (n > 1)
      for (int bi : bl) blocks_[bi].point = false;
  }
  for (size_t bi = 0; bi < blocks_.size(); ++bi) {
    Block& b = blocks_[bi];
    if (b.constant) continue;
    if (b.point) {
      b.offset = static_cast<int>(points_.size());
      Point p;
      p.block = static_cast<int>(bi);
      p.dim = b.tangent;
      p.h_offset = h_size_;
      p.g_offset = point_cols_;
      h_size_ += b.tangent * b.tangent;
      point_cols_ += b.tangent;
      points_.push_back(p);
    } else {
      b.offset = dense_cols_;
      dense_cols_ += b.tangent;
    }
  }
  for (size_t i = 0; i < ids.size(); ++i) {
    Residual r;
    r.cost = problem.GetCostFunctionForResidualBlock(ids[i]);
    r.loss = problem.GetLossFunctionForResidualBlock(ids[i]);
    r.rows = r.cost->num_residuals();
    r.blocks = rblocks[i];
    r.tangent_cost = TangentRoute(
        r.cost, static_cast<int>(r.blocks.size()), [&](int k) { return !blocks_[r.blocks[k]].constant; },
        [&](int k) { return blocks_[r.blocks[k]].manifold; });
    for (int bi : r.blocks) {
      const Block& b = blocks_[bi];
      if (b.constant) continue;
      Seg sg{r.tangent_cols, b.tangent, b.point ? -1 : b.offset, -1};
      if (b.point) {
        r.point = b.offset;
        r.pcol = r.tangent_cols;
      }
      r.segs.push_back(sg);
      r.tangent_cols += b.tangent;
    }
    if (r.tangent_cols == 0) continue;  // Ceres' fixed cost: no part in the minimisation
    if (r.point >= 0) {
      Point& p = points_[r.point];
      size_t k = 0;
      for (int bi : r.blocks) {
        const Block& b = blocks_[bi];
        if (b.constant) continue;
        Seg& sg = r.segs[k++];
        if (b.point) continue;
        auto it = std::find_if(p.neighbours.begin(), p.neighbours.end(),
                               [bi](const Neighbour& n) { return n.block == bi; });
        if (it == p.neighbours.end()) {
          p.neighbours.push_back(Neighbour{bi, b.offset, b.tangent, p.rows});
          p.rows += b.tangent;
          it = p.neighbours.end() - 1;
        }
        sg.wrow = it->row;
      }
    }
    r.jac_offset = jac_size_;
    r.res_offset = res_size_;
    if (r.tangent_cost && r.tangent_cost->ConstantTangentJacobians() && !r.loss && r.rows != 2) {
      r.hconst_offset = hconst_size_;
      hconst_size_ += r.tangent_cols * r.tangent_cols;
    }
    jac_size_ += r.rows * r.tangent_cols;
    res_size_ += r.rows;
    max_cols_ = std::max(max_cols_, r.tangent_cols);
    residuals_.push_back(std::move(r));
  }
  for (Point& p : points_) {
    p.w_offset = w_size_;
    w_size_ += p.rows * p.dim;
  }
  return true;
}

int SchurSolver::NumTangentResidualBlocks() const {
  return static_cast<int>(
      std::count_if(residuals_.begin(), residuals_.end(), [](const Residual& r) { return r.tangent_cost != nullptr; }));
}

bool SchurSolver::Cost(double* cost) const {
  std::vector<const double*> params;
  std::vector<double> r;
  return CostWith(cost, &params, &r);
}

namespace {
// |r|^2 summed in order (CostWith and the solve's evaluations agree to the bit).
inline double SquaredNorm(const double* r, int n) {
  double sq = 0.0;
  for (int i = 0; i < n; ++i) sq += r[i] * r[i];
  return sq;
}
}  // namespace

bool SchurSolver::CostWith(double* cost, std::vector<const double*>* params, std::vector<double>* rbuf) const {
  double total = 0.0;
  for (const Residual& res : residuals_) {
    params->clear();
    for (int b : res.blocks) params->push_back(blocks_[b].x);
    if (static_cast<int>(rbuf->size()) < res.rows) rbuf->resize(res.rows);
    double* r = rbuf->data();
    if (!res.cost->Evaluate(params->data(), r, nullptr)) return false;
    const double sq = SquaredNorm(r, res.rows);
    if (!std::isfinite(sq)) return false;
    total += 0.5 * RobustRho(res.loss, sq);
  }
  *cost = total;
  return true;
}

namespace {

// Levenberg-Marquardt diagonal. Ceres clamps diag(J^T J) to
// [min, max] after scaling column j by s_j = 1 / (1 + |J_j|); unscaled, that
// is clamp(d s^2, min, max) / s^2.
double LmDiagonal(double d, double lo, double hi) {
  const double s = 1.0 / (1.0 + std::sqrt(d));
  return std::clamp(d * s * s, lo, hi) / (s * s);
}

inline double Dot(const double* x, const double* y, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += x[i] * y[i];
  return s;
}

// Buffers of one Solve, kept per thread so that a window solve per keyframe
// does not allocate (and page-fault) its ~0.5 MB afresh.
struct Workspace {
  std::vector<double> jac, res, jac2, res2, hconst, plus_jac, amb, Hcc, S, gc, Dc, rhs, dc, Hpp, Ainv, gp, Dp, dp, v, W, T, dl;
  std::vector<double> hl, gl, saved, initial, candidate, xn, tmp, ng, rscratch;
  std::vector<int> plus_offset;
  std::vector<const double*> params;
  std::vector<double*> jac_ptrs;
};

template <typename T>
void Fit(std::vector<T>* v, size_t n) {
  if (v->size() < n) v->resize(n);
}

}  // namespace

SchurSolverSummary SchurSolver::Solve(const SchurSolverOptions& o) const {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  thread_local Workspace w;
  SchurSolverSummary sum;
  double cost = 0.0;
  if (residuals_.empty() || (dense_cols_ == 0 && points_.empty())) {
    if (!CostWith(&cost, &w.params, &w.rscratch)) {
      sum.message = "the initial values cannot be evaluated";
      return sum;
    }
    sum.initial_cost = sum.final_cost = cost;
    sum.usable = true;
    sum.converged = true;
    sum.message = "nothing to optimise";
    return sum;
  }

  const int N = dense_cols_;
  w.plus_offset.assign(blocks_.size(), -1);
  int plus_total = 0, max_amb = 0, total_ambient = 0;
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const Block& b = blocks_[i];
    if (b.constant) continue;
    total_ambient += b.ambient;
    if (b.manifold) {
      w.plus_offset[i] = plus_total;
      plus_total += b.ambient * b.tangent;
    }
  }
  for (const Residual& r : residuals_) {
    int a = 0;
    for (int b : r.blocks) a += blocks_[b].ambient;
    max_amb = std::max(max_amb, a * r.rows);
  }
  size_t max_t = 0;
  for (const Point& p : points_) max_t = std::max(max_t, static_cast<size_t>(p.rows * p.dim));
  Fit(&w.jac, jac_size_);
  Fit(&w.res, res_size_);
  Fit(&w.jac2, jac_size_);
  Fit(&w.hconst, hconst_size_);
  Fit(&w.res2, res_size_);
  Fit(&w.plus_jac, plus_total);
  Fit(&w.amb, max_amb);
  Fit(&w.Hcc, static_cast<size_t>(N) * N);
  Fit(&w.S, static_cast<size_t>(N) * N);
  for (auto* v : {&w.gc, &w.Dc, &w.rhs, &w.dc}) Fit(v, N);
  Fit(&w.Hpp, h_size_);
  Fit(&w.Ainv, h_size_);
  for (auto* v : {&w.gp, &w.Dp, &w.dp, &w.v}) Fit(v, point_cols_);
  Fit(&w.W, w_size_);
  Fit(&w.T, max_t);
  Fit(&w.dl, max_cols_);
  Fit(&w.hl, static_cast<size_t>(max_cols_) * max_cols_);
  Fit(&w.gl, max_cols_);
  Fit(&w.saved, total_ambient);
  Fit(&w.initial, total_ambient);
  Fit(&w.candidate, total_ambient);
  double* Hcc = w.Hcc.data();
  double* S = w.S.data();
  double* gc = w.gc.data();
  double* gp = w.gp.data();
  double* W = w.W.data();

  // Residuals and tangent Jacobians at the current values, with the robust
  // correction, into (jac, res), and the cost 0.5 sum rho(|r|^2) before that
  // correction. A step's candidate is evaluated this way at once: its cost
  // decides the step, and an accepted step's Jacobians are then already
  // there (two buffers, so that a rejected candidate leaves the current
  // linearisation intact).
  double* jac_cur = w.jac.data();
  double* res_cur = w.res.data();
  double* jac_new = w.jac2.data();
  double* res_new = w.res2.data();
  // False if a residual cannot be evaluated (no cost); *jacobians_ok false if
  // only the Jacobians failed (the cost is then still computed: Ceres decides
  // a step on the cost alone, and fails only once such a step is accepted).
  auto evaluate = [&](double* jac, double* res, double* cost_out, bool* jacobians_ok) -> bool {
    *jacobians_ok = true;
    for (size_t i = 0; i < blocks_.size(); ++i) {
      const Block& b = blocks_[i];
      if (w.plus_offset[i] >= 0 && !b.manifold->PlusJacobian(b.x, w.plus_jac.data() + w.plus_offset[i]))
        *jacobians_ok = false;
    }
    double total = 0.0;
    for (const Residual& r : residuals_) {
      const int nr = r.rows, n = r.tangent_cols;
      w.params.clear();
      w.jac_ptrs.clear();
      int off = 0;
      const bool tangent = r.tangent_cost != nullptr;
      for (int bi : r.blocks) {
        const Block& b = blocks_[bi];
        w.params.push_back(b.x);
        w.jac_ptrs.push_back(b.constant ? nullptr : w.amb.data() + off);
        off += nr * (tangent ? b.tangent : b.ambient);
      }
      double* rp = res + r.res_offset;
      const bool with_jacobians = tangent ? r.tangent_cost->EvaluateTangent(w.params.data(), rp, w.jac_ptrs.data())
                                          : r.cost->Evaluate(w.params.data(), rp, w.jac_ptrs.data());
      if (!with_jacobians) {
        if (!r.cost->Evaluate(w.params.data(), rp, nullptr)) return false;
        *jacobians_ok = false;
      }
      double* Jd = jac + r.jac_offset;
      MapM J(Jd, nr, n);
      MapV rv(rp, nr);
      const double sq = SquaredNorm(rp, nr);
      if (!std::isfinite(sq)) return false;
      total += 0.5 * RobustRho(r.loss, sq);
      if (!*jacobians_ok) continue;  // the Jacobians will not be used
      size_t k = 0;
      for (size_t bk = 0; bk < r.blocks.size(); ++bk) {
        const Block& b = blocks_[r.blocks[bk]];
        if (b.constant) continue;
        const Seg& sg = r.segs[k++];
        const double* Pd = b.manifold ? w.plus_jac.data() + w.plus_offset[r.blocks[bk]] : nullptr;
        if (tangent) {
          if (nr == 2 && b.tangent == 6)
            Eigen::Map<Eigen::Matrix<double, 2, 6>>(Jd + static_cast<size_t>(sg.lcol) * 2) =
                Eigen::Map<const Eigen::Matrix<double, 2, 6, Eigen::RowMajor>>(w.jac_ptrs[bk]);
          else
            J.middleCols(sg.lcol, b.tangent) = Eigen::Map<const RowMatrix>(w.jac_ptrs[bk], nr, b.tangent);
        } else if (b.manifold && b.ambient == 7 && b.tangent == 6) {  // the pose manifold
          J.middleCols(sg.lcol, 6).noalias() =
              Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>>(w.jac_ptrs[bk], nr, 7)
                  .lazyProduct(Eigen::Map<const Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>(Pd));
        } else if (b.manifold) {
          J.middleCols(sg.lcol, b.tangent).noalias() = Eigen::Map<const RowMatrix>(w.jac_ptrs[bk], nr, b.ambient)
                                                           .lazyProduct(Eigen::Map<const RowMatrix>(Pd, b.ambient, b.tangent));
        } else {
          J.middleCols(sg.lcol, b.tangent) = Eigen::Map<const RowMatrix>(w.jac_ptrs[bk], nr, b.ambient);
        }
      }
      if (!J.allFinite()) {
        *jacobians_ok = false;
        continue;
      }
      ApplyRobustLoss(r.loss, rv, J);  // no-op without a loss
    }
    if (!std::isfinite(total)) return false;
    *cost_out = total;
    return true;
  };

  // The normal equations of the current linearisation (jac_cur, res_cur):
  // H_cc (lower triangle) and g_c; per point H_pp, g_p and W = J_c^T J_p
  // stacked over its neighbours; and the Levenberg-Marquardt diagonals.
  bool hconst_ready = false;
  auto accumulate = [&]() {
    std::fill(Hcc, Hcc + static_cast<size_t>(N) * N, 0.0);
    std::fill(gc, gc + N, 0.0);
    std::fill(w.Hpp.begin(), w.Hpp.begin() + h_size_, 0.0);
    std::fill(gp, gp + point_cols_, 0.0);
    std::fill(W, W + w_size_, 0.0);
    for (const Residual& r : residuals_) {
      const int nr = r.rows, n = r.tangent_cols;
      double* Jd = jac_cur + r.jac_offset;
      const MapM J(Jd, nr, n);
      const MapCV rv(res_cur + r.res_offset, nr);
      auto col = [&](int c) { return Jd + static_cast<size_t>(c) * nr; };
      using Stride = Eigen::OuterStride<>;
      if (nr == 2) {
        // The reprojection shape: 2 rows, pose blocks of 6 (fixed-size kernels).
        for (const Seg& a : r.segs) {
          if (a.offset < 0) continue;
          const MapCM Ja(col(a.lcol), 2, a.tangent);
          MapV(gc + a.offset, a.tangent).noalias() += Ja.transpose() * rv;
          for (const Seg& b : r.segs) {
            if (b.offset < 0 || b.offset > a.offset) continue;
            double* hb = Hcc + static_cast<size_t>(b.offset) * N + a.offset;
            if (a.tangent == 6 && b.tangent == 6) {
              Eigen::Map<Eigen::Matrix<double, 6, 6>, 0, Stride>(hb, Stride(N)).noalias() +=
                  Eigen::Map<const Eigen::Matrix<double, 2, 6>>(col(a.lcol)).transpose() *
                  Eigen::Map<const Eigen::Matrix<double, 2, 6>>(col(b.lcol));
            } else {
              Eigen::Map<Eigen::MatrixXd, 0, Stride>(hb, a.tangent, b.tangent, Stride(N)).noalias() +=
                  Ja.transpose() * MapCM(col(b.lcol), 2, b.tangent);
            }
          }
        }
      } else {
        // One product for the whole local block (IMU factors, the
        // marginalisation prior), then scattered.
        // A constant Jacobian's J^T J is formed once per solve.
        MapM H(r.hconst_offset >= 0 ? w.hconst.data() + r.hconst_offset : w.hl.data(), n, n);
        if (r.hconst_offset < 0 || !hconst_ready) H.noalias() = J.transpose() * J;
        MapV g(w.gl.data(), n);
        g.noalias() = J.transpose() * rv;
        for (const Seg& a : r.segs) {
          if (a.offset < 0) continue;
          MapV(gc + a.offset, a.tangent) += g.segment(a.lcol, a.tangent);
          for (const Seg& b : r.segs) {
            if (b.offset < 0 || b.offset > a.offset) continue;
            Eigen::Map<Eigen::MatrixXd, 0, Stride>(Hcc + static_cast<size_t>(b.offset) * N + a.offset, a.tangent,
                                                   b.tangent, Stride(N)) += H.block(a.lcol, b.lcol, a.tangent, b.tangent);
          }
        }
      }
      if (r.point >= 0) {
        const Point& p = points_[r.point];
        const int d = p.dim;
        const MapCM Jp(col(r.pcol), nr, d);
        MapV(gp + p.g_offset, d).noalias() += Jp.transpose() * rv;
        MapM(w.Hpp.data() + p.h_offset, d, d).noalias() += Jp.transpose() * Jp;
        for (const Seg& a : r.segs) {
          if (a.offset < 0) continue;
          Eigen::Map<Eigen::MatrixXd, 0, Stride>(W + p.w_offset + a.wrow, a.tangent, d, Stride(p.rows)).noalias() +=
              MapCM(col(a.lcol), nr, a.tangent).transpose() * Jp;
        }
      }
    }
    for (int i = 0; i < N; ++i)
      w.Dc[i] = LmDiagonal(Hcc[static_cast<size_t>(i) * N + i], o.min_lm_diagonal, o.max_lm_diagonal);
    for (const Point& p : points_)
      for (int i = 0; i < p.dim; ++i)
        w.Dp[p.g_offset + i] = LmDiagonal(w.Hpp[p.h_offset + i * p.dim + i], o.min_lm_diagonal, o.max_lm_diagonal);
    hconst_ready = true;
  };

  // The damped step for `radius` into dc / dp; false if a factorisation fails.
  auto step = [&](double radius) -> bool {
    std::copy(Hcc, Hcc + static_cast<size_t>(N) * N, S);
    double* rhs = w.rhs.data();
    for (int i = 0; i < N; ++i) {
      S[static_cast<size_t>(i) * N + i] += w.Dc[i] / radius;
      rhs[i] = -gc[i];
    }
    for (const Point& p : points_) {
      const int d = p.dim, m = p.rows;
      const double* Wp = W + p.w_offset;
      double* Ai = w.Ainv.data() + p.h_offset;
      double* v = w.v.data() + p.g_offset;
      if (d == 1) {
        const double a = w.Hpp[p.h_offset] + w.Dp[p.g_offset] / radius;
        if (!(a > 0.0) || !std::isfinite(a)) return false;
        Ai[0] = 1.0 / a;
        v[0] = Ai[0] * gp[p.g_offset];
        for (const Neighbour& ni : p.neighbours) {
          const double* wi = Wp + ni.row;
          for (int c = 0; c < ni.tangent; ++c) rhs[ni.offset + c] += wi[c] * v[0];
          for (const Neighbour& nj : p.neighbours) {
            if (nj.offset > ni.offset) continue;
            const double* wj = Wp + nj.row;
            for (int cj = 0; cj < nj.tangent; ++cj) {
              const double f = Ai[0] * wj[cj];
              double* scol = S + static_cast<size_t>(nj.offset + cj) * N + ni.offset;
              for (int ci = 0; ci < ni.tangent; ++ci) scol[ci] -= wi[ci] * f;
            }
          }
        }
        continue;
      }
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxPointDim, kMaxPointDim> A =
          MapCM(w.Hpp.data() + p.h_offset, d, d);
      A.diagonal() += MapCV(w.Dp.data() + p.g_offset, d) / radius;
      Eigen::LLT<decltype(A)> llt(A);
      if (llt.info() != Eigen::Success) return false;
      MapM(Ai, d, d) = llt.solve(decltype(A)::Identity(d, d));
      MapV(v, d).noalias() = MapCM(Ai, d, d) * MapCV(gp + p.g_offset, d);
      MapM T(w.T.data(), m, d);
      T.noalias() = MapCM(Wp, m, d) * MapCM(Ai, d, d);  // W A^-1
      for (const Neighbour& ni : p.neighbours) {
        for (int c = 0; c < ni.tangent; ++c)
          for (int j = 0; j < d; ++j) rhs[ni.offset + c] += Wp[static_cast<size_t>(j) * m + ni.row + c] * v[j];
        for (const Neighbour& nj : p.neighbours) {
          if (nj.offset > ni.offset) continue;
          for (int cj = 0; cj < nj.tangent; ++cj) {
            double* scol = S + static_cast<size_t>(nj.offset + cj) * N + ni.offset;
            for (int ci = 0; ci < ni.tangent; ++ci) {
              double s = 0.0;
              for (int j = 0; j < d; ++j)
                s += T(ni.row + ci, j) * Wp[static_cast<size_t>(j) * m + nj.row + cj];
              scol[ci] -= s;
            }
          }
        }
      }
    }
    if (N > 0) {
      MapM Sm(S, N, N);
      MapV dc(w.dc.data(), N);
      // Symmetric Jacobi scaling before the Cholesky factorisation.
      Eigen::VectorXd sc = Sm.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
      for (int c = 0; c < N; ++c)
        for (int r = c; r < N; ++r) S[static_cast<size_t>(c) * N + r] *= sc[r] * sc[c];
      Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(Sm);  // in place: reads the lower triangle
      if (llt.info() != Eigen::Success) return false;
      dc = sc.cwiseProduct(llt.solve(sc.cwiseProduct(MapCV(rhs, N))));
      if (!dc.allFinite()) return false;
    }
    for (const Point& p : points_) {
      const int d = p.dim, m = p.rows;
      const double* Wp = W + p.w_offset;
      double t[kMaxPointDim];
      for (int j = 0; j < d; ++j) {
        t[j] = -gp[p.g_offset + j];
        for (const Neighbour& ni : p.neighbours)
          t[j] -= Dot(Wp + static_cast<size_t>(j) * m + ni.row, w.dc.data() + ni.offset, ni.tangent);
      }
      const double* Ai = w.Ainv.data() + p.h_offset;
      for (int i = 0; i < d; ++i) {
        double s = 0.0;
        for (int j = 0; j < d; ++j) s += Ai[j * d + i] * t[j];
        if (!std::isfinite(s)) return false;
        w.dp[p.g_offset + i] = s;
      }
    }
    return true;
  };

  auto block_step = [&](const Block& b) -> const double* {
    return b.point ? w.dp.data() + points_[b.offset].g_offset : w.dc.data() + b.offset;
  };

  // Model decrease -(J d).r - |J d|^2 / 2 of the current step.
  auto model_decrease = [&]() {
    double m = 0.0;
    double* dl = w.dl.data();
    for (const Residual& r : residuals_) {
      for (const Seg& sg : r.segs) {
        const double* d = sg.offset >= 0 ? w.dc.data() + sg.offset : w.dp.data() + points_[r.point].g_offset;
        std::copy(d, d + sg.tangent, dl + sg.lcol);
      }
      const double* Jd = jac_cur + r.jac_offset;
      const double* rp = res_cur + r.res_offset;
      for (int i = 0; i < r.rows; ++i) {
        double jd = 0.0;
        for (int c = 0; c < r.tangent_cols; ++c) jd += Jd[static_cast<size_t>(c) * r.rows + i] * dl[c];
        m -= jd * (rp[i] + 0.5 * jd);
      }
    }
    return m;
  };

  auto copy_out = [&](std::vector<double>* to) {
    int so = 0;
    for (const Block& b : blocks_) {
      if (b.constant) continue;
      std::copy(b.x, b.x + b.ambient, to->begin() + so);
      so += b.ambient;
    }
  };
  auto copy_in = [&](const std::vector<double>& from) {
    int so = 0;
    for (const Block& b : blocks_) {
      if (b.constant) continue;
      std::copy(from.begin() + so, from.begin() + so + b.ambient, b.x);
      so += b.ambient;
    }
  };
  // |x - Plus(x, -g)|_inf: Ceres' gradient measure.
  auto gradient_max_norm = [&]() {
    double m = 0.0;
    for (const Block& b : blocks_) {
      if (b.constant) continue;
      const double* g = b.point ? gp + points_[b.offset].g_offset : gc + b.offset;
      w.ng.assign(g, g + b.tangent);
      for (double& v : w.ng) v = -v;
      if (b.manifold) {
        w.tmp.resize(b.ambient);
        if (!b.manifold->Plus(b.x, w.ng.data(), w.tmp.data())) return std::numeric_limits<double>::infinity();
        for (int k = 0; k < b.ambient; ++k) m = std::max(m, std::abs(b.x[k] - w.tmp[k]));
      } else {
        for (int k = 0; k < b.ambient; ++k) m = std::max(m, std::abs(w.ng[k]));
      }
    }
    return m;
  };
  auto norm_of = [total_ambient](const std::vector<double>& v) {
    double s = 0.0;
    for (int i = 0; i < total_ambient; ++i) s += v[i] * v[i];
    return std::sqrt(s);
  };

  // The starting cost, as Ceres takes it, from the evaluation with Jacobians.
  bool jacobians_ok = true;
  if (!evaluate(jac_cur, res_cur, &cost, &jacobians_ok)) {
    sum.message = "the initial values cannot be evaluated";
    return sum;
  }
  if (!jacobians_ok) {
    sum.message = "a residual or Jacobian failed to evaluate";
    return sum;
  }
  sum.initial_cost = sum.final_cost = cost;
  sum.usable = true;
  accumulate();
  copy_out(&w.saved);
  copy_out(&w.initial);
  double x_norm = norm_of(w.saved);
  if (gradient_max_norm() <= o.gradient_tolerance) {
    sum.converged = true;
    sum.message = "gradient tolerance";
    return sum;
  }
  double radius = o.initial_trust_region_radius, decrease_factor = 2.0;
  int invalid_in_a_row = 0;
  auto reject = [&] {
    radius /= decrease_factor;
    decrease_factor *= 2.0;
  };
  while (true) {
    if (sum.iterations >= o.max_iterations) {
      sum.message = "maximum number of iterations";
      break;
    }
    if (std::chrono::duration<double>(Clock::now() - t_start).count() >= o.max_time_s) {
      sum.message = "maximum solver time";
      break;
    }
    if (radius < o.min_trust_region_radius) {
      sum.converged = true;
      sum.message = "minimum trust region radius";
      break;
    }
    ++sum.iterations;
    double model = 0.0;
    bool valid = step(radius);
    if (valid) {
      model = model_decrease();
      valid = std::isfinite(model) && model > 0.0;
    }
    if (!valid) {
      if (++invalid_in_a_row >= o.max_consecutive_invalid_steps) {
        sum.message = "too many consecutive invalid steps";
        break;
      }
      reject();
      continue;
    }
    invalid_in_a_row = 0;
    // The candidate x + delta.
    bool plus_ok = true;
    for (const Block& b : blocks_) {
      if (b.constant) continue;
      const double* d = block_step(b);
      if (b.manifold) {
        w.xn.resize(b.ambient);
        if (!b.manifold->Plus(b.x, d, w.xn.data())) {
          plus_ok = false;
          break;
        }
        std::copy(w.xn.begin(), w.xn.end(), b.x);
      } else {
        for (int k = 0; k < b.ambient; ++k) b.x[k] += d[k];
      }
    }
    if (!plus_ok) {  // no candidate: an unsuccessful step
      copy_in(w.saved);
      reject();
      continue;
    }
    double new_cost = std::numeric_limits<double>::max();
    bool candidate_jacobians_ok = true;
    if (!evaluate(jac_new, res_new, &new_cost, &candidate_jacobians_ok)) new_cost = std::numeric_limits<double>::max();
    copy_out(&w.candidate);
    double step_norm = 0.0;
    for (int i = 0; i < total_ambient; ++i)
      step_norm += (w.candidate[i] - w.saved[i]) * (w.candidate[i] - w.saved[i]);
    if (std::sqrt(step_norm) <= o.parameter_tolerance * (x_norm + o.parameter_tolerance)) {
      copy_in(w.saved);
      sum.converged = true;
      sum.message = "parameter tolerance";
      --sum.iterations;  // as Ceres counts: the step that found convergence is not taken
      break;
    }
    const double change = cost - new_cost;
    if (std::abs(change) <= o.function_tolerance * cost) {
      copy_in(w.saved);
      sum.converged = true;
      sum.message = "function tolerance";
      --sum.iterations;  // as Ceres counts: the step that found convergence is not taken
      break;
    }
    const double quality = change / model;
    if (!(quality > o.min_relative_decrease)) {
      copy_in(w.saved);
      reject();
      continue;
    }
    if (!candidate_jacobians_ok) {
      // Ceres: the accepted point's Jacobians fail to evaluate -> FAILURE,
      // and the parameters are left at their initial values.
      copy_in(w.initial);
      cost = sum.initial_cost;
      sum.usable = false;
      sum.message = "a Jacobian failed to evaluate at the accepted point";
      break;
    }
    ++sum.successful;
    cost = new_cost;
    w.saved.swap(w.candidate);
    x_norm = norm_of(w.saved);
    std::swap(jac_cur, jac_new);
    std::swap(res_cur, res_new);
    accumulate();
    radius = std::min(o.max_trust_region_radius, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * quality - 1.0, 3)));
    decrease_factor = 2.0;
    if (gradient_max_norm() <= o.gradient_tolerance) {
      sum.converged = true;
      sum.message = "gradient tolerance";
      break;
    }
  }
  sum.final_cost = cost;
  return sum;
}

}  // namespace avslam
