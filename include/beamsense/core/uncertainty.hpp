#pragma once
/// @file uncertainty.hpp
/// Predicted uncertainty of the reconstructed shape, from the model alone: the covariance of
/// v, w, phi at every model point for independent per-channel noise, propagated through the
/// pseudo-inverses to first order (the Jacobian d shape / d channels at the frame's
/// operating point), and the condition numbers of the torsion and bending problems.
///
/// Jacobian (small-slope kinematics, docs/studies.md derives it): torsion q = A_t^+ gamma,
/// phi = out_phi q; per station e = eps - R^2 T(phi'), T = theta' phi' + phi'^2/2,
/// p = D_s^+ e, kappa = R_b^T (p_1, p_2) with b = theta + phi, r = N^+ kappa, v = out_v r_v.
/// The dependence of T on phi' and of R_b on phi (both linear in q) enters to first order:
///   d kappa_v = c dp1 - s dp2 - kappa_w dphi,   d kappa_w = s dp1 + c dp2 + kappa_v dphi,
///   d e_k = d eps_k - R_k^2 (theta' + phi') d phi'.
/// Exact kinematics integrates the curvatures nonlinearly, and the transverse-shear model couples
/// torsion and bending through fixed-point passes: their Jacobian is taken by central differences
/// of solve() instead (`analytic` is false in the result).
#include <vector>

#include <Eigen/Core>

#include "beamsense/core/model.hpp"

namespace beamsense {

/// d shape / d channels at the model's points: (points x channels) for v, w, phi.
struct ShapeJacobian {
  Eigen::MatrixXd v, w, phi;
};

/// Analytic first-order Jacobian of solve() at the operating point `channels`
/// (small-slope kinematics, torsion-only shear model). @throws InputError for a wrong size,
/// non-finite channels, an exact-kinematics model or a model with Model::shear_coupled
ShapeJacobian shape_jacobian(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& channels);

/// Central finite differences of solve(): step h_k = relative_step * max(|c_k|, max_j |c_j|, 1e-12).
/// With `plan`, of the solve without its channels (their columns are zero).
/// @throws InputError for a wrong size or non-finite channels
ShapeJacobian numerical_shape_jacobian(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& channels,
                                       double relative_step = 1e-6, const ExclusionPlan* plan = nullptr);

/// Standard deviation of a uniform distribution on +-amplitude: amplitude / sqrt(3).
double uniform_sigma(double amplitude);

/// Per-channel noise sigma: `sigma` absolute (strain), or relative to the reading
/// (sigma * |channel|; eq. 5.1's uniform +-a is relative with sigma = uniform_sigma(a)).
Eigen::VectorXd channel_sigma(const Eigen::Ref<const Eigen::VectorXd>& channels, double sigma, bool relative);

struct PredictedUncertainty {
  std::vector<double> xi;  ///< the model's points [m]
  int n_stations = 0;
  Eigen::VectorXd std_v, std_w, std_phi;  ///< [m], [m], [rad]
  /// Covariance of (v at every point, then w, then phi): (3 points x 3 points).
  Eigen::MatrixXd covariance;
  ShapeJacobian jacobian;
  bool analytic = true;  ///< false: finite-difference Jacobian (exact kinematics)
  Conditioning conditioning;
};

/// Covariance J diag(sigma^2) J^T at the operating point `channels`.
/// @throws InputError if sizes differ, a sigma is negative or a value is not finite
PredictedUncertainty predict_uncertainty(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& channels,
                                         const Eigen::Ref<const Eigen::VectorXd>& sigma);

}  // namespace beamsense
