// Predicted uncertainty (uncertainty.hpp): the analytic Jacobian against finite differences of
// solve() computed here, and the predicted standard deviation against a Monte Carlo run here.
#include "beamsense/core/uncertainty.hpp"

#include <cmath>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "beamsense/core/error.hpp"
#include "study_helpers.hpp"

using namespace beamsense;
using namespace beamsense::testing;

namespace {

struct Frame {
  Model model;
  Eigen::VectorXd channels;
};

/// A twisted beam under large load case 2 with eq. 2.1 strains: every nonlinear term of the
/// inverse (rotation by theta + phi, the R^2 (theta' phi' + phi'^2/2) correction) is active.
Frame nonlinear_frame() {
  const Beam beam{kL, Twist::linear(0.2, -0.3, kL)};
  const CircleSection circle(kD);
  const AnalyticalCantilever truth(beam, circle, kAl7075, kLarge2);
  ModelOptions opt;
  opt.kinematics = Kinematics::small_slope;  // the analytic Jacobian's kinematics
  opt.output_points = {kL};
  Frame f{build_model(beam, three_sensors(), analytic_modes(5), opt), {}};
  f.channels.resize(f.model.n_channels);
  truth.strains(f.model.layout, StrainModel::nonlinear, f.channels);
  return f;
}

Eigen::MatrixXd finite_difference(const Model& m, const Eigen::VectorXd& ch, int q) {
  Workspace ws(m);
  Eigen::MatrixXd J(m.n_points(), m.n_channels);
  const double scale = ch.cwiseAbs().maxCoeff();
  for (int c = 0; c < m.n_channels; ++c) {
    const double h = 1e-5 * scale;
    Eigen::VectorXd x = ch;
    x[c] += h;
    solve(m, ws, x);
    const Eigen::VectorXd plus = q == 0 ? ws.shape.v : q == 1 ? ws.shape.w : ws.shape.phi;
    x[c] = ch[c] - h;
    solve(m, ws, x);
    const Eigen::VectorXd minus = q == 0 ? ws.shape.v : q == 1 ? ws.shape.w : ws.shape.phi;
    J.col(c) = (plus - minus) / (2 * h);
  }
  return J;
}

}  // namespace

TEST(Uncertainty, AnalyticJacobianMatchesFiniteDifferencesAtANonlinearOperatingPoint) {
  const Frame f = nonlinear_frame();
  const ShapeJacobian J = shape_jacobian(f.model, f.channels);
  const ShapeJacobian J0 = shape_jacobian(f.model, Eigen::VectorXd::Zero(f.model.n_channels));
  const ShapeJacobian Jn = numerical_shape_jacobian(f.model, f.channels);
  int q = 0;
  for (const Eigen::MatrixXd* a : {&J.v, &J.w, &J.phi}) {
    const Eigen::MatrixXd fd = finite_difference(f.model, f.channels, q);
    const double scale = fd.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    EXPECT_LE((*a - fd).cwiseAbs().maxCoeff(), 1e-6 * scale) << "quantity " << q;
    const Eigen::MatrixXd& n = q == 0 ? Jn.v : q == 1 ? Jn.w : Jn.phi;
    EXPECT_LE((n - fd).cwiseAbs().maxCoeff(), 1e-6 * scale) << "quantity " << q;
    if (q < 2) {
      // The operating point matters for bending (the terms a linear propagation would miss).
      const Eigen::MatrixXd& z = q == 0 ? J0.v : J0.w;
      EXPECT_GT((*a - z).cwiseAbs().maxCoeff(), 1e-2 * scale) << "quantity " << q;
    }
    ++q;
  }
}

TEST(Uncertainty, LinearProblemGivesTheShapeAsJacobianTimesChannels) {
  // No torque and no built-in twist: the torsion-only solve is linear in the channels, so J c is
  // the shape (the analytic Jacobian is of that solve).
  const CoreRun core = core_run(without_transverse_shear(three_sensors()), 5, kSmall1, false,
                                BeamTheory::euler_bernoulli, {kL}, ShearModel::torsion_only);
  const AnalyticalCantilever truth(Beam{kL, {}}, CircleSection(kD), kAl7075, kSmall1);
  Eigen::VectorXd ch(core.model.n_channels);
  truth.strains(core.model.layout, StrainModel::linear, ch);
  const ShapeJacobian J = shape_jacobian(core.model, ch);
  const Eigen::VectorXd v = J.v * ch, w = J.w * ch;
  for (int p = 0; p < core.model.n_points(); ++p) {
    EXPECT_NEAR(v[p], core.v[p], 1e-10 * std::abs(core.v[p]));
    EXPECT_NEAR(w[p], core.w[p], 1e-10 * std::abs(core.w[p]));
  }
}

TEST(Uncertainty, PredictedStandardDeviationMatchesMonteCarloWithin10Percent) {
  // Small load case 2 (every quantity has a spread), eq. 5.1 noise of +-0.5 %, 2000 seeds.
  const CoreRun core = core_run(three_sensors(), 5, kSmall2);
  const Model& m = core.model;
  const AnalyticalCantilever truth(Beam{kL, {}}, CircleSection(kD), kAl7075, kSmall2);
  Eigen::VectorXd clean(m.n_channels), ch(m.n_channels);
  truth.strains(m.layout, StrainModel::linear, clean);
  for (const bool relative : {true, false}) {
    const double a = relative ? 0.005 : 2e-6;  // fraction of the reading, or strain
    const PredictedUncertainty u = predict_uncertainty(m, clean, channel_sigma(clean, uniform_sigma(a), relative));
    const int seeds = 2000, P = m.n_points();
    Eigen::MatrixXd sv(seeds, P), sw(seeds, P), sp(seeds, P);
    Workspace ws(m);
    for (int i = 0; i < seeds; ++i) {
      NoiseGenerator noise(1000 + static_cast<unsigned>(i));
      for (int c = 0; c < m.n_channels; ++c)
        ch[c] = relative ? clean[c] * (1.0 + noise.uniform(-a, a)) : clean[c] + noise.uniform(-a, a);
      solve(m, ws, ch);
      sv.row(i) = ws.shape.v.transpose();
      sw.row(i) = ws.shape.w.transpose();
      sp.row(i) = ws.shape.phi.transpose();
    }
    auto sd = [&](const Eigen::MatrixXd& s, int p) {
      const double mean = s.col(p).mean();
      return std::sqrt((s.col(p).array() - mean).square().sum() / (seeds - 1));
    };
    for (int p = 0; p < P; ++p) {
      EXPECT_NEAR(u.std_v[p] / sd(sv, p), 1.0, 0.10) << "v at point " << p << (relative ? " relative" : " absolute");
      EXPECT_NEAR(u.std_w[p] / sd(sw, p), 1.0, 0.10) << "w at point " << p;
      EXPECT_NEAR(u.std_phi[p] / sd(sp, p), 1.0, 0.10) << "phi at point " << p;
    }
    EXPECT_EQ(u.covariance.rows(), 3 * P);
    EXPECT_LE((u.covariance - u.covariance.transpose()).cwiseAbs().maxCoeff(), 1e-12 * u.covariance.cwiseAbs().maxCoeff());
  }
}

TEST(Uncertainty, ConditionNumbersAreThoseOfTheModelMatrices) {
  const CoreRun core = core_run(three_sensors(), 5, kSmall2, false, BeamTheory::euler_bernoulli, {kL},
                                ShearModel::torsion_only);
  const Eigen::VectorXd sigma = Eigen::VectorXd::Constant(core.model.n_channels, 1e-6);
  const PredictedUncertainty u = predict_uncertainty(core.model, Eigen::VectorXd::Zero(core.model.n_channels), sigma);
  const Eigen::JacobiSVD<Eigen::MatrixXd> t(core.model.At), b(core.model.Nw);
  const auto& st = t.singularValues();
  const auto& sb = b.singularValues();
  EXPECT_NEAR(u.conditioning.torsion, st[0] / st[st.size() - 1], 1e-8 * u.conditioning.torsion);
  EXPECT_NEAR(u.conditioning.flapwise, sb[0] / sb[sb.size() - 1], 1e-8 * u.conditioning.flapwise);
  EXPECT_TRUE(u.analytic);
  // The transverse-shear model (the default) is differentiated numerically.
  const CoreRun coupled = core_run(three_sensors(), 5, kSmall2);
  ASSERT_TRUE(coupled.model.shear_coupled);
  EXPECT_FALSE(predict_uncertainty(coupled.model, Eigen::VectorXd::Zero(coupled.model.n_channels), sigma).analytic);
  EXPECT_THROW(shape_jacobian(coupled.model, Eigen::VectorXd::Zero(coupled.model.n_channels)), InputError);
}

TEST(Uncertainty, BadInputIsRefused) {
  const CoreRun core = core_run(three_sensors(), 5, kSmall2);
  const int C = core.model.n_channels;
  EXPECT_THROW(shape_jacobian(core.model, Eigen::VectorXd::Zero(C + 1)), InputError);
  Eigen::VectorXd nan = Eigen::VectorXd::Zero(C);
  nan[3] = std::nan("");
  EXPECT_THROW(shape_jacobian(core.model, nan), InputError);
  EXPECT_THROW(predict_uncertainty(core.model, Eigen::VectorXd::Zero(C), Eigen::VectorXd::Constant(C, -1.0)),
               InputError);
  EXPECT_THROW(predict_uncertainty(core.model, Eigen::VectorXd::Zero(C), Eigen::VectorXd::Zero(C - 1)), InputError);
  EXPECT_THROW(channel_sigma(Eigen::VectorXd::Zero(C), -1.0, false), InputError);
  EXPECT_NEAR(uniform_sigma(0.05), 0.05 / std::sqrt(3.0), 1e-17);
}

TEST(Uncertainty, ExactKinematicsUsesTheFiniteDifferenceJacobian) {
  const Beam beam{kL, {}};
  ModelOptions opt;
  opt.kinematics = Kinematics::exact;
  opt.output_points = {kL};
  const Model m = build_model(beam, three_sensors(), analytic_modes(5), opt);
  const AnalyticalCantilever truth(beam, CircleSection(kD), kAl7075, kLarge2);
  Eigen::VectorXd ch(m.n_channels);
  truth.strains(m.layout, StrainModel::nonlinear, ch);
  EXPECT_THROW(shape_jacobian(m, ch), InputError);
  const PredictedUncertainty u = predict_uncertainty(m, ch, channel_sigma(ch, 1e-3, true));
  EXPECT_FALSE(u.analytic);
  const Eigen::MatrixXd fd = finite_difference(m, ch, 1);
  EXPECT_LE((u.jacobian.w - fd).cwiseAbs().maxCoeff(), 1e-5 * fd.cwiseAbs().maxCoeff());
}
