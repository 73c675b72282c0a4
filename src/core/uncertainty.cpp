#include "beamsense/core/uncertainty.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "beamsense/core/error.hpp"
#include "beamsense/core/solve.hpp"

namespace beamsense {

namespace {

void check_channels(const Model& m, const Eigen::Ref<const Eigen::VectorXd>& ch, const char* what) {
  if (ch.size() != m.n_channels)
    throw InputError(fmt::format("{}: {} channel values given, the model has {} channels", what, ch.size(),
                                 m.n_channels));
  for (Eigen::Index c = 0; c < ch.size(); ++c)
    if (!std::isfinite(ch[c]))
      throw InputError(fmt::format("{}: channel {} ({}) is not finite", what, c,
                                   m.layout.channel_names()[static_cast<std::size_t>(c)]));
}

}  // namespace

ShapeJacobian shape_jacobian(const Model& m, const Eigen::Ref<const Eigen::VectorXd>& ch) {
  check_channels(m, ch, "shape_jacobian");
  if (m.options.kinematics != Kinematics::small_slope)
    throw InputError("shape_jacobian: the analytic Jacobian is for small-slope kinematics; use "
                     "numerical_shape_jacobian for exact kinematics");
  if (m.shear_coupled)
    throw InputError("shape_jacobian: the analytic Jacobian is for the torsion-only shear model; use "
                     "numerical_shape_jacobian for the transverse-shear model");
  const int C = m.n_channels, S = m.n_stations, P = m.n_points();
  Workspace ws(m);
  solve(m, ws, ch);  // the operating point: phi', p, kappa at every station

  // Torsion: q = A_t^+ S_t c  =>  dq/dc = A_t^+ scattered onto the shear channels.
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(m.n_torsion, C);
  for (std::size_t i = 0; i < m.shear_channel.size(); ++i)
    dq.col(m.shear_channel[i]) += m.At_pinv.col(static_cast<Eigen::Index>(i));
  const Eigen::MatrixXd dphi_st = m.n_torsion ? Eigen::MatrixXd(m.torsion_station * dq) : Eigen::MatrixXd::Zero(S, C);
  const Eigen::MatrixXd ddphi_st = m.n_torsion ? Eigen::MatrixXd(m.dtorsion_station * dq) : Eigen::MatrixXd::Zero(S, C);

  // Bending: per station e = eps - R^2 T(phi'), p = D^+ e, kappa = R_b^T (p1, p2).
  Eigen::MatrixXd dkv(S, C), dkw(S, C);
  for (int s = 0; s < S; ++s) {
    const auto& idx = m.axial_channel[static_cast<std::size_t>(s)];
    const auto ms = static_cast<Eigen::Index>(idx.size());
    const Eigen::VectorXd& r2 = m.radius2[static_cast<std::size_t>(s)];
    const double dT = m.dtheta_station[s] + ws.dphi_station[s];  // dT / dphi'
    Eigen::MatrixXd de = Eigen::MatrixXd::Zero(ms, C);
    for (Eigen::Index k = 0; k < ms; ++k) {
      de.row(k) = -r2[k] * dT * ddphi_st.row(s);
      de(k, idx[static_cast<std::size_t>(k)]) += 1.0;
    }
    const Eigen::MatrixXd dp = m.D_pinv[static_cast<std::size_t>(s)] * de;  // 3 x C
    const double b = m.theta_station[s] + ws.phi_station[s];
    const double c = std::cos(b), sn = std::sin(b);
    dkv.row(s) = c * dp.row(1) - sn * dp.row(2) - ws.kappa_w[s] * dphi_st.row(s);
    dkw.row(s) = sn * dp.row(1) + c * dp.row(2) + ws.kappa_v[s] * dphi_st.row(s);
  }

  ShapeJacobian J;
  J.v = m.n_chordwise ? Eigen::MatrixXd(m.out_v * (m.Nv_pinv * dkv)) : Eigen::MatrixXd::Zero(P, C);
  J.w = m.n_flapwise ? Eigen::MatrixXd(m.out_w * (m.Nw_pinv * dkw)) : Eigen::MatrixXd::Zero(P, C);
  J.phi = m.n_torsion ? Eigen::MatrixXd(m.out_phi * dq) : Eigen::MatrixXd::Zero(P, C);
  return J;
}

ShapeJacobian numerical_shape_jacobian(const Model& m, const Eigen::Ref<const Eigen::VectorXd>& ch,
                                       double relative_step, const ExclusionPlan* plan) {
  check_channels(m, ch, "numerical_shape_jacobian");
  const int C = m.n_channels, P = m.n_points();
  ShapeJacobian J{Eigen::MatrixXd(P, C), Eigen::MatrixXd(P, C), Eigen::MatrixXd(P, C)};
  const double scale = std::max(ch.size() ? ch.cwiseAbs().maxCoeff() : 0.0, 1e-12);
  Workspace ws(m);
  Eigen::VectorXd x = ch;
  for (int c = 0; c < C; ++c) {
    const double h = relative_step * std::max(std::abs(ch[c]), scale);
    x[c] = ch[c] + h;
    solve(m, ws, x, 0.0, plan);
    const Eigen::VectorXd vp = ws.shape.v, wp = ws.shape.w, pp = ws.shape.phi;
    x[c] = ch[c] - h;
    solve(m, ws, x, 0.0, plan);
    J.v.col(c) = (vp - ws.shape.v) / (2.0 * h);
    J.w.col(c) = (wp - ws.shape.w) / (2.0 * h);
    J.phi.col(c) = (pp - ws.shape.phi) / (2.0 * h);
    x[c] = ch[c];
  }
  return J;
}

double uniform_sigma(double amplitude) { return amplitude / std::sqrt(3.0); }

Eigen::VectorXd channel_sigma(const Eigen::Ref<const Eigen::VectorXd>& ch, double sigma, bool relative) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma))
    throw InputError(fmt::format("noise sigma must be a finite number >= 0, got {}", sigma));
  return relative ? Eigen::VectorXd(sigma * ch.cwiseAbs()) : Eigen::VectorXd::Constant(ch.size(), sigma);
}

PredictedUncertainty predict_uncertainty(const Model& m, const Eigen::Ref<const Eigen::VectorXd>& ch,
                                         const Eigen::Ref<const Eigen::VectorXd>& sigma) {
  check_channels(m, ch, "predict_uncertainty");
  if (sigma.size() != m.n_channels)
    throw InputError(fmt::format("predict_uncertainty: {} sigmas given, the model has {} channels", sigma.size(),
                                 m.n_channels));
  for (Eigen::Index c = 0; c < sigma.size(); ++c)
    if (!(sigma[c] >= 0.0) || !std::isfinite(sigma[c]))
      throw InputError(fmt::format("predict_uncertainty: sigma of channel {} must be finite and >= 0, got {}", c,
                                   sigma[c]));
  PredictedUncertainty u;
  u.xi = m.points;
  u.n_stations = m.n_stations;
  u.conditioning = m.conditioning;
  // The coupled transverse-shear passes are differentiated numerically, like exact kinematics.
  u.analytic = m.options.kinematics == Kinematics::small_slope && !m.shear_coupled;
  u.jacobian = u.analytic ? shape_jacobian(m, ch) : numerical_shape_jacobian(m, ch);
  const int P = m.n_points();
  Eigen::MatrixXd J(3 * P, m.n_channels);
  J << u.jacobian.v, u.jacobian.w, u.jacobian.phi;
  const Eigen::MatrixXd Js = J * sigma.asDiagonal();
  u.covariance = Js * Js.transpose();
  const Eigen::VectorXd sd = u.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  u.std_v = sd.segment(0, P);
  u.std_w = sd.segment(P, P);
  u.std_phi = sd.segment(2 * P, P);
  return u;
}

}  // namespace beamsense
