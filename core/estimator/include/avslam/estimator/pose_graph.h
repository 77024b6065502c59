#pragma once
/// \file
/// Pose graphs in 2-D and 3-D, their objectives, initialisation and
/// Levenberg-Marquardt optimisation on Ceres.
///
/// Objectives (docs/pose-graphs.md):
/// - g2o chi2: sum over edges of e^T Omega e with e the g2o EDGE_SE2 /
///   EDGE_SE3:QUAT error of z^-1 T_W_i^-1 T_W_j (factors/relative_pose_se*_factor.h).
/// - SE-Sync: sum over edges of kappa ||R_j - R_i R_z||_F^2 + tau ||t_j - t_i - R_i t_z||^2
///   with kappa, tau from the information as in SE-Sync's reader (Rosen et al.,
///   IJRR 2019, eq. (12) and its g2o loader): 2-D tau = 2 / tr(Omega_t^-1),
///   kappa = Omega_thth; 3-D tau = 3 / tr(Omega_t^-1), kappa = 3 / (2 tr(Omega_R^-1)).
///
/// Initialisation: the file's vertices, the odometry chain (a breadth-first
/// spanning tree of the edges from the first vertex), or chordal relaxation
/// (rotations by linear least squares on R_j = R_i R_z, projected to SO(n),
/// then translations by linear least squares; Carlone et al., "Initialization
/// techniques for 3D SLAM: a survey on rotation estimation and its use in pose
/// graph optimization", ICRA 2015; Martinec and Pajdla, CVPR 2007).

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace avslam {

/// One planar edge: z = T_i_j = (x, y, theta), information (x, y, theta).
struct PoseGraphEdge2 {
  int i = 0, j = 0;  ///< vertex indices (not file ids)
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

/// One 3-D edge: z = T_i_j, information in g2o order (x y z qx qy qz).
struct PoseGraphEdge3 {
  int i = 0, j = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
};

/// A pose graph of dimension 2 or 3. Vertices are indexed 0..N-1 in the
/// order of their file ids (ids[k] is the file id of vertex k). Poses are
/// stored as Ceres parameter blocks: 2-D (x, y, theta) = T_W_k; 3-D
/// [qx qy qz qw px py pz] = T_W_k.
struct PoseGraph {
  int dim = 0;
  std::vector<long> ids;
  std::vector<bool> has_guess;  ///< vertex had a VERTEX line
  std::vector<std::array<double, 3>> x2;
  std::vector<std::array<double, 7>> x3;
  std::vector<PoseGraphEdge2> e2;
  std::vector<PoseGraphEdge3> e3;

  int NumVertices() const { return static_cast<int>(ids.size()); }
  int NumEdges() const { return dim == 2 ? static_cast<int>(e2.size()) : static_cast<int>(e3.size()); }
  /// True if every vertex has a guess from the file.
  bool AllGuessed() const;
};

/// g2o chi2 of the current poses.
double G2oChi2(const PoseGraph& graph);
/// SE-Sync objective of the current poses (see file comment).
double SeSyncCost(const PoseGraph& graph);
/// SE-Sync's (kappa, tau) for one edge.
void SeSyncWeights(const PoseGraphEdge2& e, double* kappa, double* tau);
void SeSyncWeights(const PoseGraphEdge3& e, double* kappa, double* tau);

/// Poses by composing edges along a breadth-first spanning tree from vertex 0
/// (vertex 0 keeps its pose, identity if it has none). Throws InputError if
/// the graph is not connected.
void InitializeOdometry(PoseGraph* graph);
/// Chordal initialisation (see file comment); vertex 0 keeps its pose.
/// Throws InputError if the graph is not connected.
void InitializeChordal(PoseGraph* graph);

/// Which objective Optimize minimises.
enum class PoseGraphObjective { kG2o, kSeSync };

/// Options for OptimizePoseGraph.
struct PoseGraphOptions {
  PoseGraphObjective objective = PoseGraphObjective::kG2o;
  int max_iterations = 100;
  double function_tolerance = 1e-5;  ///< GTSAM LM relativeErrorTol default
  /// Initial LM trust region. Ceres damps with diag(J^T J) / radius, and a
  /// pose graph's J^T J is ill-conditioned (long chains bend at almost no
  /// cost), so even 1e-6 of relative damping slowed the soft modes down to
  /// linear convergence: 6-14 iterations on the 3-D benchmark files at 1e6,
  /// 3-4 at 1e10, where the step is Gauss-Newton's and LM's step rejection
  /// still guards a bad start (docs/pose-graphs.md).
  double initial_trust_region_radius = 1e10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  /// "" (none), "huber" or "cauchy", with scale robust_delta (whitened units).
  std::string robust_kernel;
  double robust_delta = 1.0;
  /// Per-edge kernel: edges with index < num_unrobust_edges get none (e.g. odometry).
  int num_unrobust_edges = 0;
  int num_threads = 1;
  /// Sparse Cholesky of SPARSE_NORMAL_CHOLESKY: "suitesparse" (CHOLMOD),
  /// "eigen" (Eigen's SimplicialLDLT) or "cxsparse"; unavailable ones fall
  /// back to Ceres' default.
  std::string sparse_library = "suitesparse";
  /// Let the sparse library choose its own fill-reducing ordering (CHOLMOD:
  /// AMD or METIS/NESDIS, whichever fills less) instead of Ceres' block AMD.
  bool use_postordering = false;
};

/// Result of OptimizePoseGraph.
struct PoseGraphResult {
  double initial_cost = 0.0;  ///< minimised objective at the start (chi2 or SE-Sync, unrobustified)
  double final_cost = 0.0;
  int iterations = 0;
  double solve_s = 0.0;  ///< wall time of ceres::Solve
  double solve_cpu_s = 0.0;  ///< process CPU time of ceres::Solve
  /// Per LM iteration (0 = start): minimised objective (2 x Ceres' cost, so
  /// chi2 for kG2o without a kernel) and process CPU seconds since the solve began.
  std::vector<std::pair<double, double>> trace;
  bool converged = false;
  std::string report;  ///< Ceres BriefReport
};

/// Levenberg-Marquardt on Ceres (SPARSE_NORMAL_CHOLESKY, SuiteSparse if
/// available), vertex 0 held fixed. Poses are updated in place.
PoseGraphResult OptimizePoseGraph(PoseGraph* graph, const PoseGraphOptions& options);

}  // namespace avslam
