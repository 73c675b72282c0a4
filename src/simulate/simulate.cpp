// Layer 5: the analytical tip-loaded cantilever of thesis sec. 2.3 (with the CONVENTIONS.md
// corrections) and the multiplicative noise of eq. 5.1.
//
// Bending. At span position xi the tip forces (F_y, F_z) (global, along +Y, +Z) give the
// "force-lever" vector f(xi) = (L - xi) (F_y, F_z). In the section frame, rotated by the built-in
// twist theta(xi), the curvature is
//     kappa_s = (E I_s)^-1 R(theta) f,   I_s = [[I_eta, I_eta_zeta], [I_eta_zeta, I_zeta]],
//     R(theta) = [[cos, sin], [-sin, cos]]  (global -> section),
// and the global curvature is [v'', w''] = R^T kappa_s. For an untwisted symmetric section
// v'' = F_y (L - xi)/(E I_eta), i.e. v = F_y xi^2 (3L - xi)/(6 E I) (eq. 2.27-2.28).
// Slopes and displacements follow from v = v' = 0 at the clamped root: in closed form when theta
// is constant, otherwise by cumulative Simpson integration of the analytic curvature on a fine
// grid (see `Loading::advance`).
// Timoshenko adds the shear deflection: the shear force (F_y, F_z) resolved in the section frame,
// divided by G k A per direction, rotated back and integrated once (untwisted: F_y xi/(G k A),
// eq. 2.29-2.30).
// Torsion: phi' = M_t/(G J), phi = M_t xi/(G J) (eq. 2.31).
// Bending is taken about the centroid (no axial force): the inertia about the elastic axis is
// moved to the centroid c (parallel axis, I_c = I - A c c^T) and the fibre strain is
// -a.(p - c), a the section-frame curvature, i.e. eq. 2.1 with u' = a.c at the elastic axis.
// For the circle and the rectangle c = 0 and u' = 0; for an airfoil whose centroid is off the
// elastic axis the axis itself stretches, which the inverse absorbs in its common strain c0.
#include "beamsense/simulate/simulate.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "beamsense/core/error.hpp"

namespace beamsense {
namespace {

constexpr int kGridIntervals = 4000;

Eigen::Matrix2d rotation(double theta) {  // global -> section
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d R;
  R << c, s, -s, c;
  return R;
}

/// Global curvature per unit force-lever, R^T (E I_s)^-1 R [1/(N m^2)].
Eigen::Matrix2d bending_compliance(const SectionProperties& p, double E, double theta) {
  Eigen::Matrix2d I;
  I << p.second_moment_eta, p.product_moment, p.product_moment, p.second_moment_zeta;
  const Eigen::Matrix2d R = rotation(theta);
  return R.transpose() * (E * I).inverse() * R;
}

/// Global shear angle per unit shear force, R^T diag(1/(G k_eta A), 1/(G k_zeta A)) R [1/N].
Eigen::Matrix2d shear_compliance(const SectionProperties& p, double G, double theta) {
  const Eigen::Matrix2d R = rotation(theta);
  const Eigen::Vector2d d(1.0 / (G * p.shear_coefficient_eta * p.area),
                          1.0 / (G * p.shear_coefficient_zeta * p.area));
  return R.transpose() * d.asDiagonal() * R;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw InputError(message);
}

/// The three cumulative integrals at one span position: bending slope, bending displacement and
/// shear displacement (each (Y, Z)).
struct Integrals {
  Eigen::Vector2d slope = Eigen::Vector2d::Zero(), disp = Eigen::Vector2d::Zero(),
                  shear = Eigen::Vector2d::Zero();
};

/// The loaded cantilever's integrands (a view of AnalyticalCantilever's members).
struct Loading {
  const Beam& beam;
  const SectionProperties& props;
  const Material& material;
  const TipLoad& load;
  BeamTheory theory;

  Eigen::Vector2d force() const { return {load.Fy, load.Fz}; }
  /// Global bending curvature [v'', w''] [1/m].
  Eigen::Vector2d curvature(double xi) const {
    return (beam.length - xi) * bending_compliance(props, material.E, beam.twist.theta(xi)) * force();
  }
  /// Global Timoshenko shear angle (zero for Euler-Bernoulli).
  Eigen::Vector2d shear_angle(double xi) const {
    if (theory != BeamTheory::timoshenko) return Eigen::Vector2d::Zero();
    return shear_compliance(props, material.G, beam.twist.theta(xi)) * force();
  }
  /// Integrals at b from those at a by Simpson's rule on [a, b] with the analytic integrands:
  ///   slope(b) = slope(a) + int_a^b kappa,
  ///   disp(b) = disp(a) + (b - a) slope(a) + int_a^b (b - t) kappa(t) dt,
  ///   shear(b) = shear(a) + int_a^b gamma.
  /// Exact for curvatures quadratic in xi; O(h^4) overall.
  Integrals advance(double a, double b, const Integrals& at_a) const {
    const double h = b - a, m = 0.5 * (a + b);
    const Eigen::Vector2d ka = curvature(a), km = curvature(m), kb = curvature(b);
    Integrals out;
    out.slope = at_a.slope + h / 6.0 * (ka + 4.0 * km + kb);
    out.disp = at_a.disp + h * at_a.slope + h * h / 6.0 * (ka + 2.0 * km);
    out.shear = at_a.shear + h / 6.0 * (shear_angle(a) + 4.0 * shear_angle(m) + shear_angle(b));
    return out;
  }
  /// Closed form for a constant twist: slope = C F (L xi - xi^2/2), disp = C F xi^2 (3L - xi)/6,
  /// shear = S F xi.
  Integrals closed_form(double xi) const {
    const double L = beam.length;
    const Eigen::Vector2d CF = bending_compliance(props, material.E, beam.twist.theta(0.0)) * force();
    Integrals out;
    out.slope = (L * xi - 0.5 * xi * xi) * CF;
    out.disp = xi * xi * (3.0 * L - xi) / 6.0 * CF;
    out.shear = xi * shear_angle(0.0);
    return out;
  }
};

/// Throws unless 0 <= xi <= L (to rounding); returns xi clamped into [0, L].
double span_position(double xi, double L) {
  if (!(xi >= -1e-12 * L && xi <= L * (1.0 + 1e-12))) {
    throw InputError(fmt::format("analytical cantilever: xi = {} m: expected 0 <= xi <= {} m (the beam length)",
                                 xi, L));
  }
  return std::clamp(xi, 0.0, L);
}

/// Integrals at xi: the closed form when `grid` is empty (constant twist), else the stored values
/// at the grid node at or below xi plus one partial Simpson step to xi.
Integrals integrals_at(const Loading& k, double xi, const std::vector<double>& grid,
                       const std::vector<double>& dv, const std::vector<double>& dw, const std::vector<double>& v,
                       const std::vector<double>& w, const std::vector<double>& sv, const std::vector<double>& sw) {
  if (grid.empty()) return k.closed_form(xi);
  const int last = static_cast<int>(grid.size()) - 2;
  const auto i = static_cast<std::size_t>(std::clamp(static_cast<int>(xi / k.beam.length * (last + 1)), 0, last));
  Integrals node;
  node.slope = {dv[i], dw[i]};
  node.disp = {v[i], w[i]};
  node.shear = {sv[i], sw[i]};
  return xi == grid[i] ? node : k.advance(grid[i], xi, node);
}

}  // namespace

AnalyticalCantilever::AnalyticalCantilever(const Beam& beam, const Section& section, Material material,
                                           TipLoad load, BeamTheory theory)
    : beam_(beam), material_(material), load_(load), theory_(theory) {
  require(std::isfinite(beam.length) && beam.length > 0.0,
          fmt::format("analytical cantilever: beam length = {} m: expected a finite value > 0", beam.length));
  require(std::isfinite(material.E) && material.E > 0.0,
          fmt::format("material: E = {} Pa: expected a finite value > 0", material.E));
  require(std::isfinite(material.G) && material.G > 0.0,
          fmt::format("material: G = {} Pa: expected a finite value > 0", material.G));
  require(std::isfinite(load.Fy) && std::isfinite(load.Fz) && std::isfinite(load.Mt),
          fmt::format("tip load (Fy, Fz, Mt) = ({}, {}, {}): expected finite values", load.Fy, load.Fz, load.Mt));
  props_ = section.properties(material.poisson_ratio());  // throws for a non-physical nu
  // Bending about the centroid (parallel-axis theorem), see the top of this file.
  props_.second_moment_eta -= props_.area * props_.centroid_eta * props_.centroid_eta;
  props_.second_moment_zeta -= props_.area * props_.centroid_zeta * props_.centroid_zeta;
  props_.product_moment -= props_.area * props_.centroid_eta * props_.centroid_zeta;
  const SectionProperties& p = props_;
  const double det = p.second_moment_eta * p.second_moment_zeta - p.product_moment * p.product_moment;
  require(p.area > 0.0 && p.second_moment_eta > 0.0 && p.second_moment_zeta > 0.0 && det > 0.0 &&
              p.torsion_constant > 0.0,
          fmt::format("{} section: degenerate properties (A = {} m^2, I_eta = {}, I_zeta = {}, I_eta_zeta = {}, "
                      "J = {} m^4): expected A, I_eta, I_zeta, J > 0 and a positive definite inertia",
                      section.type(), p.area, p.second_moment_eta, p.second_moment_zeta, p.product_moment,
                      p.torsion_constant));
  require(theory != BeamTheory::timoshenko || (p.shear_coefficient_eta > 0.0 && p.shear_coefficient_zeta > 0.0),
          fmt::format("{} section: shear coefficients ({}, {}): expected > 0 for Timoshenko", section.type(),
                      p.shear_coefficient_eta, p.shear_coefficient_zeta));

  // Closed form when theta is constant along the beam; otherwise the integration grid.
  const double L = beam.length, theta0 = beam.twist.theta(0.0);
  bool constant = true;
  for (int i = 0; i <= kGridIntervals && constant; ++i) {
    constant = beam.twist.theta(L * i / kGridIntervals) == theta0;
  }
  if (constant) return;
  grid_.resize(kGridIntervals + 1);
  for (auto* v : {&dv_, &dw_, &v_, &w_, &sv_, &sw_}) v->assign(kGridIntervals + 1, 0.0);
  for (int i = 0; i <= kGridIntervals; ++i) grid_[i] = L * i / kGridIntervals;
  const Loading k{beam_, props_, material_, load_, theory_};
  Integrals acc;
  for (int i = 0; i < kGridIntervals; ++i) {
    acc = k.advance(grid_[i], grid_[i + 1], acc);
    dv_[i + 1] = acc.slope.x();
    dw_[i + 1] = acc.slope.y();
    v_[i + 1] = acc.disp.x();
    w_[i + 1] = acc.disp.y();
    sv_[i + 1] = acc.shear.x();
    sw_[i + 1] = acc.shear.y();
  }
}

AxisState AnalyticalCantilever::state(double xi) const {
  xi = span_position(xi, beam_.length);
  const Loading k{beam_, props_, material_, load_, theory_};
  const Integrals in = integrals_at(k, xi, grid_, dv_, dw_, v_, w_, sv_, sw_);
  const Eigen::Vector2d kappa = k.curvature(xi);
  AxisState s;
  s.theta = beam_.twist.theta(xi);
  s.dtheta = beam_.twist.rate(xi);
  s.dphi = load_.Mt / (material_.G * props_.torsion_constant);
  s.phi = s.dphi * xi;
  // Axial strain of the elastic axis: a.c with a = R(theta) kappa the section-frame curvature.
  const Eigen::Vector2d a = rotation(s.theta) * kappa;
  s.du = a.x() * props_.centroid_eta + a.y() * props_.centroid_zeta;
  // Slopes of the elastic axis (bending rotation plus the Timoshenko shear angle); curvatures
  // are the bending curvatures, which are what the fibres' axial strain sees.
  const Eigen::Vector2d slope = in.slope + k.shear_angle(xi);
  s.dv = slope.x();
  s.dw = slope.y();
  s.ddv = kappa.x();
  s.ddw = kappa.y();
  // A tip load's shear force is the load itself all along the span; section frame at theta + phi.
  const Eigen::Vector2d V = rotation(s.theta + s.phi) * Eigen::Vector2d(load_.Fy, load_.Fz);
  s.shear_eta = V.x();
  s.shear_zeta = V.y();
  return s;
}

TruthPoint AnalyticalCantilever::truth(double xi) const {
  xi = span_position(xi, beam_.length);
  const Loading k{beam_, props_, material_, load_, theory_};
  const Integrals in = integrals_at(k, xi, grid_, dv_, dw_, v_, w_, sv_, sw_);
  const Eigen::Vector2d d = in.disp + in.shear;
  return {xi, d.x(), d.y(), load_.Mt / (material_.G * props_.torsion_constant) * xi};
}

void AnalyticalCantilever::strains(const SensorLayout& layout, StrainModel model,
                                   Eigen::Ref<Eigen::VectorXd> out) const {
  const int n = layout.channel_count();
  if (out.size() != n) {
    throw InputError(fmt::format("analytical cantilever strains: output has {} values: expected {} (one per "
                                 "channel of the layout)",
                                 out.size(), n));
  }
  if (model == StrainModel::nonlinear) {
    layout_strains(layout, [this](double xi) { return state(xi); }, out);
    return;
  }
  // Linear (eq. 2.25 corrected): eps = -v'' Y - w'' Z with the section rotated by theta only, so
  // phi, phi' and the slopes are zero in the axial strain; the shear keeps the real phi'.
  const std::vector<Channel> channels = layout.channels();
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const Station& st = layout.stations[static_cast<std::size_t>(channels[c].station)];
    const SectionPoint& p = st.sensors[static_cast<std::size_t>(channels[c].sensor)].point;
    AxisState s = state(st.xi);
    if (channels[c].shear) {
      out[static_cast<Eigen::Index>(c)] = shear_strain(p, s);
      continue;
    }
    s.phi = s.dphi = s.dv = s.dw = 0.0;  // du stays: the centroid offset's stretch
    out[static_cast<Eigen::Index>(c)] = axial_strain(p, s);
  }
}

// =============================================================================================
// NoiseGenerator: splitmix64 (Steele, Lea & Flood 2014; Vigna's reference splitmix64.c), a
// portable 64-bit generator; uniform doubles from the top 53 bits.

namespace {
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
}  // namespace

NoiseGenerator::NoiseGenerator(std::uint64_t seed) : state_(seed) {}

double NoiseGenerator::uniform(double lo, double hi) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo <= hi)) {
    throw InputError(fmt::format("noise: uniform range [{}, {}]: expected finite bounds with lo <= hi", lo, hi));
  }
  const double u = static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53;  // [0, 1), 53-bit mantissa
  return lo + (hi - lo) * u;
}

void NoiseGenerator::apply(double amplitude, Eigen::Ref<Eigen::VectorXd> channels) {
  if (!(std::isfinite(amplitude) && amplitude >= 0.0)) {
    throw InputError(fmt::format("noise amplitude = {}: expected a finite value >= 0 (relative, e.g. 0.01 for "
                                 "1 %)",
                                 amplitude));
  }
  for (Eigen::Index i = 0; i < channels.size(); ++i) channels[i] *= 1.0 + uniform(-amplitude, amplitude);
}

double NoiseGenerator::gaussian() {
  const double u1 = 1.0 - uniform(0.0, 1.0);  // (0, 1]: log is finite
  const double u2 = uniform(0.0, 1.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void NoiseGenerator::apply_additive(double sigma, Eigen::Ref<Eigen::VectorXd> channels) {
  if (!(std::isfinite(sigma) && sigma >= 0.0))
    throw InputError(fmt::format("noise sigma = {}: expected a finite strain >= 0 (e.g. 2e-6)", sigma));
  for (Eigen::Index i = 0; i < channels.size(); ++i) channels[i] += sigma * gaussian();
}

}  // namespace beamsense
