#include "beamsense/core/exclusion.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "beamsense/core/error.hpp"
#include "pinv.hpp"

namespace beamsense {

namespace {

using detail::pseudo_inverse;

/// Pseudo-inverse of the first k columns of `a` for the largest k whose columns are
/// independent (the lowest modes: a smooth load lives mostly in them), padded with zero rows
/// to a.cols(). With `keep_all` (the model allows underdetermined problems), all columns and
/// the minimum-norm answer. Returns k.
int fallback_pinv(const Eigen::MatrixXd& a, double tol, bool keep_all, Eigen::MatrixXd& out) {
  const auto n = a.cols();
  out = Eigen::MatrixXd::Zero(n, a.rows());
  if (n == 0) return 0;
  if (keep_all) {
    out = pseudo_inverse(a, tol).matrix;
    return static_cast<int>(n);
  }
  for (Eigen::Index k = n; k > 0; --k) {
    detail::Pinv p = pseudo_inverse(a.leftCols(k), tol);
    if (p.rank == k) {
      out.topRows(k) = p.matrix;
      return static_cast<int>(k);
    }
  }
  return 0;
}

}  // namespace

ExclusionPlan make_exclusion_plan(const Model& m, std::vector<int> excluded) {
  for (int c : excluded)
    if (c < 0 || c >= m.n_channels)
      throw InputError(fmt::format("channel index {} is outside the model's {} channels", c, m.n_channels));
  std::sort(excluded.begin(), excluded.end());
  excluded.erase(std::unique(excluded.begin(), excluded.end()), excluded.end());
  std::vector<char> out(static_cast<std::size_t>(m.n_channels), 0);
  for (int c : excluded) out[static_cast<std::size_t>(c)] = 1;

  ExclusionPlan p;
  p.excluded = excluded;
  const double tol = m.options.rank_tolerance;
  const bool keep_all = m.options.allow_underdetermined;
  const int S = m.n_stations;
  std::vector<std::string> notes;

  // Torsion: the rows of left-out shear channels are zeroed (zero columns in the pinv).
  const auto rows_t = static_cast<Eigen::Index>(m.shear_channel.size());
  p.shear_weight = Eigen::VectorXd::Ones(rows_t);
  Eigen::MatrixXd At = m.At;
  for (Eigen::Index i = 0; i < rows_t; ++i)
    if (out[static_cast<std::size_t>(m.shear_channel[static_cast<std::size_t>(i)])]) {
      p.shear_weight[i] = 0.0;
      At.row(i).setZero();
    }
  p.torsion_modes = fallback_pinv(At, tol, keep_all, p.At_pinv);
  if (p.torsion_modes < m.n_torsion)
    notes.push_back(fmt::format("torsion keeps {} of {} modes", p.torsion_modes, m.n_torsion));

  // Stations: a station needs 3 usable, non-collinear axial sensors.
  p.D_pinv.resize(static_cast<std::size_t>(S));
  p.axial_weight.resize(static_cast<std::size_t>(S));
  p.station_weight = Eigen::VectorXd::Ones(S);
  const bool bending = m.n_chordwise + m.n_flapwise > 0;
  for (int s = 0; s < S; ++s) {
    const auto& idx = m.axial_channel[static_cast<std::size_t>(s)];
    const auto ms = static_cast<Eigen::Index>(idx.size());
    Eigen::VectorXd w = Eigen::VectorXd::Ones(ms);
    Eigen::MatrixXd D = m.D[static_cast<std::size_t>(s)];
    for (Eigen::Index k = 0; k < ms; ++k)
      if (out[static_cast<std::size_t>(idx[static_cast<std::size_t>(k)])]) {
        w[k] = 0.0;
        D.row(k).setZero();
      }
    detail::Pinv pi = pseudo_inverse(D, tol);
    if (w.sum() == static_cast<double>(ms)) {
      p.D_pinv[static_cast<std::size_t>(s)] = m.D_pinv[static_cast<std::size_t>(s)];
    } else if (pi.rank == 3 || (keep_all && pi.rank > 0)) {
      p.D_pinv[static_cast<std::size_t>(s)] = pi.matrix;
    } else {
      p.D_pinv[static_cast<std::size_t>(s)] = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, ms);
      w.setZero();
      p.station_weight[s] = 0.0;
      if (bending) notes.push_back(fmt::format("station {} left out of the bending fit", s + 1));
    }
    p.axial_weight[static_cast<std::size_t>(s)] = w;
  }
  if (p.station_weight.sum() < S) {
    // Common strain of a left-out station: linear between the nearest solved stations,
    // the nearest one's beyond them, zero if none is solved.
    p.common_interpolation = Eigen::MatrixXd::Zero(S, S);
    std::vector<int> solved;
    for (int s = 0; s < S; ++s)
      if (p.station_weight[s] > 0.0) solved.push_back(s);
    for (int s = 0; s < S && !solved.empty(); ++s) {
      if (p.station_weight[s] > 0.0) {
        p.common_interpolation(s, s) = 1.0;
        continue;
      }
      const auto hi = std::upper_bound(solved.begin(), solved.end(), s);
      if (hi == solved.begin()) {
        p.common_interpolation(s, solved.front()) = 1.0;
      } else if (hi == solved.end()) {
        p.common_interpolation(s, solved.back()) = 1.0;
      } else {
        const int a = *(hi - 1), b = *hi;
        const double xa = m.layout.stations[static_cast<std::size_t>(a)].xi;
        const double xb = m.layout.stations[static_cast<std::size_t>(b)].xi;
        const double t = (m.layout.stations[static_cast<std::size_t>(s)].xi - xa) / (xb - xa);
        p.common_interpolation(s, a) = 1.0 - t;
        p.common_interpolation(s, b) = t;
      }
    }
  }

  // Bending: left-out stations' rows zeroed.
  auto bend = [&](const Eigen::MatrixXd& N, int n, const char* dir, Eigen::MatrixXd& pinv) {
    Eigen::MatrixXd Nm = N;
    for (int s = 0; s < S; ++s)
      if (p.station_weight[s] == 0.0) Nm.row(s).setZero();
    const int k = fallback_pinv(Nm, tol, keep_all, pinv);
    if (k < n) notes.push_back(fmt::format("{} bending keeps {} of {} modes", dir, k, n));
    return k;
  };
  p.chordwise_modes = bend(m.Nv, m.n_chordwise, "chordwise", p.Nv_pinv);
  p.flapwise_modes = bend(m.Nw, m.n_flapwise, "flapwise", p.Nw_pinv);
  // Transverse shear: the slope map of Model::Qv over the stations this plan solves.
  if (m.shear_coupled) {
    auto slope_map = [&](const Eigen::MatrixXd& N, const Eigen::MatrixXd& N3, int kept) -> Eigen::MatrixXd {
      const int wanted = m.options.shear_force_modes > 0 ? m.options.shear_force_modes : kept;
      const int k = std::min(wanted, kept);
      if (k <= 0) return Eigen::MatrixXd::Zero(S, S);
      Eigen::MatrixXd Nm = N.leftCols(k);
      for (int s = 0; s < S; ++s)
        if (p.station_weight[s] == 0.0) Nm.row(s).setZero();
      Eigen::MatrixXd pinv;
      const int r = fallback_pinv(Nm, tol, keep_all, pinv);
      return N3.leftCols(r) * pinv.topRows(r);
    };
    p.Qv = slope_map(m.Nv, m.Nv3, p.chordwise_modes);
    p.Qw = slope_map(m.Nw, m.Nw3, p.flapwise_modes);
  }

  std::string names;
  const std::vector<std::string> channel_names = m.layout.channel_names();
  for (int c : excluded) names += (names.empty() ? "" : ", ") + channel_names[static_cast<std::size_t>(c)];
  p.note = excluded.empty() ? std::string("all channels") : "without " + names;
  for (const std::string& n : notes) p.note += "; " + n;
  return p;
}

std::vector<ExclusionPlan> standard_exclusion_plans(const Model& m) {
  std::vector<std::vector<int>> sets;
  for (int c = 0; c < m.n_channels; ++c) sets.push_back({c});
  const std::vector<Channel> channels = m.layout.channels();
  std::vector<std::vector<int>> station(static_cast<std::size_t>(m.n_stations));
  for (int c = 0; c < m.n_channels; ++c) {
    const Channel& ch = channels[static_cast<std::size_t>(c)];
    station[static_cast<std::size_t>(ch.station)].push_back(c);
    // The shear channel follows its rosette's axial channel in the canonical order.
    if (ch.shear && c > 0) sets.push_back({c - 1, c});
  }
  for (const auto& st : station)
    if (st.size() > 1) sets.push_back(st);
  std::vector<ExclusionPlan> plans;
  plans.reserve(sets.size());
  for (auto& set : sets) plans.push_back(make_exclusion_plan(m, std::move(set)));
  return plans;
}

const ExclusionPlan* find_exclusion_plan(const Model& m, std::span<const int> excluded) noexcept {
  for (const ExclusionPlan& p : m.exclusion_plans)
    if (p.excluded.size() == excluded.size() && std::equal(excluded.begin(), excluded.end(), p.excluded.begin()))
      return &p;
  return nullptr;
}

StageMaps linear_stage_maps(const Model& m, const ExclusionPlan* plan) {
  const int n = m.n_channels, S = m.n_stations;
  const auto rows_t = static_cast<Eigen::Index>(m.shear_channel.size());
  StageMaps maps{Eigen::MatrixXd::Zero(m.n_residuals, n), Eigen::MatrixXd::Zero(n, n)};
  const Eigen::MatrixXd& At_pinv = plan ? plan->At_pinv : m.At_pinv;
  const Eigen::MatrixXd& Nv_pinv = plan ? plan->Nv_pinv : m.Nv_pinv;
  const Eigen::MatrixXd& Nw_pinv = plan ? plan->Nw_pinv : m.Nw_pinv;
  auto shear_w = [&](Eigen::Index i) { return plan ? plan->shear_weight[i] : 1.0; };
  auto axial_w = [&](int s, Eigen::Index k) { return plan ? plan->axial_weight[static_cast<std::size_t>(s)][k] : 1.0; };
  auto station_w = [&](int s) { return plan ? plan->station_weight[s] : 1.0; };

  // Column j of both maps: the stages applied to the unit reading of channel j.
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd y = Eigen::VectorXd::Unit(n, j);
    Eigen::VectorXd gamma(rows_t);
    for (Eigen::Index i = 0; i < rows_t; ++i) gamma[i] = shear_w(i) * y[m.shear_channel[static_cast<std::size_t>(i)]];
    Eigen::VectorXd dphi = Eigen::VectorXd::Zero(S);
    if (m.n_torsion > 0) {
      const Eigen::VectorXd q = At_pinv * gamma;
      const Eigen::VectorXd fit = m.At * q;
      for (Eigen::Index i = 0; i < rows_t; ++i) {
        maps.residual(i, j) = shear_w(i) * (fit[i] - gamma[i]);
        maps.fitted(m.shear_channel[static_cast<std::size_t>(i)], j) = fit[i];
      }
      dphi = m.dtorsion_station * q;
    }
    Eigen::VectorXd kv = Eigen::VectorXd::Zero(S), kw = Eigen::VectorXd::Zero(S), c0 = Eigen::VectorXd::Zero(S);
    std::vector<Eigen::VectorXd> correction(static_cast<std::size_t>(S));
    for (int s = 0; s < S; ++s) {
      const auto& idx = m.axial_channel[static_cast<std::size_t>(s)];
      const auto ms = static_cast<Eigen::Index>(idx.size());
      // Linear part of the 2nd-order correction: R^2 theta' phi'.
      correction[static_cast<std::size_t>(s)] = m.radius2[static_cast<std::size_t>(s)] * (m.dtheta_station[s] * dphi[s]);
      Eigen::VectorXd e(ms);
      for (Eigen::Index k = 0; k < ms; ++k)
        e[k] = axial_w(s, k) * (y[idx[static_cast<std::size_t>(k)]] - correction[static_cast<std::size_t>(s)][k]);
      const Eigen::Matrix<double, 3, Eigen::Dynamic>& Dp = plan ? plan->D_pinv[static_cast<std::size_t>(s)]
                                                                 : m.D_pinv[static_cast<std::size_t>(s)];
      const Eigen::Vector3d p = Dp * e;
      const Eigen::VectorXd fit = m.D[static_cast<std::size_t>(s)] * p;
      for (Eigen::Index k = 0; k < ms; ++k) {
        maps.residual(m.axial_offset[static_cast<std::size_t>(s)] + k, j) = axial_w(s, k) * (fit[k] - e[k]);
        if (station_w(s) > 0.0)
          maps.fitted(idx[static_cast<std::size_t>(k)], j) = fit[k] + correction[static_cast<std::size_t>(s)][k];
      }
      const double c = std::cos(m.theta_station[s]), sn = std::sin(m.theta_station[s]);
      c0[s] = p[0];
      kv[s] = c * p[1] - sn * p[2];
      kw[s] = sn * p[1] + c * p[2];
    }
    if (plan && plan->common_interpolation.size() > 0) c0 = plan->common_interpolation * c0;
    Eigen::VectorXd fv = Eigen::VectorXd::Zero(S), fw = Eigen::VectorXd::Zero(S);
    if (m.n_chordwise > 0) fv = m.Nv * (Nv_pinv * kv);
    if (m.n_flapwise > 0) fw = m.Nw * (Nw_pinv * kw);
    for (int s = 0; s < S; ++s) {
      if (m.n_chordwise > 0) maps.residual(m.curvature_offset + s, j) = station_w(s) * (fv[s] - kv[s]);
      if (m.n_flapwise > 0) maps.residual(m.curvature_offset + S + s, j) = station_w(s) * (fw[s] - kw[s]);
      if (station_w(s) > 0.0) continue;
      // A left-out station's readings predicted from the bending fit and the interpolated c0.
      const double c = std::cos(m.theta_station[s]), sn = std::sin(m.theta_station[s]);
      const double a_eta = c * fv[s] + sn * fw[s], a_zeta = -sn * fv[s] + c * fw[s];
      const auto& idx = m.axial_channel[static_cast<std::size_t>(s)];
      for (std::size_t k = 0; k < idx.size(); ++k) {
        const Eigen::Index kk = static_cast<Eigen::Index>(k);
        const auto& D = m.D[static_cast<std::size_t>(s)];
        maps.fitted(idx[k], j) = c0[s] + D(kk, 1) * a_eta + D(kk, 2) * a_zeta + correction[static_cast<std::size_t>(s)][kk];
      }
    }
  }
  return maps;
}

}  // namespace beamsense
