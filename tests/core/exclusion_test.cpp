// Solving without some channels (issue 10): the plans against models built without the
// sensor (independent pseudo-inverses), the dropout path, the fallback to fewer modes and the
// linear stage maps against the solve's own residuals.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/core/exclusion.hpp"
#include "beamsense/core/solve.hpp"
#include "modal_field.hpp"

using namespace beamsense;
using namespace beamsense::test;

namespace {

constexpr double kL = 0.91;

int channel_index(const Model& m, const std::string& name) {
  const auto names = m.layout.channel_names();
  return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}

/// `ch` without its entry `dropped`: the readings of the layout without that channel.
Eigen::VectorXd without_channel(const Eigen::VectorXd& ch, int dropped) {
  Eigen::VectorXd out(ch.size() - 1);
  for (Eigen::Index i = 0, j = 0; i < ch.size(); ++i)
    if (i != dropped) out[j++] = ch[i];
  return out;
}

ModelOptions small_slope() {
  ModelOptions o;
  o.kinematics = Kinematics::small_slope;
  o.output_points = {kL};
  return o;
}

}  // namespace

TEST(Exclusion, LeavingOutAFibreEqualsAModelBuiltWithoutIt) {
  // Independent check: the plan that leaves out s3_b_axial must give what build_model gives
  // for the layout without fibre b at station 3 (its own pseudo-inverses), on any strains.
  const ModalField f = random_field(kL, 3, 3, 3, 7, 0.02);
  const Model full = build_model(f.beam, irregular_layout(kL), f.modes, small_slope());
  SensorLayout reduced = irregular_layout(kL);
  auto& sensors = reduced.stations[2].sensors;
  sensors.erase(std::find_if(sensors.begin(), sensors.end(), [](const Sensor& s) { return s.id == "b"; }));
  const Model without = build_model(f.beam, reduced, f.modes, small_slope());

  const int dropped = channel_index(full, "s3_b_axial");
  ASSERT_LT(dropped, full.n_channels);
  const ExclusionPlan plan = make_exclusion_plan(full, {dropped});
  EXPECT_EQ(plan.dropped_modes(3, 3, 3), 0) << plan.note;

  Eigen::VectorXd ch(full.n_channels);
  layout_strains(full.layout, [&](double x) { return f.state(x); }, ch);
  // Perturb every channel so that the answer depends on the pseudo-inverses, not only on
  // the exactness of the data; then the excluded reading must not matter at all.
  for (Eigen::Index i = 0; i < ch.size(); ++i) ch[i] += 1e-6 * std::sin(3.0 * i);
  const Eigen::VectorXd ch_without = without_channel(ch, dropped);
  ch[dropped] = std::nan("");  // never read

  Workspace ws(full), ws2(without);
  ASSERT_TRUE(solve(full, ws, ch, 0.0, &plan).ok());
  ASSERT_TRUE(solve(without, ws2, ch_without).ok());
  EXPECT_EQ(ws.summary.excluded, 1);
  for (int p = 0; p < full.n_points(); ++p) {
    EXPECT_NEAR(ws.shape.v[p], ws2.shape.v[p], 1e-12);
    EXPECT_NEAR(ws.shape.w[p], ws2.shape.w[p], 1e-12);
    EXPECT_NEAR(ws.shape.phi[p], ws2.shape.phi[p], 1e-12);
  }
}

TEST(Exclusion, RosetteShearLeftOutEqualsAFibreInItsPlace) {
  // A rosette without its shear channel is a fibre at the same point.
  const ModalField f = random_field(kL, 3, 3, 3, 11, 0.02);
  const Model full = build_model(f.beam, irregular_layout(kL), f.modes, small_slope());
  SensorLayout reduced = irregular_layout(kL);
  reduced.stations[4].sensors[0].kind = SensorKind::fbg;  // s5_a
  const Model without = build_model(f.beam, reduced, f.modes, small_slope());
  const int dropped = channel_index(full, "s5_a_shear");
  const ExclusionPlan plan = make_exclusion_plan(full, {dropped});
  Eigen::VectorXd ch(full.n_channels);
  layout_strains(full.layout, [&](double x) { return f.state(x); }, ch);
  for (Eigen::Index i = 0; i < ch.size(); ++i) ch[i] += 2e-6 * std::cos(5.0 * i);
  const Eigen::VectorXd ch_without = without_channel(ch, dropped);
  Workspace ws(full), ws2(without);
  ASSERT_TRUE(solve(full, ws, ch, 0.0, &plan).ok());
  ASSERT_TRUE(solve(without, ws2, ch_without).ok());
  EXPECT_LT((ws.shape.phi - ws2.shape.phi).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((ws.shape.w - ws2.shape.w).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Exclusion, ADropoutOfAnySingleChannelLosesNoFrame) {
  const ModalField f = random_field(kL, 3, 3, 3, 3, 0.02);
  const Model model = build_model(f.beam, irregular_layout(kL), f.modes, small_slope());
  ASSERT_EQ(model.exclusion_plans.size(),
            static_cast<std::size_t>(model.n_channels + 3 * model.n_stations + model.n_stations));
  Eigen::VectorXd ch(model.n_channels);
  layout_strains(model.layout, [&](double x) { return f.state(x); }, ch);
  Workspace ws(model), ref(model);
  for (int c = 0; c < model.n_channels; ++c) {
    for (double bad : {std::nan(""), double(INFINITY), 1e308}) {
      Eigen::VectorXd b = ch;
      b[c] = bad;
      const long before = allocations();
      const SolveSummary s = solve(model, ws, b, 0.0);
      EXPECT_EQ(allocations(), before) << "a dropout must not allocate";
      ASSERT_TRUE(s.ok()) << c << ": " << s.message();
      EXPECT_EQ(s.excluded, 1);
      EXPECT_EQ(s.bad_channel, c);
      ASSERT_NE(s.plan, nullptr);
      EXPECT_EQ(s.plan->excluded, std::vector<int>{c});
      // Exact data: every plan that keeps the modes determined reconstructs the field exactly.
      for (int p = 0; p < model.n_points(); ++p) {
        EXPECT_NEAR(ws.shape.w[p], f.w(model.points[p]), 1e-9 * 0.02) << c;
        EXPECT_NEAR(ws.shape.phi[p], f.phi(model.points[p]), 1e-9) << c;
      }
    }
  }
  // A whole rosette (its two channels) too; two channels of different sensors: not precomputed.
  Eigen::VectorXd b = ch;
  b[channel_index(model, "s2_a_axial")] = b[channel_index(model, "s2_a_shear")] = std::nan("");
  EXPECT_TRUE(solve(model, ws, b).ok());
  EXPECT_EQ(ws.summary.excluded, 2);
  b = ch;
  b[channel_index(model, "s2_a_axial")] = b[channel_index(model, "s4_b_axial")] = std::nan("");
  EXPECT_EQ(solve(model, ws, b).status, SolveStatus::non_finite_input);
  EXPECT_TRUE(ws.shape.v.array().isNaN().all());
  // ... which the caller's own plan covers.
  const ExclusionPlan two =
      make_exclusion_plan(model, {channel_index(model, "s4_b_axial"), channel_index(model, "s2_a_axial")});
  EXPECT_TRUE(solve(model, ws, b, 0.0, &two).ok());
  EXPECT_NEAR(ws.shape.w[model.n_points() - 1], f.w(kL), 1e-9 * 0.02);

  // The option off: the thesis's behaviour, the frame is NaN.
  ModelOptions off = small_slope();
  off.exclude_failed_channels = false;
  const Model strict = build_model(f.beam, irregular_layout(kL), f.modes, off);
  Workspace wst(strict);
  b = ch;
  b[4] = std::nan("");
  EXPECT_EQ(solve(strict, wst, b).status, SolveStatus::non_finite_input);
}

TEST(Exclusion, ALayoutWithoutRedundancyFallsBackToFewerModes) {
  // Three axial sensors per station and as many modes as stations (the thesis's layout):
  // losing one axial reading leaves its station undetermined; the bending fit then has one
  // station fewer than modes and keeps the lowest modes it can determine.
  SensorLayout layout;
  for (double x : {0.1, 0.3, 0.5, 0.7}) {
    Station st;
    st.xi = x;
    st.sensors.push_back({"a", SensorKind::rosette, point(0.03, 0.0, 0.0, 1.0, 0.03)});
    st.sensors.push_back({"b", SensorKind::rosette, point(-0.015, 0.026, -0.866, -0.5, 0.03)});
    st.sensors.push_back({"c", SensorKind::fbg, point(-0.015, -0.026, 0.866, -0.5, 0.0)});
    layout.stations.push_back(st);
  }
  ModeSets modes;
  modes.chordwise = std::make_shared<CantileverBendingModes>(kL, 4);
  modes.flapwise = std::make_shared<CantileverBendingModes>(kL, 4);
  modes.torsion = std::make_shared<CantileverTorsionModes>(kL, 2);
  Beam beam;
  beam.length = kL;
  const Model model = build_model(beam, layout, modes, small_slope());
  const int c = channel_index(model, "s3_c_axial");
  const ExclusionPlan plan = make_exclusion_plan(model, {c});
  EXPECT_EQ(plan.station_weight[2], 0.0);
  EXPECT_EQ(plan.chordwise_modes, 3);
  EXPECT_EQ(plan.flapwise_modes, 3);
  EXPECT_EQ(plan.dropped_modes(2, 4, 4), 2);
  EXPECT_NE(plan.note.find("station 3 left out"), std::string::npos) << plan.note;
  EXPECT_NE(plan.note.find("flapwise bending keeps 3 of 4 modes"), std::string::npos) << plan.note;
  // The common strain of station 3 is interpolated half-way between stations 2 and 4.
  EXPECT_DOUBLE_EQ(plan.common_interpolation(2, 1), 0.5);
  EXPECT_DOUBLE_EQ(plan.common_interpolation(2, 3), 0.5);

  // A field of the three lowest modes is still reconstructed exactly, and the frame reports
  // the dropped modes.
  Eigen::VectorXd rw(4);
  rw << 0.01, -0.003, 0.001, 0.0;
  Eigen::VectorXd ch(model.n_channels);
  layout_strains(model.layout, [&](double x) {
    AxisState s;
    Eigen::VectorXd n(4);
    modes.flapwise->evaluate(x, 2, n);
    s.ddw = n.dot(rw);
    return s;
  }, ch);
  ch[c] = std::nan("");
  Workspace ws(model);
  ASSERT_TRUE(solve(model, ws, ch).ok());
  EXPECT_EQ(ws.summary.dropped_modes, 2);
  Eigen::VectorXd n(4);
  modes.flapwise->evaluate(kL, 0, n);
  EXPECT_NEAR(ws.shape.w[model.n_points() - 1], n.dot(rw), 1e-12);
}

TEST(Exclusion, LinearStageMapsAreTheSolvesResiduals) {
  // At zero deformation the solve is linear in a small reading: its residual vector and its
  // fit of each channel must be the maps' columns, with and without a plan.
  const ModalField f = random_field(kL, 3, 3, 3, 5, 0.02);
  const Model model = build_model(f.beam, irregular_layout(kL), f.modes, small_slope());
  const ExclusionPlan plan = make_exclusion_plan(model, {2, 9, channel_index(model, "s6_b_axial")});
  Workspace ws(model);
  for (const ExclusionPlan* p : {static_cast<const ExclusionPlan*>(nullptr), &plan}) {
    const StageMaps maps = linear_stage_maps(model, p);
    ASSERT_EQ(maps.residual.rows(), model.n_residuals);
    for (int j = 0; j < model.n_channels; ++j) {
      const double h = 1e-9;
      Eigen::VectorXd y = Eigen::VectorXd::Zero(model.n_channels);
      y[j] = h;
      ASSERT_TRUE(solve(model, ws, y, 0.0, p).ok());
      EXPECT_LT((ws.residual / h - maps.residual.col(j)).cwiseAbs().maxCoeff(), 1e-6) << j;
    }
  }
  // Left-out channels have zero columns in the residual map, and their prediction from the
  // others is what the field says (the fitted map applied to exact strains).
  const StageMaps maps = linear_stage_maps(model, &plan);
  Eigen::VectorXd ch(model.n_channels);
  ModalField lin = f;
  lin.beam.twist = Twist{};  // the maps drop the rotation by phi; keep theta = 0 and small phi
  lin.q *= 1e-3;
  const Model m0 = build_model(lin.beam, irregular_layout(kL), lin.modes, small_slope());
  const ExclusionPlan plan0 = make_exclusion_plan(m0, plan.excluded);
  const StageMaps maps0 = linear_stage_maps(m0, &plan0);
  layout_strains(m0.layout, [&](double x) { return lin.state(x); }, ch);
  for (int c : plan.excluded) {
    EXPECT_EQ(maps.residual.col(c).norm(), 0.0);
    EXPECT_NEAR(maps0.fitted.row(c).dot(ch), ch[c], 1e-3 * std::abs(ch[c]) + 1e-9) << c;
  }
}

TEST(Exclusion, RefusesAChannelOutsideTheModel) {
  const ModalField f = random_field(kL, 2, 2, 2, 1, 0.02);
  const Model model = build_model(f.beam, irregular_layout(kL), f.modes, small_slope());
  EXPECT_THROW(make_exclusion_plan(model, {model.n_channels}), InputError);
  EXPECT_THROW(make_exclusion_plan(model, {-1}), InputError);
}
