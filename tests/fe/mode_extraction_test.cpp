// Numerical shape functions (thesis sec. 2.5): synthetic FE models whose modes are the
// analytical cantilever modes with rigid sections, written as .frd / .f06 text and read back,
// must give the analytical modes back; classification, degenerate pairs, the modes YAML that
// make_modes loads, the real Nastran beam, and refusals.
#include <cmath>
#include <cstdlib>
#include <sys/wait.h>
#include <filesystem>
#include <numbers>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "beamsense/io/config.hpp"
#include "beamsense/fe/fe.hpp"
#include "beamsense/fe/mode_extraction.hpp"
#include "error_message.hpp"
#include "fe_synthetic.hpp"

namespace beamsense {
namespace {

using testing::error_message;

constexpr double kL = 1.0;
const std::vector<double> kStations{0.045, 0.09, 0.135, 0.27, 0.54};
constexpr double kQuantum = 5e-6;  // half a unit in the 6th digit of E12.5 values of size <= 1

/// Expected normalised mode: the analytical shape, unit max over the span, positive at the tip.
struct Analytic {
  ModeDirection direction;
  int index;  // 0-based within its direction
};

struct Expect {
  double value, d1, d2, d3max, d4max;  // d3max, d4max: bounds of |f'''|, |f''''| over the span
};

Expect analytic(const Analytic& a, double x) {
  if (a.direction == ModeDirection::torsion || a.direction == ModeDirection::axial) {
    const double k = (2 * a.index + 1) * std::numbers::pi / (2 * kL);
    return {std::sin(k * x), k * std::cos(k * x), -k * k * std::sin(k * x), k * k * k, k * k * k * k};
  }
  const CantileverBendingModes modes(kL, a.index + 1);
  Eigen::VectorXd n(a.index + 1), tip(a.index + 1), d1(a.index + 1), d2(a.index + 1);
  modes.evaluate(x, 0, n);
  modes.evaluate(x, 1, d1);
  modes.evaluate(x, 2, d2);
  modes.evaluate(kL, 0, tip);
  const double s = tip(a.index) > 0 ? 1.0 : -1.0;  // |n(L)| = 1 is the span maximum
  const double k = modes.eigenvalue(a.index) / kL;
  // n''' and n'''' are k^3, k^4 times cosh/sinh/cos/sin combinations bounded by 2 in magnitude.
  return {s * n(a.index), s * d1(a.index), s * d2(a.index), 2 * k * k * k, 2 * k * k * k * k};
}

int component(ModeDirection d) {
  switch (d) {
    case ModeDirection::axial: return 0;
    case ModeDirection::chordwise: return 1;
    case ModeDirection::flapwise: return 2;
    default: return 3;
  }
}

/// The seven-mode synthetic beam (modes in ascending frequency, arbitrary amplitudes and signs).
testing::SynthModel seven_modes(const std::vector<Eigen::Vector3d>& nodes) {
  testing::SynthModel sm;
  sm.length = kL;
  sm.nodes = nodes;
  sm.modes = {{10.0, testing::bending(kL, 0, true, 0.37)},   {40.0, testing::bending(kL, 0, false, -2.0)},
              {62.0, testing::bending(kL, 1, true, 1.3)},    {150.0, testing::torsion(kL, 0, -0.8)},
              {175.0, testing::bending(kL, 2, true, -0.05)}, {250.0, testing::bending(kL, 1, false, 0.9)},
              {1200.0, testing::axial(kL, 0, 0.01)}};
  return sm;
}
const std::vector<Analytic> kSeven{{ModeDirection::flapwise, 0}, {ModeDirection::chordwise, 0},
                                   {ModeDirection::flapwise, 1}, {ModeDirection::torsion, 0},
                                   {ModeDirection::flapwise, 2}, {ModeDirection::chordwise, 1},
                                   {ModeDirection::axial, 0}};

/// Checks every mode against the analytical one: direction, MAC, values, derivatives within
/// the truncation error of eqs. 2.43-2.44 (plus the amplified rounding of the file's digits).
/// `noise`: the error of the section values (the file's rounding, or a slice's rigid-fit error),
/// amplified by the difference formulas; at the two ends a one-sided cubic is used.
void check_modes(const ExtractedModes& x, const std::vector<Analytic>& expected, double value_tol, double h,
                 double noise = kQuantum) {
  ASSERT_EQ(x.modes.size(), expected.size());
  for (std::size_t m = 0; m < expected.size(); ++m) {
    const ExtractedMode& e = x.modes[m];
    SCOPED_TRACE(fmt::format("FE mode {} ({})", e.fe_mode, to_string(expected[m].direction)));
    EXPECT_EQ(e.direction, expected[m].direction);
    const int c = component(expected[m].direction);
    Eigen::VectorXd ref(static_cast<Eigen::Index>(x.xi.size()));
    double worst_v = 0;
    for (std::size_t p = 0; p < x.xi.size(); ++p) {
      const Expect a = analytic(expected[m], x.xi[p]);
      const Eigen::Index r = static_cast<Eigen::Index>(p);
      ref(r) = a.value;
      worst_v = std::max(worst_v, std::abs(e.value(r, c) - a.value));
      // Truncation: interior d1 h^2/6 f''', d2 h^2/12 f'''' (+ h^2/8 f'''' from the interpolation
      // between planes); one-sided cubic at the ends: d1 h^3/4 f'''', d2 11/12 h^2 f''''. The
      // values' error amplified by about 2/h (d1) and 4/h^2 (d2), more one-sided.
      const bool end = p == 0 || p + 1 == x.xi.size();
      const double tol_d1 = (end ? h * h * h / 4 * a.d4max + h * h / 6 * a.d3max : h * h / 3 * a.d3max) +
                            (end ? 6 : 2) * noise / h;
      const double tol_d2 =
          h * h * (end ? 11.0 / 12 : 1.0 / 12 + 1.0 / 8) * a.d4max + (end ? 20 : 4) * noise / (h * h);
      EXPECT_LE(std::abs(e.d1(r, c) - a.d1), tol_d1) << "xi " << x.xi[p];
      EXPECT_LE(std::abs(e.d2(r, c) - a.d2), tol_d2) << "xi " << x.xi[p];
    }
    EXPECT_GE(mac(e.value.col(c), ref), 0.999);
    EXPECT_LE(worst_v, value_tol);
    // Normalised: unit max of its own component, positive at the tip.
    EXPECT_NEAR(e.value.col(c).cwiseAbs().maxCoeff(), 1.0, 1e-12);
    EXPECT_GT(e.value(e.value.rows() - 1, c), 0.0);
    // The other components stay out (rigid sections of a pure mode).
    for (int o = 0; o < 3; ++o)
      if (o != c && !(c == 0))
        EXPECT_LE(e.value.col(o).cwiseAbs().maxCoeff(), std::max(1e-4, 2 * value_tol)) << "component " << o;
  }
}

ModeExtractionOptions options(double h = 0.02) {
  ModeExtractionOptions o;
  o.length = kL;
  o.points = span_points(kL, 21, kStations);
  o.h = h;
  return o;
}

TEST(SpanPoints, StationsAlwaysIncludedNoNearDuplicates) {
  const std::vector<double> p = span_points(0.91, 20, {0.045, 0.09, 0.135, 0.27, 0.54});
  for (double s : {0.045, 0.09, 0.135, 0.27, 0.54}) EXPECT_NE(std::find(p.begin(), p.end(), s), p.end()) << s;
  EXPECT_EQ(p.front(), 0.0);
  EXPECT_EQ(p.back(), 0.91);
  const double spacing = 0.91 / 19;
  for (std::size_t i = 1; i < p.size(); ++i) EXPECT_GE(p[i] - p[i - 1], 0.25 * spacing - 1e-12);
  EXPECT_NE(error_message([] { span_points(1.0, 20, {1.5}); }).find("station 1.5 m is outside (0, 1] m"),
            std::string::npos);
}

TEST(DerivativeFormulas, Eq243AndCorrectedEq244) {
  // f = 3 - 2x + 5x^2 at unequal spacings: both formulas are exact for a quadratic.
  const auto f = [](double x) { return Vector6d::Constant(3 - 2 * x + 5 * x * x); };
  const double x0 = 0.3, h1 = 0.02, h2 = 0.05;
  Vector6d d1, d2;
  central_derivatives(f(x0 - h1), f(x0), f(x0 + h2), h1, h2, d1, d2);
  EXPECT_NEAR(d1(0), -2 + 10 * x0, 1e-12);
  EXPECT_NEAR(d2(0), 10.0, 1e-9);
  // The thesis's printed eq. 2.44 (squared spacings on d_j) is not exact: it is the slip.
  const double printed =
      (2 * h1 * f(x0 + h2)(0) - 2 * (h2 * h2 + h1 * h1) * f(x0)(0) + 2 * h2 * f(x0 - h1)(0)) / (h1 * h2 * (h1 + h2));
  EXPECT_GT(std::abs(printed - 10.0), 1.0);
  // The quadratic evaluated at the middle section is the same formula.
  Vector6d v, q1, q2;
  polynomial_at({x0 - h1, x0, x0 + h2}, {f(x0 - h1), f(x0), f(x0 + h2)}, x0, v, q1, q2);
  EXPECT_NEAR(q1(0), d1(0), 1e-12);
  EXPECT_NEAR(q2(0), d2(0), 1e-9);
  polynomial_at({x0 - h1, x0, x0 + h2}, {f(x0 - h1), f(x0), f(x0 + h2)}, 0.41, v, q1, q2);
  EXPECT_NEAR(v(0), 3 - 2 * 0.41 + 5 * 0.41 * 0.41, 1e-12);
  EXPECT_NEAR(q1(0), -2 + 10 * 0.41, 1e-10);
}

TEST(RigidSection, RecoversARigidMotion) {
  Eigen::Matrix3Xd delta(3, 4);
  delta << 0.001, -0.002, 0.0, 0.003, 0.04, -0.04, 0.01, 0.0, 0.0, 0.01, -0.01, 0.005;
  const Eigen::Vector3d t(1e-3, -2e-3, 5e-4), r(0.02, -0.01, 0.03);
  Eigen::MatrixXd phi(3, 4);
  for (int i = 0; i < 4; ++i) phi.col(i) = t + r.cross(delta.col(i).eval());
  const Vector6d d = fit_rigid_section(delta, phi);
  EXPECT_LE((d.head<3>() - t).norm(), 1e-15);
  EXPECT_LE((d.tail<3>() - r).norm(), 1e-12);
  // One node with rotations is enough; collinear nodes without rotations are refused.
  Eigen::MatrixXd one(6, 1);
  one << t + r.cross(delta.col(0).eval()), r;
  const Vector6d d1 = fit_rigid_section(delta.leftCols(1), one);
  EXPECT_LE((d1.tail<3>() - r).norm(), 1e-14);
  EXPECT_LE((d1.head<3>() - t).norm(), 1e-15);
  Eigen::Matrix3Xd line(3, 3);
  line << 0, 0, 0, -0.01, 0, 0.01, 0, 0, 0;
  const std::string msg = error_message([&] { fit_rigid_section(line, Eigen::MatrixXd::Zero(3, 3)); });
  EXPECT_NE(msg.find("collinear"), std::string::npos) << msg;
}

TEST(RigidSection, FiniteRotationPose) {
  Eigen::Matrix3Xd delta(3, 5);
  delta << 0, 0, 0, 0, 0, 0.04, -0.04, 0.0, 0.0, 0.02, 0.0, 0.0, 0.01, -0.01, 0.004;
  const Eigen::Matrix3d rot = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  const Eigen::Vector3d t(-0.1, 0.05, 0.4);
  const Eigen::Matrix3Xd u = ((rot * delta).colwise() + t) - delta;
  const SectionPose pose = fit_section_pose(delta, u);
  EXPECT_LE((pose.rotation - rot).norm(), 1e-12);
  EXPECT_LE((pose.translation - t).norm(), 1e-12);
  EXPECT_LE(pose.rms_residual, 1e-12);
}

TEST(ModeExtraction, LayeredFrdGivesTheAnalyticalModes) {
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 101), 0.08, 0.02));
  const FeModel fe = read_frd(testing::write_temp("seven.frd", testing::frd_text(sm)));
  const ExtractedModes x = extract_modes(fe, options());
  EXPECT_EQ(x.mesh, "layered: 101 node planes");
  for (std::size_t m = 0; m < 7; ++m) EXPECT_NEAR(x.modes[m].frequency_hz, sm.modes[m].frequency_hz, 1e-5 * sm.modes[m].frequency_hz);
  check_modes(x, kSeven, 1e-4, 0.02);
  // The torsion mode is dominated by rx (radius of gyration of the 3 x 3 grid), the axial by u.
  EXPECT_GT(x.modes[3].share[3], 0.99);
  EXPECT_GT(x.modes[6].share[0], 0.99);
  EXPECT_TRUE(x.notes.empty());
}

// A model whose root plane sits a little off X = 0 (within the 1e-3 L allowed): the span
// point 0 lies below the first plane. It read out of bounds (an unsigned j - 1) and aborted.
TEST(ModeExtraction, RootPlaneSlightlyOffZero) {
  std::vector<double> planes = testing::uniform(kL, 101);
  planes.front() = 0.5e-3 * kL;
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(planes, 0.08, 0.02));
  const FeModel fe = read_frd(testing::write_temp("offset-root.frd", testing::frd_text(sm)));
  const ExtractedModes x = extract_modes(fe, options());
  ASSERT_EQ(x.modes.size(), 7u);
  for (const ExtractedMode& m : x.modes) EXPECT_TRUE(m.value.allFinite()) << m.fe_mode;
  check_modes(x, kSeven, 1e-3, 0.05);
}

TEST(ModeExtraction, F06WithRotationsGivesTheAnalyticalModes) {
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 51), 0.08, 0.02, 2, 2));
  const FeModel fe = parse_f06(testing::f06_text(sm, 40), "seven.f06");
  ASSERT_EQ(fe.modes().front()->displacement.cols(), 6);
  check_modes(extract_modes(fe, options()), kSeven, 1e-4, 0.02);
}

TEST(ModeExtraction, UnstructuredMeshUsesSlices) {
  // Nodes jittered along X: no node planes, sections are slices of thickness h around xi.
  const testing::SynthModel sm =
      seven_modes(testing::beam_nodes(testing::uniform(kL, 101), 0.08, 0.02, 3, 3, 0.004));
  const FeModel fe = read_frd(testing::write_temp("jitter.frd", testing::frd_text(sm)));
  const ExtractedModes x = extract_modes(fe, options());
  EXPECT_EQ(x.mesh, "slices of 0.02 m");
  // The rigid fit of a slice misses the curvature over the slice: error <= (slice/2)^2/2 |n''|.
  std::vector<Analytic> first{kSeven[0], kSeven[1]};
  ExtractedModes two = x;
  two.modes.resize(2);
  const double slice_error = 0.01 * 0.01 / 2 * 3.6;  // (slice/2)^2/2 max|n''| of mode 1
  check_modes(two, first, slice_error + 1e-5, 0.02, slice_error);
}

TEST(ModeExtraction, DegeneratePairResolvedIntoSectionAxes) {
  const double c = std::cos(30 * std::numbers::pi / 180), s = std::sin(30 * std::numbers::pi / 180);
  const auto flap = testing::bending(kL, 0, true), chord = testing::bending(kL, 0, false);
  testing::SynthModel sm;
  sm.length = kL;
  sm.nodes = testing::beam_nodes(testing::uniform(kL, 41), 0.05, 0.05);
  sm.modes = {{20.0, testing::combine(flap, c, chord, s)},
              {20.0, testing::combine(flap, -s, chord, c)},
              {300.0, testing::torsion(kL, 0)}};
  for (const bool f06 : {false, true}) {
    SCOPED_TRACE(f06 ? "f06" : "frd");
    const FeModel fe = f06 ? parse_f06(testing::f06_text(sm, 30), "pair.f06")
                           : read_frd(testing::write_temp("pair.frd", testing::frd_text(sm)));
    const ExtractedModes x = extract_modes(fe, options());
    ASSERT_EQ(x.notes.size(), 1u);
    EXPECT_NE(x.notes[0].find("FE modes 1 and 2"), std::string::npos) << x.notes[0];
    EXPECT_NEAR(std::abs(x.modes[0].pair_rotation_deg), 30.0, 1e-3);
    EXPECT_EQ(x.modes[0].pair_partner, 2);
    std::vector<Analytic> expected{{ModeDirection::flapwise, 0}, {ModeDirection::chordwise, 0},
                                   {ModeDirection::torsion, 0}};
    if (x.modes[0].direction == ModeDirection::chordwise) std::swap(expected[0], expected[1]);
    check_modes(x, expected, 1e-4, 0.02);
    EXPECT_DOUBLE_EQ(x.modes[0].frequency_hz, 20.0);
  }
}

TEST(ModeExtraction, ClassificationOverrideAndCount) {
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 26), 0.08, 0.02));
  const FeModel fe = read_frd(testing::write_temp("override.frd", testing::frd_text(sm)));
  ModeExtractionOptions o = options();
  o.count = 5;
  o.classification = {{4, ModeDirection::skip}, {1, ModeDirection::chordwise}};
  const ExtractedModes x = extract_modes(fe, o);
  ASSERT_EQ(x.modes.size(), 5u);
  EXPECT_EQ(x.modes[0].direction, ModeDirection::chordwise);
  EXPECT_TRUE(x.modes[0].overridden);
  EXPECT_EQ(x.modes[3].direction, ModeDirection::skip);
  EXPECT_EQ(x.modes[2].direction, ModeDirection::flapwise);
  const std::string yaml = modes_yaml(x, "override test");
  EXPECT_EQ(yaml.find("direction: torsion"), std::string::npos);
  EXPECT_NE(yaml.find("#   FE mode 4 (150 Hz): skip"), std::string::npos) << yaml;
}

TEST(ModeExtraction, ModesFileLoadsThroughMakeModes) {
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 101), 0.08, 0.02));
  const FeModel fe = read_frd(testing::write_temp("load.frd", testing::frd_text(sm)));
  const ExtractedModes x = extract_modes(fe, options());
  const auto modes_path = testing::write_temp("load_modes.yaml", "");
  write_modes_yaml(modes_path, x, "synthetic \"seven\" beam");
  const std::string config =
      "beam: {length: 1.0}\nsection: {type: rectangle, width: 0.08, thickness: 0.02}\n"
      "stations: [0.045, 0.09, 0.135, 0.27, 0.54]\n"
      "sensors:\n  - {id: sg1, kind: rosette, side: top}\n  - {id: sg2, kind: rosette, side: right}\n"
      "  - {id: fo1, kind: fbg, side: bottom}\n"
      "modes:\n  flapwise: {source: file, path: load_modes.yaml, count: 3}\n"
      "  chordwise: {source: file, path: load_modes.yaml, count: 2}\n"
      "  torsion: {source: file, path: load_modes.yaml, count: 1}\n";
  const Config cfg = load_config(testing::write_temp("load.yaml", config));
  const ModeSets sets = make_modes(cfg);
  ASSERT_EQ(sets.flapwise->count(), 3);
  ASSERT_EQ(sets.chordwise->count(), 2);
  ASSERT_EQ(sets.torsion->count(), 1);
  EXPECT_EQ(sets.flapwise->frequencies_hz(), (std::vector<double>{10.0, 62.0, 175.0}));
  // At the stations (some between node planes, some between span points of the table).
  for (double xi : {0.045, 0.135, 0.27, 0.5, 0.77}) {
    Eigen::VectorXd n(3), n2(3);
    sets.flapwise->evaluate(xi, 0, n);
    sets.flapwise->evaluate(xi, 2, n2);
    for (int i = 0; i < 3; ++i) {
      const Expect a = analytic({ModeDirection::flapwise, i}, xi);
      EXPECT_NEAR(n(i), a.value, 2e-4) << "xi " << xi << " mode " << i;
      EXPECT_NEAR(n2(i), a.d2, 0.01 * a.d4max / (i == 0 ? 1 : 4) + 0.05) << "xi " << xi << " mode " << i;
    }
  }
}

TEST(ModeExtraction, RealNastranBeamPairs) {
  // The pyNastran beam_modes.f06 (BSD-3-Clause, Steven Doyle; tests/data/nastran/README.md):
  // CBAR/CBEAM rods along X = 0..10 with a round section, so bending modes come in pairs that
  // Nastran printed in arbitrary directions of the section plane.
  const std::filesystem::path f06 = BEAMSENSE_SOURCE_DIR "/tests/data/nastran/beam_modes.f06";
  if (!std::filesystem::exists(f06)) GTEST_SKIP() << "sample data not present";
  const FeModel fe = read_f06(f06);
  ModeExtractionOptions o;
  o.length = 10.0;
  o.points = span_points(10.0, 11, {});  // the grid positions 0, 1, ..., 10
  o.h = 1.0;
  o.count = 4;
  const ExtractedModes x = extract_modes(fe, o);
  ASSERT_EQ(x.notes.size(), 3u);  // two pairs and the radius used for torsion shares
  EXPECT_NE(x.notes[0].find("the sections have no extent"), std::string::npos) << x.notes[0];
  for (int pair = 0; pair < 2; ++pair) {
    const ExtractedMode& a = x.modes[2 * pair];
    const ExtractedMode& b = x.modes[2 * pair + 1];
    EXPECT_NE(a.direction, b.direction);
    const ExtractedMode& flap = a.direction == ModeDirection::flapwise ? a : b;
    const ExtractedMode& chord = a.direction == ModeDirection::chordwise ? a : b;
    EXPECT_EQ(flap.direction, ModeDirection::flapwise);
    EXPECT_EQ(chord.direction, ModeDirection::chordwise);
    EXPECT_LE(flap.value.col(1).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LE(chord.value.col(2).cwiseAbs().maxCoeff(), 1e-5);
    // A round section: the resolved flapwise and chordwise shapes are the same curve.
    EXPECT_GE(mac(flap.value.col(2), chord.value.col(1)), 0.99999);
    EXPECT_LE((flap.value.col(2) - chord.value.col(1)).cwiseAbs().maxCoeff(), 1e-5);
  }
  // Mode 1 printed T2 = -0.1784742, T3 = 1 at the tip: a rotation of atan(0.1784742) = 10.12 deg.
  EXPECT_NEAR(std::abs(x.modes[0].pair_rotation_deg), std::atan(0.1784742) * 180 / std::numbers::pi, 0.01);
}

// ---- refusals ---------------------------------------------------------------------------------

TEST(ModeExtractionErrors, SliceWithTooFewNodes) {
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 26), 0.08, 0.02, 3, 3, 0.01));
  const FeModel fe = read_frd(testing::write_temp("thin.frd", testing::frd_text(sm)));
  ModeExtractionOptions o = options();
  o.slice = 1e-4;
  const std::string msg = error_message([&] { extract_modes(fe, o); });
  EXPECT_NE(msg.find("span point xi = 0 m: the section at X = 0 m (slice +-5e-05 m)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("widen --slice"), std::string::npos) << msg;
}

TEST(ModeExtractionErrors, CollinearNodes) {
  testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 26), 0.0, 0.02, 2, 3));
  const FeModel fe = read_frd(testing::write_temp("line.frd", testing::frd_text(sm)));
  const std::string msg = error_message([&] { extract_modes(fe, options()); });
  EXPECT_NE(msg.find("span point xi = 0 m: the section at X = 0 m (node plane): the 6 nodes are collinear"),
            std::string::npos)
      << msg;
}

TEST(ModeExtractionErrors, NoCoordinatesSpanOutsideCountAndOverride) {
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 11), 0.08, 0.02));
  std::string text = testing::f06_text(sm, 60);
  const std::string echo = "S O R T E D   B U L K   D A T A   E C H O";
  text.replace(text.find(echo), echo.size(), "(no bulk data echo)");
  const FeModel bare = parse_f06(text, "bare.f06");
  EXPECT_NE(error_message([&] { extract_modes(bare, options()); }).find("bare.f06: the FE results have no node coordinates"),
            std::string::npos);

  const FeModel fe = parse_f06(testing::f06_text(sm, 60), "short.f06");
  ModeExtractionOptions o = options();
  o.length = 2.0;
  o.points = span_points(2.0, 10, {});
  EXPECT_NE(error_message([&] { extract_modes(fe, o); }).find("is outside the FE model, whose nodes span X = 0 .. 1 m"),
            std::string::npos);
  o = options();
  o.count = 9;
  EXPECT_NE(error_message([&] { extract_modes(fe, o); }).find("--count 9 but the file has 7 modes"), std::string::npos);
  o = options();
  o.classification = {{12, ModeDirection::torsion}};
  EXPECT_NE(error_message([&] { extract_modes(fe, o); }).find("classification override for FE mode 12"),
            std::string::npos);
  o = options();
  o.points = {0.0, 0.5, 0.4, 1.0};
  EXPECT_NE(error_message([&] { extract_modes(fe, o); }).find("span point 0.4 m; expected strictly increasing"),
            std::string::npos);
}

}  // namespace
}  // namespace beamsense

namespace beamsense {
namespace {

TEST(ModesExtractCli, WritesAModesFileTheConfigLoads) {
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 51), 0.08, 0.02));
  const auto frd = testing::write_temp("cli.frd", testing::frd_text(sm));
  const std::string config =
      "beam: {length: 1.0}\nsection: {type: rectangle, width: 0.08, thickness: 0.02}\n"
      "stations: [0.045, 0.09, 0.135, 0.27, 0.54]\n"
      "sensors:\n  - {id: sg1, kind: rosette, side: top}\n  - {id: sg2, kind: rosette, side: right}\n"
      "  - {id: fo1, kind: fbg, side: bottom}\n"
      "modes:\n  flapwise: {source: file, path: cli_modes.yaml, count: 3}\n"
      "  chordwise: {source: file, path: cli_modes.yaml, count: 2}\n"
      "  torsion: {source: file, path: cli_modes.yaml, count: 1}\n";
  // The config names the modes file that the extraction is about to write: it loads all
  // the same (a missing modes file is only an error when modes are made from it).
  const auto cfg = testing::write_temp("cli.yaml", config);
  const auto out = cfg.parent_path() / "cli_modes.yaml";
  std::filesystem::remove(out);
  const auto extract_cfg = cfg;
  const auto log = cfg.parent_path() / "cli.log";
  const std::string cmd = fmt::format("'{}' modes extract --fe '{}' --config '{}' --out '{}' --sections 20 > '{}' 2>&1",
                                      BEAMSENSE_CLI, frd.string(), extract_cfg.string(), out.string(), log.string());
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::read_file(log);
  const std::string printed = testing::read_file(log);
  EXPECT_NE(printed.find("wrote"), std::string::npos) << printed;
  EXPECT_NE(printed.find("3 flapwise"), std::string::npos) << printed;
  const ModeSets sets = make_modes(load_config(cfg));
  EXPECT_EQ(sets.flapwise->count(), 3);
  EXPECT_EQ(sets.torsion->frequencies_hz(), std::vector<double>{150.0});

  // The config's classification table overrides the automatic one (here: mode 7 skipped).
  const auto skip_cfg = testing::write_temp("cli_skip.yaml", config + "  classification: {7: skip}\n");
  const auto skip_out = cfg.parent_path() / "cli_skip_modes.yaml";
  const std::string skip = fmt::format("'{}' modes extract --fe '{}' --config '{}' --out '{}' --sections 20 > '{}' 2>&1",
                                       BEAMSENSE_CLI, frd.string(), skip_cfg.string(), skip_out.string(), log.string());
  ASSERT_EQ(std::system(skip.c_str()), 0) << testing::read_file(log);
  EXPECT_NE(testing::read_file(log).find("set by modes.classification or --classify"), std::string::npos)
      << testing::read_file(log);
  EXPECT_LT(testing::read_file(skip_out).size(), testing::read_file(out).size());

  // A bad override is a bad-input exit (2) naming the option; the file is left as it was.
  const std::string before = testing::read_file(out);
  const std::string bad = fmt::format("'{}' modes extract --fe '{}' --config '{}' --out '{}' --classify 3-torsion > '{}' 2>&1",
                                      BEAMSENSE_CLI, frd.string(), extract_cfg.string(), out.string(), log.string());
  const int status = std::system(bad.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(testing::read_file(log).find("--classify '3-torsion': expected MODE=DIRECTION"), std::string::npos)
      << testing::read_file(log);
  EXPECT_EQ(testing::read_file(out), before);
}


// Pins: `modes extract --h` / `--slice` far larger than the beam gave derivatives 100 % off
// without a word; a step over a quarter of the beam length is refused, one of exactly L/4 is
// accepted.
TEST(ModeExtractionErrors, StepsLargerThanAQuarterOfTheBeam) {
  const testing::SynthModel sm = seven_modes(testing::beam_nodes(testing::uniform(kL, 101), 0.08, 0.02));
  const FeModel fe = read_frd(testing::write_temp("steps.frd", testing::frd_text(sm)));
  EXPECT_EQ(extract_modes(fe, options(kL / 4)).h, kL / 4);
  for (const double h : {std::nextafter(kL / 4, 1.0), 5.0 * kL}) {
    const std::string msg = error_message([&] { extract_modes(fe, options(h)); });
    EXPECT_NE(msg.find(fmt::format("mode extraction: h (--h) = {} m is more than a quarter of the beam length {} m", h, kL)),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find(fmt::format("expected h <= L/4 = {} m", kL / 4)), std::string::npos) << msg;
  }
  ModeExtractionOptions o = options();
  o.slice = 2.0 * kL;
  const std::string msg = error_message([&] { extract_modes(fe, o); });
  EXPECT_NE(msg.find("mode extraction: slice (--slice) = 2 m is more than a quarter of the beam length 1 m"),
            std::string::npos)
      << msg;
}

}  // namespace
}  // namespace beamsense
