#pragma once
// Test helpers shared by the core and faults tests: an irregular sensor layout and a random
// modal field whose strains (the forward model, eq. 2.1) the solve must invert exactly.
#include <cmath>
#include <memory>
#include <random>

#include <Eigen/Core>

#include "beamsense/core/model.hpp"
#include "beamsense/core/modes.hpp"
#include "beamsense/core/strain_model.hpp"

namespace beamsense::test {

inline SectionPoint point(double eta, double zeta, double t_eta, double t_zeta, double g) {
  const double n = std::hypot(t_eta, t_zeta);
  return SectionPoint{eta, zeta, t_eta / n, t_zeta / n, g};
}

/// An irregular layout: 6 stations, 3 rosettes + 1 fibre each, in general positions.
inline SensorLayout irregular_layout(double L) {
  SensorLayout layout;
  const double xs[] = {0.05, 0.14, 0.27, 0.41, 0.63, 0.86};
  for (double f : xs) {
    Station st;
    st.xi = f * L;
    st.sensors.push_back({"a", SensorKind::rosette, point(0.030, 0.011, -0.3, 1.0, 0.021)});
    st.sensors.push_back({"b", SensorKind::fbg, point(-0.022, 0.019, -1.0, -0.8, 0.0)});
    st.sensors.push_back({"c", SensorKind::rosette, point(-0.012, -0.027, 1.0, -0.4, 0.018)});
    st.sensors.push_back({"d", SensorKind::rosette, point(0.025, -0.015, 0.5, 1.0, 0.025)});
    layout.stations.push_back(st);
  }
  return layout;
}

struct ModalField {
  ModeSets modes;
  Eigen::VectorXd rv, rw, q;
  Beam beam;
  double du = 0.0;

  AxisState state(double x) const {
    const auto eval = [&](const ModeSet& m, int d, const Eigen::VectorXd& c) {
      Eigen::VectorXd n(m.count());
      m.evaluate(x, d, n);
      return n.dot(c);
    };
    AxisState s;
    s.theta = beam.twist.theta(x);
    s.dtheta = beam.twist.rate(x);
    s.phi = eval(*modes.torsion, 0, q);
    s.dphi = eval(*modes.torsion, 1, q);
    s.du = du * (1.0 + x);  // u' varies along the span
    s.dv = eval(*modes.chordwise, 1, rv);
    s.dw = eval(*modes.flapwise, 1, rw);
    s.ddv = eval(*modes.chordwise, 2, rv);
    s.ddw = eval(*modes.flapwise, 2, rw);
    // The transverse shear of this bending field (zero unless beam.bending_stiffness is set).
    transverse_shear_force(beam.bending_stiffness, s.theta + s.phi, s.dtheta + s.dphi, s.ddv, s.ddw,
                           eval(*modes.chordwise, 3, rv), eval(*modes.flapwise, 3, rw), s.shear_eta, s.shear_zeta);
    return s;
  }
  double v(double x) const { Eigen::VectorXd n(rv.size()); modes.chordwise->evaluate(x, 0, n); return n.dot(rv); }
  double w(double x) const { Eigen::VectorXd n(rw.size()); modes.flapwise->evaluate(x, 0, n); return n.dot(rw); }
  double phi(double x) const { Eigen::VectorXd n(q.size()); modes.torsion->evaluate(x, 0, n); return n.dot(q); }
};

/// Gives every rosette of `layout` shear-force coefficients h (1/N, varying per sensor and
/// station) and `beam` a bending stiffness with a product term: the transverse-shear model's data.
inline void add_transverse_shear(SensorLayout& layout, Beam& beam) {
  beam.bending_stiffness = {2.0e4, 5.0e3, 8.0e2};
  int k = 0;
  for (Station& st : layout.stations)
    for (Sensor& sensor : st.sensors) {
      if (!sensor.has_shear()) continue;
      ++k;
      sensor.point.h_eta = 1e-7 * std::sin(0.7 * k + 0.3);
      sensor.point.h_zeta = 1e-7 * (0.5 + std::cos(1.3 * k));
    }
}

inline ModalField random_field(double L, int nv, int nw, int nt, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ModalField f;
  f.beam.length = L;
  f.beam.twist = Twist::linear(0.12, -0.25, L);
  f.modes.chordwise = std::make_shared<CantileverBendingModes>(L, nv);
  f.modes.flapwise = std::make_shared<CantileverBendingModes>(L, nw);
  f.modes.torsion = std::make_shared<CantileverTorsionModes>(L, nt);
  f.rv = Eigen::VectorXd(nv);
  f.rw = Eigen::VectorXd(nw);
  f.q = Eigen::VectorXd(nt);
  for (int i = 0; i < nv; ++i) f.rv[i] = scale * u(rng) / (i + 1);
  for (int i = 0; i < nw; ++i) f.rw[i] = scale * u(rng) / (i + 1);
  for (int i = 0; i < nt; ++i) f.q[i] = 0.05 * u(rng) / (i + 1);
  f.du = 2e-4 * u(rng);
  return f;
}

}  // namespace beamsense::test
