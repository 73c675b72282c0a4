// Model construction: what it precomputes and what it refuses (and why).
#include <gtest/gtest.h>

#include "beamsense/core/error.hpp"
#include "beamsense/core/modes.hpp"
#include "beamsense/core/model.hpp"

using namespace beamsense;

namespace {

SectionPoint on_circle(double R, double deg) {
  const double a = deg * M_PI / 180.0;
  return SectionPoint{R * std::cos(a), R * std::sin(a), -std::sin(a), std::cos(a), R};
}

/// The thesis's circular beam layout: 2 rosettes (90, 210 deg) + 1 fibre (330 deg).
SensorLayout thesis_layout(std::vector<double> xs = {0.045, 0.090, 0.135, 0.270, 0.540}) {
  const double R = 0.0725 / 2;
  SensorLayout layout;
  for (double x : xs) {
    Station st;
    st.xi = x;
    st.sensors = {{"sg1", SensorKind::rosette, on_circle(R, 90)},
                  {"sg2", SensorKind::rosette, on_circle(R, 210)},
                  {"fo1", SensorKind::fbg, on_circle(R, 330)}};
    layout.stations.push_back(st);
  }
  return layout;
}

ModeSets analytic(double L, int nv, int nw, int nt) {
  return {std::make_shared<CantileverBendingModes>(L, nv), std::make_shared<CantileverBendingModes>(L, nw),
          std::make_shared<CantileverTorsionModes>(L, nt)};
}

std::string refusal(const SensorLayout& layout, const ModeSets& modes, ModelOptions opt = {}) {
  try {
    build_model(Beam{0.91, {}}, layout, modes, opt);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Model, PrecomputesConsistentPseudoInverses) {
  const Model m = build_model(Beam{0.91, {}}, thesis_layout(), analytic(0.91, 5, 5, 5));
  EXPECT_EQ(m.n_channels, 25);
  EXPECT_EQ(m.n_stations, 5);
  EXPECT_EQ(m.At.rows(), 10);  // 2 rosettes x 5 stations
  // Full column rank: A^+ A = I.
  EXPECT_TRUE((m.At_pinv * m.At).isApprox(Eigen::MatrixXd::Identity(5, 5), 1e-9));
  EXPECT_TRUE((m.Nv_pinv * m.Nv).isApprox(Eigen::MatrixXd::Identity(5, 5), 1e-9));
  for (int s = 0; s < 5; ++s) EXPECT_TRUE((m.D_pinv[s] * m.D[s]).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_EQ(m.conditioning.torsion_rank, 5);
  EXPECT_GT(m.conditioning.flapwise, 1.0);
  EXPECT_TRUE(std::isfinite(m.conditioning.flapwise));
  EXPECT_EQ(m.points.size(), 5u);
}

TEST(Model, RefusesMoreModesThanStations) {
  const std::string msg = refusal(thesis_layout(), analytic(0.91, 5, 6, 5));
  EXPECT_NE(msg.find("6 flapwise modes on 5 stations"), std::string::npos) << msg;
  EXPECT_NE(msg.find("allow_underdetermined"), std::string::npos) << msg;
  const std::string chord = refusal(thesis_layout(), analytic(0.91, 7, 5, 5));
  EXPECT_NE(chord.find("7 chordwise modes on 5 stations"), std::string::npos) << chord;
}

TEST(Model, RefusesMoreTorsionModesThanShearStations) {
  const std::string msg = refusal(thesis_layout(), analytic(0.91, 5, 5, 6));
  EXPECT_NE(msg.find("6 torsion modes but only 5 stations carry shear sensors"), std::string::npos) << msg;
}

TEST(Model, AllowUnderdeterminedKeepsMinimumNorm) {
  ModelOptions opt;
  opt.allow_underdetermined = true;
  const Model m = build_model(Beam{0.91, {}}, thesis_layout(), analytic(0.91, 6, 6, 6), opt);
  EXPECT_EQ(m.conditioning.flapwise_rank, 5);
  EXPECT_EQ(m.conditioning.torsion_rank, 5);
  EXPECT_FALSE(m.notes.empty());
  // Minimum norm: N N^+ N = N and N^+ has rank 5.
  EXPECT_TRUE((m.Nw * m.Nw_pinv * m.Nw).isApprox(m.Nw, 1e-9));
}

TEST(Model, RefusesFewerThanThreeAxialSensors) {
  SensorLayout layout = thesis_layout();
  layout.stations[2].sensors.pop_back();
  const std::string msg = refusal(layout, analytic(0.91, 5, 5, 5));
  EXPECT_NE(msg.find("station 3 (xi = 0.135 m) has 2 axial sensor(s)"), std::string::npos) << msg;
}

TEST(Model, RefusesCollinearAxialSensors) {
  SensorLayout layout = thesis_layout();
  const double R = 0.0725 / 2;
  // Three sensors on the line zeta = 0.3 R.
  layout.stations[1].sensors = {{"a", SensorKind::rosette, {-0.5 * R, 0.3 * R, -1, 0, R}},
                                {"b", SensorKind::rosette, {0.1 * R, 0.3 * R, -1, 0, R}},
                                {"c", SensorKind::fbg, {0.7 * R, 0.3 * R, -1, 0, R}}};
  const std::string msg = refusal(layout, analytic(0.91, 5, 5, 5));
  EXPECT_NE(msg.find("collinear"), std::string::npos) << msg;
  EXPECT_NE(msg.find("station 2"), std::string::npos) << msg;
}

TEST(Model, RefusesTorsionModesWithoutShearSensors) {
  SensorLayout layout = thesis_layout();
  for (auto& st : layout.stations)
    for (auto& s : st.sensors) s.kind = SensorKind::fbg;
  const std::string msg = refusal(layout, analytic(0.91, 5, 5, 2));
  EXPECT_NE(msg.find("no sensor measures shear strain"), std::string::npos) << msg;
  // Zero torsion modes is fine with fibres only.
  EXPECT_NO_THROW(build_model(Beam{0.91, {}}, layout, analytic(0.91, 5, 5, 0)));
}

TEST(Model, RejectsOutputPointsOffTheBeam) {
  ModelOptions opt;
  opt.output_points = {1.2};
  EXPECT_THROW(build_model(Beam{0.91, {}}, thesis_layout(), analytic(0.91, 5, 5, 5), opt), InputError);
}

TEST(Model, ExactKinematicsGridContainsEveryPoint) {
  ModelOptions opt;
  opt.kinematics = Kinematics::exact;
  opt.output_points = {0.91, 0.3333};
  opt.integration_steps = 100;
  const Model m = build_model(Beam{0.91, {}}, thesis_layout(), analytic(0.91, 5, 5, 5), opt);
  for (int p = 0; p < m.n_points(); ++p)
    EXPECT_NEAR(m.grid[static_cast<std::size_t>(m.grid_point[static_cast<std::size_t>(p)])], m.points[static_cast<std::size_t>(p)], 1e-12);
  EXPECT_NEAR(m.grid.back(), 0.91, 1e-12);
  EXPECT_EQ(m.grid.front(), 0.0);
}

// Conditioning::tip_growth_*: with one shape per direction the solve's response at a point is
// that shape's value times one coefficient, so the growth is the shape's ratio n(L) / n(x_S),
// whatever the readings: L / x_S for the tip-torque shape (linear twist) and s^2 (3 - s) for
// the tip-force shape.
TEST(Model, TipGrowthOfOneShapeIsItsTipOverLastStationValue) {
  const double L = 0.91, xs = 0.54;
  const auto one_static = [&](CantileverStaticShapes::Kind kind) {
    return std::make_shared<CantileverStaticShapes>(L, 1, kind);
  };
  const ModeSets shapes{one_static(CantileverStaticShapes::Kind::bending),
                        one_static(CantileverStaticShapes::Kind::bending),
                        one_static(CantileverStaticShapes::Kind::torsion)};
  const Model m = build_model(Beam{L, {}}, thesis_layout(), shapes);
  const auto tip_force = [&](double x) { return x * x * (3 * L - x); };
  EXPECT_NEAR(m.conditioning.tip_growth_phi, L / xs, 1e-6);
  EXPECT_NEAR(m.conditioning.tip_growth_w, tip_force(L) / tip_force(xs), 1e-6);
  EXPECT_NEAR(m.conditioning.tip_growth_v, tip_force(L) / tip_force(xs), 1e-6);
  for (const std::string& note : m.notes) EXPECT_EQ(note.find("extrapolate"), std::string::npos) << note;

  // A last station at the tip: nothing to extrapolate.
  const Model at_tip = build_model(Beam{L, {}}, thesis_layout({0.045, 0.09, 0.135, 0.27, L}), shapes);
  EXPECT_EQ(at_tip.conditioning.tip_growth_phi, 1.0);
}

// Four torsion modes and a static shape fitted to five stations swing beyond the last one
// (the FE case's tip twist went to 60 times its value, docs/fe-truth.md): build_model says so.
TEST(Model, ShapesThatExtrapolateWildlyAreReportedInTheNotes) {
  const double L = 0.91;
  const auto torsion = std::make_shared<ConcatenatedModes>(std::vector<std::shared_ptr<const ModeSet>>{
      std::make_shared<CantileverStaticShapes>(L, 1, CantileverStaticShapes::Kind::torsion),
      std::make_shared<CantileverTorsionModes>(L, 4)});
  const ModeSets shapes{std::make_shared<CantileverBendingModes>(L, 3), std::make_shared<CantileverBendingModes>(L, 3),
                        torsion};
  const Model m = build_model(Beam{L, {}}, thesis_layout(), shapes);
  EXPECT_GT(m.conditioning.tip_growth_phi, 40.0);
  EXPECT_LT(m.conditioning.tip_growth_w, 10.0);
  int torsion_notes = 0;
  for (const std::string& note : m.notes)
    torsion_notes += note.find("torsion: phi at the tip") != std::string::npos &&
                     note.find("Choosing the shape functions") != std::string::npos;
  EXPECT_EQ(torsion_notes, 1);
  // The thesis's 5 torsion modes grow by about 9: below the note's threshold of 10.
  const Model thesis = build_model(Beam{L, {}}, thesis_layout(), analytic(L, 3, 3, 5));
  EXPECT_GT(thesis.conditioning.tip_growth_phi, 5.0);
  EXPECT_LT(thesis.conditioning.tip_growth_phi, 10.0);
}
