#include "avslam/estimator/divergence_monitor.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

namespace avslam {
namespace {

std::string Sci(double v) {
  std::ostringstream s;
  s.precision(3);
  s << std::scientific << v;
  return s.str();
}

// "" or why the matrix is not square, finite and symmetric.
std::string CheckShape(const Eigen::MatrixXd& M, double rel_tol) {
  if (M.rows() != M.cols()) return "not square (" + std::to_string(M.rows()) + "x" + std::to_string(M.cols()) + ")";
  if (!M.allFinite()) return "non-finite entries";
  const double scale = M.cwiseAbs().maxCoeff();
  const double asym = (M - M.transpose()).cwiseAbs().maxCoeff();
  if (asym > rel_tol * scale) return "not symmetric (max |M - M^T| " + Sci(asym) + ", max |M| " + Sci(scale) + ")";
  return "";
}

}  // namespace

std::string CheckInformationMatrix(const Eigen::MatrixXd& H, double rel_tol) {
  if (H.size() == 0) return "";
  std::string why = CheckShape(H, rel_tol);
  if (!why.empty()) return "information matrix " + why;
  const Eigen::MatrixXd Hs = 0.5 * (H + H.transpose());
  // Fast path: a Cholesky factorisation of Hs + s I with s = rel_tol *
  // max |H_ii| <= rel_tol * max |eigenvalue| succeeds only if the smallest
  // eigenvalue is > -s, which passes the test below; a failure (or a zero
  // diagonal) leaves the decision to the eigenvalues.
  const double s = rel_tol * Hs.diagonal().cwiseAbs().maxCoeff();
  if (s > 0.0) {
    Eigen::MatrixXd shifted = Hs;
    shifted.diagonal().array() += s;
    if (Eigen::LLT<Eigen::MatrixXd>(shifted).info() == Eigen::Success) return "";
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hs, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) return "information matrix: eigen-decomposition failed";
  const double lo = es.eigenvalues().minCoeff();
  const double hi = es.eigenvalues().cwiseAbs().maxCoeff();
  if (lo < -rel_tol * hi)
    return "information matrix not positive semi-definite (min eigenvalue " + Sci(lo) + ", max |eigenvalue| " +
           Sci(hi) + ")";
  return "";
}

std::string CheckCovarianceMatrix(const Eigen::MatrixXd& C, double rel_tol) {
  if (C.size() == 0) return "covariance is empty";
  std::string why = CheckShape(C, rel_tol);
  if (!why.empty()) return "covariance " + why;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (C + C.transpose()), Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) return "covariance: eigen-decomposition failed";
  const double lo = es.eigenvalues().minCoeff();
  const double hi = es.eigenvalues().maxCoeff();
  if (!(hi > 0.0) || !(lo > rel_tol * hi))
    return "covariance not positive definite (min eigenvalue " + Sci(lo) + ", max " + Sci(hi) + ")";
  return "";
}

}  // namespace avslam
