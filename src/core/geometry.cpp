// Layer 1: cross-sections (circle, rectangle, NACA airfoil) and the built-in twist.
// Frames and signs: CONVENTIONS.md. Section frame (eta, zeta) [m] with origin on the elastic
// axis; surface tangents t = xi_hat x n = (-n_zeta, n_eta), counter-clockwise seen from the tip.
// Torsion coefficient g [m]: engineering shear strain along the tangent per unit elastic twist
// rate, gamma = g phi'. From Prandtl's stress function Phi (laplacian Phi = -2, Phi = 0 on the
// boundary): gamma_eta = dPhi/dzeta, gamma_zeta = -dPhi/deta, so
//   g = dPhi/dzeta t_eta - dPhi/deta t_zeta.
#include "beamsense/core/geometry.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <cctype>
#include <cmath>
#include <numbers>
#include <utility>

#include <Eigen/Core>
#include <fmt/format.h>

#include "beamsense/core/error.hpp"
#include "spline.hpp"

namespace beamsense {
namespace {

constexpr double kPi = std::numbers::pi;

/// Throws unless `value` is finite and > 0; `what` names it ("circle diameter").
void require_positive(double value, const char* what, const char* unit) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw InputError(fmt::format("{} = {} {}: expected a finite value > 0", what, value, unit));
  }
}

/// Throws unless nu is a physical isotropic Poisson ratio, -1 < nu <= 0.5.
void require_poisson(double nu) {
  if (!(std::isfinite(nu) && nu > -1.0 && nu <= 0.5)) {
    throw InputError(fmt::format("Poisson ratio nu = {}: expected -1 < nu <= 0.5 (nu = E/(2G) - 1)", nu));
  }
}

void require_outline_count(int count, int minimum, std::string_view type) {
  if (count < minimum) {
    throw InputError(fmt::format("{} outline: count = {}: expected at least {} points", type, count, minimum));
  }
}

/// A surface point from its position and outward unit normal; t = (-n_zeta, n_eta), g from the section.
SectionPoint surface_point(const Section& section, double eta, double zeta, double n_eta, double n_zeta) {
  SectionPoint p;
  p.eta = eta;
  p.zeta = zeta;
  p.t_eta = -n_zeta;
  p.t_zeta = n_eta;
  p.g = section.torsion_coefficient(eta, zeta, p.t_eta, p.t_zeta);
  return p;
}

// ---------------------------------------------------------------------------------------------
// Rectangle: Saint-Venant series of Prandtl's function.

struct Gradient {
  double d_first = 0.0, d_second = 0.0;  // dPhi/dy, dPhi/dz
};

/// Gradient of Prandtl's function of the rectangle |y| <= A, |z| <= B from the series expanded
/// in cos(n pi z / (2B)) (Timoshenko & Goodier, Theory of Elasticity, sec. 109):
///   Phi = (B^2 - z^2) - (32 B^2/pi^3) sum_{n odd} (-1)^((n-1)/2)/n^3
///                         cosh(n pi y/(2B))/cosh(n pi A/(2B)) cos(n pi z/(2B)).
/// The terms decay like exp(-n pi (A - |y|)/(2B)) / n^2: fast except on the faces y = +-A, where
/// the caller uses the same series with the roles of (y, A) and (z, B) swapped.
/// The hyperbolic ratios are evaluated as exp(|x| - X)(1 +- exp(-2|x|))/(1 + exp(-2X)), which
/// never overflows.
Gradient rectangle_series_gradient(double y, double z, double A, double B) {
  constexpr int kMaxTerms = 200000;  // odd n up to 4e5: only reached on the corners
  const double ay = std::abs(y);
  const double sy = y < 0.0 ? -1.0 : 1.0;
  double sum_z = 0.0, sum_y = 0.0;
  for (int j = 0; j < kMaxTerms; ++j) {
    const double n = 2.0 * j + 1.0;
    const double k = n * kPi / (2.0 * B);
    const double decay = std::exp(k * (ay - A));
    if (decay < 1e-20) break;  // every later term is smaller still
    const double e2x = std::exp(-2.0 * k * ay), e2X = std::exp(-2.0 * k * A);
    const double ch = decay * (1.0 + e2x) / (1.0 + e2X);       // cosh(k y)/cosh(k A)
    const double sh = sy * decay * (1.0 - e2x) / (1.0 + e2X);  // sinh(k y)/cosh(k A)
    const double sign = (j % 2 == 0) ? 1.0 : -1.0;
    const double c = sign / (n * n);
    sum_z += c * ch * std::sin(k * z);
    sum_y += c * sh * std::cos(k * z);
  }
  const double scale = 16.0 * B / (kPi * kPi);
  return {-scale * sum_y, -2.0 * z + scale * sum_z};
}

// ---------------------------------------------------------------------------------------------
// NACA 4- and 5-digit airfoils (Abbott & von Doenhoff, Theory of Wing Sections, sec. 6.4;
// NACA Reports 460, 537, 610). Chord fraction x in [0, 1] from the leading edge.

/// Half thickness / chord of the NACA thickness distribution with the closed trailing edge
/// (coefficient -0.1036 instead of -0.1015), divided by sqrt(x): finite at x = 0.
double half_thickness_over_sqrt(double t, double x) {
  const double r = std::sqrt(x);
  return 5.0 * t * (0.2969 - 0.1260 * r - 0.3516 * x * r + 0.2843 * x * x * r - 0.1036 * x * x * x * r);
}
/// Half thickness / chord y_t(x).
double half_thickness(double t, double x) { return std::sqrt(x) * half_thickness_over_sqrt(t, x); }
/// y_t'(x) sqrt(x): finite at x = 0 (y_t' itself is infinite there).
double half_thickness_slope_times_sqrt(double t, double x) {
  const double r = std::sqrt(x);
  return 5.0 * t *
         (0.5 * 0.2969 - 0.1260 * r - 2.0 * 0.3516 * x * r + 3.0 * 0.2843 * x * x * r -
          4.0 * 0.1036 * x * x * x * r);
}

struct CamberPoint {
  double y = 0.0, dy = 0.0, ddy = 0.0;  // y_c / chord and its x-derivatives
};

/// The mean line of a decoded code (see NacaSection's members): 4-digit (m, p), 5-digit standard
/// (r, k1) or reflex (r, k1, k2/k1). All lengths are chord fractions.
struct MeanLine {
  int digits = 4;
  double m = 0.0, p = 0.0, k1 = 0.0, k2_over_k1 = 0.0;
  bool reflex = false;

  CamberPoint at(double x) const {
    if (digits == 4) {
      if (m == 0.0) return {};
      const double q = x < p ? p * p : (1.0 - p) * (1.0 - p);
      const double y = x < p ? m / q * (2.0 * p * x - x * x) : m / q * (1.0 - 2.0 * p + 2.0 * p * x - x * x);
      return {y, 2.0 * m / q * (p - x), -2.0 * m / q};
    }
    const double r = m;  // end of the cubic part ("m" of the NACA 5-digit tables)
    if (!reflex) {
      if (x < r) {
        return {k1 / 6.0 * (x * x * x - 3.0 * r * x * x + r * r * (3.0 - r) * x),
                k1 / 6.0 * (3.0 * x * x - 6.0 * r * x + r * r * (3.0 - r)), k1 * (x - r)};
      }
      return {k1 * r * r * r / 6.0 * (1.0 - x), -k1 * r * r * r / 6.0, 0.0};
    }
    const double K = k2_over_k1, d = x - r, e = (1.0 - r) * (1.0 - r) * (1.0 - r), r3 = r * r * r;
    const double f = x < r ? 1.0 : K;  // factor of the (x - r)^3 term
    return {k1 / 6.0 * (f * d * d * d - K * e * x - r3 * x + r3), k1 / 6.0 * (3.0 * f * d * d - K * e - r3),
            k1 * f * d};
  }
};

struct NacaSurface {
  double x = 0.0, y = 0.0;      // airfoil coordinates / chord (x from the LE, y up)
  double dx = 0.0, dy = 0.0;    // direction of increasing station along the surface (not unit)
};

/// Surface point of station x (side = +1 upper, -1 lower): thickness applied perpendicular to
/// the mean line, (x - side yt sin th, yc + side yt cos th), th = atan(yc'). The direction is
/// d/dx of that point times sqrt(x), finite at the leading edge.
NacaSurface naca_surface(const MeanLine& line, double t, double x, double side) {
  const CamberPoint c = line.at(x);
  const double th = std::atan(c.dy), s = std::sin(th), co = std::cos(th);
  const double dth = c.ddy / (1.0 + c.dy * c.dy);
  const double r = std::sqrt(x);
  const double yt = half_thickness(t, x), ytp_r = half_thickness_slope_times_sqrt(t, x);
  NacaSurface out;
  out.x = x - side * yt * s;
  out.y = c.y + side * yt * co;
  out.dx = r - side * (ytp_r * s + r * yt * co * dth);
  out.dy = r * c.dy + side * (ytp_r * co - r * yt * s * dth);
  return out;
}

/// Chord station whose mean-line normal passes through the airfoil point (X, Y) (chord
/// fractions), by bisection of (X - x) + (Y - yc(x)) yc'(x) = 0 on [0, 1] (decreasing for the
/// gentle NACA mean lines); clamped to the ends for points ahead of the LE or behind the TE.
double nearest_station(const MeanLine& line, double X, double Y) {
  auto f = [&](double x) {
    const CamberPoint c = line.at(x);
    return (X - x) + (Y - c.y) * c.dy;
  };
  if (f(0.0) <= 0.0) return 0.0;
  if (f(1.0) >= 0.0) return 1.0;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct Naca5Row {
  int p_digit;
  double r, k1, k2_over_k1;
};
// Design lift coefficient 0.3 (L = 2). Standard: NACA Report 537; reflex: NACA Report 610.
// r is the "m" column of the tables (end of the cubic part), not the max-camber position P/20.
constexpr std::array<Naca5Row, 5> kNaca5Standard{{{1, 0.0580, 361.400, 0.0},
                                                  {2, 0.1260, 51.640, 0.0},
                                                  {3, 0.2025, 15.957, 0.0},
                                                  {4, 0.2900, 6.643, 0.0},
                                                  {5, 0.3910, 3.230, 0.0}}};
constexpr std::array<Naca5Row, 4> kNaca5Reflex{{{2, 0.1300, 51.990, 0.000764},
                                                {3, 0.2170, 15.793, 0.00677},
                                                {4, 0.3180, 6.520, 0.0303},
                                                {5, 0.4410, 3.191, 0.1355}}};

}  // namespace

// =============================================================================================
// CircleSection

CircleSection::CircleSection(double diameter) : diameter_(diameter) {
  require_positive(diameter, "circle diameter", "m");
}

SectionProperties CircleSection::properties(double poisson_ratio) const {
  require_poisson(poisson_ratio);
  const double R = 0.5 * diameter_, R2 = R * R;
  SectionProperties p;
  p.area = kPi * R2;
  p.second_moment_eta = p.second_moment_zeta = kPi * R2 * R2 / 4.0;
  p.torsion_constant = kPi * R2 * R2 / 2.0;  // polar moment: no warping
  // Cowper (1966), solid circle.
  p.shear_coefficient_eta = p.shear_coefficient_zeta =
      6.0 * (1.0 + poisson_ratio) / (7.0 + 6.0 * poisson_ratio);
  return p;
}

double CircleSection::torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const {
  // Saint-Venant torsion of a circle has no warping: gamma = phi' (eta t_zeta - zeta t_eta),
  // eq. 2.10 without its factor 1/2 (CONVENTIONS.md). Valid inside the section as well.
  const double R = 0.5 * diameter_;
  if (std::hypot(eta, zeta) > R * (1.0 + 1e-6)) {
    throw InputError(fmt::format("point (eta, zeta) = ({}, {}) m lies outside the circle of diameter {} m",
                                 eta, zeta, diameter_));
  }
  return eta * t_zeta - zeta * t_eta;
}

std::vector<std::pair<double, double>> CircleSection::outline(int count) const {
  require_outline_count(count, 3, type());
  std::vector<std::pair<double, double>> out;
  out.reserve(static_cast<std::size_t>(count));
  const double R = 0.5 * diameter_;
  for (int i = 0; i < count; ++i) {
    const double a = 2.0 * kPi * i / count;
    out.emplace_back(R * std::cos(a), R * std::sin(a));
  }
  return out;
}

SectionPoint CircleSection::at_angle(double angle_rad) const {
  if (!std::isfinite(angle_rad)) {
    throw InputError(fmt::format("circle sensor angle = {} rad: expected a finite angle", angle_rad));
  }
  const double R = 0.5 * diameter_, c = std::cos(angle_rad), s = std::sin(angle_rad);
  return surface_point(*this, R * c, R * s, c, s);
}

// =============================================================================================
// RectangleSection

RectangleSection::RectangleSection(double width, double thickness) : width_(width), thickness_(thickness) {
  require_positive(width, "rectangle width", "m");
  require_positive(thickness, "rectangle thickness", "m");
}

SectionProperties RectangleSection::properties(double poisson_ratio) const {
  require_poisson(poisson_ratio);
  const double W = width_, T = thickness_;
  SectionProperties p;
  p.area = W * T;
  p.second_moment_eta = T * W * W * W / 12.0;   // integral of eta^2: width along eta
  p.second_moment_zeta = W * T * T * T / 12.0;  // integral of zeta^2
  // Saint-Venant: J = (1/3) a b^3 [1 - (192/pi^5)(b/a) sum_{n odd} tanh(n pi a/(2b))/n^5],
  // a >= b the long and short sides (Timoshenko & Goodier sec. 109). Terms fall like 1/n^5.
  const double a = std::max(W, T), b = std::min(W, T);
  double sum = 0.0;
  for (int n = 1; n < 20000; n += 2) {
    const double n5 = std::pow(static_cast<double>(n), 5);
    const double term = std::tanh(n * kPi * a / (2.0 * b)) / n5;
    sum += term;
    if (term < 1e-18 * sum) break;
  }
  p.torsion_constant = a * b * b * b / 3.0 * (1.0 - 192.0 / std::pow(kPi, 5) * (b / a) * sum);
  // Cowper (1966), solid rectangle, both directions.
  p.shear_coefficient_eta = p.shear_coefficient_zeta =
      10.0 * (1.0 + poisson_ratio) / (12.0 + 11.0 * poisson_ratio);
  return p;
}

double RectangleSection::torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const {
  const double a = 0.5 * width_, b = 0.5 * thickness_;
  const double tol = 1e-6 * std::max(a, b);
  if (!(std::abs(eta) <= a + tol && std::abs(zeta) <= b + tol)) {
    throw InputError(fmt::format("point (eta, zeta) = ({}, {}) m lies outside the {} x {} m rectangle", eta,
                                 zeta, width_, thickness_));
  }
  eta = std::clamp(eta, -a, a);
  zeta = std::clamp(zeta, -b, b);
  // Pick the expansion whose terms decay faster at this point: along zeta (decay rate
  // (a - |eta|)/b) near the top/bottom faces, along eta (rate (b - |zeta|)/a) near the sides.
  double d_eta, d_zeta;
  if ((a - std::abs(eta)) / b >= (b - std::abs(zeta)) / a) {
    const Gradient gr = rectangle_series_gradient(eta, zeta, a, b);
    d_eta = gr.d_first;
    d_zeta = gr.d_second;
  } else {
    const Gradient gr = rectangle_series_gradient(zeta, eta, b, a);
    d_zeta = gr.d_first;
    d_eta = gr.d_second;
  }
  return d_zeta * t_eta - d_eta * t_zeta;
}

std::vector<std::pair<double, double>> RectangleSection::outline(int count) const {
  require_outline_count(count, 4, type());
  const double a = 0.5 * width_, b = 0.5 * thickness_;
  // The four corners, counter-clockwise from the bottom-right one, then the remaining points
  // shared among the sides in proportion to their lengths (largest remainders first).
  const std::array<std::pair<double, double>, 4> corner{{{a, -b}, {a, b}, {-a, b}, {-a, -b}}};
  const std::array<double, 4> length{thickness_, width_, thickness_, width_};
  const int extra = count - 4;
  const double perimeter = 2.0 * (width_ + thickness_);
  std::array<int, 4> n{};
  std::array<std::pair<double, int>, 4> remainder{};
  int used = 0;
  for (int i = 0; i < 4; ++i) {
    const double ideal = extra * length[i] / perimeter;
    n[i] = static_cast<int>(std::floor(ideal));
    used += n[i];
    remainder[i] = {ideal - n[i], i};
  }
  std::sort(remainder.begin(), remainder.end(), [](auto l, auto r) { return l.first > r.first; });
  for (int i = 0; used < extra; ++i, ++used) ++n[remainder[i % 4].second];

  std::vector<std::pair<double, double>> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < 4; ++i) {
    const auto [x0, y0] = corner[i];
    const auto [x1, y1] = corner[(i + 1) % 4];
    out.emplace_back(x0, y0);
    for (int k = 1; k <= n[i]; ++k) {
      const double s = static_cast<double>(k) / (n[i] + 1);
      out.emplace_back(x0 + s * (x1 - x0), y0 + s * (y1 - y0));
    }
  }
  return out;
}

SectionPoint RectangleSection::on_side(Side side, double offset) const {
  const bool horizontal = side == Side::top || side == Side::bottom;
  const double half = 0.5 * (horizontal ? width_ : thickness_);
  if (!(std::isfinite(offset) && std::abs(offset) <= half * (1.0 + 1e-12))) {
    throw InputError(fmt::format("rectangle sensor offset = {} m on the {} side: expected |offset| <= {} m "
                                 "(half the side)",
                                 offset, horizontal ? (side == Side::top ? "top" : "bottom")
                                                    : (side == Side::right ? "right" : "left"),
                                 half));
  }
  offset = std::clamp(offset, -half, half);
  const double a = 0.5 * width_, b = 0.5 * thickness_;
  switch (side) {
    case Side::top: return surface_point(*this, offset, b, 0.0, 1.0);
    case Side::bottom: return surface_point(*this, offset, -b, 0.0, -1.0);
    case Side::right: return surface_point(*this, a, offset, 1.0, 0.0);
    case Side::left: break;
  }
  return surface_point(*this, -a, offset, -1.0, 0.0);
}

// =============================================================================================
// NacaSection

NacaSection::NacaSection(std::string code, double chord, double elastic_axis)
    : code_(std::move(code)), chord_(chord), elastic_axis_(elastic_axis) {
  require_positive(chord, "NACA chord", "m");
  if (!(std::isfinite(elastic_axis) && elastic_axis >= 0.0 && elastic_axis <= 1.0)) {
    throw InputError(fmt::format("NACA elastic axis = {} (chord fraction from the leading edge): expected a "
                                 "value in [0, 1]",
                                 elastic_axis));
  }
  const bool all_digits =
      !code_.empty() && std::all_of(code_.begin(), code_.end(), [](unsigned char c) { return std::isdigit(c); });
  if (!all_digits || (code_.size() != 4 && code_.size() != 5)) {
    throw InputError(fmt::format("NACA code \"{}\": expected 4 digits (MPXX, e.g. 2412) or 5 digits "
                                 "(LPQXX, e.g. 23012)",
                                 code_));
  }
  auto digit = [&](std::size_t i) { return code_[i] - '0'; };
  const int xx = 10 * digit(code_.size() - 2) + digit(code_.size() - 1);
  if (xx == 0) {
    throw InputError(fmt::format("NACA code \"{}\": thickness digits XX = 00: expected 01-99 (% of chord)", code_));
  }
  thickness_ratio_ = xx / 100.0;
  digits_ = static_cast<int>(code_.size());
  if (digits_ == 4) {
    m_ = digit(0) / 100.0;
    p_ = digit(1) / 10.0;
    if (m_ > 0.0 && digit(1) == 0) {
      throw InputError(fmt::format("NACA code \"{}\": camber digit M = {} needs a camber position digit P in "
                                   "1-9, got 0",
                                   code_, digit(0)));
    }
    return;
  }
  const int L = digit(0), P = digit(1), Q = digit(2);
  if (L == 0) {
    throw InputError(fmt::format("NACA code \"{}\": design-lift digit L = 0: expected 1-9 (use 00{:02d} for a "
                                 "symmetric section)",
                                 code_, xx));
  }
  if (Q > 1) {
    throw InputError(fmt::format("NACA code \"{}\": reflex digit Q = {}: expected 0 (standard) or 1 (reflex)",
                                 code_, Q));
  }
  reflex_ = Q == 1;
  const Naca5Row* row = nullptr;
  if (reflex_) {
    for (const auto& r : kNaca5Reflex) row = r.p_digit == P ? &r : row;
  } else {
    for (const auto& r : kNaca5Standard) row = r.p_digit == P ? &r : row;
  }
  if (row == nullptr) {
    throw InputError(fmt::format("NACA code \"{}\": camber position digit P = {} is not tabulated for {} "
                                 "5-digit mean lines: expected {}",
                                 code_, P, reflex_ ? "reflex" : "standard", reflex_ ? "2-5" : "1-5"));
  }
  m_ = row->r;
  p_ = 0.05 * P;
  k1_ = row->k1 * L / 2.0;  // the tables are for L = 2 (design c_l = 0.3); camber scales with c_l
  k2_over_k1_ = row->k2_over_k1;
}

// Membrane (thin-section) estimate of Prandtl's function, in mean-line coordinates (sigma along
// the mean line, s along its normal, h(sigma) the local thickness measured perpendicular to the
// mean line):
//     Phi ~ h(sigma)^2 / 4 - s^2,
// which vanishes on both surfaces. On the mid-thickness of a thin strip it gives g = h (the
// exact limit for a thin rectangle at mid side); for a thin ellipse it is the exact solution up to
// a factor a^2/(a^2 + b^2). The gradient includes the thickness-variation term (h/2) dh/dsigma, so
// on the surface the shear is along the surface and g = h / cos(alpha), alpha the angle between
// the surface and the mean line: g = h where the thickness is maximal, finite (h dh/dsigma / 2) at
// the leading edge (2 x the nose radius, as for a thin ellipse). Limits of the estimate: it
// overestimates (for an ellipse by the factor 1 + b^2/a^2, 1.4 % at 12 % thickness), it ignores the
// mean-line curvature and the 2-D character of the stress field near the nose and the trailing
// edge, where the section is not thin compared with the length over which h varies: expect errors
// of a few % there. Saint-Venant shear does not depend on the position of the twist centre, so the
// elastic axis does not enter g.
double NacaSection::torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const {
  const MeanLine line{digits_, m_, p_, k1_, k2_over_k1_, reflex_};
  const double c = chord_;
  const double X = elastic_axis_ - eta / c, Y = zeta / c;  // airfoil coordinates / chord
  const double x = nearest_station(line, X, Y);
  const CamberPoint cp = line.at(x);
  const double q = std::sqrt(1.0 + cp.dy * cp.dy);
  // Mean-line unit tangent (increasing x) and upward unit normal, in the section frame
  // (eta = (elastic_axis - x) c flips the chordwise component).
  const double e_eta = -1.0 / q, e_zeta = cp.dy / q;
  const double nu_eta = cp.dy / q, nu_zeta = 1.0 / q;
  const double s = ((X - x) * -cp.dy + (Y - cp.y)) / q * c;  // signed normal distance [m]
  const double h = 2.0 * half_thickness(thickness_ratio_, x) * c;
  if (std::abs(s) > 0.5 * h + 1e-6 * c) {
    throw InputError(fmt::format("point (eta, zeta) = ({}, {}) m lies outside the NACA {} section (chord {} m, "
                                 "elastic axis at {} chord)",
                                 eta, zeta, code_, chord_, elastic_axis_));
  }
  // (h/2) dh/dsigma = 2 c yt yt' / q, with yt yt' = (yt/sqrt(x)) (yt' sqrt(x)), finite at x = 0.
  const double half_h_dh = 2.0 * c * half_thickness_over_sqrt(thickness_ratio_, x) *
                           half_thickness_slope_times_sqrt(thickness_ratio_, x) / q;
  const double grad_eta = half_h_dh * e_eta - 2.0 * s * nu_eta;
  const double grad_zeta = half_h_dh * e_zeta - 2.0 * s * nu_zeta;
  return grad_zeta * t_eta - grad_eta * t_zeta;
}

SectionPoint NacaSection::on_surface(double chord_fraction, Surface surface) const {
  if (!(std::isfinite(chord_fraction) && chord_fraction >= 0.0 && chord_fraction <= 1.0)) {
    throw InputError(fmt::format("NACA {} sensor chord fraction = {}: expected a value in [0, 1] (0 = leading "
                                 "edge)",
                                 code_, chord_fraction));
  }
  const MeanLine line{digits_, m_, p_, k1_, k2_over_k1_, reflex_};
  const double side = surface == Surface::upper ? 1.0 : -1.0;
  const NacaSurface sp = naca_surface(line, thickness_ratio_, chord_fraction, side);
  // Direction of increasing x in the section frame is (-dx, dy); the upper surface runs
  // counter-clockwise with increasing x (leading edge at +eta toward the trailing edge at -eta).
  const double len = std::hypot(sp.dx, sp.dy);
  const double t_eta = -side * sp.dx / len, t_zeta = side * sp.dy / len;
  return surface_point(*this, (elastic_axis_ - sp.x) * chord_, sp.y * chord_, t_zeta, -t_eta);
}

std::vector<std::pair<double, double>> NacaSection::outline(int count) const {
  require_outline_count(count, 3, type());
  const MeanLine line{digits_, m_, p_, k1_, k2_over_k1_, reflex_};
  // Cosine spacing, beta in [0, 2 pi): lower surface from the trailing edge to the leading edge
  // (beta <= pi), then the upper surface back toward the trailing edge: counter-clockwise.
  std::vector<std::pair<double, double>> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double beta = 2.0 * kPi * k / count;
    const double x = std::clamp(0.5 * (1.0 + std::cos(beta)), 0.0, 1.0);
    const NacaSurface sp = naca_surface(line, thickness_ratio_, x, 2.0 * k <= count ? -1.0 : 1.0);
    out.emplace_back((elastic_axis_ - sp.x) * chord_, sp.y * chord_);
  }
  return out;
}

SectionProperties NacaSection::properties(double poisson_ratio) const {
  require_poisson(poisson_ratio);
  // Polygon integrals (Green's theorem) of a fine cosine-spaced outline, about the elastic axis.
  const auto poly = outline(4000);
  double A = 0.0, Se = 0.0, Sz = 0.0, Iee = 0.0, Izz = 0.0, Iez = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto [x0, y0] = poly[i];
    const auto [x1, y1] = poly[(i + 1) % poly.size()];
    const double cr = x0 * y1 - x1 * y0;
    A += cr;
    Se += (x0 + x1) * cr;
    Sz += (y0 + y1) * cr;
    Iee += (x0 * x0 + x0 * x1 + x1 * x1) * cr;
    Izz += (y0 * y0 + y0 * y1 + y1 * y1) * cr;
    Iez += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * cr;
  }
  SectionProperties p;
  p.area = A / 2.0;
  p.centroid_eta = Se / (6.0 * p.area);
  p.centroid_zeta = Sz / (6.0 * p.area);
  p.second_moment_eta = Iee / 12.0;
  p.second_moment_zeta = Izz / 12.0;
  p.product_moment = Iez / 24.0;
  // Thin-section torsion constant, consistent with the estimate of torsion_coefficient:
  // J = 2 integral Phi dA = integral h^3/3 dsigma along the mean line (Simpson in beta,
  // x = (1 - cos beta)/2). Overestimates like g (thin ellipse: by 1 + b^2/a^2).
  const MeanLine line{digits_, m_, p_, k1_, k2_over_k1_, reflex_};
  constexpr int kIntervals = 2000;
  double J = 0.0;
  for (int i = 0; i <= kIntervals; ++i) {
    const double beta = kPi * i / kIntervals;
    const double x = 0.5 * (1.0 - std::cos(beta));
    const double dy = line.at(x).dy;
    const double h = 2.0 * half_thickness(thickness_ratio_, x) * chord_;
    const double f = h * h * h / 3.0 * chord_ * std::sqrt(1.0 + dy * dy) * 0.5 * std::sin(beta);
    J += f * ((i == 0 || i == kIntervals) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0));
  }
  p.torsion_constant = J * (kPi / kIntervals) / 3.0;
  // Documented estimate: the rectangle-like value 5/6 (solid thin sections lie between the
  // circle's ~0.89 and the thin rectangle's ~0.85 at nu = 0.3; 5/6 is the classical choice).
  p.shear_coefficient_eta = p.shear_coefficient_zeta = 5.0 / 6.0;
  return p;
}

// =============================================================================================
// Twist

namespace {
void require_finite(double value, const char* what) {
  if (!std::isfinite(value)) throw InputError(fmt::format("{} = {}: expected a finite value", what, value));
}
}  // namespace

Twist Twist::constant(double theta) {
  require_finite(theta, "constant twist [rad]");
  Twist t;
  t.kind_ = Kind::constant;
  t.a_ = theta;
  return t;
}

Twist Twist::linear(double theta_root, double theta_tip, double length) {
  require_finite(theta_root, "root twist [rad]");
  require_finite(theta_tip, "tip twist [rad]");
  require_positive(length, "linear twist length", "m");
  Twist t;
  t.kind_ = Kind::linear;
  t.a_ = theta_root;
  t.b_ = (theta_tip - theta_root) / length;
  return t;
}

Twist Twist::table(std::vector<double> xi, std::vector<double> theta) {
  if (xi.size() != theta.size()) {
    throw InputError(fmt::format("twist table: {} xi values but {} theta values: expected equal counts",
                                 xi.size(), theta.size()));
  }
  if (xi.size() < 2) {
    throw InputError(fmt::format("twist table: {} point(s): expected at least 2", xi.size()));
  }
  for (std::size_t i = 0; i < xi.size(); ++i) {
    if (!std::isfinite(xi[i]) || !std::isfinite(theta[i])) {
      throw InputError(fmt::format("twist table row {}: (xi, theta) = ({}, {}): expected finite values", i + 1,
                                   xi[i], theta[i]));
    }
    if (i > 0 && !(xi[i] > xi[i - 1])) {
      throw InputError(fmt::format("twist table row {}: xi = {} m after {} m: expected strictly increasing xi",
                                   i + 1, xi[i], xi[i - 1]));
    }
  }
  Twist t;
  t.kind_ = Kind::table;
  t.table_ = std::make_shared<const detail::CubicSpline>(std::move(xi), std::move(theta));
  return t;
}

double Twist::theta(double xi) const {
  switch (kind_) {
    case Kind::constant: return a_;
    case Kind::linear: return a_ + b_ * xi;
    case Kind::table: break;
  }
  const std::vector<double>& x = table_->knots();
  return (*table_)(std::clamp(xi, x.front(), x.back()), 0);  // clamped outside the table
}

double Twist::rate(double xi) const {
  switch (kind_) {
    case Kind::constant: return 0.0;
    case Kind::linear: return b_;
    case Kind::table: break;
  }
  const std::vector<double>& x = table_->knots();
  if (xi < x.front() || xi > x.back()) return 0.0;  // clamped outside the table
  return (*table_)(xi, 1);
}

// ---- arc length along the outline (Section defaults; the circle's are exact) ----------

namespace {

constexpr int kArcOutlinePoints = 2000;

/// The polygon of a section's outline with its cumulative arc lengths.
struct OutlinePolygon {
  std::vector<Eigen::Vector2d> p;
  std::vector<double> arc;  // arc[i]: length up to point i; arc.back(): the perimeter
  explicit OutlinePolygon(const Section& section) {
    for (const auto& [eta, zeta] : section.outline(kArcOutlinePoints)) p.emplace_back(eta, zeta);
    arc.assign(p.size() + 1, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) arc[i + 1] = arc[i] + segment(i).norm();
  }
  Eigen::Vector2d segment(std::size_t i) const { return p[(i + 1) % p.size()] - p[i]; }
};

}  // namespace

double Section::perimeter() const { return OutlinePolygon(*this).arc.back(); }

SectionPoint Section::at_arc(double s) const {
  SectionPoint point = surface_at_arc(s);
  point.g = torsion_coefficient(point.eta, point.zeta, point.t_eta, point.t_zeta);
  return point;
}

SectionPoint Section::surface_at_arc(double s) const {
  const OutlinePolygon o(*this);
  const double total = o.arc.back();
  s = std::fmod(std::fmod(s, total) + total, total);
  const auto it = std::upper_bound(o.arc.begin(), o.arc.end(), s);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(it - o.arc.begin()) - 1, o.p.size() - 1);
  const Eigen::Vector2d d = o.segment(i);
  const Eigen::Vector2d x = o.p[i] + (s - o.arc[i]) / (o.arc[i + 1] - o.arc[i]) * d;
  const Eigen::Vector2d t = d.normalized();
  return SectionPoint{x.x(), x.y(), t.x(), t.y(), 0.0};
}

double Section::arc_position(double eta, double zeta) const {
  const OutlinePolygon o(*this);
  double best = std::numeric_limits<double>::infinity(), where = 0.0;
  const Eigen::Vector2d x(eta, zeta);
  for (std::size_t i = 0; i < o.p.size(); ++i) {
    const Eigen::Vector2d a = o.p[i], d = o.segment(i);
    const double t = std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double dist = (a + t * d - x).norm();
    if (dist < best) {
      best = dist;
      where = o.arc[i] + t * (o.arc[i + 1] - o.arc[i]);
    }
  }
  return where;
}

double CircleSection::perimeter() const { return std::numbers::pi * diameter_; }

SectionPoint CircleSection::surface_at_arc(double s) const {
  const double total = perimeter();
  s = std::fmod(std::fmod(s, total) + total, total);
  SectionPoint p = at_angle(s / (0.5 * diameter_));
  p.g = 0.0;
  return p;
}

double CircleSection::arc_position(double eta, double zeta) const {
  double a = std::atan2(zeta, eta);
  if (a < 0) a += 2 * std::numbers::pi;
  return a * 0.5 * diameter_;
}

// ---- hollow circle ------------------------------------------------------------------------

HollowCircleSection::HollowCircleSection(double outer_diameter, double inner_diameter)
    : outer_(outer_diameter), inner_(inner_diameter) {
  require_positive(outer_diameter, "hollow circle outer diameter", "m");
  require_positive(inner_diameter, "hollow circle inner diameter", "m");
  if (!(inner_diameter < outer_diameter)) {
    throw InputError(fmt::format("hollow circle inner diameter = {} m: expected less than the outer diameter {} m",
                                 inner_diameter, outer_diameter));
  }
}

SectionProperties HollowCircleSection::properties(double poisson_ratio) const {
  require_poisson(poisson_ratio);
  const double D2 = outer_ * outer_, d2 = inner_ * inner_;
  SectionProperties p;
  p.area = kPi * (D2 - d2) / 4.0;
  p.second_moment_eta = p.second_moment_zeta = kPi * (D2 * D2 - d2 * d2) / 64.0;
  p.torsion_constant = kPi * (D2 * D2 - d2 * d2) / 32.0;  // polar moment: no warping
  // Cowper (1966), hollow circle, m = d/D (m = 0: the solid circle's value).
  const double m2 = d2 / D2, nu = poisson_ratio, f = (1.0 + m2) * (1.0 + m2);
  p.shear_coefficient_eta = p.shear_coefficient_zeta =
      6.0 * (1.0 + nu) * f / ((7.0 + 6.0 * nu) * f + (20.0 + 12.0 * nu) * m2);
  return p;
}

double HollowCircleSection::torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const {
  const double r = std::hypot(eta, zeta);
  if (!(r <= 0.5 * outer_ * (1.0 + 1e-6) && r >= 0.5 * inner_ * (1.0 - 1e-6))) {
    throw InputError(fmt::format("point (eta, zeta) = ({}, {}) m lies outside the wall of the tube {} x {} m "
                                 "(outer x inner diameter)",
                                 eta, zeta, outer_, inner_));
  }
  return eta * t_zeta - zeta * t_eta;  // no warping, as the solid circle
}

std::vector<std::pair<double, double>> HollowCircleSection::outline(int count) const {
  return CircleSection(outer_).outline(count);
}

double HollowCircleSection::perimeter() const { return kPi * outer_; }

SectionPoint HollowCircleSection::surface_at_arc(double s) const { return CircleSection(outer_).surface_at_arc(s); }

double HollowCircleSection::arc_position(double eta, double zeta) const {
  return CircleSection(outer_).arc_position(eta, zeta);
}

SectionPoint HollowCircleSection::at_angle(double angle_rad, Wall wall) const {
  if (!std::isfinite(angle_rad)) {
    throw InputError(fmt::format("hollow circle sensor angle = {} rad: expected a finite angle", angle_rad));
  }
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  if (wall == Wall::outer) return surface_point(*this, 0.5 * outer_ * c, 0.5 * outer_ * s, c, s);
  return surface_point(*this, 0.5 * inner_ * c, 0.5 * inner_ * s, -c, -s);  // normal toward the axis
}

// ---- box ------------------------------------------------------------------------------------

BoxSection::BoxSection(double width, double height, double side_wall, double flange_wall)
    : width_(width), height_(height), side_wall_(side_wall), flange_wall_(flange_wall) {
  require_positive(width, "box width", "m");
  require_positive(height, "box height", "m");
  require_positive(side_wall, "box side wall", "m");
  require_positive(flange_wall, "box flange wall", "m");
  if (!(2.0 * side_wall < width)) {
    throw InputError(fmt::format("box side wall = {} m: expected less than half the width {} m", side_wall, width));
  }
  if (!(2.0 * flange_wall < height)) {
    throw InputError(
        fmt::format("box flange wall = {} m: expected less than half the height {} m", flange_wall, height));
  }
}

namespace {
/// Bredt's thin-walled quantities of a box: enclosed mid-line area and J = 4 A_m^2 / sum(s/t).
struct BoxBredt {
  double enclosed, J;
};
BoxBredt box_bredt(double W, double H, double ts, double tf) {
  const double a = W - ts, b = H - tf;  // mid-line sides
  const double enclosed = a * b;
  return {enclosed, 4.0 * enclosed * enclosed / (2.0 * b / ts + 2.0 * a / tf)};
}
}  // namespace

SectionProperties BoxSection::properties(double poisson_ratio) const {
  require_poisson(poisson_ratio);
  const double W = width_, H = height_, w = W - 2.0 * side_wall_, h = H - 2.0 * flange_wall_;
  SectionProperties p;
  p.area = W * H - w * h;
  p.second_moment_eta = (H * W * W * W - h * w * w * w) / 12.0;
  p.second_moment_zeta = (W * H * H * H - w * h * h * h) / 12.0;
  p.torsion_constant = box_bredt(W, H, side_wall_, flange_wall_).J;
  // Documented estimate: the walls parallel to the force carry the shear (k = their area / A).
  p.shear_coefficient_zeta = 2.0 * side_wall_ * H / p.area;
  p.shear_coefficient_eta = 2.0 * flange_wall_ * W / p.area;
  return p;
}

double BoxSection::torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const {
  const double a = 0.5 * width_, b = 0.5 * height_, tol = 1e-6 * std::max(a, b);
  const double depth_side = a - std::abs(eta), depth_flange = b - std::abs(zeta);  // into the wall
  const bool inside = depth_side >= -tol && depth_flange >= -tol &&
                      (depth_side <= side_wall_ + tol || depth_flange <= flange_wall_ + tol);
  if (!inside) {
    throw InputError(fmt::format("point (eta, zeta) = ({}, {}) m lies outside the walls of the {} x {} m box", eta,
                                 zeta, width_, height_));
  }
  const BoxBredt bredt = box_bredt(width_, height_, side_wall_, flange_wall_);
  // The wall the point is in (at a corner: the one it is relatively less deep in), and the
  // direction of the counter-clockwise shear flow along it.
  const bool side = depth_side / side_wall_ <= depth_flange / flange_wall_;
  double dir_eta = 0.0, dir_zeta = 0.0;
  if (side)
    dir_zeta = eta > 0.0 ? 1.0 : -1.0;
  else
    dir_eta = zeta > 0.0 ? -1.0 : 1.0;
  const double t = side ? side_wall_ : flange_wall_;
  return bredt.J / (2.0 * bredt.enclosed * t) * (dir_eta * t_eta + dir_zeta * t_zeta);
}

std::vector<std::pair<double, double>> BoxSection::outline(int count) const {
  return RectangleSection(width_, height_).outline(count);
}

SectionPoint BoxSection::on_side(Side side, double offset) const {
  SectionPoint p = RectangleSection(width_, height_).on_side(side, offset);  // checks the offset
  p.g = torsion_coefficient(p.eta, p.zeta, p.t_eta, p.t_zeta);
  return p;
}

// ---- polygon --------------------------------------------------------------------------------

namespace {
double signed_area(const PolygonSection::Loop& loop) {
  double twice = 0.0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const auto [x0, y0] = loop[i];
    const auto [x1, y1] = loop[(i + 1) % loop.size()];
    twice += x0 * y1 - x1 * y0;
  }
  return 0.5 * twice;
}

void check_loop(PolygonSection::Loop& loop, const std::string& what, bool counter_clockwise) {
  if (loop.size() < 3) {
    throw InputError(fmt::format("polygon section {}: {} vertices: expected at least 3", what, loop.size()));
  }
  for (std::size_t i = 0; i < loop.size(); ++i) {
    if (!(std::isfinite(loop[i].first) && std::isfinite(loop[i].second))) {
      throw InputError(fmt::format("polygon section {}: vertex {} = ({}, {}): expected finite coordinates in m",
                                   what, i + 1, loop[i].first, loop[i].second));
    }
  }
  const double a = signed_area(loop);
  if (!(a != 0.0)) throw InputError(fmt::format("polygon section {}: zero area: expected a closed polygon", what));
  if ((a > 0.0) != counter_clockwise) std::reverse(loop.begin(), loop.end());
}
}  // namespace

PolygonSection::PolygonSection(Loop outer, std::vector<Loop> holes) : outer_(std::move(outer)), holes_(std::move(holes)) {
  check_loop(outer_, "outer boundary", true);
  for (std::size_t k = 0; k < holes_.size(); ++k) check_loop(holes_[k], fmt::format("hole {}", k + 1), false);
}

double PolygonSection::area() const {
  double a = signed_area(outer_);
  for (const Loop& h : holes_) a += signed_area(h);  // clockwise: negative
  return a;
}

SectionProperties PolygonSection::properties(double) const {
  throw InputError(
      "polygon section: no closed-form torsion constant or shear coefficients: analyse the section "
      "(beamsense::section AnalysedSection; a config does so unless coefficients: closed_form)");
}

double PolygonSection::torsion_coefficient(double, double, double, double) const {
  throw InputError(
      "polygon section: no closed-form torsion coefficient g: analyse the section "
      "(beamsense::section AnalysedSection; a config does so unless coefficients: closed_form)");
}

std::vector<std::pair<double, double>> PolygonSection::outline(int) const { return outer_; }

}  // namespace beamsense
