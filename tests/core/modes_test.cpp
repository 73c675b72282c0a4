// Shape functions: analytic cantilever bending/torsion and tabulated modes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>

#include "beamsense/core/error.hpp"
#include "beamsense/core/modes.hpp"

using namespace beamsense;

namespace {
double central(const ModeSet& m, double x, int d, int mode, double h) {
  Eigen::VectorXd a(m.count()), b(m.count());
  m.evaluate(x + h, d, a);
  m.evaluate(x - h, d, b);
  return (a[mode] - b[mode]) / (2 * h);
}
}  // namespace

TEST(CantileverBending, RootsSolveTheFrequencyEquation) {
  // Known values (Blevins): 1.8751041, 4.6940911, 7.8547574, 10.9955407, 14.1371684.
  const double ref[] = {1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349, 14.1371683910};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(CantileverBendingModes::cantilever_root(i), ref[i], 1e-9);
  for (int i = 0; i < 40; ++i) {
    const double k = CantileverBendingModes::cantilever_root(i);
    // cos k cosh k + 1 = 0, checked in the scaled form cos k + sech k.
    EXPECT_NEAR(std::cos(k) + 1.0 / std::cosh(k), 0.0, 1e-12) << "mode " << i + 1;
    if (i >= 2) EXPECT_NEAR(k, (2 * i + 1) * std::numbers::pi / 2, 1e-3);
  }
}

TEST(CantileverBending, BoundaryConditionsAndNormalisation) {
  const double L = 0.91;
  CantileverBendingModes m(L, 20);
  Eigen::VectorXd n0(20), d0(20), nL(20), ddL(20), dddL(20);
  m.evaluate(0.0, 0, n0);
  m.evaluate(0.0, 1, d0);
  m.evaluate(L, 0, nL);
  m.evaluate(L, 2, ddL);
  for (int i = 0; i < 20; ++i) {
    // Clamped root: n = n' = 0; free tip: n'' = 0 (no moment) and |n(L)| = 1.
    const double scale2 = std::pow(m.eigenvalue(i) / L, 2);
    EXPECT_NEAR(n0[i], 0.0, 1e-12) << i;
    EXPECT_NEAR(d0[i], 0.0, 1e-10 * m.eigenvalue(i) / L) << i;
    EXPECT_NEAR(std::abs(nL[i]), 1.0, 1e-10) << i;
    EXPECT_NEAR(nL[i], i % 2 == 0 ? 1.0 : -1.0, 1e-10) << i;
    EXPECT_NEAR(ddL[i] / scale2, 0.0, 1e-9) << i;
  }
}

TEST(CantileverBending, ThesisTable31Mode1) {
  // Table 3.1 mode 1: n = A1 cos + A2 sin + A3 sinh + A4 cosh with (1, -0.734, 0.734, -1): ours is
  // -(that)/2, checked at a few points independently of our stable form (mode 1 is benign).
  const double L = 0.91, k = CantileverBendingModes::cantilever_root(0);
  const double s = (std::cosh(k) + std::cos(k)) / (std::sinh(k) + std::sin(k));
  EXPECT_NEAR(s, 0.734, 5e-4);
  CantileverBendingModes m(L, 1);
  Eigen::VectorXd n(1);
  for (double x : {0.1, 0.45, 0.8}) {
    const double y = k * x / L;
    const double direct = std::cos(y) - s * std::sin(y) + s * std::sinh(y) - std::cosh(y);
    m.evaluate(x, 0, n);
    EXPECT_NEAR(n[0], -direct / 2, 1e-12);
  }
}

TEST(CantileverBending, DerivativesMatchFiniteDifferencesModes1to20) {
  const double L = 0.91;
  CantileverBendingModes m(L, 20);
  for (int i = 0; i < 20; ++i) {
    const double kl = m.eigenvalue(i) / L;
    const double h = 1e-4 / kl;  // resolve the mode's wavelength
    for (double x : {0.013, 0.2, 0.45, 0.6, 0.89}) {
      Eigen::VectorXd d1(20), d2(20);
      m.evaluate(x, 1, d1);
      m.evaluate(x, 2, d2);
      // Derivatives scale like kl, kl^2: compare relative to that scale.
      EXPECT_NEAR(central(m, x, 0, i, h) / kl, d1[i] / kl, 1e-6) << "mode " << i + 1 << " x " << x;
      EXPECT_NEAR(central(m, x, 1, i, h) / (kl * kl), d2[i] / (kl * kl), 1e-6) << "mode " << i + 1 << " x " << x;
    }
  }
}

TEST(CantileverBending, OrthogonalityShowsNoCancellationForHighModes) {
  // Cantilever modes are orthogonal on [0, L]; a naive cosh - sinh evaluation loses it from
  // about mode 8 on. Simpson quadrature with 4000 intervals.
  const double L = 1.0;
  const int N = 20, K = 4000;
  CantileverBendingModes m(L, N);
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(N, N);
  Eigen::VectorXd n(N);
  for (int j = 0; j <= K; ++j) {
    const double x = L * j / K;
    const double wgt = (j == 0 || j == K) ? 1 : (j % 2 ? 4 : 2);
    m.evaluate(x, 0, n);
    gram += wgt * n * n.transpose();
  }
  gram *= L / (3.0 * K);
  for (int i = 0; i < N; ++i) {
    EXPECT_NEAR(gram(i, i), 0.25 * L, 1e-6) << i;  // int (phi/2)^2 = L/4 for the standard phi
    for (int j = 0; j < i; ++j) EXPECT_NEAR(gram(i, j), 0.0, 1e-6) << i << "," << j;
  }
}

TEST(CantileverTorsion, ValuesAndDerivatives) {
  const double L = 0.91;
  CantileverTorsionModes m(L, 20);
  Eigen::VectorXd n(20), d(20);
  m.evaluate(L, 0, n);
  m.evaluate(0.0, 0, d);
  for (int i = 0; i < 20; ++i) {
    EXPECT_NEAR(std::abs(n[i]), 1.0, 1e-12);
    EXPECT_NEAR(d[i], 0.0, 1e-15);
  }
  m.evaluate(L, 1, d);
  for (int i = 0; i < 20; ++i) EXPECT_NEAR(d[i], 0.0, 1e-9);  // free end: no torque
  for (int i = 0; i < 20; ++i)
    for (double x : {0.1, 0.5, 0.85}) {
      const double h = 1e-6;
      Eigen::VectorXd a(20);
      m.evaluate(x, 1, a);
      EXPECT_NEAR(central(m, x, 0, i, h), a[i], 1e-6 * (2 * i + 1));
      m.evaluate(x, 2, a);
      EXPECT_NEAR(central(m, x, 1, i, h), a[i], 1e-5 * (2 * i + 1) * (2 * i + 1));
    }
}

TEST(TabulatedModes, ReproducesAnalyticModesFromTable) {
  const double L = 0.91;
  CantileverBendingModes ref(L, 3);
  std::vector<double> xi;
  for (int i = 0; i <= 40; ++i) xi.push_back(L * i / 40);
  const Eigen::MatrixXd v = ref.matrix(xi, 0), d1 = ref.matrix(xi, 1), d2 = ref.matrix(xi, 2);
  TabulatedModes with_derivs(xi, v, d1, d2, {4.6, 29.4, 81.5}, "fe");
  TabulatedModes values_only(xi, v);
  EXPECT_EQ(with_derivs.count(), 3);
  EXPECT_EQ(with_derivs.frequencies_hz().size(), 3u);
  Eigen::VectorXd a(3), b(3), c(3);
  for (double x : {0.05, 0.33, 0.71}) {
    for (int d = 0; d <= 2; ++d) {
      ref.evaluate(x, d, a);
      with_derivs.evaluate(x, d, b);
      values_only.evaluate(x, d, c);
      const double scale = std::pow(7.85 / L, d);
      EXPECT_NEAR((a - b).norm() / scale, 0.0, 2e-4) << "x " << x << " d " << d;
      EXPECT_NEAR((a - c).norm() / scale, 0.0, d == 2 ? 2e-2 : 2e-3) << "x " << x << " d " << d;
    }
  }
}

TEST(TabulatedModes, RejectsBadTables) {
  Eigen::MatrixXd v = Eigen::MatrixXd::Ones(5, 2);
  EXPECT_THROW(TabulatedModes({0, 0.1, 0.2}, Eigen::MatrixXd::Ones(3, 2)), InputError);
  try {
    TabulatedModes({0, 0.1, 0.1, 0.3, 0.4}, v, {}, {}, {}, "m");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("strictly increasing"), std::string::npos) << e.what();
  }
  try {
    TabulatedModes({0, 0.1, 0.2, 0.3, 0.4}, v, Eigen::MatrixXd::Ones(4, 2));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("d1 is 4x2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CantileverBendingModes(-1.0, 3), InputError);
  EXPECT_THROW(CantileverTorsionModes(1.0, -2), InputError);
}

namespace beamsense {
namespace {

TEST(CantileverStaticShapes, ClosedFormsOfTheLoadCases) {
  const double L = 0.8;
  const CantileverStaticShapes bend(L, 5, CantileverStaticShapes::Kind::bending);
  const CantileverStaticShapes tors(L, 4, CantileverStaticShapes::Kind::torsion);
  Eigen::VectorXd n(5), t(4);
  for (const double x : {0.0, 0.13, 0.4, 0.77, 0.8}) {
    const double s = x / L;
    bend.evaluate(x, 0, n);
    EXPECT_NEAR(n[0], s * s * (3 - s) / 2, 1e-15) << x;                   // tip force
    EXPECT_NEAR(n[1], s * s * (6 - 4 * s + s * s) / 3, 1e-15) << x;       // uniform load
    EXPECT_NEAR(n[2], s * s, 1e-15) << x;                                 // tip moment
    tors.evaluate(x, 0, t);
    EXPECT_NEAR(t[0], s, 1e-15) << x;                                     // tip torque
    EXPECT_NEAR(t[1], s * (2 - s), 1e-15) << x;                           // uniform torque
  }
  // Clamped root, unit tip value; the free tip carries no moment for force and load shapes.
  bend.evaluate(0.0, 0, n);
  EXPECT_EQ(n.norm(), 0.0);
  bend.evaluate(0.0, 1, n);
  EXPECT_EQ(n.norm(), 0.0);
  bend.evaluate(L, 0, n);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(n[i], 1.0, 1e-15) << i;
  bend.evaluate(L, 2, n);
  EXPECT_EQ(n[0], 0.0);
  EXPECT_GT(n[2], 0.0);  // the tip moment's curvature is constant
  tors.evaluate(L, 0, t);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(t[i], 1.0, 1e-15) << i;
  tors.evaluate(0.0, 0, t);
  EXPECT_EQ(t.norm(), 0.0);
}

TEST(CantileverStaticShapes, DerivativesAgreeWithFiniteDifferences) {
  const double L = 1.3, h = 1e-5;
  for (const auto kind : {CantileverStaticShapes::Kind::bending, CantileverStaticShapes::Kind::torsion}) {
    const CantileverStaticShapes shapes(L, 6, kind);
    Eigen::VectorXd lo(6), hi(6), d(6);
    for (const double x : {0.1, 0.5, 1.1}) {
      for (int k = 1; k <= 3; ++k) {
        shapes.evaluate(x - h, k - 1, lo);
        shapes.evaluate(x + h, k - 1, hi);
        shapes.evaluate(x, k, d);
        for (int i = 0; i < 6; ++i)
          EXPECT_NEAR(d[i], (hi[i] - lo[i]) / (2 * h), 1e-6 * (1 + std::abs(d[i]))) << k << " " << i << " " << x;
      }
    }
  }
}

TEST(ConcatenatedModes, PartsInOrder) {
  auto shapes = std::make_shared<CantileverStaticShapes>(1.0, 2, CantileverStaticShapes::Kind::torsion);
  auto modes = std::make_shared<CantileverTorsionModes>(1.0, 3);
  const ConcatenatedModes both({shapes, modes});
  EXPECT_EQ(both.count(), 5);
  Eigen::VectorXd all(5), a(2), b(3);
  both.evaluate(0.6, 1, all);
  shapes->evaluate(0.6, 1, a);
  modes->evaluate(0.6, 1, b);
  EXPECT_EQ(all.head(2), a);
  EXPECT_EQ(all.tail(3), b);
  EXPECT_EQ(both.describe(), "static cantilever torsion shapes, 2 + analytic cantilever torsion, 3 modes");
  EXPECT_TRUE(both.frequencies_hz().empty());
  EXPECT_THROW(ConcatenatedModes({shapes, nullptr}), InputError);
  EXPECT_THROW(CantileverStaticShapes(1.0, -1, CantileverStaticShapes::Kind::torsion), InputError);
}

}  // namespace
}  // namespace beamsense

// The restrained-warping torsion shapes against Vlasov's closed form for a tip torque T on a
// cantilever clamped against warping at 0 and free at L (G J phi' - E Gamma phi''' = T,
// phi(0) = phi'(0) = 0, phi''(L) = 0):
//   phi(x) = (T / GJ) [x - (sinh kL - sinh k(L - x)) / (k cosh kL)],
// independent of the code; with n = x / L the static tip-torque shape, phi GJ / (T L) = n_r to
// within e^(-kL) / (kL) (checked at kL = 80, and at kL = 3 where the difference shows). And n_r(0) = n_r'(0) = 0 for every shape, the derivatives by finite differences.
TEST(WarpingRestrainedTorsion, TipTorqueIsVlasovsSolutionAndTheRootCannotTurnOrWarp) {
  const double L = 2.0, k = 40.0;
  const auto tip_torque = std::make_shared<const CantileverStaticShapes>(L, 1, CantileverStaticShapes::Kind::torsion);
  const WarpingRestrainedTorsion restrained(tip_torque, k);
  Eigen::VectorXd n(1);
  for (double x : {0.0, 0.01, 0.05, 0.2, 1.0, 1.9, 2.0}) {
    const double vlasov = (x - (std::sinh(k * L) - std::sinh(k * (L - x))) / (k * std::cosh(k * L))) / L;
    restrained.evaluate(x, 0, n);
    EXPECT_NEAR(n[0], vlasov, 1e-12) << "x = " << x;
    const double vlasov_rate = (1.0 - std::cosh(k * (L - x)) / std::cosh(k * L)) / L;
    restrained.evaluate(x, 1, n);
    EXPECT_NEAR(n[0], vlasov_rate, 1e-12) << "x = " << x;
  }
  // A short boundary layer's end: at kL = 3 the free end's bimoment condition shows, by at
  // most e^(-kL) / (kL) of the tip twist.
  {
    const double k3 = 3.0 / L;
    const WarpingRestrainedTorsion short_layer(tip_torque, k3);
    double worst = 0.0;
    for (double x = 0.0; x <= L; x += L / 50) {
      const double vlasov = (x - (std::sinh(k3 * L) - std::sinh(k3 * (L - x))) / (k3 * std::cosh(k3 * L))) / L;
      short_layer.evaluate(x, 0, n);
      worst = std::max(worst, std::abs(n[0] - vlasov));
    }
    EXPECT_GT(worst, 1e-4);                            // not Vlasov's exactly ...
    EXPECT_LT(worst, std::exp(-k3 * L) / (k3 * L));  // ... but within e^(-kL) / (kL)
  }
  // Far from the root the twist is the free shape's less n'(0) / k: 1/(kL) = 1.25 % of the tip's.
  restrained.evaluate(L, 0, n);
  EXPECT_NEAR(n[0], 1.0 - 1.0 / (k * L), 1e-15);

  const auto modes = std::make_shared<const ConcatenatedModes>(std::vector<std::shared_ptr<const ModeSet>>{
      std::make_shared<const CantileverStaticShapes>(L, 2, CantileverStaticShapes::Kind::torsion),
      std::make_shared<const CantileverTorsionModes>(L, 3)});
  const WarpingRestrainedTorsion set(modes, k);
  ASSERT_EQ(set.count(), 5);
  Eigen::VectorXd a(5), b(5), d(5);
  set.evaluate(0.0, 0, a);
  set.evaluate(0.0, 1, b);
  EXPECT_LT(a.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(b.cwiseAbs().maxCoeff(), 1e-12);
  const double h = 1e-6;
  for (double x : {0.003, 0.05, 0.7, 1.5}) {
    for (int order = 0; order < 3; ++order) {
      set.evaluate(x + h, order, a);
      set.evaluate(x - h, order, b);
      set.evaluate(x, order + 1, d);
      const Eigen::VectorXd fd = (a - b) / (2 * h);
      EXPECT_LT((fd - d).cwiseAbs().maxCoeff(), 1e-5 * std::pow(k, order + 1)) << "x = " << x << ", order " << order;
    }
  }
  EXPECT_NE(set.describe().find("root warping restrained (k = 40 1/m)"), std::string::npos) << set.describe();
  EXPECT_THROW(WarpingRestrainedTorsion(modes, 0.0), InputError);
  EXPECT_THROW(WarpingRestrainedTorsion(modes, std::numeric_limits<double>::infinity()), InputError);
  EXPECT_THROW(WarpingRestrainedTorsion(nullptr, k), InputError);
}
