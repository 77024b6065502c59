#include "avslam/core/marginalization.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "avslam/core/error.h"
#include "avslam/core/tangent_cost_function.h"

namespace avslam {

int LinearizedPrior::TangentDim() const {
  int n = 0;
  for (int t : tangent_sizes) n += t;
  return n;
}

int LinearizedPrior::TangentOffset(int i) const {
  int n = 0;
  for (int k = 0; k < i; ++k) n += tangent_sizes[k];
  return n;
}

int LinearizedPrior::IndexOf(const double* block) const {
  for (size_t i = 0; i < blocks.size(); ++i)
    if (blocks[i] == block) return static_cast<int>(i);
  return -1;
}

Eigen::MatrixXd PseudoInverseSymmetric(const Eigen::MatrixXd& A, double rel_threshold) {
  if (A.size() == 0) return A;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
  const Eigen::VectorXd& s = es.eigenvalues();
  const double smax = std::max(s.maxCoeff(), 0.0);
  const double eps = std::max(rel_threshold * smax, 1e-300);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
  for (int i = 0; i < s.size(); ++i)
    if (s[i] > eps) inv[i] = 1.0 / s[i];
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

namespace {
// A Cholesky factorisation that succeeded with its smallest pivot of L above
// eigen_threshold^(1/4) times the largest (on a Jacobi-scaled matrix).
bool WellConditioned(const Eigen::LLT<Eigen::MatrixXd>& llt, double eigen_threshold) {
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd piv = llt.matrixLLT().diagonal();
  return piv.minCoeff() > std::sqrt(std::sqrt(eigen_threshold)) * piv.maxCoeff();
}
}  // namespace

void Marginalizer::SetManifold(double* block, const ceres::Manifold* manifold) {
  BlockInfo& b = info_[block];
  b.manifold = manifold;
  if (manifold) b.ambient = manifold->AmbientSize();
  b.declared = manifold != nullptr;
}

void Marginalizer::AddResidualBlock(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                                    const std::vector<double*>& blocks) {
  AVSLAM_CHECK(cost != nullptr);
  AVSLAM_CHECK(cost->parameter_block_sizes().size() == blocks.size())
      << "cost function has " << cost->parameter_block_sizes().size() << " blocks, " << blocks.size()
      << " given";
  for (size_t i = 0; i < blocks.size(); ++i) {
    auto it = info_.find(blocks[i]);
    const bool is_new = it == info_.end();
    BlockInfo& b = info_[blocks[i]];
    if (is_new || !b.declared) b.ambient = cost->parameter_block_sizes()[i];
    AVSLAM_CHECK(b.ambient == cost->parameter_block_sizes()[i]) << "block size mismatch";
    if (ordered_.insert(blocks[i]).second) order_.push_back(blocks[i]);
  }
  residuals_.push_back({cost, loss, blocks});
}

void Marginalizer::MarkMarginalized(double* block) { marginalized_.insert(block); }

void Marginalizer::AddFromProblem(const ceres::Problem& problem, const std::vector<double*>& marginalize) {
  std::set<const double*> marg;
  for (double* m : marginalize) {
    if (!problem.HasParameterBlock(m)) continue;
    MarkMarginalized(m);
    marg.insert(m);
  }
  if (marg.empty()) return;
  // One pass over the residual blocks, in the problem's order: without
  // Problem::Options::enable_fast_removal, GetResidualBlocksForParameterBlock
  // scans every residual block on each call (Ceres 2.1, problem.h), which
  // for a window's ~200 marginalised blocks was most of the marginalisation.
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  std::vector<double*> blocks;
  for (ceres::ResidualBlockId id : ids) {
    problem.GetParameterBlocksForResidualBlock(id, &blocks);
    if (std::none_of(blocks.begin(), blocks.end(), [&marg](const double* b) { return marg.count(b) > 0; })) continue;
    for (double* b : blocks) {
      if (info_.count(b) == 0) {
        BlockInfo bi;
        bi.manifold = problem.GetManifold(b);
        bi.ambient = problem.ParameterBlockSize(b);
        bi.declared = true;
        bi.constant = problem.IsParameterBlockConstant(b);
        info_[b] = bi;
      }
    }
    AddResidualBlock(problem.GetCostFunctionForResidualBlock(id), problem.GetLossFunctionForResidualBlock(id), blocks);
  }
}

double RobustRho(const ceres::LossFunction* loss, double sq) {
  if (!loss) return sq;
  double rho[3];
  loss->Evaluate(sq, rho);
  return rho[0];
}

void ApplyRobustLoss(const ceres::LossFunction* loss, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> J) {
  if (!loss) return;
  const double sq = r.squaredNorm();
  double rho[3];
  loss->Evaluate(sq, rho);
  const double sqrt_rho1 = std::sqrt(std::max(rho[1], 0.0));
  double residual_scaling, alpha_sq_norm;
  if (sq == 0.0 || rho[2] <= 0.0) {
    residual_scaling = sqrt_rho1;
    alpha_sq_norm = 0.0;
  } else {
    const double D = 1.0 + 2.0 * sq * rho[2] / rho[1];
    const double alpha = 1.0 - std::sqrt(D);
    residual_scaling = sqrt_rho1 / (1.0 - alpha);
    alpha_sq_norm = alpha / sq;
  }
  if (alpha_sq_norm != 0.0) {
    const Eigen::RowVectorXd rtJ = r.transpose() * J;
    J = sqrt_rho1 * (J - alpha_sq_norm * r * rtJ);
  } else {
    J *= sqrt_rho1;
  }
  r *= residual_scaling;
}

bool Marginalizer::Marginalize(LinearizedPrior* prior, std::string* error) const {
  AVSLAM_CHECK(prior != nullptr);
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  // Column layout: marginalised blocks first, then kept, each in first-seen order.
  std::vector<double*> cols;
  for (double* b : order_)
    if (marginalized_.count(b)) cols.push_back(b);
  const size_t n_marg_blocks = cols.size();
  for (double* b : order_)
    if (!marginalized_.count(b)) cols.push_back(b);
  std::map<double*, int> offset;
  std::map<double*, int> tsize;
  int n = 0, m = 0;
  for (size_t i = 0; i < cols.size(); ++i) {
    const BlockInfo& bi = info_.at(cols[i]);
    const int t = bi.manifold ? bi.manifold->TangentSize() : bi.ambient;
    offset[cols[i]] = n;
    tsize[cols[i]] = t;
    n += t;
    if (i < n_marg_blocks) m = n;
  }
  skipped_ = 0;
  // H lives in a per-thread buffer: at a window's size (n ~ 130, 135 KB) a
  // fresh matrix per marginalisation comes from mmap and is page-faulted in
  // on every call.
  thread_local std::vector<double> h_buffer;
  if (h_buffer.size() < static_cast<size_t>(n) * n) h_buffer.resize(static_cast<size_t>(n) * n);
  Eigen::Map<Eigen::MatrixXd> H(h_buffer.data(), n, n);
  H.setZero();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);

  // Buffers reused across residual blocks (a window marginalises a few
  // hundred).
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<double> amb;
  std::vector<double*> jac_ptrs;
  std::vector<int> col_off, col_t;
  Eigen::VectorXd r;
  Eigen::MatrixXd J, Hl;
  RowMatrix P;
  for (const Residual& res : residuals_) {
    const int nr = res.cost->num_residuals();
    const auto& sizes = res.cost->parameter_block_sizes();
    col_off.clear();
    col_t.clear();
    int n_local = 0;
    for (double* b : res.blocks) {
      col_off.push_back(offset[b]);
      col_t.push_back(tsize[b]);
      n_local += col_t.back();
    }
    // Tangent Jacobians straight from the factor where it gives them
    // (TangentCostFunction), else ambient ones mapped through PlusJacobian.
    const TangentCostFunction* tangent_cost = TangentRoute(
        res.cost, static_cast<int>(res.blocks.size()), [&](int k) { return !info_.at(res.blocks[k]).constant; },
        [&](int k) { return info_.at(res.blocks[k]).manifold; });
    size_t total = 0;
    for (size_t k = 0; k < sizes.size(); ++k) total += static_cast<size_t>(nr) * sizes[k];
    if (amb.size() < total) amb.resize(total);
    jac_ptrs.resize(sizes.size());
    total = 0;
    for (size_t k = 0; k < sizes.size(); ++k) {
      const bool skip = tangent_cost && info_.at(res.blocks[k]).constant;
      jac_ptrs[k] = skip ? nullptr : amb.data() + total;
      total += static_cast<size_t>(nr) * (tangent_cost ? col_t[k] : sizes[k]);
    }
    r.resize(nr);
    const bool evaluated = tangent_cost ? tangent_cost->EvaluateTangent(res.blocks.data(), r.data(), jac_ptrs.data())
                                        : res.cost->Evaluate(res.blocks.data(), r.data(), jac_ptrs.data());
    if (!evaluated || !r.allFinite()) {
      if (options_.skip_failed_residuals) {
        ++skipped_;
        continue;
      }
      return fail("a residual block failed to evaluate or is not finite");
    }
    // Stack the tangent Jacobian [nr x n_local].
    J.resize(nr, n_local);
    int c = 0;
    for (size_t k = 0; k < sizes.size(); ++k) {
      double* b = res.blocks[k];
      const BlockInfo& bi = info_.at(b);
      const int t = col_t[k];
      if (bi.constant) {
        J.middleCols(c, t).setZero();
      } else if (tangent_cost) {
        J.middleCols(c, t) = Eigen::Map<const RowMatrix>(jac_ptrs[k], nr, t);
      } else if (bi.manifold) {
        P.resize(bi.ambient, t);
        if (!bi.manifold->PlusJacobian(b, P.data())) return fail("PlusJacobian failed");
        J.middleCols(c, t).noalias() = Eigen::Map<const RowMatrix>(jac_ptrs[k], nr, sizes[k]) * P;
      } else {
        J.middleCols(c, t) = Eigen::Map<const RowMatrix>(jac_ptrs[k], nr, sizes[k]);
      }
      c += t;
    }
    if (!J.allFinite()) {
      if (options_.skip_failed_residuals) {
        ++skipped_;
        continue;
      }
      return fail("a residual block produced a non-finite Jacobian");
    }
    ApplyRobustLoss(res.loss, r, J);
    // One product for the local block, then scattered (short residuals, such
    // as reprojections, by the coefficient-based product: no GEMM set-up).
    if (nr <= 8)
      Hl.noalias() = J.transpose().lazyProduct(J);
    else
      Hl.noalias() = J.transpose() * J;
    int ci = 0;
    for (size_t a = 0; a < res.blocks.size(); ++a) {
      const int ta = col_t[a], oa = col_off[a];
      int cj = 0;
      for (size_t bb = 0; bb < res.blocks.size(); ++bb) {
        const int tb = col_t[bb];
        H.block(oa, col_off[bb], ta, tb) += Hl.block(ci, cj, ta, tb);
        cj += tb;
      }
      g.segment(oa, ta).noalias() += J.middleCols(ci, ta).transpose() * r;
      ci += ta;
    }
  }

  const int k = n - m;
  // Jacobi scaling: the blocks mix units (bias random walks reach 1e10 in
  // information, positions 1e2), so the Schur complement and the eigen
  // decompositions are done on D H D with D = diag(H)^-1/2, where the
  // cancellation in H_kk - H_km H_mm^+ H_mk stays at the level of machine
  // precision of the scaled (order-one) entries.
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d[i] = H(i, i) > 0.0 ? 1.0 / std::sqrt(H(i, i)) : 1.0;
  H = d.asDiagonal() * H * d.asDiagonal();  // coefficient-wise: in place
  const auto& Hsc = H;
  const Eigen::VectorXd gsc = d.asDiagonal() * g;
  // H_mm^+: a Cholesky factorisation when H_mm is well conditioned (the
  // usual case: the marginalised keyframe is anchored by its IMU factor and
  // priors), the eigen-decomposition pseudo-inverse otherwise. The test is
  // on the scaled matrix (unit diagonal): smallest pivot ratio above
  // sqrt(eigen_threshold) keeps the two answers identical to rounding.
  const auto Hkm = Hsc.bottomLeftCorner(k, m);
  Eigen::MatrixXd Hs_sc;
  Eigen::VectorXd gs_sc;
  Eigen::LLT<Eigen::MatrixXd> llt(Hsc.topLeftCorner(m, m));
  if (m > 0 && WellConditioned(llt, options_.eigen_threshold)) {
    Hs_sc = Hsc.bottomRightCorner(k, k);
    gs_sc = gsc.tail(k);
    // Nothing kept (k = 0): an empty prior. Eigen's triangular solve with an
    // empty right-hand side binds a reference to its null data (UBSan).
    if (k > 0) {
      const Eigen::MatrixXd X = llt.matrixL().solve(Hkm.transpose());  // L^-1 H_mk
      Hs_sc.selfadjointView<Eigen::Lower>().rankUpdate(X.transpose(), -1.0);
      Hs_sc.triangularView<Eigen::StrictlyUpper>() = Hs_sc.transpose();
      gs_sc -= X.transpose() * llt.matrixL().solve(gsc.head(m));
    }
  } else {
    const Eigen::MatrixXd Hmm_inv = PseudoInverseSymmetric(Hsc.topLeftCorner(m, m), options_.eigen_threshold);
    Hs_sc = Hsc.bottomRightCorner(k, k) - Hkm * Hmm_inv * Hkm.transpose();
    gs_sc = gsc.tail(k) - Hkm * (Hmm_inv * gsc.head(m));
  }
  Hs_sc = (0.5 * (Hs_sc + Hs_sc.transpose())).eval();  // .eval(): the transpose aliases
  if (!Hs_sc.allFinite() || !gs_sc.allFinite()) return fail("Schur complement is not finite");
  const Eigen::VectorXd dk_inv = d.tail(k).cwiseInverse();
  const Eigen::MatrixXd Hs = dk_inv.asDiagonal() * Hs_sc * dk_inv.asDiagonal();
  const Eigen::VectorXd gs = dk_inv.asDiagonal() * gs_sc;

  *prior = LinearizedPrior();
  for (size_t i = n_marg_blocks; i < cols.size(); ++i) {
    const BlockInfo& bi = info_.at(cols[i]);
    prior->blocks.push_back(cols[i]);
    prior->ambient_sizes.push_back(bi.ambient);
    prior->tangent_sizes.push_back(tsize[cols[i]]);
    prior->manifolds.push_back(bi.manifold);
    prior->linearization_points.emplace_back(cols[i], cols[i] + bi.ambient);
  }
  prior->information = Hs;
  prior->gradient = gs;
  if (k == 0) {
    prior->sqrt_information.resize(0, 0);
    prior->residual0.resize(0);
    return true;
  }
  // The square root of the (scaled) prior. When it is well conditioned, by
  // Cholesky, Hs_sc = L L^T: sqrt_information = L^T D^-1 and residual0 =
  // L^-1 gs_sc, so that J^T J = Hs and J^T r0 = gs, the same quadratic as the
  // eigen form below (the two square roots differ by an orthogonal factor).
  // The test is H_mm's above, on the pivots; pivots are not eigenvalues (a
  // matrix can have good pivots and a tiny eigenvalue, which the eigen form
  // would drop and this one keeps), so it is a heuristic for "nothing below
  // the threshold". Otherwise the eigen decomposition, keeping the
  // eigenvalues above the threshold.
  Eigen::LLT<Eigen::MatrixXd> llt_s(Hs_sc);
  if (WellConditioned(llt_s, options_.eigen_threshold)) {
    prior->sqrt_information = Eigen::MatrixXd(llt_s.matrixU()) * dk_inv.asDiagonal();
    prior->residual0 = llt_s.matrixL().solve(gs_sc);
    if (prior->sqrt_information.allFinite() && prior->residual0.allFinite()) return true;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hs_sc);
  const Eigen::VectorXd& s = es.eigenvalues();
  const double eps = std::max(options_.eigen_threshold * std::max(s.maxCoeff(), 0.0), 1e-300);
  std::vector<int> keep;
  for (int i = 0; i < s.size(); ++i)
    if (s[i] > eps) keep.push_back(i);
  const int rank = static_cast<int>(keep.size());
  prior->sqrt_information.resize(rank, k);
  prior->residual0.resize(rank);
  for (int j = 0; j < rank; ++j) {
    const double sj = s[keep[j]];
    const Eigen::VectorXd vj = es.eigenvectors().col(keep[j]);
    prior->sqrt_information.row(j) = std::sqrt(sj) * (vj.cwiseProduct(dk_inv)).transpose();
    prior->residual0[j] = vj.dot(gs_sc) / std::sqrt(sj);
  }
  return true;
}

}  // namespace avslam
