#include "avslam/estimator/pose_graph.h"

#include <ceres/ceres.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <chrono>
#include <ctime>
#include <cmath>
#include <deque>
#include <memory>

#include "avslam/core/ceres_log.h"
#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/core/manifold.h"
#include "avslam/core/openmp_scope.h"
#include "avslam/core/se2.h"
#include "avslam/core/time.h"
#include "avslam/factors/relative_pose_se2_factor.h"
#include "avslam/factors/relative_pose_se3_factor.h"

namespace avslam {

bool PoseGraph::AllGuessed() const {
  for (bool g : has_guess)
    if (!g) return false;
  return true;
}

namespace {

Eigen::Quaterniond Quat(const std::array<double, 7>& x) {
  return Eigen::Quaterniond(x[3], x[0], x[1], x[2]).normalized();
}
Eigen::Vector3d Trans(const std::array<double, 7>& x) { return Eigen::Vector3d(x[4], x[5], x[6]); }
void SetPose3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, std::array<double, 7>* x) {
  const Eigen::Quaterniond qn = q.normalized();
  *x = {qn.x(), qn.y(), qn.z(), qn.w(), t.x(), t.y(), t.z()};
}

void CheckDim(const PoseGraph& g) {
  AVSLAM_CHECK(g.dim == 2 || g.dim == 3) << "pose graph dimension " << g.dim;
  AVSLAM_CHECK(g.dim == 2 ? g.x2.size() == g.ids.size() : g.x3.size() == g.ids.size()) << "pose count mismatch";
}

// Adjacency over edge indices.
std::vector<std::vector<std::pair<int, int>>> Adjacency(const PoseGraph& g) {
  std::vector<std::vector<std::pair<int, int>>> adj(g.NumVertices());
  for (int k = 0; k < g.NumEdges(); ++k) {
    const int i = g.dim == 2 ? g.e2[k].i : g.e3[k].i;
    const int j = g.dim == 2 ? g.e2[k].j : g.e3[k].j;
    adj[i].push_back({j, k});
    adj[j].push_back({i, k});
  }
  return adj;
}

void CheckConnected(const PoseGraph& g) {
  const auto adj = Adjacency(g);
  std::vector<char> seen(g.NumVertices(), 0);
  std::deque<int> queue;
  if (g.NumVertices() == 0) return;
  seen[0] = 1;
  queue.push_back(0);
  int count = 1;
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (const auto& [u, k] : adj[v]) {
      (void)k;
      if (!seen[u]) {
        seen[u] = 1;
        ++count;
        queue.push_back(u);
      }
    }
  }
  if (count != g.NumVertices()) {
    long bad = 0;
    for (int v = 0; v < g.NumVertices(); ++v)
      if (!seen[v]) {
        bad = g.ids[v];
        break;
      }
    throw InputError("", 0, "edges",
                     "pose graph is not connected: " + std::to_string(g.NumVertices() - count) +
                         " vertices (e.g. id " + std::to_string(bad) + ") are not reachable from id " +
                         std::to_string(g.ids[0]));
  }
}

// Sparse linear least squares over blocks X_v (D x K) of the free vertices
// (all but vertex 0, which is given as X0): residual per edge
// r = A_i X_i + A_j X_j + c, weight W (D x D). Returns X for every vertex.
struct LinearEdge {
  int i, j;
  Eigen::MatrixXd A_i, A_j, W, c;
};

std::vector<Eigen::MatrixXd> SolveBlockLeastSquares(int n, int D, int K, const Eigen::MatrixXd& X0,
                                                    const std::vector<LinearEdge>& edges) {
  const int m = D * (n - 1);
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(edges.size() * 4 * D * D);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(m, K);
  auto add_block = [&](int vr, int vc, const Eigen::MatrixXd& B) {
    for (int r = 0; r < D; ++r)
      for (int c = 0; c < D; ++c) trip.emplace_back(D * (vr - 1) + r, D * (vc - 1) + c, B(r, c));
  };
  for (const LinearEdge& e : edges) {
    Eigen::MatrixXd c = e.c;
    if (e.i == 0) c += e.A_i * X0;
    if (e.j == 0) c += e.A_j * X0;
    const Eigen::MatrixXd WAi = e.W * e.A_i, WAj = e.W * e.A_j;
    if (e.i != 0) {
      add_block(e.i, e.i, e.A_i.transpose() * WAi);
      b.middleRows(D * (e.i - 1), D) -= WAi.transpose() * c;
    }
    if (e.j != 0) {
      add_block(e.j, e.j, e.A_j.transpose() * WAj);
      b.middleRows(D * (e.j - 1), D) -= WAj.transpose() * c;
    }
    if (e.i != 0 && e.j != 0) {
      add_block(e.i, e.j, e.A_i.transpose() * WAj);
      add_block(e.j, e.i, e.A_j.transpose() * WAi);
    }
  }
  Eigen::SparseMatrix<double> H(m, m);
  H.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
  if (solver.info() != Eigen::Success) throw NumericalError("chordal initialisation: normal equations are singular");
  const Eigen::MatrixXd X = solver.solve(b);
  std::vector<Eigen::MatrixXd> out(n);
  out[0] = X0;
  for (int v = 1; v < n; ++v) out[v] = X.middleRows(D * (v - 1), D);
  return out;
}

// Records (2 x cost, CPU seconds since `start`) after every LM iteration.
class TraceCallback final : public ceres::IterationCallback {
 public:
  TraceCallback(double start, std::vector<std::pair<double, double>>* trace) : start_(start), trace_(trace) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.step_is_successful || s.iteration == 0) trace_->emplace_back(2.0 * s.cost, ProcessCpuSeconds() - start_);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  double start_;
  std::vector<std::pair<double, double>>* trace_;
};

}  // namespace

void SeSyncWeights(const PoseGraphEdge2& e, double* kappa, double* tau) {
  const Eigen::Matrix2d It = e.information.topLeftCorner<2, 2>();
  *tau = 2.0 / It.inverse().trace();
  *kappa = e.information(2, 2);
}

void SeSyncWeights(const PoseGraphEdge3& e, double* kappa, double* tau) {
  const Eigen::Matrix3d It = e.information.topLeftCorner<3, 3>();
  const Eigen::Matrix3d Ir = e.information.bottomRightCorner<3, 3>();
  *tau = 3.0 / It.inverse().trace();
  *kappa = 3.0 / (2.0 * Ir.inverse().trace());
}

double G2oChi2(const PoseGraph& g) {
  CheckDim(g);
  double chi2 = 0.0;
  if (g.dim == 2) {
    for (const auto& e : g.e2) {
      const Eigen::Vector3d r = RelativePoseSE2Factor::Error(g.x2[e.i].data(), g.x2[e.j].data(), e.z);
      chi2 += r.dot(e.information * r);
    }
  } else {
    for (const auto& e : g.e3) {
      const Eigen::Matrix<double, 6, 1> r =
          RelativePoseSE3Factor::Error(g.x3[e.i].data(), g.x3[e.j].data(), e.q, e.t);
      chi2 += r.dot(e.information * r);
    }
  }
  return chi2;
}

double SeSyncCost(const PoseGraph& g) {
  CheckDim(g);
  double f = 0.0, kappa = 0.0, tau = 0.0;
  if (g.dim == 2) {
    for (const auto& e : g.e2) {
      SeSyncWeights(e, &kappa, &tau);
      const auto& xi = g.x2[e.i];
      const auto& xj = g.x2[e.j];
      const Eigen::Matrix2d Ri = Rot2(xi[2]);
      const Eigen::Matrix2d D = Rot2(xj[2]) - Ri * Rot2(e.z[2]);
      const Eigen::Vector2d dt = Eigen::Vector2d(xj[0] - xi[0], xj[1] - xi[1]) - Ri * e.z.head<2>();
      f += kappa * D.squaredNorm() + tau * dt.squaredNorm();
    }
  } else {
    for (const auto& e : g.e3) {
      SeSyncWeights(e, &kappa, &tau);
      const Eigen::Matrix3d Ri = Quat(g.x3[e.i]).toRotationMatrix();
      const Eigen::Matrix3d D = Quat(g.x3[e.j]).toRotationMatrix() - Ri * e.q.normalized().toRotationMatrix();
      const Eigen::Vector3d dt = Trans(g.x3[e.j]) - Trans(g.x3[e.i]) - Ri * e.t;
      f += kappa * D.squaredNorm() + tau * dt.squaredNorm();
    }
  }
  return f;
}

void InitializeOdometry(PoseGraph* graph) {
  PoseGraph& g = *graph;
  CheckDim(g);
  CheckConnected(g);
  const int n = g.NumVertices();
  if (n == 0) return;
  if (!g.has_guess[0]) {
    if (g.dim == 2) g.x2[0] = {0, 0, 0};
    else g.x3[0] = {0, 0, 0, 1, 0, 0, 0};
  }
  std::vector<char> done(n, 0);
  done[0] = 1;
  // Propagate vertex `from` to `to` through edge k.
  auto propagate = [&](int from, int to, int k) {
    if (g.dim == 2) {
      const auto& e = g.e2[k];
      const Eigen::Vector3d xf(g.x2[from][0], g.x2[from][1], g.x2[from][2]);
      const Eigen::Vector3d xt = e.i == from ? ComposeSE2(xf, e.z) : ComposeSE2(xf, InverseSE2(e.z));
      g.x2[to] = {xt[0], xt[1], xt[2]};
    } else {
      const auto& e = g.e3[k];
      const Eigen::Quaterniond qf = Quat(g.x3[from]);
      const Eigen::Vector3d tf = Trans(g.x3[from]);
      if (e.i == from) SetPose3(qf * e.q, tf + qf * e.t, &g.x3[to]);
      else SetPose3(qf * e.q.conjugate(), tf - qf * (e.q.conjugate() * e.t), &g.x3[to]);
    }
    done[to] = 1;
  };
  const auto adj = Adjacency(g);
  // 1. The odometry chain: consecutive vertices.
  for (int v = 1; v < n; ++v) {
    if (!done[v - 1]) continue;
    for (const auto& [u, k] : adj[v - 1])
      if (u == v) {
        propagate(v - 1, v, k);
        break;
      }
  }
  // 2. Breadth-first over everything else.
  std::deque<int> queue;
  for (int v = 0; v < n; ++v)
    if (done[v]) queue.push_back(v);
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (const auto& [u, k] : adj[v])
      if (!done[u]) {
        propagate(v, u, k);
        queue.push_back(u);
      }
  }
}

void InitializeChordal(PoseGraph* graph) {
  PoseGraph& g = *graph;
  CheckDim(g);
  CheckConnected(g);
  const int n = g.NumVertices();
  if (n <= 1) {
    if (n == 1 && !g.has_guess[0]) InitializeOdometry(graph);
    return;
  }
  const int D = g.dim;
  // Rotations: Y_v = R_v^T, residual Y_j - R_z^T Y_i, weight kappa.
  Eigen::MatrixXd R0;
  if (g.dim == 2) {
    R0 = g.has_guess[0] ? Eigen::MatrixXd(Rot2(g.x2[0][2])) : Eigen::MatrixXd(Eigen::Matrix2d::Identity());
  } else {
    R0 = g.has_guess[0] ? Eigen::MatrixXd(Quat(g.x3[0]).toRotationMatrix())
                        : Eigen::MatrixXd(Eigen::Matrix3d::Identity());
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(D, D);
  std::vector<LinearEdge> rot_edges;
  std::vector<Eigen::MatrixXd> Rz(g.NumEdges()), Wt(g.NumEdges()), tz(g.NumEdges());
  std::vector<std::pair<int, int>> ij(g.NumEdges());
  rot_edges.reserve(g.NumEdges());
  for (int k = 0; k < g.NumEdges(); ++k) {
    double kappa = 0.0, tau = 0.0;
    if (g.dim == 2) {
      const auto& e = g.e2[k];
      SeSyncWeights(e, &kappa, &tau);
      Rz[k] = Rot2(e.z[2]);
      tz[k] = e.z.head<2>();
      Wt[k] = e.information.topLeftCorner<2, 2>();
      ij[k] = {e.i, e.j};
    } else {
      const auto& e = g.e3[k];
      SeSyncWeights(e, &kappa, &tau);
      Rz[k] = e.q.normalized().toRotationMatrix();
      tz[k] = e.t;
      Wt[k] = e.information.topLeftCorner<3, 3>();
      ij[k] = {e.i, e.j};
    }
    if (!(kappa > 0.0) || !std::isfinite(kappa)) kappa = 1.0;
    rot_edges.push_back({ij[k].first, ij[k].second, -Rz[k].transpose(), I, kappa * I, Eigen::MatrixXd::Zero(D, D)});
  }
  const std::vector<Eigen::MatrixXd> Y = SolveBlockLeastSquares(n, D, D, R0.transpose(), rot_edges);
  std::vector<Eigen::MatrixXd> R(n);
  for (int v = 0; v < n; ++v) {
    const Eigen::MatrixXd M = Y[v].transpose();
    if (D == 2) {
      R[v] = Rot2(std::atan2(M(1, 0) - M(0, 1), M(0, 0) + M(1, 1)));
    } else {
      R[v] = ProjectToSO3(Eigen::Matrix3d(M));
    }
  }
  R[0] = R0;
  // Translations: r = t_j - t_i - R_i t_z, weight (R_i R_z) Omega_t (R_i R_z)^T.
  std::vector<LinearEdge> tr_edges;
  tr_edges.reserve(g.NumEdges());
  for (int k = 0; k < g.NumEdges(); ++k) {
    const auto [i, j] = ij[k];
    const Eigen::MatrixXd Ra = R[i] * Rz[k];
    Eigen::MatrixXd W = Ra * Wt[k] * Ra.transpose();
    W = 0.5 * (W + W.transpose());
    if (!(W.trace() > 0.0)) W = I;
    tr_edges.push_back({i, j, -I, I, W, -R[i] * tz[k]});
  }
  Eigen::VectorXd t0 = Eigen::VectorXd::Zero(D);
  if (g.has_guess[0]) {
    if (g.dim == 2) t0 << g.x2[0][0], g.x2[0][1];
    else t0 = Trans(g.x3[0]);
  }
  const std::vector<Eigen::MatrixXd> t = SolveBlockLeastSquares(n, D, 1, t0, tr_edges);
  for (int v = 0; v < n; ++v) {
    if (g.dim == 2) {
      g.x2[v] = {t[v](0, 0), t[v](1, 0), std::atan2(R[v](1, 0), R[v](0, 0))};
    } else {
      SetPose3(Eigen::Quaterniond(Eigen::Matrix3d(R[v])), Eigen::Vector3d(t[v](0, 0), t[v](1, 0), t[v](2, 0)),
               &g.x3[v]);
    }
  }
}

PoseGraphResult OptimizePoseGraph(PoseGraph* graph, const PoseGraphOptions& options) {
  PoseGraph& g = *graph;
  CheckDim(g);
  PoseGraphResult result;
  const bool sesync = options.objective == PoseGraphObjective::kSeSync;
  result.initial_cost = sesync ? SeSyncCost(g) : G2oChi2(g);
  if (g.NumVertices() <= 1 || g.NumEdges() == 0) {
    result.final_cost = result.initial_cost;
    result.converged = true;
    return result;
  }
  RouteCeresLogging();  // Ceres' glog output into our log sink, never stderr
  static PoseManifold pose_manifold;
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.enable_fast_removal = false;
  ceres::Problem problem(problem_options);
  auto loss_for = [&](int k) -> ceres::LossFunction* {
    if (k < options.num_unrobust_edges || options.robust_kernel.empty()) return nullptr;
    if (options.robust_kernel == "huber") return new ceres::HuberLoss(options.robust_delta);
    if (options.robust_kernel == "cauchy") return new ceres::CauchyLoss(options.robust_delta);
    throw ConfigError("pose_graph.robust_kernel = " + options.robust_kernel + "; must be '', huber or cauchy");
  };
  double kappa = 0.0, tau = 0.0;
  if (g.dim == 2) {
    for (int k = 0; k < g.NumEdges(); ++k) {
      const auto& e = g.e2[k];
      ceres::CostFunction* cost = nullptr;
      if (sesync) {
        SeSyncWeights(e, &kappa, &tau);
        cost = ChordalRelativePoseSE2Factor::Create(e.z, kappa, tau);
      } else {
        cost = new RelativePoseSE2Factor(e.z, e.information);
      }
      problem.AddResidualBlock(cost, loss_for(k), g.x2[e.i].data(), g.x2[e.j].data());
    }
    if (problem.HasParameterBlock(g.x2[0].data())) problem.SetParameterBlockConstant(g.x2[0].data());
  } else {
    for (int k = 0; k < g.NumEdges(); ++k) {
      const auto& e = g.e3[k];
      ceres::CostFunction* cost = nullptr;
      if (sesync) {
        SeSyncWeights(e, &kappa, &tau);
        cost = ChordalRelativePoseSE3Factor::Create(e.q, e.t, kappa, tau);
      } else {
        cost = new RelativePoseSE3Factor(e.q, e.t, e.information);
      }
      problem.AddResidualBlock(cost, loss_for(k), g.x3[e.i].data(), g.x3[e.j].data());
    }
    for (auto& x : g.x3)
      if (problem.HasParameterBlock(x.data())) problem.SetManifold(x.data(), &pose_manifold);
    if (problem.HasParameterBlock(g.x3[0].data())) problem.SetParameterBlockConstant(g.x3[0].data());
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  ceres::SparseLinearAlgebraLibraryType lib = ceres::SUITE_SPARSE;
  if (options.sparse_library == "eigen") lib = ceres::EIGEN_SPARSE;
  else if (options.sparse_library == "cxsparse") lib = ceres::CX_SPARSE;
  else if (options.sparse_library != "suitesparse")
    throw ConfigError("pose_graph.sparse_library = " + options.sparse_library +
                      "; must be suitesparse, eigen or cxsparse");
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(lib)) so.sparse_linear_algebra_library_type = lib;
  so.use_postordering = options.use_postordering;
  so.num_threads = options.num_threads;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.initial_trust_region_radius = options.initial_trust_region_radius;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.logging_type = ceres::SILENT;

  ceres::Solver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = ProcessCpuSeconds();
  TraceCallback trace(c0, &result.trace);
  so.callbacks.push_back(&trace);
  SolveCeres(so, &problem, &summary);
  result.solve_cpu_s = ProcessCpuSeconds() - c0;
  result.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Re-normalise quaternions (the manifold keeps them unit up to rounding).
  if (g.dim == 3)
    for (auto& x : g.x3) SetPose3(Quat(x), Trans(x), &x);
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.report = summary.FullReport();
  result.final_cost = sesync ? SeSyncCost(g) : G2oChi2(g);
  return result;
}

}  // namespace avslam
