// Tests of the rotating-beam modal solver against independent values: the exact roots of
// the non-rotating cantilever, the published table of Wright, Smith, Thresher & Wang (1982)
// for the centrifugally stiffened uniform cantilever, an independent power-series
// (Frobenius) solution of the same differential equation written here, and closed-form
// relations for the lag softening, the propeller moment and precone (docs/rotor.md).
#include "beamsense/rotor/rotating_beam.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "beamsense/core/error.hpp"
#include "rotor/rotating_beam_series.hpp"

#ifdef BEAMSENSE_ROTOR_WITH_CORE
#include "beamsense/io/config.hpp"
#include "beamsense/core/modes.hpp"
#endif

namespace beamsense {
namespace {

constexpr double kPi = std::numbers::pi;

// Uniform beam, L = 1, EI_flap = 1, m = 1: omega is then the nondimensional
// omega sqrt(m L^4 / EI_flap) and Omega the rotation parameter lambda = Omega sqrt(m L^4 / EI).
// Lag much stiffer and torsion much stiffer so that the flap modes come first and apart.
BladeSection unit_section(double ei_lag = 30.0) {
  BladeSection s;
  s.ei_flap = 1.0;
  s.ei_lag = ei_lag;
  s.gj = 1.0e4;
  s.mass = 1.0;
  s.i_flap = 1.0e-5;
  s.i_lag = 1.0e-3;
  return s;
}

std::vector<double> flap_rad_s(const RotatingBeamSolver& solver, const RotorState& st, int count) {
  const RotatingBeamModes m = solver.solve(st, 3 * count + 6);
  std::vector<double> f;
  for (int i : m.modes_of(BladeModeDirection::flapwise))
    if (static_cast<int>(f.size()) < count) f.push_back(m.frequency_rad_s(i));
  return f;
}

std::vector<double> lag_rad_s(const RotatingBeamModes& m, int count) {
  std::vector<double> f;
  for (int i : m.modes_of(BladeModeDirection::chordwise))
    if (static_cast<int>(f.size()) < count) f.push_back(m.frequency_rad_s(i));
  return f;
}

// ---- non-rotating cantilever ----------------------------------------------------------------

TEST(RotatingBeam, NonRotatingUniformCantileverMatchesExactRoots) {
  // omega sqrt(m L^4/EI) = k_i^2 with cos k cosh k = -1: 3.5160, 22.0345, 61.6972 (e.g. the
  // clamped-free table of Thomson & Dahleh, Theory of Vibration with Applications, App. D).
  const double published[] = {3.5160, 22.0345, 61.6972};
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section()), {.elements = 80});
  const std::vector<double> f = flap_rad_s(solver, {}, 3);
  ASSERT_EQ(f.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    // The exact root by Newton iteration on cos k cosh k + 1 = 0, independent of the FE.
    double k = (i + 0.5) * kPi;
    for (int it = 0; it < 50; ++it)
      k -= (std::cos(k) * std::cosh(k) + 1) / (-std::sin(k) * std::cosh(k) + std::cos(k) * std::sinh(k));
    EXPECT_NEAR(f[static_cast<std::size_t>(i)] / (k * k), 1.0, 1e-7) << "mode " << i;
    EXPECT_NEAR(f[static_cast<std::size_t>(i)] / published[i], 1.0, 1e-4) << "mode " << i;
  }
}

// Pins: the element count was unbounded (100000 elements: std::bad_alloc; 2000: 9 GiB of a
// dense eigenproblem); 1 .. max_elements is accepted, anything else is an input error.
TEST(RotatingBeam, ElementCountJustUnderAndJustOverTheLimit) {
  const BladeProperties blade = BladeProperties::uniform(1.0, unit_section());
  constexpr int max = RotatingBeamOptions::max_elements;
  EXPECT_EQ(RotatingBeamSolver(blade, {.elements = max}).elements(), max);
  for (const int n : {max + 1, 100000, 0}) {
    try {
      (void)RotatingBeamSolver(blade, {.elements = n});
      ADD_FAILURE() << n << " elements accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                "options.elements: " + std::to_string(n) + " elements; expected 1 to " + std::to_string(max) +
                    " elements (docs/rotor.md)");
    }
  }
}

TEST(RotatingBeam, FrequenciesInHzAreRadPerSecondOverTwoPi) {
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section()), {.elements = 10});
  const RotatingBeamModes m = solver.solve({.omega = 3.0}, 4);
  for (int i = 0; i < m.count(); ++i) EXPECT_DOUBLE_EQ(m.frequency_hz(i) * 2 * kPi, m.frequency_rad_s(i));
}

// ---- rotating cantilever: Wright et al. 1982 -----------------------------------------------

// Wright, A. D., Smith, C. E., Thresher, R. W., Wang, J. L. C., "Vibration modes of
// centrifugally stiffened beams", J. Appl. Mech. 49 (1982) 197-202, table of the first three
// flapwise frequencies omega sqrt(m L^4/EI) of the uniform cantilever without hub radius
// against lambda = Omega sqrt(m L^4/EI) (the same figures are reproduced by later papers,
// e.g. Banerjee, J. Sound Vib. 233 (2000) 857-875). These numbers were not found through
// this project's search tool (see docs/rotor.md): they are checked here also against the
// independent power series above, which would expose a mis-remembered entry.
struct WrightRow {
  double lambda;
  double f[3];
};
constexpr WrightRow kWright1982[] = {
    {1, {3.6816, 22.1810, 61.8418}},  {2, {4.1373, 22.6149, 62.2732}},  {3, {4.7973, 23.3203, 62.9850}},
    {4, {5.5850, 24.2734, 63.9668}},  {5, {6.4495, 25.4461, 65.2050}},  {6, {7.3604, 26.8091, 66.6840}},
    {8, {9.2568, 29.9954, 70.2930}},  {10, {11.2023, 33.6404, 74.6493}}, {12, {13.1702, 37.6031, 79.6145}},
};

TEST(RotatingBeam, PowerSeriesReferenceReproducesTheNonRotatingRoots) {
  const std::vector<double> f = test::series_frequencies(0.0, 0.0, 3);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_NEAR(f[0], 3.5160153, 1e-6);
  EXPECT_NEAR(f[1], 22.0344916, 1e-6);
  EXPECT_NEAR(f[2], 61.6972144, 1e-6);
}

TEST(RotatingBeam, RotatingUniformCantileverMatchesWright1982) {
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section(200.0)), {.elements = 60});
  for (const WrightRow& row : kWright1982) {
    const std::vector<double> fe = flap_rad_s(solver, {.omega = row.lambda}, 3);
    const std::vector<double> series = test::series_frequencies(row.lambda, 0.0, 3);
    ASSERT_EQ(fe.size(), 3u);
    ASSERT_EQ(series.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(fe[i] / row.f[i], 1.0, 1e-3) << "lambda " << row.lambda << " mode " << i;
      EXPECT_NEAR(series[i] / row.f[i], 1.0, 1e-3) << "series, lambda " << row.lambda << " mode " << i;
      EXPECT_NEAR(fe[i] / series[i], 1.0, 1e-6) << "FE vs series, lambda " << row.lambda << " mode " << i;
    }
  }
}

TEST(RotatingBeam, FundamentalFlapMatchesHamzaCherifHoumat2004) {
  // Second published source: Hamza Cherif & Houmat, "Natural frequencies of rotating
  // cantilever flexible beams by using the p-version of the finite element method", 24th
  // ICAS congress (2004), Table 2, fundamental flapwise omega sqrt(m L^4/EI) at
  // mu = Omega sqrt(m L^4/EI) = 2, 4, 6, 8, 10, 50, as quoted by the test suite of
  // octave-user/mboct-fem-pkg (fem_tests.m, test 60). mu = 50 is beyond the power series'
  // double-precision range (cancellation), so only the FE is checked there.
  const double mu[] = {2, 4, 6, 8, 10, 50};
  const double published[] = {4.1373, 5.5850, 7.3603, 9.2568, 11.2023, 51.0805};
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section(2000.0)), {.elements = 60});
  for (int i = 0; i < 6; ++i) {
    const std::vector<double> fe = flap_rad_s(solver, {.omega = mu[i]}, 1);
    ASSERT_EQ(fe.size(), 1u);
    EXPECT_NEAR(fe[0] / published[i], 1.0, 1e-4) << "mu " << mu[i];
  }
}

TEST(RotatingBeam, HubRadiusMatchesThePowerSeries) {
  // No published hub-radius table was found through the search tool; the reference is the
  // power series with delta = e/L (same equation, tension including e (L - x)).
  for (const double delta : {0.5, 1.0, 2.0}) {
    for (const double lambda : {2.0, 6.0, 10.0}) {
      const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section(400.0)), {.elements = 60});
      const std::vector<double> fe = flap_rad_s(solver, {.omega = lambda, .hub_radius = delta}, 3);
      const std::vector<double> series = test::series_frequencies(lambda, delta, 3);
      ASSERT_EQ(fe.size(), 3u);
      ASSERT_EQ(series.size(), 3u);
      for (std::size_t i = 0; i < 3; ++i)
        EXPECT_NEAR(fe[i] / series[i], 1.0, 1e-6) << "delta " << delta << " lambda " << lambda << " mode " << i;
    }
  }
}

TEST(RotatingBeam, HubRadiusStiffensTheFlapModes) {
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section()), {.elements = 20});
  const double f0 = flap_rad_s(solver, {.omega = 5.0}, 1)[0];
  const double f1 = flap_rad_s(solver, {.omega = 5.0, .hub_radius = 1.0}, 1)[0];
  EXPECT_GT(f1, f0 * 1.05);
}

// ---- lag: centrifugal softening --------------------------------------------------------------

TEST(RotatingBeam, LagFrequenciesAreFlapFrequenciesSoftenedByOmegaSquared) {
  // Lag: EI v'''' - (T v')' - m Omega^2 v - m omega^2 v = 0, the flap operator with omega^2
  // replaced by omega^2 + Omega^2 (docs/rotor.md). So with EI_lag = EI_flap and no twist,
  // omega_lag^2 = omega_flap^2 - Omega^2 exactly, mode by mode, with any hub radius.
  // The lag check against the published flap table: omega_lag^2 + lambda^2 = Wright^2.
  BladeSection s = unit_section(1.0);
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, s), {.elements = 40});
  for (const double hub : {0.0, 0.5}) {
    for (const WrightRow& row : kWright1982) {
      const RotatingBeamModes m = solver.solve({.omega = row.lambda, .hub_radius = hub}, 8);
      const std::vector<double> lag = lag_rad_s(m, 3);
      std::vector<double> flap;
      for (int i : m.modes_of(BladeModeDirection::flapwise)) flap.push_back(m.frequency_rad_s(i));
      ASSERT_GE(lag.size(), 3u);
      ASSERT_GE(flap.size(), 3u);
      for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(lag[i] * lag[i] + row.lambda * row.lambda, flap[i] * flap[i], 1e-8 * flap[i] * flap[i])
            << "hub " << hub << " lambda " << row.lambda << " mode " << i;
        if (hub == 0.0) {
          EXPECT_NEAR(std::sqrt(lag[i] * lag[i] + row.lambda * row.lambda) / row.f[i], 1.0, 1e-3)
              << "lambda " << row.lambda << " mode " << i;
        }
      }
    }
  }
}

// ---- torsion: propeller moment -----------------------------------------------------------------

TEST(RotatingBeam, TorsionFrequencyWithPropellerMoment) {
  // GJ phi'' - I_p phi_tt - Omega^2 (i_lag - i_flap) cos(2 theta) phi = 0 (docs/rotor.md):
  // for a uniform untwisted blade omega_t^2 = omega_t0^2 + Omega^2 (i_lag - i_flap)/(i_lag + i_flap),
  // omega_t0 = (pi/2) sqrt(GJ / I_p) / L; a thin plate (i_flap = 0) gives omega_t0^2 + Omega^2.
  BladeSection s = unit_section(50.0);
  s.gj = 2.0e-3;
  s.i_lag = 1.0e-3;
  s.i_flap = 2.0e-4;
  const double ip = s.i_lag + s.i_flap, ratio = (s.i_lag - s.i_flap) / ip;
  const double w0 = kPi / 2 * std::sqrt(s.gj / ip);
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, s), {.elements = 40});
  for (const double omega : {0.0, 1.0, 2.0, 4.0}) {
    const RotatingBeamModes m = solver.solve({.omega = omega}, 10);
    const std::vector<int> t = m.modes_of(BladeModeDirection::torsion);
    ASSERT_FALSE(t.empty());
    const double f = m.frequency_rad_s(t.front());
    EXPECT_NEAR(f / std::sqrt(w0 * w0 + omega * omega * ratio), 1.0, 1e-5) << "Omega " << omega;
    // The second torsion mode: 3 omega_t0 with the same shift.
    ASSERT_GE(t.size(), 2u);
    EXPECT_NEAR(m.frequency_rad_s(t[1]) / std::sqrt(9 * w0 * w0 + omega * omega * ratio), 1.0, 1e-5);
  }
}

// ---- centre-of-mass offset: bending-torsion coupling ---------------------------------------------

// Exact reference for a uniform cantilever with the centre of mass a distance e ahead of the
// elastic axis, at rest (no twist): EI w'''' = omega^2 (m w + m e phi),
// -GJ phi'' = omega^2 (m e w + I_p phi). State y = (w, w', w'', w''', phi, phi'), y' = A y,
// y(L) = exp(A L) y(0); clamped root y(0) = (0, 0, a, b, 0, c); free tip w'' = w''' = phi' = 0.
// The frequencies are the roots of the 3 x 3 determinant, exp by scaling and squaring.
long double coupled_determinant(long double omega, long double L, long double EI, long double GJ, long double m,
                                long double e, long double Ip) {
  using M6 = Eigen::Matrix<long double, 6, 6>;
  M6 A = M6::Zero();
  const long double w2 = omega * omega;
  A(0, 1) = A(1, 2) = A(2, 3) = A(4, 5) = 1;
  A(3, 0) = w2 * m / EI;
  A(3, 4) = w2 * m * e / EI;
  A(5, 0) = -w2 * m * e / GJ;
  A(5, 4) = -w2 * Ip / GJ;
  int squarings = 0;
  M6 X = A * L;
  while (X.cwiseAbs().maxCoeff() > 0.1L) {
    X /= 2;
    ++squarings;
  }
  M6 E = M6::Identity(), term = M6::Identity();
  for (int k = 1; k < 30; ++k) {
    term = term * X / static_cast<long double>(k);
    E += term;
  }
  for (int i = 0; i < squarings; ++i) E = E * E;
  Eigen::Matrix<long double, 3, 3> D;
  const int rows[3] = {2, 3, 5}, cols[3] = {2, 3, 5};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) D(i, j) = E(rows[i], cols[j]);
  return D.determinant();
}

TEST(RotatingBeam, CentreOfMassOffsetCouplingMatchesTheExactCoupledBeam) {
  // A wing-like uniform beam with substantial bending-torsion coupling (numbers of the
  // order of Banerjee's example, J. Sound Vib. 224 (1999) 267-281; the reference here is
  // the exact solution above, not his table).
  const double L = 6.0, EI = 9.75e6, GJ = 9.88e5, m = 35.75, e = 0.18, Ip = 8.64;
  BladeSection s;
  s.ei_flap = EI;
  s.ei_lag = 1e12;  // lag out of the way
  s.gj = GJ;
  s.mass = m;
  s.i_flap = 0.64;
  s.i_lag = Ip - 0.64;
  s.cg_offset = e;
  const RotatingBeamSolver solver(BladeProperties::uniform(L, s), {.elements = 60});
  const RotatingBeamModes modes = solver.solve({}, 8);
  std::vector<double> fe;
  for (int i = 0; i < modes.count(); ++i)
    if (modes.direction(i) != BladeModeDirection::chordwise) fe.push_back(modes.frequency_rad_s(i));
  std::vector<double> exact;
  long double x0 = 1.0L, f0 = coupled_determinant(x0, L, EI, GJ, m, e, Ip);
  for (long double x1 = x0 + 0.25L; exact.size() < 5 && x1 < 2000; x1 += 0.25L) {
    const long double f1 = coupled_determinant(x1, L, EI, GJ, m, e, Ip);
    if ((f0 < 0) != (f1 < 0)) {
      long double a = x0, b = x1, fa = f0;
      for (int it = 0; it < 80; ++it) {
        const long double mid = 0.5L * (a + b), fm = coupled_determinant(mid, L, EI, GJ, m, e, Ip);
        if ((fm < 0) == (fa < 0)) {
          a = mid;
          fa = fm;
        } else {
          b = mid;
        }
      }
      exact.push_back(static_cast<double>(0.5L * (a + b)));
    }
    x0 = x1;
    f0 = f1;
  }
  ASSERT_EQ(exact.size(), 5u);
  ASSERT_GE(fe.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(fe[i] / exact[i], 1.0, 1e-6) << "mode " << i << " exact " << exact[i];
  // Without the offset the first torsion frequency is (pi/2L) sqrt(GJ/Ip); the coupling moves it.
  EXPECT_GT(std::abs(exact[1] - std::numbers::pi / (2 * L) * std::sqrt(GJ / Ip)), 1.0);
}

// ---- pretwist and precone ------------------------------------------------------------------------

TEST(RotatingBeam, PretwistDoesNotChangeAnIsotropicSection) {
  // With EI_flap = EI_lag the bending stiffness is the same in every direction: twist must
  // leave the bending frequencies unchanged (checks the rotation of the stiffness).
  BladeSection s = unit_section(1.0);
  const RotatingBeamSolver straight(BladeProperties::uniform(1.0, s), {.elements = 30});
  const RotatingBeamSolver twisted(BladeProperties::uniform(1.0, s, 0.3, -0.5), {.elements = 30});
  const RotatingBeamModes a = straight.solve({.omega = 4.0}, 6), b = twisted.solve({.omega = 4.0}, 6);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(a.frequency_rad_s(i), b.frequency_rad_s(i), 1e-9 * a.frequency_rad_s(i));
}

TEST(RotatingBeam, PresetAngleCouplesFlapAndLag) {
  // A uniform 90 deg set angle swaps the flap and lag stiffnesses: the mode classified
  // flapwise then has the frequency of the lag-stiffness beam, at Omega = 0.
  const BladeSection s = unit_section(9.0);
  const RotatingBeamSolver set(BladeProperties::uniform(1.0, s, kPi / 2, kPi / 2), {.elements = 30});
  const RotatingBeamModes m = set.solve({}, 4);
  const std::vector<double> flap = m.frequencies_hz(BladeModeDirection::flapwise);
  const std::vector<double> lag = m.frequencies_hz(BladeModeDirection::chordwise);
  ASSERT_FALSE(flap.empty());
  ASSERT_FALSE(lag.empty());
  EXPECT_NEAR(flap[0] / lag[0], 3.0, 1e-9);  // sqrt(9) = 3: flap now carries EI = 9
}

TEST(RotatingBeam, PresetModesBendAlongThePrincipalAxes) {
  // A uniform set angle theta at rest: the modes bend exactly along the section's principal
  // axes. The soft (flapwise, zeta) direction is (Y, Z) = (-sin theta, cos theta)
  // (CONVENTIONS.md: Z = eta sin b + zeta cos b, Y = eta cos b - zeta sin b), so the first
  // mode has v / w = -tan(theta) everywhere; the first lag mode (eta) has w / v = tan(theta).
  const double theta = 0.3;
  const RotatingBeamSolver set(BladeProperties::uniform(1.0, unit_section(100.0), theta, theta), {.elements = 20});
  const RotatingBeamModes m = set.solve({}, 4);
  ASSERT_EQ(m.direction(0), BladeModeDirection::flapwise);
  for (double x : {0.4, 1.0}) EXPECT_NEAR(m.shape(0, x).v / m.shape(0, x).w, -std::tan(theta), 1e-9);
  const int lag = m.modes_of(BladeModeDirection::chordwise).front();
  EXPECT_NEAR(m.shape(lag, 1.0).w / m.shape(lag, 1.0).v, std::tan(theta), 1e-9);
}

TEST(RotatingBeam, TwistCouplesFlapAndLagOfAnAnisotropicSection) {
  // 45 deg of linear pretwist with EI_lag = 9 EI_flap: the first mode has both w and v.
  const RotatingBeamSolver twisted(BladeProperties::uniform(1.0, unit_section(9.0), 0.0, kPi / 4), {.elements = 30});
  const RotatingBeamModes m = twisted.solve({.omega = 2.0}, 3);
  const Eigen::Vector3d share = m.energy_share(0);
  EXPECT_EQ(m.direction(0), BladeModeDirection::flapwise);
  EXPECT_GT(share(0), 1e-4);
  EXPECT_NEAR(share.sum(), 1.0, 1e-12);
}

TEST(RotatingBeam, PreconeScalesTheTensionAndSoftensFlap) {
  // With zero hub radius the tension becomes cos^2(beta_p) times that without precone and
  // the flap motion gains -m Omega^2 sin^2(beta_p) w: so
  // omega_flap(beta_p, Omega)^2 = omega_flap(0, Omega cos beta_p)^2 - Omega^2 sin^2 beta_p.
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section()), {.elements = 30});
  const double beta = 0.1, omega = 6.0;
  const std::vector<double> coned = flap_rad_s(solver, {.omega = omega, .precone = beta}, 3);
  const std::vector<double> flat = flap_rad_s(solver, {.omega = omega * std::cos(beta)}, 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const double expect = std::sqrt(flat[i] * flat[i] - std::pow(omega * std::sin(beta), 2));
    EXPECT_NEAR(coned[i], expect, 1e-9 * expect);
  }
  EXPECT_NEAR(solver.tension({.omega = omega, .precone = beta}, 0.0), omega * omega * std::pow(std::cos(beta), 2) / 2,
              1e-12);
}

TEST(RotatingBeam, TensionOfATaperedBladeIsTheIntegralOfTheMassOutboard) {
  BladeProperties b = BladeProperties::uniform(2.0, unit_section());
  b.sections[0].mass = 3.0;  // m(x) = 3 - x
  b.sections[1].mass = 1.0;
  const RotatingBeamSolver solver(b, {.elements = 4});
  // T(x) = Omega^2 int_x^2 (3 - s)(e + s) ds, here Omega = 2, e = 0.5, x = 0.7.
  const auto F = [](double s) { return 1.5 * s + 1.25 * s * s - s * s * s / 3; };  // antiderivative
  EXPECT_NEAR(solver.tension({.omega = 2.0, .hub_radius = 0.5}, 0.7), 4.0 * (F(2.0) - F(0.7)), 1e-12);
}

// ---- mode shapes ---------------------------------------------------------------------------------

TEST(RotatingBeam, ModeShapesAreNormalisedAndDerivativesConsistent) {
  const RotatingBeamSolver solver(BladeProperties::uniform(1.5, unit_section(), 0.0, 0.4), {.elements = 40});
  const RotatingBeamModes m = solver.solve({.omega = 3.0, .hub_radius = 0.2}, 6);
  for (int i = 0; i < m.count(); ++i) {
    const ModeShapePoint tip = m.shape(i, 1.5);
    const double dominant = m.direction(i) == BladeModeDirection::flapwise    ? tip.w
                            : m.direction(i) == BladeModeDirection::chordwise ? tip.v
                                                                         : tip.phi;
    EXPECT_NEAR(dominant, 1.0, 1e-12) << "mode " << i;
    const ModeShapePoint root = m.shape(i, 0.0);
    EXPECT_EQ(root.v, 0.0);
    EXPECT_EQ(root.w, 0.0);
    EXPECT_EQ(root.dw, 0.0);
    EXPECT_EQ(root.phi, 0.0);
    // Central differences inside an element against the analytic derivatives.
    const double x = 0.6 + 0.3 * 1.5 / 40, d = 1e-5;
    const ModeShapePoint a = m.shape(i, x - d), b = m.shape(i, x + d), c = m.shape(i, x);
    EXPECT_NEAR((b.w - a.w) / (2 * d), c.dw, 1e-6 * (1 + std::abs(c.dw)));
    EXPECT_NEAR((b.dw - a.dw) / (2 * d), c.ddw, 1e-5 * (1 + std::abs(c.ddw)));
    EXPECT_NEAR((b.v - a.v) / (2 * d), c.dv, 1e-6 * (1 + std::abs(c.dv)));
    EXPECT_NEAR((b.phi - a.phi) / (2 * d), c.dphi, 1e-6 * (1 + std::abs(c.dphi)));
  }
}

TEST(RotatingBeam, FirstFlapModeShapeMatchesTheCantileverShapeAtRest) {
  // At Omega = 0 the first flap mode is the cantilever mode n(x) of modes.hpp (unit tip).
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section()), {.elements = 40});
  const RotatingBeamModes m = solver.solve({}, 3);
  const int i = m.modes_of(BladeModeDirection::flapwise).front();
  const double k = 1.8751040687119611, sk = (std::cosh(k) + std::cos(k)) / (std::sinh(k) + std::sin(k));
  const auto n = [&](double x) { return (std::cosh(k * x) - std::cos(k * x) - sk * (std::sinh(k * x) - std::sin(k * x))) / 2; };
  for (double x : {0.2, 0.5, 0.8}) EXPECT_NEAR(m.shape(i, x).w, n(x) / n(1.0), 1e-6);
}

TEST(RotatingBeam, ModeSetAdapterEvaluatesTheDominantComponent) {
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section(), 0.0, 0.3), {.elements = 20});
  const RotatingBeamModes m = solver.solve({.omega = 4.0}, 8);
  const std::shared_ptr<const ModeSet> flap = as_mode_set(m, BladeModeDirection::flapwise, 2);
  ASSERT_EQ(flap->count(), 2);
  const std::vector<int> f = m.modes_of(BladeModeDirection::flapwise);
  Eigen::VectorXd out(2);
  for (int d = 0; d < 3; ++d) {
    flap->evaluate(0.37, d, out);
    const ModeShapePoint p = m.shape(f[1], 0.37);
    EXPECT_EQ(out(1), d == 0 ? p.w : d == 1 ? p.dw : p.ddw);
  }
  EXPECT_EQ(flap->frequencies_hz()[0], m.frequency_hz(f[0]));
  EXPECT_THROW(as_mode_set(m, BladeModeDirection::torsion, 1), InputError);
}

// ---- Campbell sweep and writers -----------------------------------------------------------------

TEST(RotatingBeam, CampbellSweepRowsAndCsv) {
  const RotatingBeamSolver solver(BladeProperties::uniform(1.0, unit_section()), {.elements = 12});
  const std::vector<CampbellRow> rows = campbell_sweep(solver, {.omega = 10.0}, 3, 4);
  ASSERT_EQ(rows.size(), 15u);
  EXPECT_DOUBLE_EQ(rows.front().omega, 0.0);
  EXPECT_DOUBLE_EQ(rows.back().omega, 12.0);
  EXPECT_GT(rows.back().frequency_hz, 0.0);
  std::ostringstream csv;
  write_campbell_csv(csv, rows);
  EXPECT_EQ(csv.str().substr(0, 33), "omega,mode,direction,frequency_hz");
  EXPECT_NE(csv.str().find("\n0,0,flapwise,"), std::string::npos);
}

TEST(RotatingBeam, ModesYamlHasOneEntryPerModeWithFrequency) {
  const RotatingBeamSolver solver(BladeProperties::uniform(0.91, unit_section()), {.elements = 10});
  const RotatingBeamModes m = solver.solve({.omega = 2.0}, 5);
  std::ostringstream y;
  write_rotating_modes_yaml(y, m);
  const std::string s = y.str();
  EXPECT_EQ(s.rfind("beamsense_modes: 1\n", 0), 0u);
  EXPECT_NE(s.find("length: 0.91\n"), std::string::npos);
  std::size_t entries = 0, freq = 0;
  for (std::size_t p = s.find("  - direction: "); p != std::string::npos; p = s.find("  - direction: ", p + 1)) ++entries;
  for (std::size_t p = s.find("    frequency_hz: "); p != std::string::npos; p = s.find("    frequency_hz: ", p + 1)) ++freq;
  EXPECT_EQ(entries, 5u);
  EXPECT_EQ(freq, 5u);
  EXPECT_THROW(write_rotating_modes_yaml(y, m, {0.0, 0.2, 0.1, 0.5}), InputError);
}

#ifdef BEAMSENSE_ROTOR_WITH_CORE
TEST(RotatingBeam, ModesYamlLoadsAsTabulatedModes) {
  const RotatingBeamSolver solver(BladeProperties::uniform(0.91, unit_section()), {.elements = 20});
  const RotatingBeamModes m = solver.solve({.omega = 2.0}, 8);
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "beamsense_rotor_modes_test.yaml";
  {
    std::ofstream f(path);
    write_rotating_modes_yaml(f, m);
  }
  std::ifstream ex(std::string(BEAMSENSE_ROTOR_SOURCE_DIR) + "/examples/circular-beam.yaml");
  std::stringstream text;
  text << ex.rdbuf();
  std::string yaml = text.str();
  const std::size_t a = yaml.find("modes:\n"), b = yaml.find("options:");
  ASSERT_NE(a, std::string::npos);
  yaml.replace(a, b - a,
               "modes:\n  chordwise: {source: file, path: \"" + path.string() +
                   "\", count: 1}\n  flapwise: {source: file, path: \"" + path.string() +
                   "\", count: 2}\n  torsion: {source: analytic, count: 1}\n\n");
  const Config config = parse_config(yaml);
  const ModeSets sets = make_modes(config);
  ASSERT_EQ(sets.flapwise->count(), 2);
  ASSERT_EQ(sets.chordwise->count(), 1);
  const std::vector<int> flap = m.modes_of(BladeModeDirection::flapwise);
  const std::vector<int> lag = m.modes_of(BladeModeDirection::chordwise);
  Eigen::VectorXd out(2), lag_out(1);
  for (const double x : {0.3, 0.5, 0.91}) {
    sets.flapwise->evaluate(x, 0, out);
    EXPECT_NEAR(out(0), m.shape(flap[0], x).w, 1e-6);
    EXPECT_NEAR(out(1), m.shape(flap[1], x).w, 1e-6);
    sets.flapwise->evaluate(x, 1, out);
    EXPECT_NEAR(out(1), m.shape(flap[1], x).dw, 2e-4);  // spline of the tabulated d1 between nodes
    sets.flapwise->evaluate(x, 2, out);
    EXPECT_NEAR(out(0), m.shape(flap[0], x).ddw, 2e-3 * std::abs(m.shape(flap[0], 0.0).ddw));
    sets.chordwise->evaluate(x, 0, lag_out);
    EXPECT_NEAR(lag_out(0), m.shape(lag[0], x).v, 1e-6);
  }
  EXPECT_NEAR(sets.flapwise->frequencies_hz()[0], m.frequency_hz(flap[0]), 1e-9);
  EXPECT_NEAR(sets.flapwise->frequencies_hz()[1], m.frequency_hz(flap[1]), 1e-9);
  EXPECT_NEAR(sets.chordwise->frequencies_hz()[0], m.frequency_hz(lag[0]), 1e-9);
  std::filesystem::remove(path);
}
#endif

// ---- input errors ------------------------------------------------------------------------------

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(RotatingBeam, BadInputIsAnInputErrorNamingTheField) {
  BladeProperties b = BladeProperties::uniform(1.0, unit_section());
  b.sections[1].ei_flap = -1.0;
  EXPECT_NE(message_of([&] { RotatingBeamSolver s(b); }).find("blade.sections[1].ei_flap"), std::string::npos);
  b = BladeProperties::uniform(1.0, unit_section());
  b.sections.insert(b.sections.begin() + 1, b.sections[0]);
  EXPECT_NE(message_of([&] { RotatingBeamSolver s(b); }).find("strictly increasing"), std::string::npos);
  b = BladeProperties::uniform(1.0, unit_section());
  b.sections[1].xi = 0.9;
  EXPECT_NE(message_of([&] { RotatingBeamSolver s(b); }).find("blade.length"), std::string::npos);
  b = BladeProperties::uniform(1.0, unit_section());
  b.sections[0].gj = 0.0;
  EXPECT_NE(message_of([&] { RotatingBeamSolver s(b); }).find("gj"), std::string::npos);
  const RotatingBeamSolver ok(BladeProperties::uniform(1.0, unit_section()), {.elements = 4});
  EXPECT_NE(message_of([&] { (void)ok.solve({.omega = -1.0}, 2); }).find("state.omega"), std::string::npos);
  EXPECT_NE(message_of([&] { (void)ok.solve({.hub_radius = -1.0}, 2); }).find("state.hub_radius"), std::string::npos);
  EXPECT_NE(message_of([&] { (void)ok.solve({}, 0); }).find("modes"), std::string::npos);
  EXPECT_NE(message_of([&] { RotatingBeamSolver s(BladeProperties::uniform(1.0, unit_section()), {.elements = 0}); })
                .find("options.elements"),
            std::string::npos);
}

}  // namespace
}  // namespace beamsense
