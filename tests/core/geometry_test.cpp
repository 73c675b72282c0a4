// Cross-sections and twist, checked against closed forms, classical tables (Timoshenko &
// Goodier, Roark), the NACA definitions and independent numerical solutions written here.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Sparse>
#include <gtest/gtest.h>

#include "beamsense/core/error.hpp"
#include "beamsense/core/geometry.hpp"
#include "error_message.hpp"

using namespace beamsense;
using beamsense::testing::error_message;

namespace {

constexpr double kPi = std::numbers::pi;

/// Shoelace signed area of a closed polygon (positive when counter-clockwise).
double signed_area(const std::vector<std::pair<double, double>>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto [x0, y0] = poly[i];
    const auto [x1, y1] = poly[(i + 1) % poly.size()];
    a += x0 * y1 - x1 * y0;
  }
  return 0.5 * a;
}


}  // namespace

// ---------------------------------------------------------------------------------------------
// Hollow circle, box, polygon

TEST(HollowCircleSection, ClosedFormsAndWalls) {
  const HollowCircleSection tube(0.1, 0.06);
  const SectionProperties p = tube.properties(0.3);
  EXPECT_DOUBLE_EQ(p.area, kPi * (0.01 - 0.0036) / 4);
  EXPECT_DOUBLE_EQ(p.second_moment_zeta, kPi * (1e-4 - 0.06 * 0.06 * 0.06 * 0.06) / 64);
  EXPECT_DOUBLE_EQ(p.torsion_constant, 2 * p.second_moment_zeta);
  // Cowper's tube coefficient: between the thin tube's 0.53 and the solid circle's 0.886 (nu = 0.3).
  const double solid = CircleSection(0.1).properties(0.3).shear_coefficient_zeta;
  EXPECT_LT(p.shear_coefficient_zeta, solid);
  EXPECT_GT(p.shear_coefficient_zeta, 0.53);
  EXPECT_NEAR(HollowCircleSection(0.1, 1e-9).properties(0.3).shear_coefficient_zeta, solid, 1e-12);
  const SectionPoint o = tube.at_angle(kPi / 2), i = tube.at_angle(kPi / 2, HollowCircleSection::Wall::inner);
  EXPECT_NEAR(o.zeta, 0.05, 1e-17);
  EXPECT_NEAR(o.t_eta, -1.0, 1e-15);  // counter-clockwise outside
  EXPECT_NEAR(o.g, 0.05, 1e-17);
  EXPECT_NEAR(i.zeta, 0.03, 1e-17);
  EXPECT_NEAR(i.t_eta, 1.0, 1e-15);  // clockwise on the hole: t = xi x n, n toward the axis
  EXPECT_NEAR(i.g, -0.03, 1e-17);
  EXPECT_NEAR(tube.perimeter(), kPi * 0.1, 1e-15);
  EXPECT_NEAR(tube.at_arc(kPi * 0.025).zeta, 0.05, 1e-15);  // a quarter round: the top
  EXPECT_NE(error_message<InputError>([] { HollowCircleSection(0.1, 0.2); }).find("less than the outer"),
            std::string::npos);
  EXPECT_NE(error_message<InputError>([&] { (void)tube.torsion_coefficient(0.0, 0.0, 1.0, 0.0); }).find("outside"),
            std::string::npos);
}

TEST(BoxSection, ClosedFormsAreExactMomentsAndBredt) {
  const BoxSection box(0.1, 0.06, 0.002, 0.003);
  const SectionProperties p = box.properties(0.3);
  EXPECT_DOUBLE_EQ(p.area, 0.1 * 0.06 - 0.096 * 0.054);
  EXPECT_DOUBLE_EQ(p.second_moment_zeta, (0.1 * std::pow(0.06, 3) - 0.096 * std::pow(0.054, 3)) / 12);
  const double a = 0.098, b = 0.057, Am = a * b, J = 4 * Am * Am / (2 * b / 0.002 + 2 * a / 0.003);
  EXPECT_DOUBLE_EQ(p.torsion_constant, J);
  // Bredt: one shear flow q = T / (2 A_m) around the box, gamma = q / (G t) along it.
  EXPECT_DOUBLE_EQ(box.on_side(BoxSection::Side::top, 0.01).g, J / (2 * Am * 0.003));
  EXPECT_DOUBLE_EQ(box.on_side(BoxSection::Side::left, -0.01).g, J / (2 * Am * 0.002));
  // Against the flow the sign turns.
  EXPECT_DOUBLE_EQ(box.torsion_coefficient(0.0499, 0.0, 0.0, -1.0), -J / (2 * Am * 0.002));
  EXPECT_NE(error_message<InputError>([&] { (void)box.torsion_coefficient(0.0, 0.0, 1.0, 0.0); }).find("outside"),
            std::string::npos);
  EXPECT_NE(error_message<InputError>([] { BoxSection(0.1, 0.06, 0.05, 0.003); }).find("half the width"),
            std::string::npos);
}

TEST(PolygonSection, OrientationAreaAndNoClosedForm) {
  // Given clockwise with a counter-clockwise hole: turned around, area by Green's theorem.
  const PolygonSection p({{-0.02, -0.01}, {-0.02, 0.01}, {0.02, 0.01}, {0.02, -0.01}},
                         {{{-0.005, -0.005}, {0.005, -0.005}, {0.005, 0.005}, {-0.005, 0.005}}});
  EXPECT_GT(signed_area(p.outer()), 0.0);
  EXPECT_LT(signed_area(p.holes()[0]), 0.0);
  EXPECT_NEAR(p.area(), 0.04 * 0.02 - 0.01 * 0.01, 1e-18);
  EXPECT_EQ(p.outline(17).size(), 4u);  // the vertices, exactly
  EXPECT_NEAR(p.perimeter(), 0.12, 1e-15);
  const SectionPoint s = p.surface_at_arc(0.01);  // 10 mm along the first (counter-clockwise) edge
  EXPECT_NEAR(std::hypot(s.t_eta, s.t_zeta), 1.0, 1e-15);
  EXPECT_NE(error_message<InputError>([&] { (void)p.properties(0.3); }).find("no closed-form"), std::string::npos);
  EXPECT_NE(error_message<InputError>([&] { (void)p.at_arc(0.01); }).find("no closed-form"), std::string::npos);
  EXPECT_NE(error_message<InputError>([] { PolygonSection({{0, 0}, {1, 1}}); }).find("at least 3"), std::string::npos);
  EXPECT_NE(error_message<InputError>([] { PolygonSection({{0, 0}, {1, 1}, {2, 2}}); }).find("zero area"),
            std::string::npos);
  EXPECT_NE(error_message<InputError>([] { PolygonSection({{0, 0}, {1, NAN}, {2, 0}}); }).find("vertex 2"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Circle

TEST(CircleSection, SurfacePointsFollowTheFrameConventions) {
  const double d = 0.0725, R = d / 2;
  const CircleSection c(d);
  for (double a : {0.0, 0.3, kPi / 2, 2.0, kPi, 4.0, -1.0}) {
    const SectionPoint p = c.at_angle(a);
    EXPECT_NEAR(p.eta, R * std::cos(a), 1e-15);
    EXPECT_NEAR(p.zeta, R * std::sin(a), 1e-15);
    // Counter-clockwise tangent: perpendicular to the radius, turning +eta into +zeta.
    EXPECT_NEAR(p.t_eta, -std::sin(a), 1e-15);
    EXPECT_NEAR(p.t_zeta, std::cos(a), 1e-15);
    EXPECT_NEAR(p.g, R, 1e-15);  // Saint-Venant, no warping: gamma = R phi'
  }
  // The shear per unit twist rate falls linearly with the radius inside the section.
  EXPECT_NEAR(c.torsion_coefficient(0.25 * R, 0.0, 0.0, 1.0), 0.25 * R, 1e-15);
  EXPECT_NEAR(c.torsion_coefficient(0.0, 0.0, 0.0, 1.0), 0.0, 1e-15);
}

TEST(CircleSection, PropertiesMatchClosedForms) {
  const double d = 0.0725, nu = 0.3;
  const SectionProperties p = CircleSection(d).properties(nu);
  EXPECT_NEAR(p.area, 4.128249e-3, 1e-9);            // pi d^2 / 4
  EXPECT_NEAR(p.second_moment_eta, 1.3562e-6, 1e-10); // pi d^4 / 64
  EXPECT_DOUBLE_EQ(p.second_moment_eta, p.second_moment_zeta);
  EXPECT_NEAR(p.torsion_constant, 2.7124e-6, 1e-10);  // pi d^4 / 32
  EXPECT_EQ(p.product_moment, 0.0);
  EXPECT_NEAR(p.shear_coefficient_eta, 7.8 / 8.8, 1e-15);  // Cowper 6(1+nu)/(7+6nu)
  EXPECT_NEAR(p.shear_coefficient_zeta, 7.8 / 8.8, 1e-15);
}

TEST(CircleSection, OutlineIsCounterClockwiseOnTheCircle) {
  const double R = 0.5;
  const auto poly = CircleSection(2 * R).outline(64);
  ASSERT_EQ(poly.size(), 64u);
  for (auto [x, y] : poly) EXPECT_NEAR(std::hypot(x, y), R, 1e-15);
  EXPECT_NEAR(signed_area(poly), 32 * R * R * std::sin(2 * kPi / 64), 1e-14);
}

TEST(CircleSection, RejectsBadInput) {
  EXPECT_NE(error_message([] { CircleSection(0.0); }).find("diameter"), std::string::npos);
  EXPECT_NE(error_message([] { CircleSection(-1.0); }).find("-1"), std::string::npos);
  EXPECT_NE(error_message([] { CircleSection(std::nan("")); }).find("diameter"), std::string::npos);
  const CircleSection c(1.0);
  EXPECT_NE(error_message([&] { c.outline(2); }).find("at least 3"), std::string::npos);
  EXPECT_NE(error_message([&] { c.properties(0.6); }).find("Poisson"), std::string::npos);
  EXPECT_NE(error_message([&] { c.torsion_coefficient(0.6, 0.0, 0.0, 1.0); }).find("outside"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Rectangle

TEST(RectangleSection, ThinRectangleMidSideGivesTheFullThickness) {
  // CONVENTIONS: g ~ T at the middle of a long side, twice the geometric value T/2.
  const double W = 0.0635, T = W / 20;
  const RectangleSection r(W, T);
  const SectionPoint top = r.on_side(RectangleSection::Side::top, 0.0);
  EXPECT_NEAR(top.g, T, 1e-12 * T);
  EXPECT_NEAR(r.on_side(RectangleSection::Side::bottom, 0.0).g, T, 1e-12 * T);
  // Membrane (thin strip) value away from the short ends, Phi = T^2/4 - zeta^2, up to the end
  // effect (8/pi^2) exp(-pi (W/2 - |eta|)/T) ~ 3e-6 at eta = 0.3 W.
  const double g = r.on_side(RectangleSection::Side::top, 0.3 * W).g;
  EXPECT_NEAR(g, T, 5e-6 * T);
  EXPECT_LT(g, T);
  EXPECT_NEAR(r.torsion_coefficient(0.0, 0.25 * T, -1.0, 0.0), 0.5 * T, 1e-9 * T);
}

TEST(RectangleSection, MaxShearMatchesTimoshenkoTable) {
  // tau_max = k G theta' b at the middle of the long side, b the short side (Timoshenko &
  // Goodier, Theory of Elasticity, table of sec. 109; Roark table 10.1).
  struct Row {
    double ratio, k;
  };
  for (const Row row : {Row{1.0, 0.675}, Row{1.5, 0.848}, Row{2.0, 0.930}, Row{3.0, 0.985}, Row{4.0, 0.997}}) {
    const double T = 0.01, W = row.ratio * T;
    const RectangleSection r(W, T);
    EXPECT_NEAR(r.on_side(RectangleSection::Side::top, 0.0).g / T, row.k, 6e-4) << "W/T = " << row.ratio;
    // The same section stood on its short side: same answer through the other series.
    const RectangleSection tall(T, W);
    EXPECT_NEAR(tall.on_side(RectangleSection::Side::right, 0.0).g / T, row.k, 6e-4) << "T/W = " << row.ratio;
  }
}

TEST(RectangleSection, TorsionConstantMatchesTable) {
  // J = beta b^3 a, a >= b (Timoshenko & Goodier sec. 109: k1 column).
  struct Row {
    double ratio, beta;
  };
  for (const Row row : {Row{1.0, 0.1406}, Row{1.5, 0.196}, Row{2.0, 0.229}, Row{3.0, 0.263}, Row{4.0, 0.281},
                        Row{5.0, 0.291}, Row{10.0, 0.312}}) {
    const double T = 0.01, W = row.ratio * T;
    const double tol = row.ratio == 1.0 ? 6e-5 : 6e-4;
    EXPECT_NEAR(RectangleSection(W, T).properties(0.3).torsion_constant / (W * T * T * T), row.beta, tol)
        << "W/T = " << row.ratio;
    EXPECT_NEAR(RectangleSection(T, W).properties(0.3).torsion_constant / (W * T * T * T), row.beta, tol)
        << "T/W = " << row.ratio;
  }
}

TEST(RectangleSection, CornersAndCentreCarryNoShear) {
  const RectangleSection r(0.02, 0.01);
  EXPECT_NEAR(r.on_side(RectangleSection::Side::top, 0.01).g, 0.0, 1e-4 * 0.01);
  EXPECT_NEAR(r.on_side(RectangleSection::Side::left, -0.005).g, 0.0, 1e-4 * 0.01);
  EXPECT_NEAR(r.torsion_coefficient(0.0, 0.0, 1.0, 0.0), 0.0, 1e-15);
  EXPECT_NEAR(r.torsion_coefficient(0.0, 0.0, 0.0, 1.0), 0.0, 1e-15);
}

TEST(RectangleSection, AgreesWithFiniteDifferencePoissonSolution) {
  // Independent solution of laplacian Phi = -2, Phi = 0 on the boundary, by the 5-point scheme
  // on two grids and Richardson extrapolation of the (second-order) central differences.
  const double W = 2.0, T = 1.0, a = W / 2, b = T / 2;
  auto solve = [&](int ny) {  // ny intervals across T, 2 ny across W
    const int nx = 2 * ny;
    const double h = T / ny;
    const int ix = nx - 1, iy = ny - 1;  // interior nodes
    auto id = [&](int i, int j) { return (j - 1) * ix + (i - 1); };
    std::vector<Eigen::Triplet<double>> trip;
    for (int j = 1; j <= iy; ++j) {
      for (int i = 1; i <= ix; ++i) {
        trip.emplace_back(id(i, j), id(i, j), 4.0);
        if (i > 1) trip.emplace_back(id(i, j), id(i - 1, j), -1.0);
        if (i < ix) trip.emplace_back(id(i, j), id(i + 1, j), -1.0);
        if (j > 1) trip.emplace_back(id(i, j), id(i, j - 1), -1.0);
        if (j < iy) trip.emplace_back(id(i, j), id(i, j + 1), -1.0);
      }
    }
    Eigen::SparseMatrix<double> A(ix * iy, ix * iy);
    A.setFromTriplets(trip.begin(), trip.end());
    const Eigen::VectorXd rhs = Eigen::VectorXd::Constant(ix * iy, 2.0 * h * h);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
    const Eigen::VectorXd phi = ldlt.solve(rhs);
    // Full grid including the zero boundary; node (i, j) at (-a + i h, -b + j h).
    std::vector<std::vector<double>> full(nx + 1, std::vector<double>(ny + 1, 0.0));
    for (int j = 1; j <= iy; ++j)
      for (int i = 1; i <= ix; ++i) full[i][j] = phi[id(i, j)];
    return full;
  };
  const int coarse = 40, fine = 80;
  const auto pc = solve(coarse), pf = solve(fine);
  // Engineering shear per unit twist (gamma_eta, gamma_zeta) = (dPhi/dzeta, -dPhi/deta) at an
  // interior node (fractions of the half sides), central differences extrapolated.
  auto gamma = [&](double fx, double fy) {
    auto at = [&](const std::vector<std::vector<double>>& p, int n) {
      const double h = T / n;
      const int i = static_cast<int>(std::lround((fx * a + a) / h)), j = static_cast<int>(std::lround((fy * b + b) / h));
      return std::pair{(p[i][j + 1] - p[i][j - 1]) / (2 * h), -(p[i + 1][j] - p[i - 1][j]) / (2 * h)};
    };
    const auto c = at(pc, coarse), f = at(pf, fine);
    return std::pair{(4 * f.first - c.first) / 3, (4 * f.second - c.second) / 3};
  };
  const RectangleSection r(W, T);
  for (auto [fx, fy] : {std::pair{0.0, 0.5}, {0.5, 0.5}, {0.75, -0.25}, {0.9, 0.0}, {-0.5, 0.9}, {0.95, 0.75}}) {
    const auto [ge, gz] = gamma(fx, fy);
    const double eta = fx * a, zeta = fy * b;
    EXPECT_NEAR(r.torsion_coefficient(eta, zeta, 1.0, 0.0), ge, 2e-4 * T) << fx << ", " << fy;
    EXPECT_NEAR(r.torsion_coefficient(eta, zeta, 0.0, 1.0), gz, 2e-4 * T) << fx << ", " << fy;
  }
}

TEST(RectangleSection, SidesFollowTheFrameConventions) {
  const double W = 0.0127, T = 0.003175;
  const RectangleSection r(W, T);
  using S = RectangleSection::Side;
  const SectionPoint top = r.on_side(S::top, 0.002), right = r.on_side(S::right, -0.001);
  const SectionPoint bottom = r.on_side(S::bottom, 0.002), left = r.on_side(S::left, 0.001);
  EXPECT_DOUBLE_EQ(top.eta, 0.002);
  EXPECT_DOUBLE_EQ(top.zeta, T / 2);
  EXPECT_DOUBLE_EQ(bottom.zeta, -T / 2);
  EXPECT_DOUBLE_EQ(right.eta, W / 2);
  EXPECT_DOUBLE_EQ(right.zeta, -0.001);
  EXPECT_DOUBLE_EQ(left.eta, -W / 2);
  // Counter-clockwise: -eta on top, +zeta on the right, +eta at the bottom, -zeta on the left.
  EXPECT_EQ(top.t_eta, -1.0);
  EXPECT_EQ(right.t_zeta, 1.0);
  EXPECT_EQ(bottom.t_eta, 1.0);
  EXPECT_EQ(left.t_zeta, -1.0);
  // Positive g everywhere on the surface for a positive twist rate; symmetric about both axes.
  for (const SectionPoint& p : {top, right, bottom, left}) EXPECT_GT(p.g, 0.0);
  EXPECT_NEAR(top.g, bottom.g, 1e-15);
  EXPECT_NEAR(r.on_side(S::top, -0.002).g, top.g, 1e-15);
  EXPECT_NEAR(r.on_side(S::left, -0.001).g, right.g, 1e-15);
  EXPECT_LT(right.g, top.g);  // the short sides carry less shear
}

TEST(RectangleSection, PropertiesAndOutline) {
  const double W = 0.04, T = 0.01, nu = 0.3;
  const RectangleSection r(W, T);
  const SectionProperties p = r.properties(nu);
  EXPECT_DOUBLE_EQ(p.area, 4e-4);
  EXPECT_NEAR(p.second_moment_eta, 0.01 * 0.04 * 0.04 * 0.04 / 12, 1e-20);
  EXPECT_NEAR(p.second_moment_zeta, 0.04 * 1e-6 / 12, 1e-20);
  EXPECT_EQ(p.product_moment, 0.0);
  EXPECT_NEAR(p.shear_coefficient_eta, 13.0 / 15.3, 1e-15);  // Cowper 10(1+nu)/(12+11nu)
  const auto poly = r.outline(23);
  ASSERT_EQ(poly.size(), 23u);
  EXPECT_NEAR(signed_area(poly), W * T, 1e-18);
  int corners = 0;
  for (auto [x, y] : poly) {
    EXPECT_TRUE(std::abs(std::abs(x) - W / 2) < 1e-15 || std::abs(std::abs(y) - T / 2) < 1e-15);
    corners += std::abs(std::abs(x) - W / 2) < 1e-15 && std::abs(std::abs(y) - T / 2) < 1e-15;
  }
  EXPECT_EQ(corners, 4);
}

TEST(RectangleSection, RejectsBadInput) {
  EXPECT_NE(error_message([] { RectangleSection(0.0, 1.0); }).find("width"), std::string::npos);
  EXPECT_NE(error_message([] { RectangleSection(1.0, -2.0); }).find("thickness = -2"), std::string::npos);
  const RectangleSection r(0.02, 0.01);
  const std::string m = error_message([&] { r.on_side(RectangleSection::Side::left, 0.006); });
  EXPECT_NE(m.find("0.006"), std::string::npos) << m;
  EXPECT_NE(m.find("left"), std::string::npos) << m;
  EXPECT_NE(error_message([&] { r.torsion_coefficient(0.0, 0.02, 1.0, 0.0); }).find("outside"), std::string::npos);
  EXPECT_NE(error_message([&] { r.outline(3); }).find("at least 4"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// NACA

namespace {
// Independent integrals of the closed-TE NACA thickness y_t/(5t) = sum c_i x^e_i.
constexpr double kC[5] = {0.2969, -0.1260, -0.3516, 0.2843, -0.1036};
constexpr double kE[5] = {0.5, 1.0, 2.0, 3.0, 4.0};
double thickness_half(double t, double x) {
  double y = 0.0;
  for (int i = 0; i < 5; ++i) y += kC[i] * std::pow(x, kE[i]);
  return 5 * t * y;
}
/// Camber point (x, y)/chord from the midpoint of the two surface points of a station: exact when
/// the thickness is applied perpendicular to the mean line.
std::pair<double, double> camber(const NacaSection& s, double x) {
  const SectionPoint u = s.on_surface(x, NacaSection::Surface::upper);
  const SectionPoint l = s.on_surface(x, NacaSection::Surface::lower);
  const double c = s.chord();
  return {s.elastic_axis() - 0.5 * (u.eta + l.eta) / c, 0.5 * (u.zeta + l.zeta) / c};
}
/// Fourier coefficient A_n of thin-airfoil theory of the mean line slope (x = (1 - cos b)/2).
double thin_airfoil_A(const NacaSection& s, int n) {
  const int N = 4000;
  double sum = 0.0;
  for (int i = 0; i < N; ++i) {
    const double b = kPi * (i + 0.5) / N, x = 0.5 * (1 - std::cos(b)), dx = 1e-6;
    const double slope = (camber(s, std::min(1.0, x + dx)).second - camber(s, std::max(0.0, x - dx)).second) /
                         (std::min(1.0, x + dx) - std::max(0.0, x - dx));
    sum += slope * std::cos(n * b);
  }
  return 2.0 / kPi * sum * kPi / N;
}
}  // namespace

TEST(NacaSection, SymmetricSectionGeometry) {
  const double c = 0.0725, ea = 0.25;
  const NacaSection s("0012", c, ea);
  // Leading edge at eta = +ea c, trailing edge at -(1 - ea) c, upper surface zeta > 0.
  const SectionPoint le = s.on_surface(0.0, NacaSection::Surface::upper);
  const SectionPoint te = s.on_surface(1.0, NacaSection::Surface::lower);
  EXPECT_NEAR(le.eta, ea * c, 1e-15);
  EXPECT_NEAR(le.zeta, 0.0, 1e-15);
  EXPECT_NEAR(le.t_zeta, 1.0, 1e-12);  // going up the nose, counter-clockwise
  EXPECT_NEAR(te.eta, -(1 - ea) * c, 1e-15);
  EXPECT_NEAR(te.zeta, 0.0, 1e-12);
  // Maximum thickness 0.12 c close to x = 0.30.
  double best = 0.0, at = 0.0;
  for (int i = 0; i <= 200; ++i) {
    const double x = 0.2 + 0.2 * i / 200;
    const double th = (s.on_surface(x, NacaSection::Surface::upper).zeta -
                       s.on_surface(x, NacaSection::Surface::lower).zeta) / c;
    if (th > best) best = th, at = x;
  }
  EXPECT_NEAR(best, 0.12, 2e-4);
  EXPECT_NEAR(at, 0.30, 0.005);
  const SectionPoint mid = s.on_surface(0.3, NacaSection::Surface::upper);
  EXPECT_NEAR(mid.zeta, thickness_half(0.12, 0.3) * c, 1e-15);
  EXPECT_NEAR(mid.eta, (ea - 0.3) * c, 1e-15);
}

TEST(NacaSection, SymmetricPropertiesMatchIntegralsOfTheThickness) {
  const double c = 0.5, ea = 0.3, t = 0.12;
  const SectionProperties p = NacaSection("0012", c, ea).properties(0.3);
  // Area from the exact integral of the thickness polynomial: 2 c^2 int y_t dx.
  double area = 0.0;
  for (int i = 0; i < 5; ++i) area += kC[i] / (kE[i] + 1);
  area *= 10 * t * c * c;
  EXPECT_NEAR(area / (c * c), 0.081706, 1e-6);  // closed-TE 0012 (0.0821 c^2 with the open TE)
  EXPECT_NEAR(p.area, area, 2e-6 * area);
  // Moments by a midpoint rule in the cosine variable of the vertical strips.
  double S = 0.0, Iee = 0.0, Izz = 0.0;
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    const double b = kPi * (i + 0.5) / N, x = 0.5 * (1 - std::cos(b)), dx = 0.5 * std::sin(b) * kPi / N;
    const double h = 2 * thickness_half(t, x) * c, eta = (ea - x) * c;
    S += eta * h * dx * c;
    Iee += eta * eta * h * dx * c;
    Izz += h * h * h / 12 * dx * c;
  }
  EXPECT_NEAR(p.centroid_eta, S / area, 1e-6 * c);
  EXPECT_NEAR(p.centroid_eta / c, ea - 0.418, 0.001);  // centroid 0.418 c behind the leading edge
  EXPECT_NEAR(p.centroid_zeta, 0.0, 1e-15);
  EXPECT_NEAR(p.second_moment_eta, Iee, 1e-5 * Iee);
  EXPECT_NEAR(p.second_moment_zeta, Izz, 1e-5 * Izz);
  EXPECT_NEAR(p.product_moment, 0.0, 1e-12 * Iee);
  // Thin-section J = int h^3/3: four times the flapwise second moment for a symmetric section.
  EXPECT_NEAR(p.torsion_constant, 4 * Izz, 1e-6 * Izz);
  EXPECT_DOUBLE_EQ(p.shear_coefficient_eta, 5.0 / 6.0);
}

TEST(NacaSection, FourDigitCamberLine) {
  const NacaSection s("2412", 1.0, 0.25);
  const auto [x, y] = camber(s, 0.4);
  EXPECT_NEAR(x, 0.4, 1e-14);
  EXPECT_NEAR(y, 0.02, 1e-14);  // M = 2 % at P = 40 %
  EXPECT_LT(camber(s, 0.38).second, 0.02);
  EXPECT_LT(camber(s, 0.42).second, 0.02);
  EXPECT_NEAR(camber(s, 0.2).second, 0.02 / 0.16 * (0.8 * 0.2 - 0.04), 1e-14);  // m/p^2 (2px - x^2)
  EXPECT_NEAR(camber(s, 1.0).second, 0.0, 1e-15);
  // The cambered section has a product moment about its axes and a lifted centroid.
  const SectionProperties p = s.properties(0.3);
  EXPECT_GT(p.centroid_zeta, 0.0);
  EXPECT_NE(p.product_moment, 0.0);
  // Thickness applied perpendicular to the mean line: area = int h dsigma along the mean line.
  double area = 0.0;
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    const double b = kPi * (i + 0.5) / N, x = 0.5 * (1 - std::cos(b)), dx = 0.5 * std::sin(b) * kPi / N;
    const double slope = x < 0.4 ? 2 * 0.02 / 0.16 * (0.4 - x) : 2 * 0.02 / 0.36 * (0.4 - x);
    area += 2 * thickness_half(0.12, x) * std::sqrt(1 + slope * slope) * dx;
  }
  EXPECT_NEAR(p.area, area, 2e-6 * area);
}

TEST(NacaSection, FiveDigitBladeProfile23012) {
  // NACA 23012, the thesis's blade: design c_l = 0.3, maximum camber at 15 % chord (1.8 %).
  const NacaSection s("23012", 0.0725, 0.25);
  double best = 0.0, at = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double x = 0.1 + 0.1 * i / 1000, y = camber(s, x).second;
    if (y > best) best = y, at = x;
  }
  EXPECT_NEAR(at, 0.15, 0.002);
  EXPECT_NEAR(best, 0.0184, 2e-4);
  // Straight aft of r = 0.2025: three collinear points.
  const double y5 = camber(s, 0.5).second, y7 = camber(s, 0.7).second, y9 = camber(s, 0.9).second;
  EXPECT_NEAR(y7 - y5, y9 - y7, 1e-14);
  EXPECT_NEAR(camber(s, 1.0).second, 0.0, 1e-15);
  // Thin-airfoil theory: ideal lift coefficient pi A_1 equals the design value 0.3.
  EXPECT_NEAR(kPi * thin_airfoil_A(s, 1), 0.30, 0.003);
}

TEST(NacaSection, FiveDigitFamilies) {
  // Standard mean lines 210-250 and the design-lift scaling: c_l,i = 0.15 L.
  // (The rounded constants of the 210 line, r = 0.0580, k1 = 361.4, give 0.308.)
  for (const char* code : {"21012", "22012", "24012", "25012", "43012"}) {
    const NacaSection s(code, 1.0, 0.25);
    const double L = code[0] - '0', tol = code[1] == '1' ? 0.01 : 0.003;
    EXPECT_NEAR(kPi * thin_airfoil_A(s, 1), 0.15 * L, tol * L / 2) << code;
  }
  // Reflex mean lines 221-251: designed for zero moment about the quarter chord, A_1 = A_2
  // (c_m,c/4 = -pi/4 (A_1 - A_2)), maximum camber at P/20 like the standard ones.
  for (const char* code : {"22112", "23112", "24112", "25112"}) {
    const NacaSection s(code, 1.0, 0.25);
    const double A1 = thin_airfoil_A(s, 1), A2 = thin_airfoil_A(s, 2);
    EXPECT_NEAR(kPi * A1, 0.30, 0.006) << code;
    EXPECT_NEAR(A1 - A2, 0.0, 0.02 * A1) << code;  // standard lines: 0.1-0.3 A1
    const double p = 0.05 * (code[1] - '0');
    EXPECT_GT(camber(s, p).second, camber(s, p - 0.01).second) << code;
    EXPECT_GT(camber(s, p).second, camber(s, p + 0.01).second) << code;
    EXPECT_NEAR(camber(s, 1.0).second, 0.0, 1e-15) << code;
  }
}

TEST(NacaSection, OutlineAndSurfaceFrames) {
  for (const char* code : {"0012", "2412", "23012", "23112"}) {
    const NacaSection s(code, 0.0725, 0.3);
    const auto poly = s.outline(401);
    ASSERT_EQ(poly.size(), 401u);
    EXPECT_GT(signed_area(poly), 0.0) << code;  // counter-clockwise
    EXPECT_NEAR(signed_area(poly), s.properties(0.3).area, 1e-4 * signed_area(poly)) << code;
    for (auto surface : {NacaSection::Surface::upper, NacaSection::Surface::lower}) {
      const double dir = surface == NacaSection::Surface::upper ? 1.0 : -1.0;
      for (double x : {0.0005, 0.01, 0.1, 0.3, 0.6, 0.95}) {
        const SectionPoint p = s.on_surface(x, surface);
        const SectionPoint a = s.on_surface(x - 1e-6, surface), b = s.on_surface(x + 1e-6, surface);
        const double de = b.eta - a.eta, dz = b.zeta - a.zeta, len = std::hypot(de, dz);
        EXPECT_NEAR(std::hypot(p.t_eta, p.t_zeta), 1.0, 1e-14);
        // Tangent along the surface, counter-clockwise: the upper surface runs with x, the lower against it.
        EXPECT_NEAR((p.t_eta * de + p.t_zeta * dz) / len, dir, 1e-6) << code << " x = " << x;
        // Outward normal n = (t_zeta, -t_eta) points away from the mean line.
        const auto [xc, yc] = camber(s, x);
        const double ce = (s.elastic_axis() - xc) * s.chord(), cz = yc * s.chord();
        EXPECT_GT(p.t_zeta * (p.eta - ce) - p.t_eta * (p.zeta - cz), 0.0) << code << " x = " << x;
      }
    }
  }
}

TEST(NacaSection, TorsionCoefficientThinSectionEstimate) {
  const double c = 0.0725, t = 0.12;
  const NacaSection s("0012", c, 0.25);
  // At the maximum thickness the surface is parallel to the chord: g = local thickness.
  const double x = 0.2998;
  const double h = 2 * thickness_half(t, x) * c;
  EXPECT_NEAR(s.on_surface(x, NacaSection::Surface::upper).g, h, 1e-6 * h);
  EXPECT_NEAR(s.on_surface(x, NacaSection::Surface::lower).g, h, 1e-6 * h);
  // Elsewhere g = h / cos(alpha) >= h (alpha: surface slope), positive everywhere, small at the TE.
  for (double xs : {0.05, 0.5, 0.9}) {
    const double hs = 2 * thickness_half(t, xs) * c;
    const SectionPoint p = s.on_surface(xs, NacaSection::Surface::upper);
    EXPECT_NEAR(p.g, hs / std::abs(p.t_eta), 1e-9 * hs) << xs;
  }
  EXPECT_GT(s.on_surface(0.0, NacaSection::Surface::upper).g, 0.0);
  EXPECT_LT(s.on_surface(0.999, NacaSection::Surface::upper).g, 0.01 * h);
  // Inside: linear through the thickness at the mid chord, zero on the mean line.
  EXPECT_NEAR(s.torsion_coefficient((0.25 - x) * c, 0.25 * h, -1.0, 0.0), 0.5 * h, 1e-6 * h);
  EXPECT_NEAR(s.torsion_coefficient((0.25 - x) * c, 0.0, -1.0, 0.0), 0.0, 1e-6 * h);
  // Independent of the elastic axis (Saint-Venant shear does not depend on the twist centre).
  EXPECT_NEAR(NacaSection("0012", c, 0.4).on_surface(0.5, NacaSection::Surface::lower).g,
              s.on_surface(0.5, NacaSection::Surface::lower).g, 1e-15);
}

TEST(NacaSection, RejectsBadCodes) {
  struct Case {
    const char* code;
    const char* expect;
  };
  for (const Case k : {Case{"230", "LPQXX"}, Case{"abcde", "4 digits"}, Case{"", "4 digits"},
                       Case{"230123", "5 digits"}, Case{"2012", "position digit P"}, Case{"0000", "XX = 00"},
                       Case{"03012", "L = 0"}, Case{"23212", "Q = 2"}, Case{"26012", "P = 6"},
                       Case{"21112", "reflex"}, Case{"NACA0012", "4 digits"}}) {
    const std::string m = error_message([&] { NacaSection(k.code, 1.0, 0.25); });
    EXPECT_NE(m.find('"' + std::string(k.code) + '"'), std::string::npos) << m;
    EXPECT_NE(m.find(k.expect), std::string::npos) << m;
  }
  EXPECT_NE(error_message([] { NacaSection("0012", 0.0, 0.25); }).find("chord"), std::string::npos);
  EXPECT_NE(error_message([] { NacaSection("0012", 1.0, 1.5); }).find("elastic axis"), std::string::npos);
  const NacaSection s("0012", 1.0, 0.25);
  EXPECT_NE(error_message([&] { s.on_surface(1.2, NacaSection::Surface::upper); }).find("1.2"), std::string::npos);
  EXPECT_NE(error_message([&] { s.torsion_coefficient(0.0, 0.2, 1.0, 0.0); }).find("outside"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Twist

TEST(Twist, ConstantAndLinear) {
  EXPECT_EQ(Twist().theta(0.3), 0.0);
  EXPECT_EQ(Twist().rate(0.3), 0.0);
  const Twist c = Twist::constant(0.1);
  EXPECT_EQ(c.theta(0.7), 0.1);
  EXPECT_EQ(c.rate(0.7), 0.0);
  const Twist l = Twist::linear(0.0, 0.3, 0.91);
  EXPECT_NEAR(l.theta(0.455), 0.15, 1e-15);
  EXPECT_NEAR(l.theta(0.91), 0.3, 1e-15);
  EXPECT_NEAR(l.rate(0.2), 0.3 / 0.91, 1e-15);
}

TEST(Twist, TableInterpolatesLikeTheSpline) {
  // 2 points: linear; 3 points: the parabola through them; >= 4: not-a-knot reproduces a cubic.
  const Twist two = Twist::table({0.0, 2.0}, {0.1, 0.5});
  EXPECT_NEAR(two.theta(0.5), 0.2, 1e-15);
  EXPECT_NEAR(two.rate(1.5), 0.2, 1e-15);
  const Twist three = Twist::table({0.0, 1.0, 2.0}, {0.0, 1.0, 4.0});
  EXPECT_NEAR(three.theta(1.5), 2.25, 1e-14);
  EXPECT_NEAR(three.rate(0.5), 1.0, 1e-14);
  auto f = [](double x) { return x * x * x - 2 * x + 0.5; };
  const std::vector<double> xs{0.0, 0.3, 0.7, 1.0, 1.5};
  std::vector<double> ys;
  for (double x : xs) ys.push_back(f(x));
  const Twist cubic = Twist::table(xs, ys);
  for (double x : {0.0, 0.1, 0.45, 0.7, 1.2, 1.5}) {
    EXPECT_NEAR(cubic.theta(x), f(x), 1e-12) << x;
    EXPECT_NEAR(cubic.rate(x), 3 * x * x - 2, 1e-11) << x;
  }
  // Clamped to the end values outside the table.
  EXPECT_DOUBLE_EQ(cubic.theta(-1.0), f(0.0));
  EXPECT_DOUBLE_EQ(cubic.theta(3.0), f(1.5));
  EXPECT_EQ(cubic.rate(-1.0), 0.0);
  EXPECT_EQ(cubic.rate(3.0), 0.0);
}

TEST(Twist, RejectsBadInput) {
  EXPECT_NE(error_message([] { Twist::table({0.0}, {0.0}); }).find("at least 2"), std::string::npos);
  EXPECT_NE(error_message([] { Twist::table({0.0, 1.0}, {0.0}); }).find("equal"), std::string::npos);
  const std::string m = error_message([] { Twist::table({0.0, 0.5, 0.5}, {0.0, 0.1, 0.2}); });
  EXPECT_NE(m.find("row 3"), std::string::npos) << m;
  EXPECT_NE(m.find("strictly increasing"), std::string::npos) << m;
  EXPECT_NE(error_message([] { Twist::table({0.0, std::nan("")}, {0.0, 0.1}); }).find("finite"), std::string::npos);
  EXPECT_NE(error_message([] { Twist::linear(0.0, 0.1, 0.0); }).find("length"), std::string::npos);
  EXPECT_NE(error_message([] { Twist::constant(INFINITY); }).find("finite"), std::string::npos);
}
