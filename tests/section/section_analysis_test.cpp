// Section analysis (section_analysis.hpp) against closed forms computed here: Saint-Venant
// torsion of the circle, ellipse, tube and rectangle (series), Bredt, thin-walled shear centre of
// a channel, the parabolic flexural shear of a slender rectangle, energy shear coefficients.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "beamsense/core/error.hpp"
#include "beamsense/core/geometry.hpp"
#include "beamsense/section/section_analysis.hpp"

using namespace beamsense;

namespace {

constexpr double kPi = std::numbers::pi;

double rel(double x, double ref) { return std::abs(x - ref) / std::abs(ref); }

/// Saint-Venant torsion constant of a b x t rectangle (b >= t), Timoshenko & Goodier sec. 109:
/// J = b t^3 / 3 [1 - 192 t / (pi^5 b) sum_{n odd} tanh(n pi b / (2 t)) / n^5].
double rectangle_J(double b, double t) {
  if (b < t) std::swap(b, t);
  double sum = 0.0;
  for (int n = 1; n < 200; n += 2) sum += std::tanh(n * kPi * b / (2 * t)) / std::pow(n, 5);
  return b * t * t * t / 3.0 * (1.0 - 192.0 * t / (std::pow(kPi, 5) * b) * sum);
}

/// Ellipse of semi-axes a (eta), b (zeta) as a polygon of n vertices.
PolygonShape ellipse(double a, double b, int n) {
  PolygonShape p;
  for (int k = 0; k < n; ++k) {
    const double th = 2 * kPi * k / n;
    p.outer.emplace_back(a * std::cos(th), b * std::sin(th));
  }
  return p;
}

/// Channel: web (thickness t) along zeta with its mid-line at eta = 0, flanges (thickness t)
/// with mid-lines at zeta = +-h/2 reaching to eta = b; opening toward +eta.
PolygonShape channel(double h, double b, double t) {
  PolygonShape p;
  p.outer = {{-t / 2, -h / 2 - t / 2}, {b, -h / 2 - t / 2}, {b, -h / 2 + t / 2}, {t / 2, -h / 2 + t / 2},
             {t / 2, h / 2 - t / 2},   {b, h / 2 - t / 2},  {b, h / 2 + t / 2},  {-t / 2, h / 2 + t / 2}};
  return p;
}

SectionAnalysisOptions opts(double size, double nu = 0.3) {
  SectionAnalysisOptions o;
  o.poisson_ratio = nu;
  o.mesh.size = size;
  return o;
}

template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

}  // namespace

// ---- geometry ---------------------------------------------------------------------------------

TEST(SectionAnalysis, CircleGeometryAndTorsion) {
  const double d = 0.0725, R = d / 2;
  const SectionAnalysis s(CircleShape{d}, opts(d / 24));
  EXPECT_LT(rel(s.area(), kPi * R * R), 1e-5);
  EXPECT_NEAR(s.centroid().norm(), 0.0, 1e-12);
  EXPECT_LT(rel(s.second_moments_centroid()(0, 0), kPi * std::pow(d, 4) / 64), 1e-5);
  EXPECT_LT(rel(s.second_moments_centroid()(1, 1), kPi * std::pow(d, 4) / 64), 1e-5);
  EXPECT_NEAR(s.second_moments_centroid()(0, 1), 0.0, 1e-12 * std::pow(d, 4));
  EXPECT_LT(rel(s.torsion_constant(), kPi * std::pow(d, 4) / 32), 5e-3);
  EXPECT_LT(rel(s.torsion_constant(), kPi * std::pow(d, 4) / 32), 1e-4);  // measured: far better
  EXPECT_LT(s.shear_centre().norm(), 1e-9 * d);
  EXPECT_LT(s.flexural_centre().norm(), 1e-9 * d);
}

TEST(SectionAnalysis, CircleSurfaceShearPerTwistIsTheRadius) {
  const double d = 0.0725, R = d / 2;
  const SectionAnalysis s(CircleShape{d}, opts(d / 24));
  for (double a : {0.0, 0.3, 1.0, 2.2, 3.5, 5.9}) {
    const double eta = R * std::cos(a), zeta = R * std::sin(a);
    const SurfaceCoefficients c = s.surface_coefficients(eta, zeta, -std::sin(a), std::cos(a), 26.9e9);
    // The exact warping (0) is in the finite-element space: g = R to round-off (measured 2e-15).
    EXPECT_NEAR(c.g, R, 1e-9 * R) << "angle " << a;
    EXPECT_NEAR(c.eta_centroid, eta, 1e-12);
    EXPECT_NEAR(c.zeta_centroid, zeta, 1e-12);
    // Clockwise tangent: the opposite sign.
    EXPECT_NEAR(s.surface_coefficients(eta, zeta, std::sin(a), -std::cos(a), 26.9e9).g, -R, 1e-9 * R);
  }
}

TEST(SectionAnalysis, RectangleTorsionAgainstTheSaintVenantSeries) {
  for (double aspect : {1.0, 3.0, 10.0}) {
    const double t = 0.01, b = aspect * t;
    const SectionAnalysis s(RectangleShape{b, t}, opts(t / 8));
    const double ref = rectangle_J(b, t);
    EXPECT_LT(rel(s.torsion_constant(), ref), 5e-3) << "aspect " << aspect;
    EXPECT_LT(rel(s.area(), b * t), 1e-12);
    EXPECT_LT(s.shear_centre().norm(), 1e-9 * b) << "symmetric section";
    // Turned by 90 degrees (thickness along eta): the same J.
    const SectionAnalysis turned(RectangleShape{t, b}, opts(t / 8));
    EXPECT_LT(rel(turned.torsion_constant(), ref), 5e-3);
  }
}

/// Warping constant int psi^2 dA of the rectangle |x| <= a, |y| <= b from its Saint-Venant
/// warping function (Timoshenko & Goodier sec. 109, u = phi' psi):
/// psi = x y - 32 a^2 / pi^3 sum_{n odd} (-1)^((n-1)/2) sin(n pi x / 2a) sinh(n pi y / 2a) / (n^3 cosh(n pi b / 2a)),
/// integrated by 64 x 64-point Gauss-Legendre (psi is smooth): independent of the section FE.
double rectangle_warping_constant(double a, double b) {
  // Gauss-Legendre nodes on [-1, 1] by Newton on P_n.
  const int n = 64;
  std::vector<double> x(n), w(n);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[static_cast<std::size_t>(i)] = z;
    w[static_cast<std::size_t>(i)] = 2 / ((1 - z * z) * dp * dp);
  }
  auto psi = [&](double X, double Y) {
    double sum = 0.0;
    for (int m = 1; m < 400; m += 2) {
      const double k = m * kPi / (2 * a);
      // sinh(k Y) / cosh(k b) without overflow: |Y| <= b.
      const double ratio = (std::exp(k * (Y - b)) - std::exp(-k * (Y + b))) / (1 + std::exp(-2 * k * b));
      sum += ((m / 2) % 2 == 0 ? 1.0 : -1.0) * std::sin(k * X) * ratio / (m * m * m);
    }
    return X * Y - 32 * a * a / (kPi * kPi * kPi) * sum;
  };
  double gamma = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double v = psi(a * x[static_cast<std::size_t>(i)], b * x[static_cast<std::size_t>(j)]);
      gamma += w[static_cast<std::size_t>(i)] * w[static_cast<std::size_t>(j)] * v * v;
    }
  return gamma * a * b;
}

// The warping constant against closed forms: zero for a circle, k^2 pi a^3 b^3 / 24 for an
// ellipse (w = -k eta zeta), the series above for rectangles, b^3 t^3 / 144 for a thin strip.
TEST(SectionAnalysis, WarpingConstantAgainstClosedForms) {
  const double R = 0.02;
  const SectionAnalysis circle(CircleShape{R}, opts(R / 10));
  EXPECT_LT(circle.warping_constant(), 1e-6 * kPi * std::pow(R, 6) / 2) << circle.warping_constant();
  const double a = 0.04, b = 0.02, k = (a * a - b * b) / (a * a + b * b);
  const SectionAnalysis ell(ellipse(a, b, 400), opts(b / 10));
  EXPECT_LT(rel(ell.warping_constant(), k * k * kPi * std::pow(a * b, 3) / 24), 5e-3) << ell.warping_constant();
  for (double aspect : {1.0, 3.0, 10.0}) {
    const double t = 0.01, w = aspect * t;
    const double ref = rectangle_warping_constant(t / 2, w / 2);
    // (t / 16: the square's small Gamma is a difference of near terms; t / 8 leaves 0.6 % there)
    const SectionAnalysis s(RectangleShape{w, t}, opts(t / 16));
    EXPECT_LT(rel(s.warping_constant(), ref), 5e-3) << "aspect " << aspect << ": " << s.warping_constant() << " vs " << ref;
    const SectionAnalysis turned(RectangleShape{t, w}, opts(t / 16));
    EXPECT_LT(rel(turned.warping_constant(), ref), 5e-3) << "aspect " << aspect << " turned";
  }
  // The series against the thin-strip limit b^3 t^3 / 144 (a check of the reference itself).
  EXPECT_LT(rel(rectangle_warping_constant(0.0005, 0.05), std::pow(0.1 * 0.001, 3) / 144), 0.03);
}

TEST(SectionAnalysis, RectangleSurfaceShearMatchesTheSeriesOfGeometry) {
  // g at the middle of the long side, against RectangleSection's series (geometry.cpp).
  const double W = 0.1, T = 0.01;
  const SectionAnalysis s(RectangleShape{W, T}, opts(T / 8));
  const RectangleSection section(W, T);
  const double ref = section.torsion_coefficient(0.0, T / 2, -1.0, 0.0);
  const double g = s.surface_coefficients(0.0, T / 2, -1.0, 0.0, 1.0).g;
  EXPECT_LT(rel(g, ref), 1e-2);
  EXPECT_GT(g, 0.9 * T);  // close to the full thickness (CONVENTIONS.md)
}

TEST(SectionAnalysis, DefaultMeshReadsTheShortSideWithinAQuarterPercent) {
  // A side rosette (middle of the short side) of the Princeton strip, 12.7 x 3.175 mm, on the
  // default mesh: its g against the series. At T/8 it was 0.70 % high (docs/section.md).
  const double W = 0.0127, T = 0.003175;
  SectionAnalysisOptions o;
  o.poisson_ratio = 0.3;
  const SectionAnalysis s(RectangleShape{W, T}, o);
  const RectangleSection section(W, T);
  const double ref = section.torsion_coefficient(W / 2, 0.0, 0.0, 1.0);
  const double g = s.surface_coefficients(W / 2, 0.0, 0.0, 1.0, 1.0).g;
  EXPECT_LT(std::abs(rel(g, ref)), 2.5e-3) << "g " << g << " series " << ref;
}

TEST(SectionAnalysis, EllipseWarpingAndSurfaceShear) {
  // Saint-Venant: J = pi a^3 b^3/(a^2 + b^2), w = -(a^2 - b^2)/(a^2 + b^2) eta zeta,
  // g at the end of the minor axis = 2 a^2 b / (a^2 + b^2). A polygon, meshed by Delaunay.
  const double a = 0.04, b = 0.02;
  const SectionAnalysis s(ellipse(a, b, 400), opts(b / 10));
  EXPECT_LT(rel(s.torsion_constant(), kPi * std::pow(a * b, 3) / (a * a + b * b)), 5e-3);
  const double k = (a * a - b * b) / (a * a + b * b);
  EXPECT_NEAR(s.warping(0.5 * a, 0.4 * b), -k * 0.5 * a * 0.4 * b, 2e-3 * a * b);
  const double g = s.surface_coefficients(0.0, b, -1.0, 0.0, 1.0).g;
  EXPECT_LT(rel(g, 2 * a * a * b / (a * a + b * b)), 1e-2);
  EXPECT_LT(s.shear_centre().norm(), 1e-4 * a);
}

TEST(SectionAnalysis, HollowCircleAndThinTube) {
  const double D = 0.1, d = 0.06;
  const SectionAnalysis s(HollowCircleShape{D, d}, opts((D - d) / 8));
  EXPECT_LT(rel(s.torsion_constant(), kPi * (std::pow(D, 4) - std::pow(d, 4)) / 32), 5e-3);
  EXPECT_LT(rel(s.area(), kPi * (D * D - d * d) / 4), 1e-5);
  EXPECT_LT(s.shear_centre().norm(), 1e-9 * D);
  // Thin-walled tube against Bredt: J = 4 A_m^2 t / perimeter = 2 pi R_m^3 t.
  const double t = 0.0025, Rm = (D - t) / 2;
  const SectionAnalysis tube(HollowCircleShape{D, D - 2 * t}, opts(t / 2));
  EXPECT_LT(rel(tube.torsion_constant(), 2 * kPi * Rm * Rm * Rm * t), 5e-3);
  // g at the outer surface: R_o (no warping).
  EXPECT_NEAR(tube.surface_coefficients(D / 2, 0.0, 0.0, 1.0, 1.0).g, D / 2, 1e-4 * D);
}

TEST(SectionAnalysis, ThinWalledBoxAgainstBredt) {
  // Bredt neglects the corners: the gap is O(t / H) (measured: 2.6 %, 1.2 %, 0.60 % for t = 4, 2,
  // 1 mm; docs/section.md), so a thin wall here.
  const double W = 0.1, H = 0.06, t = 0.001;
  const SectionAnalysis box(BoxShape{W, H, t, t}, opts(t / 2));
  const double Am = (W - t) * (H - t), perimeter = 2 * ((W - t) + (H - t));
  const double bredt = 4 * Am * Am * t / perimeter;
  EXPECT_LT(rel(box.torsion_constant(), bredt), 1e-2);
  EXPECT_LT(box.shear_centre().norm(), 1e-9 * W);
  // The same box as a polygon with a hole (Delaunay mesher): the same J.
  PolygonShape p;
  p.outer = {{-W / 2, -H / 2}, {W / 2, -H / 2}, {W / 2, H / 2}, {-W / 2, H / 2}};
  p.holes = {{{-W / 2 + t, -H / 2 + t}, {W / 2 - t, -H / 2 + t}, {W / 2 - t, H / 2 - t}, {-W / 2 + t, H / 2 - t}}};
  const SectionAnalysis poly(p, opts(t / 2));
  EXPECT_LT(rel(poly.torsion_constant(), box.torsion_constant()), 5e-3);
  EXPECT_LT(rel(poly.area(), W * H - (W - 2 * t) * (H - 2 * t)), 1e-12);
  EXPECT_LT(poly.shear_centre().norm(), 1e-3 * W);
}

// ---- shear centre -----------------------------------------------------------------------------

TEST(SectionAnalysis, ChannelShearCentreAgainstThinWalledTheory) {
  // Thin-walled theory: e = 3 b^2 / (h + 6 b) from the web's mid-line, away from the flanges.
  const double h = 0.1, b = 0.05, t = 0.002;
  const SectionAnalysis s(channel(h, b, t), opts(t / 2, 0.0));
  const double e = 3 * b * b / (h + 6 * b);
  EXPECT_LT(rel(-s.shear_centre().x(), e), 2e-2) << s.shear_centre().transpose();
  EXPECT_NEAR(s.shear_centre().y(), 0.0, 1e-3 * h);
  // nu = 0: the flexural centre is the Trefftz shear centre.
  EXPECT_NEAR(s.flexural_centre().x(), s.shear_centre().x(), 1e-9 * h);
  // With Poisson's ratio: close to it (the definitions differ by terms in nu).
  const SectionAnalysis s3(channel(h, b, t), opts(t / 2, 0.3));
  EXPECT_NEAR(s3.shear_centre().x(), s.shear_centre().x(), 1e-9 * h);
  EXPECT_LT(rel(s3.flexural_centre().x(), s.shear_centre().x()), 2e-2);
}

TEST(SectionAnalysis, UnequalAngleShearCentreAtTheCornerOfTheMidLines) {
  // Thin-walled theory: the shear flow of an angle runs along its two legs, so the shear centre
  // is where their mid-lines meet. An unequal angle has no symmetry and a product moment, which
  // exercises the I~yz terms of the Trefftz formula. Measured offset 0.06 mm (t = 2 mm; it
  // falls as t^2: 0.23, 0.057, 0.014 mm for t = 4, 2, 1 mm).
  // The corner away from the origin (so that the warping about the origin is not already the
  // one about the shear centre).
  const double a = 0.1, b = 0.06, t = 0.002;
  const Eigen::Vector2d corner(-0.03, 0.02);
  PolygonShape p;
  p.outer = {{-t / 2, -t / 2}, {a, -t / 2}, {a, t / 2}, {t / 2, t / 2}, {t / 2, b}, {-t / 2, b}};
  for (auto& v : p.outer) v += corner;
  const SectionAnalysis s(p, opts(t / 2));
  EXPECT_GT(std::abs(s.second_moments_centroid()(0, 1)), 0.3 * std::sqrt(s.second_moments_centroid().determinant()));
  EXPECT_LT((s.shear_centre() - corner).norm(), 0.4e-3) << s.shear_centre().transpose();
  EXPECT_LT((s.flexural_centre() - s.shear_centre()).norm(), 0.4e-3);
}

TEST(SectionAnalysis, ShearCentreMovesWithTheSection) {
  // The channel shifted by (d_eta, d_zeta): every point result shifts with it.
  const double h = 0.1, b = 0.05, t = 0.004, de = 0.03, dz = -0.02;
  PolygonShape p = channel(h, b, t), q = p;
  for (auto& v : q.outer) v += Eigen::Vector2d(de, dz);
  const SectionAnalysis s(p, opts(t / 2)), u(q, opts(t / 2));
  EXPECT_NEAR(u.shear_centre().x() - s.shear_centre().x(), de, 1e-6 * h);
  EXPECT_NEAR(u.shear_centre().y() - s.shear_centre().y(), dz, 1e-6 * h);
  EXPECT_NEAR(u.centroid().x() - s.centroid().x(), de, 1e-12);
  EXPECT_LT(rel(u.torsion_constant(), s.torsion_constant()), 1e-6);
  EXPECT_NEAR(u.second_moments_origin()(0, 0),
              u.second_moments_centroid()(0, 0) + u.area() * u.centroid().x() * u.centroid().x(), 1e-15);
}

// ---- flexure ----------------------------------------------------------------------------------

TEST(SectionAnalysis, SlenderRectangleShearAtTheNeutralAxis) {
  // Narrow rectangle (width b along eta, depth d along zeta), unit V_zeta: tau = 3 V / (2 A) at z = 0.
  const double b = 0.01, d = 0.05, A = b * d, G = 26.9e9;
  for (double nu : {0.0, 0.3}) {
    const SectionAnalysis s(RectangleShape{b, d}, opts(b / 8, nu));
    const Eigen::Vector2d tau = s.shear_stress(0.0, 0.0, true);
    EXPECT_LT(rel(tau.y(), 1.5 / A), 2e-2) << "nu " << nu;
    EXPECT_NEAR(tau.x(), 0.0, 1e-3 * 1.5 / A);  // zero by symmetry; a node: one element's gradient
    // On the side surface (eta = b/2), along the tangent +zeta: h = tau / G.
    const SurfaceCoefficients c = s.surface_coefficients(b / 2, 0.0, 0.0, 1.0, G);
    EXPECT_LT(rel(c.h_zeta * G, 1.5 / A), 2e-2);
    EXPECT_NEAR(c.h_eta, 0.0, 5e-3 * 1.5 / (A * G));
  }
  const SectionAnalysis s0(RectangleShape{b, d}, opts(b / 8, 0.0));
  EXPECT_LT(rel(s0.shear_stress(0.0, 0.0, true).y(), 1.5 / A), 1e-3);  // nu = 0: exact parabola
  // Vanishes at the top and bottom (zeta = +-d/2).
  EXPECT_NEAR(s0.shear_stress(0.0, d / 2, true).y(), 0.0, 1e-3 / A);
}

TEST(SectionAnalysis, CircleFlexureWithPoissonAgainstTimoshenkoGoodier) {
  // Timoshenko & Goodier, Theory of Elasticity, bending of a cantilever of circular cross
  // section, for a unit V along zeta:
  //   tau_zeta = (3 + 2 nu)/(8 (1 + nu) I) [R^2 - zeta^2 - (1 - 2 nu)/(3 + 2 nu) eta^2],
  //   tau_eta  = -(1 + 2 nu)/(4 (1 + nu) I) eta zeta.
  const double R = 0.025, I = kPi * std::pow(R, 4) / 4, A = kPi * R * R;
  for (double nu : {0.0, 0.3, 0.45}) {
    auto tz = [&](double y, double z) {
      return (3 + 2 * nu) / (8 * (1 + nu) * I) * (R * R - z * z - (1 - 2 * nu) / (3 + 2 * nu) * y * y);
    };
    auto ty = [&](double y, double z) { return -(1 + 2 * nu) / (4 * (1 + nu) * I) * y * z; };
    const SectionAnalysis s(CircleShape{2 * R}, opts(R / 12, nu));
    for (auto [y, z] : {std::pair{0.0, 0.0}, {0.4 * R, 0.3 * R}, {-0.2 * R, 0.7 * R}}) {
      // Tolerance 5e-3 / A = 0.3 % of the peak 1.5 / A (the exact field is cubic, not in P2).
      const Eigen::Vector2d tau = s.shear_stress(y, z, true);
      EXPECT_NEAR(tau.y(), tz(y, z), 5e-3 / A) << "nu " << nu;
      EXPECT_NEAR(tau.x(), ty(y, z), 5e-3 / A) << "nu " << nu;
      // A shear force along eta: the same field turned by 90 degrees.
      const Eigen::Vector2d turned = s.shear_stress(-z, y, false);
      EXPECT_NEAR(turned.x(), tz(y, z), 5e-3 / A);
      EXPECT_NEAR(turned.y(), -ty(y, z), 5e-3 / A);
    }
    // Energy shear coefficient of that exact field: k = 1 / (A int tau.tau dA) (midpoint rule).
    double F = 0.0;
    const int n = 400;
    for (int i = 0; i < n; ++i) {
      const double r = (i + 0.5) / n * R;
      for (int j = 0; j < n; ++j) {
        const double th = (j + 0.5) / n * 2 * kPi, y = r * std::cos(th), z = r * std::sin(th);
        F += (tz(y, z) * tz(y, z) + ty(y, z) * ty(y, z)) * r * (R / n) * (2 * kPi / n);
      }
    }
    EXPECT_LT(rel(s.shear_coefficients().y(), 1 / (A * F)), 1e-3) << "nu " << nu;
    EXPECT_LT(rel(s.shear_coefficients().x(), 1 / (A * F)), 1e-3) << "nu " << nu;
  }
}

TEST(SectionAnalysis, EnergyShearCoefficientsForNuZero) {
  const SectionAnalysis r(RectangleShape{0.02, 0.05}, opts(0.0025, 0.0));
  EXPECT_LT(rel(r.shear_coefficients().x(), 5.0 / 6), 5e-3);
  EXPECT_LT(rel(r.shear_coefficients().y(), 5.0 / 6), 5e-3);
  const SectionAnalysis c(CircleShape{0.05}, opts(0.05 / 24, 0.0));
  EXPECT_LT(rel(c.shear_coefficients().x(), 6.0 / 7), 5e-3);
  EXPECT_LT(rel(c.shear_coefficients().y(), 6.0 / 7), 5e-3);
  EXPECT_NEAR(c.shear_compliance()(0, 1), 0.0, 1e-9 * c.shear_compliance()(0, 0));
}

TEST(SectionAnalysis, ClassicalShearCoefficientsDoNotDependOnPoissonsRatio) {
  // The flexure field is linear in nu/(2(1+nu)): its nu = 0 part gives 5/6 and 6/7 whatever
  // the analysis's nu, and equals a separate nu = 0 analysis.
  for (const double nu : {0.0, 0.3, 0.45}) {
    const SectionAnalysis r(RectangleShape{0.02, 0.05}, opts(0.0025, nu));
    const SectionAnalysis plain(RectangleShape{0.02, 0.05}, opts(0.0025, 0.0));
    EXPECT_NEAR(r.classical_shear_coefficients().x(), plain.shear_coefficients().x(), 1e-12) << nu;
    EXPECT_NEAR(r.classical_shear_coefficients().y(), plain.shear_coefficients().y(), 1e-12) << nu;
    EXPECT_LT(rel(r.classical_shear_coefficients().y(), 5.0 / 6), 5e-3) << nu;
    const SectionAnalysis c(CircleShape{0.05}, opts(0.05 / 24, nu));
    EXPECT_LT(rel(c.classical_shear_coefficients().x(), 6.0 / 7), 5e-3) << nu;
  }
  // With nu > 0 the energy coefficient of a wide section falls well below it (docs/section.md).
  const SectionAnalysis wide(RectangleShape{0.1, 0.01}, opts(0.00125, 0.3));
  EXPECT_LT(wide.shear_coefficients().y(), 0.3);
  EXPECT_GT(wide.classical_shear_coefficients().y(), 0.8);
}

TEST(SectionAnalysis, AnalysedSectionTakesJAndGFromTheAnalysis) {
  // NACA 0012: the thin-section estimates of geometry.cpp are 2.25 % high in J and 2.7 % in g at
  // x/c = 0.3 (docs/section.md); the analysed section carries the FE values.
  auto naca = std::make_shared<const NacaSection>("0012", 0.5, 0.25);
  const AnalysedSection analysed(naca, opts(0.5 / 160));
  EXPECT_EQ(analysed.type(), "naca");
  EXPECT_EQ(&analysed.geometry(), naca.get());
  const SectionProperties fe = analysed.properties(0.3), closed = naca->properties(0.3);
  EXPECT_DOUBLE_EQ(fe.torsion_constant, analysed.analysis().torsion_constant());
  EXPECT_GT(closed.torsion_constant / fe.torsion_constant, 1.015);
  EXPECT_EQ(fe.area, closed.area);  // the geometry's integrals
  EXPECT_EQ(fe.second_moment_zeta, closed.second_moment_zeta);
  const SectionPoint p = naca->on_surface(0.3, NacaSection::Surface::upper);
  const double g = analysed.torsion_coefficient(p.eta, p.zeta, p.t_eta, p.t_zeta);
  EXPECT_EQ(g, analysed.analysis().surface_coefficients(p, 1.0).g);
  EXPECT_GT(p.g / g, 1.015);
  EXPECT_LT(p.g / g, 1.04);
  // at_arc takes the geometry's point and the analysis's g.
  const SectionPoint q = analysed.at_arc(0.3);
  const SectionPoint q0 = naca->surface_at_arc(0.3);
  EXPECT_EQ(q.eta, q0.eta);
  EXPECT_EQ(q.g, analysed.torsion_coefficient(q.eta, q.zeta, q.t_eta, q.t_zeta));
  EXPECT_NE(input_error([] { AnalysedSection(nullptr); }).find("no geometry"), std::string::npos);
  // A polygon has no closed form; analysed, its area and J come from the FE.
  auto square = std::make_shared<const PolygonSection>(
      PolygonSection::Loop{{0.01, -0.01}, {0.01, 0.01}, {-0.01, 0.01}, {-0.01, -0.01}});
  const AnalysedSection sq(square, opts(0.001));
  EXPECT_NEAR(sq.properties(0.3).area, 4e-4, 1e-16);
  EXPECT_LT(rel(sq.properties(0.3).torsion_constant, rectangle_J(0.02, 0.02)), 5e-3);
  EXPECT_NE(input_error([&] { (void)sq.properties(0.6); }).find("Poisson"), std::string::npos);
}

TEST(SectionAnalysis, AdapterForTheNewSectionsOfGeometry) {
  const HollowCircleSection tube(0.1, 0.08);
  const auto t = std::get<HollowCircleShape>(shape_of(tube));
  EXPECT_EQ(t.outer_diameter, 0.1);
  EXPECT_EQ(t.inner_diameter, 0.08);
  const BoxSection box(0.1, 0.06, 0.002, 0.003);
  const auto b = std::get<BoxShape>(shape_of(box));
  EXPECT_EQ(b.side_wall, 0.002);
  EXPECT_EQ(b.flange_wall, 0.003);
  const PolygonSection holed({{0.02, -0.02}, {0.02, 0.02}, {-0.02, 0.02}, {-0.02, -0.02}},
                             {{{0.01, 0.01}, {-0.01, 0.01}, {-0.01, -0.01}, {0.01, -0.01}}});
  const auto p = std::get<PolygonShape>(shape_of(holed));
  ASSERT_EQ(p.holes.size(), 1u);
  EXPECT_EQ(p.holes[0].size(), 4u);
  const SectionAnalysis a = analyse_section(holed, opts(0.002));
  EXPECT_NEAR(a.area(), 0.04 * 0.04 - 0.02 * 0.02, 1e-15);
  // Through an AnalysedSection, the adapter sees the geometry.
  const AnalysedSection wrapped(std::make_shared<const HollowCircleSection>(0.1, 0.08));
  EXPECT_TRUE(std::holds_alternative<HollowCircleShape>(shape_of(wrapped)));
}

// ---- principal axes, adapter, NACA --------------------------------------------------------------

TEST(SectionAnalysis, PrincipalAngleStaysInItsRangeForTallSymmetricSections) {
  // Symmetric tall sections: the product moment is +-0 or round-off, axis 1 along zeta; the
  // angle must be +pi/2 (or within round-off of it), never -pi/2 (atan2(-0.0, x < 0) = -pi).
  const PolygonShape channel{{{0.0, -0.05}, {0.025, -0.05}, {0.025, -0.048}, {0.002, -0.048}, {0.002, 0.048},
                              {0.025, 0.048}, {0.025, 0.05}, {0.0, 0.05}},
                             {}};
  for (const SectionShape& shape : {SectionShape{RectangleShape{0.01, 0.05}}, SectionShape{BoxShape{0.02, 0.06, 0.002, 0.002}},
                                    SectionShape{channel}}) {
    const PrincipalAxes p = SectionAnalysis(shape, opts(0.001)).principal_axes();
    EXPECT_GT(p.angle, -0.5 * kPi);
    EXPECT_LE(p.angle, 0.5 * kPi);
    EXPECT_NEAR(std::abs(p.angle), 0.5 * kPi, 1e-6);
    EXPECT_GE(p.moment_1, p.moment_2);
  }
}

TEST(SectionAnalysis, PrincipalAxesOfATurnedRectangle) {
  const double W = 0.06, T = 0.02, a = 0.5;  // turned by 0.5 rad
  PolygonShape p;
  for (auto [x, y] : {std::pair{-W / 2, -T / 2}, {W / 2, -T / 2}, {W / 2, T / 2}, {-W / 2, T / 2}}) {
    p.outer.emplace_back(x * std::cos(a) - y * std::sin(a) + 0.01, x * std::sin(a) + y * std::cos(a));
  }
  const SectionAnalysis s(p, opts(T / 6));
  const PrincipalAxes ax = s.principal_axes();
  EXPECT_NEAR(ax.angle, a, 1e-10);
  EXPECT_LT(rel(ax.moment_1, T * W * W * W / 12), 1e-10);
  EXPECT_LT(rel(ax.moment_2, W * T * T * T / 12), 1e-10);
  EXPECT_NEAR(s.centroid().x(), 0.01, 1e-12);
  const SurfaceCoefficients c = s.surface_coefficients(0.01 + 0.5 * W * std::cos(a), 0.5 * W * std::sin(a),
                                                       -std::sin(a), std::cos(a), 1.0);
  EXPECT_NEAR(c.principal_1, W / 2, 1e-12);
  EXPECT_NEAR(c.principal_2, 0.0, 1e-12);
  EXPECT_LT(rel(s.torsion_constant(), rectangle_J(W, T)), 5e-3);
}

namespace {
/// A Section known only through its outline (an ellipse): the adapter's polygon path.
class EllipseOutline final : public Section {
 public:
  std::string_view type() const override { return "ellipse"; }
  SectionProperties properties(double) const override { return {}; }
  double torsion_coefficient(double, double, double, double) const override { return 0.0; }
  std::vector<std::pair<double, double>> outline(int count) const override {
    std::vector<std::pair<double, double>> out;
    for (int k = 0; k < count; ++k) {
      out.emplace_back(0.03 * std::cos(2 * kPi * k / count), 0.01 * std::sin(2 * kPi * k / count));
    }
    return out;
  }
};
}  // namespace

TEST(SectionAnalysis, AdapterForTheSectionsOfGeometry) {
  const CircleSection circle(0.0725);
  EXPECT_TRUE(std::holds_alternative<CircleShape>(shape_of(circle)));
  const SectionAnalysis c = analyse_section(circle, opts(0.0725 / 24));
  EXPECT_LT(rel(c.torsion_constant(), circle.properties(0.3).torsion_constant), 1e-4);
  // A sensor point of geometry.hpp: the FE g equals the circle's g = R.
  const SectionPoint p = circle.at_angle(0.7);
  EXPECT_NEAR(c.surface_coefficients(p, 26.9e9).g, p.g, 1e-9 * p.g);
  const RectangleSection rect(0.05, 0.01);
  EXPECT_TRUE(std::holds_alternative<RectangleShape>(shape_of(rect)));
  EXPECT_LT(rel(analyse_section(rect, opts(0.01 / 8)).torsion_constant(), rectangle_J(0.05, 0.01)), 5e-3);
  const EllipseOutline ell;
  EXPECT_TRUE(std::holds_alternative<PolygonShape>(shape_of(ell)));
  const SectionAnalysis e = analyse_section(ell, opts(0.001));
  const double a = 0.03, b = 0.01;
  EXPECT_LT(rel(e.torsion_constant(), kPi * std::pow(a * b, 3) / (a * a + b * b)), 5e-3);
  EXPECT_NE(input_error([&] { (void)shape_of(ell, 2); }).find("at least 3"), std::string::npos);
}

TEST(SectionAnalysis, NacaAirfoil) {
  const NacaSection naca("0012", 0.5, 0.25);
  const SectionShape shape = shape_of(naca);
  ASSERT_TRUE(std::holds_alternative<NacaShape>(shape));
  const SectionAnalysis s(shape, opts(0.5 / 80));
  const SectionProperties ref = naca.properties(0.3);  // polygon integrals of geometry.cpp
  EXPECT_LT(rel(s.area(), ref.area), 1e-4);
  EXPECT_LT(rel(s.second_moments_origin()(0, 0), ref.second_moment_eta), 1e-4);
  EXPECT_LT(rel(s.second_moments_origin()(1, 1), ref.second_moment_zeta), 1e-3);
  EXPECT_NEAR(s.centroid().y(), 0.0, 1e-12);
  EXPECT_NEAR(s.shear_centre().y(), 0.0, 1e-9 * 0.5) << "symmetric about the chord";
  EXPECT_GT(s.torsion_constant(), 0.0);
  // Cambered 4- and 5-digit airfoils mesh and solve.
  for (const char* code : {"2412", "23012"}) {
    const SectionAnalysis c(NacaShape{code, 0.5, 0.25}, opts(0.5 / 60));
    EXPECT_LT(rel(c.area(), NacaSection(code, 0.5, 0.25).properties(0.3).area), 1e-4) << code;
    EXPECT_GT(c.torsion_constant(), 0.0);
  }
}

TEST(SectionAnalysis, PropertiesRecord) {
  const SectionAnalysis s(RectangleShape{0.05, 0.02}, opts(0.0025));
  const SectionProperties p = s.properties();
  EXPECT_DOUBLE_EQ(p.area, s.area());
  EXPECT_LT(rel(p.second_moment_eta, 0.02 * std::pow(0.05, 3) / 12), 1e-12);
  EXPECT_LT(rel(p.second_moment_zeta, 0.05 * std::pow(0.02, 3) / 12), 1e-12);
  EXPECT_DOUBLE_EQ(p.torsion_constant, s.torsion_constant());
  EXPECT_DOUBLE_EQ(p.shear_coefficient_eta, s.shear_coefficients().x());
}

// ---- bad input ----------------------------------------------------------------------------------

TEST(SectionAnalysis, BadInputIsRefusedWithAClearMessage) {
  auto msg = [](const SectionShape& shape, SectionAnalysisOptions o = {}) {
    return input_error([&] { SectionAnalysis s(shape, o); });
  };
  EXPECT_NE(msg(CircleShape{0.0}).find("circle diameter = 0: expected a finite value > 0"), std::string::npos);
  EXPECT_NE(msg(CircleShape{std::nan("")}).find("circle diameter"), std::string::npos);
  EXPECT_NE(msg(HollowCircleShape{0.1, 0.1}).find("expected 0 <= inner < outer"), std::string::npos);
  EXPECT_NE(msg(BoxShape{0.1, 0.1, 0.06, 0.01}).find("2 side_wall < width"), std::string::npos);
  EXPECT_NE(msg(RectangleShape{0.1, -1}).find("rectangle thickness"), std::string::npos);
  EXPECT_NE(msg(NacaShape{"12x4", 1.0, 0.25}).find("12x4"), std::string::npos);
  PolygonShape line;
  line.outer = {{0, 0}, {1, 0}, {2, 0}};
  EXPECT_NE(msg(line).find("zero area"), std::string::npos);
  PolygonShape two;
  two.outer = {{0, 0}, {1, 0}};
  EXPECT_NE(msg(two).find("expected at least 3"), std::string::npos);
  PolygonShape bowtie;
  bowtie.outer = {{0, 0}, {2, 0}, {0, 1}, {1, 1}};  // edges 1-2 and 3-0 cross
  EXPECT_NE(msg(bowtie).find("intersect: expected a simple"), std::string::npos);
  PolygonShape square;
  square.outer = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  PolygonShape outside = square;
  outside.holes = {{{2, 2}, {3, 2}, {3, 3}}};
  EXPECT_NE(msg(outside).find("outside the outer boundary"), std::string::npos);
  PolygonShape crossing = square;
  crossing.holes = {{{0.5, 0.5}, {1.5, 0.5}, {0.5, 0.8}}};
  EXPECT_NE(msg(crossing).find("strictly inside"), std::string::npos);
  PolygonShape overlap = square;
  overlap.holes = {{{0.2, 0.2}, {0.6, 0.2}, {0.6, 0.6}, {0.2, 0.6}}, {{0.4, 0.4}, {0.8, 0.4}, {0.8, 0.8}, {0.4, 0.8}}};
  EXPECT_NE(msg(overlap).find("expected disjoint holes"), std::string::npos);
  SectionAnalysisOptions negative;
  negative.mesh.size = -1;
  EXPECT_NE(msg(CircleShape{1.0}, negative).find("mesh size = -1"), std::string::npos);
  SectionAnalysisOptions incompressible;
  incompressible.poisson_ratio = 0.5;
  EXPECT_NE(msg(CircleShape{1.0}, incompressible).find("Poisson ratio = 0.5"), std::string::npos);

  const SectionAnalysis s(CircleShape{0.1}, opts(0.01));
  EXPECT_NE(input_error([&] { (void)s.surface_coefficients(0.2, 0.0, 0, 1, 1.0); }).find("not in the section"),
            std::string::npos);
  // Non-finite coordinates: refused too (a NaN once passed as inside and gave NaN values).
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_NE(input_error([&] { (void)s.warping(bad, 0.0); }).find("not in the section"), std::string::npos);
    EXPECT_NE(input_error([&] { (void)s.shear_stress(0.0, bad, true); }).find("not in the section"), std::string::npos);
    EXPECT_NE(input_error([&] { (void)s.surface_coefficients(bad, 0.0, 0, 1, 1.0); }).find("not in the section"),
              std::string::npos);
  }
  EXPECT_NE(input_error([&] { (void)s.surface_coefficients(0.05, 0.0, 0, 0, 1.0); }).find("non-zero direction"),
            std::string::npos);
  EXPECT_NE(input_error([&] { (void)s.surface_coefficients(0.05, 0.0, 0, 1, 0.0); }).find("shear modulus"),
            std::string::npos);
}

// ---- mesh convergence (docs/section.md) --------------------------------------------------------
// Not a check: prints the table of docs/section.md. Run with
//   section_analysis_test --gtest_also_run_disabled_tests --gtest_filter='*ConvergenceTable*'
TEST(SectionAnalysis, DISABLED_ConvergenceTable) {
  std::printf("| case | reference | mesh size | elements | nodes | value | rel. error |\n|---|---|---|---|---|---|---|\n");
  auto row = [](const char* name, const char* ref_name, double size, const SectionAnalysis& s, double value,
                double ref) {
    std::printf("| %s | %s | %.4g m | %zu | %ld | %.6g | %.2e |\n", name, ref_name, size, s.mesh().elements.size(),
                static_cast<long>(s.mesh().nodes.cols()), value, (value - ref) / ref);
  };
  const double d = 0.0725, R = d / 2;
  for (int n : {6, 12, 24, 48}) {
    const SectionAnalysis s(CircleShape{d}, opts(d / n));
    row("circle d = 72.5 mm, J", "pi d^4/32", d / n, s, s.torsion_constant(), kPi * std::pow(d, 4) / 32);
    const double g = s.surface_coefficients(R * std::cos(0.3), R * std::sin(0.3), -std::sin(0.3), std::cos(0.3), 1).g;
    row("circle, g at the surface", "R", d / n, s, g, R);
  }
  for (double aspect : {1.0, 3.0, 10.0}) {
    for (int n : {2, 4, 8}) {
      const double t = 0.01;
      const SectionAnalysis s(RectangleShape{aspect * t, t}, opts(t / n));
      char name[64];
      std::snprintf(name, sizeof name, "rectangle %g:1, J", aspect);
      row(name, "series", t / n, s, s.torsion_constant(), rectangle_J(aspect * t, t));
    }
  }
  for (int n : {1, 2, 4}) {
    const double D = 0.1, t = 0.0025, Rm = (D - t) / 2;
    const SectionAnalysis s(HollowCircleShape{D, D - 2 * t}, opts(t / n));
    row("tube D = 100 mm, t = 2.5 mm, J", "Bredt 2 pi Rm^3 t", t / n, s, s.torsion_constant(), 2 * kPi * Rm * Rm * Rm * t);
    row("tube, J", "pi (D^4 - d^4)/32", t / n, s, s.torsion_constant(),
        kPi * (std::pow(D, 4) - std::pow(D - 2 * t, 4)) / 32);
  }
  for (double t : {0.004, 0.002, 0.001}) {
    for (int n : {1, 2, 4}) {
      const double W = 0.1, H = 0.06;
      const SectionAnalysis s(BoxShape{W, H, t, t}, opts(t / n));
      const double Am = (W - t) * (H - t), per = 2 * ((W - t) + (H - t));
      char name[64];
      std::snprintf(name, sizeof name, "box 100 x 60 x %g mm, J", t * 1e3);
      row(name, "Bredt", t / n, s, s.torsion_constant(), 4 * Am * Am * t / per);
    }
  }
  for (int n : {1, 2, 4}) {
    const double h = 0.1, b = 0.05, t = 0.002;
    const SectionAnalysis s(channel(h, b, t), opts(t / n, 0.0));
    row("channel 100 x 50 x 2 mm, shear centre -eta_s", "3b^2/(h+6b)", t / n, s, -s.shear_centre().x(),
        3 * b * b / (h + 6 * b));
  }
  for (int n : {2, 4, 8}) {
    const double b = 0.01, dd = 0.05;
    const SectionAnalysis s(RectangleShape{b, dd}, opts(b / n, 0.3));
    row("rectangle 10 x 50 mm, nu = 0.3, tau(0,0) of V_zeta", "3V/(2A)", b / n, s, s.shear_stress(0, 0, true).y(),
        1.5 / (b * dd));
  }
  for (int n : {6, 12, 24}) {
    const double R = 0.025, I = kPi * std::pow(R, 4) / 4, nu = 0.3;
    const SectionAnalysis s(CircleShape{2 * R}, opts(R / n, nu));
    row("circle d = 50 mm, nu = 0.3, tau_zeta(0,0) of V_zeta", "T&G (3+2nu)R^2/(8(1+nu)I)", R / n, s,
        s.shear_stress(0, 0, true).y(), (3 + 2 * nu) * R * R / (8 * (1 + nu) * I));
  }
  for (int n : {5, 10, 20}) {
    const double a = 0.04, b = 0.02;
    const SectionAnalysis s(ellipse(a, b, 400), opts(b / n));
    row("ellipse 80 x 40 mm (polygon), J", "pi a^3 b^3/(a^2+b^2)", b / n, s, s.torsion_constant(),
        kPi * std::pow(a * b, 3) / (a * a + b * b));
    row("ellipse, g at (0, b)", "2a^2b/(a^2+b^2)", b / n, s, s.surface_coefficients(0, b, -1, 0, 1).g,
        2 * a * a * b / (a * a + b * b));
  }
  for (int n : {40, 80, 160}) {
    const SectionAnalysis s(NacaShape{"0012", 0.5, 0.25}, opts(0.5 / n));
    const SectionAnalysis fine(NacaShape{"0012", 0.5, 0.25}, opts(0.5 / 320));
    row("NACA 0012 c = 0.5 m, J", "mesh c/320", 0.5 / n, s, s.torsion_constant(), fine.torsion_constant());
  }
}

// Not a check: the FE J and g of NACA sections against NacaSection's estimates (docs/section.md).
//   section_analysis_test --gtest_also_run_disabled_tests --gtest_filter='*NacaAgainstGeometry*'
TEST(SectionAnalysis, DISABLED_NacaAgainstGeometryEstimates) {
  for (const char* code : {"0012", "2412"}) {
    const NacaSection naca(code, 0.5, 0.25);
    const SectionAnalysis s(shape_of(naca), opts(0.5 / 160));
    const double J = naca.properties(0.3).torsion_constant;
    std::printf("NACA %s c = 0.5 m, size c/160: J FE %.6g, NacaSection %.6g (%+.2f %%)\n", code, s.torsion_constant(),
                J, 100 * (J / s.torsion_constant() - 1));
    for (double x : {0.05, 0.1, 0.3, 0.5, 0.7}) {
      for (auto surface : {NacaSection::Surface::upper, NacaSection::Surface::lower}) {
        const SectionPoint p = naca.on_surface(x, surface);
        const double g = s.surface_coefficients(p.eta, p.zeta, p.t_eta, p.t_zeta, 1.0).g;
        std::printf("  x/c %.2f %s: g FE %.6f m, NacaSection %.6f m (%+.2f %%)\n", x,
                    surface == NacaSection::Surface::upper ? "upper" : "lower", g, p.g, 100 * (p.g / g - 1));
      }
    }
  }
}
