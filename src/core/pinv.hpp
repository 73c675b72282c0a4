#pragma once
// Private to layer core: the SVD pseudo-inverse shared by build_model and the exclusion plans.
#include <limits>

#include <Eigen/Core>
#include <Eigen/SVD>

namespace beamsense::detail {

/// Pseudo-inverse through the SVD: singular values below tol * largest are dropped
/// (minimum-norm least squares). Returns rank and condition number of what is kept.
struct Pinv {
  Eigen::MatrixXd matrix;
  int rank = 0;
  double condition = 0.0;
};

inline Pinv pseudo_inverse(const Eigen::MatrixXd& a, double tol) {
  Pinv p;
  p.matrix = Eigen::MatrixXd::Zero(a.cols(), a.rows());
  if (a.size() == 0) return p;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double smax = s.size() ? s[0] : 0.0;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
  double smin = smax;
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (smax > 0.0 && s[i] > tol * smax) {
      inv[i] = 1.0 / s[i];
      smin = s[i];
      ++p.rank;
    }
  }
  const Eigen::Index k = s.size();
  p.matrix = svd.matrixV().leftCols(k) * inv.asDiagonal() * svd.matrixU().leftCols(k).transpose();
  p.condition = p.rank > 0 ? smax / smin : std::numeric_limits<double>::infinity();
  return p;
}

}  // namespace beamsense::detail
