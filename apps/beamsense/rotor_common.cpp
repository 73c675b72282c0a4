#include "rotor_common.hpp"

#include <cmath>
#include <numbers>

#include <fmt/core.h>

#include "beamsense/core/error.hpp"
#include "beamsense/io/csv.hpp"
#include "common.hpp"

namespace beamsense::cli {

BladeProperties blade_of(const Config& config) {
  const double length = config.beam.length;
  BladeProperties blade;
  blade.length = length;
  if (config.blade_properties) {
    const BladePropertyTable& t = *config.blade_properties;
    for (std::size_t i = 0; i < t.xi.size(); ++i) {
      BladeSection s;
      s.xi = t.xi[i];
      s.ei_flap = t.ei_flap[i];
      s.ei_lag = t.ei_lag[i];
      s.gj = t.gj[i];
      s.mass = t.mass[i];
      s.i_flap = t.i_flap[i];
      s.i_lag = t.i_lag[i];
      s.cg_offset = t.cg_offset[i];
      s.twist = config.beam.twist.theta(s.xi);
      blade.sections.push_back(s);
    }
    return blade;
  }
  if (!config.material || !(config.material->density > 0.0))
    throw InputError(fmt::format("{}: material: {}; expected material: {{E: Pa, G: Pa, density: kg/m^3}} for the "
                                 "uniform blade (or a blade_properties table, docs/config.md)",
                                 config.source, config.material ? "no density" : "missing"));
  const Material& m = *config.material;
  const SectionProperties p = config.section->properties(m.poisson_ratio());
  BladeSection s;
  // Bending about the centroid (the neutral axis of a homogeneous section with no axial force),
  // not about the elastic axis: off it (a NACA section's quarter chord) the parallel-axis term
  // made a NACA 23012 blade 18 % stiff in lag, 8 % in flap (frequencies, against CalculiX).
  s.ei_flap = m.E * (p.second_moment_zeta - p.area * p.centroid_zeta * p.centroid_zeta);
  s.ei_lag = m.E * (p.second_moment_eta - p.area * p.centroid_eta * p.centroid_eta);
  s.gj = m.G * p.torsion_constant;
  s.mass = m.density * p.area;
  s.i_flap = m.density * p.second_moment_zeta;
  s.i_lag = m.density * p.second_moment_eta;
  s.cg_offset = p.centroid_eta;
  constexpr int rows = 41;  // enough for a tabulated twist; exact for constant and linear ones
  for (int i = 0; i < rows; ++i) {
    s.xi = i + 1 == rows ? length : length * i / (rows - 1);
    s.twist = config.beam.twist.theta(s.xi);
    blade.sections.push_back(s);
  }
  return blade;
}

RotorState rotor_state_of(const Config& config) {
  RotorState state;
  if (config.rotor) {
    state.omega = config.rotor->omega;
    state.hub_radius = config.rotor->hub_radius;
    state.precone = config.rotor->precone;
  }
  return state;
}

RotorState rotor_state_with(const Config& config, const std::optional<double>& omega) {
  RotorState state = rotor_state_of(config);
  if (omega) {
    if (!(std::isfinite(*omega) && *omega >= 0.0))
      throw InputError(fmt::format("--omega {}: expected a finite rotor speed >= 0 [rad/s]", *omega));
    state.omega = *omega;
  }
  return state;
}

Eigen::VectorXd read_azimuth(const std::string& path, const std::vector<double>& times, const std::string& timed,
                             bool unwrap) {
  StrainCsvReader reader(path, {"azimuth"});
  for (const std::string& w : reader.warnings()) warn(w);
  Eigen::VectorXd psi(static_cast<Eigen::Index>(times.size()));
  Eigen::VectorXd value(1);
  double t = 0.0, offset = 0.0, previous = 0.0;
  std::size_t f = 0;
  while (reader.next(t, value)) {
    if (f >= times.size())
      throw CsvError(fmt::format("{}:{}: more rows than the {} frames of {}; expected one row per frame", path,
                                 reader.row(), times.size(), timed),
                     path, static_cast<int>(reader.row()));
    if (!same(t, times[f]))
      throw CsvError(fmt::format("{}:{}: time {} where frame {} of {} is at {}; expected the same times", path,
                                 reader.row(), t, f + 1, timed, times[f]),
                     path, static_cast<int>(reader.row()));
    if (!std::isfinite(value[0]))
      throw CsvError(fmt::format("{}:{}: azimuth {}; expected a finite angle in rad", path, reader.row(), value[0]), path,
                     static_cast<int>(reader.row()));
    if (unwrap && f > 0 && value[0] + offset < previous - std::numbers::pi) offset += (2.0 * std::numbers::pi) * std::ceil((previous - value[0] - offset - std::numbers::pi) / (2.0 * std::numbers::pi));
    psi[static_cast<Eigen::Index>(f)] = previous = value[0] + offset;
    ++f;
  }
  if (f != times.size())
    throw CsvError(fmt::format("{}: {} rows for the {} frames of {}; expected one row per frame", path, f, times.size(),
                               timed),
                   path);
  return psi;
}

}  // namespace beamsense::cli
