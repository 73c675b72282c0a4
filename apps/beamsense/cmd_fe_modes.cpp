// beamsense fe modes: eigenfrequencies and the extracted shape functions (docs/fe-truth.md).
#include "fe_common.hpp"

namespace beamsense::cli {
namespace {

using namespace fe_cmd;

// ---- fe modes -----------------------------------------------------------------------------

struct ModesOptions {
  FeCommon common;
  int count = 12;
  std::string out;
  int sections = 20;
};

void setup_modes(CLI::App& sub, ModesOptions& o) {
  add_common(sub, o.common);
  // At most the modes a modes file holds (3 directions x limits::max_modes_per_direction).
  sub.add_option("--count", o.count, "eigenmodes to compute (default 12)")
      ->check(CLI::Range(1, 3 * limits::max_modes_per_direction));
  sub.add_option("--out", o.out, "modes YAML to write (numerical shape functions, docs/file-formats.md)");
  sub.add_option("--sections", o.sections, "evenly spaced span points of the extracted modes (default 20)")
      ->check(CLI::Range(1, 100000));
}

int run_modes(const ModesOptions& o) {
  const Setup s = prepare(o.common, "modes");
  WorkNote note(s);
  const FeCantilever fe = make_cantilever(o.common, s);
  double seconds = 0.0;
  const ExtractedModes modes = fe_shape_functions(s.config, fe, o.count, o.sections, seconds);

  // Analytical references of the uniform beam (fe_truth.hpp).
  const Section& section = *s.config.section;
  const SectionProperties p = section.properties(s.material.nu);
  const double E = s.material.E, G = E / (2 * (1 + s.material.nu)), rho = s.material.density,
               L = s.config.beam.length;
  const int n = o.count;
  const auto flap_t = cantilever_bending_frequencies(L, E * p.second_moment_zeta, p.shear_coefficient_zeta * G * p.area,
                                                     rho * p.area, rho * p.second_moment_zeta, n, true);
  const auto flap_eb = cantilever_bending_frequencies(L, E * p.second_moment_zeta, 1, rho * p.area, 0, n, false);
  const auto chord_t = cantilever_bending_frequencies(L, E * p.second_moment_eta, p.shear_coefficient_eta * G * p.area,
                                                      rho * p.area, rho * p.second_moment_eta, n, true);
  const auto chord_eb = cantilever_bending_frequencies(L, E * p.second_moment_eta, 1, rho * p.area, 0, n, false);
  const auto tors =
      cantilever_torsion_frequencies(L, G * p.torsion_constant, rho * (p.second_moment_eta + p.second_moment_zeta), n);
  fmt::print("| FE mode | f FE [Hz] | direction | # | f Euler-Bernoulli [Hz] | err EB | f Timoshenko [Hz] | err T |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  int counts[3] = {0, 0, 0};
  for (const ExtractedMode& m : modes.modes) {
    const int d = m.direction == ModeDirection::chordwise ? 0
                  : m.direction == ModeDirection::flapwise ? 1
                  : m.direction == ModeDirection::torsion  ? 2
                                                           : -1;
    if (d < 0) {
      fmt::print("| {} | {:.4f} | {} | | | | | |\n", m.fe_mode, m.frequency_hz, to_string(m.direction));
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(counts[d]++);
    auto err = [&](const std::vector<double>& ref) {
      return k < ref.size() ? fmt::format("{:+.2f} %", 100.0 * (m.frequency_hz / ref[k] - 1.0)) : std::string("");
    };
    auto val = [&](const std::vector<double>& ref) {
      return k < ref.size() ? fmt::format("{:.4f}", ref[k]) : std::string("");
    };
    const auto& eb = d == 0 ? chord_eb : d == 1 ? flap_eb : tors;
    const auto& ti = d == 0 ? chord_t : d == 1 ? flap_t : tors;
    fmt::print("| {} | {:.4f} | {} | {} | {} | {} | {} | {} |\n", m.fe_mode, m.frequency_hz, to_string(m.direction),
               k + 1, val(eb), err(eb), d == 2 ? "(Saint-Venant)" : val(ti), d == 2 ? "" : err(ti));
  }
  for (const std::string& note : modes.notes) fmt::print(stderr, "beamsense: note: {}\n", note);
  if (!o.out.empty())
    write_modes_yaml(o.out, modes,
                     fmt::format("CalculiX C3D20R modal analysis of {} ({} nodes), beamsense fe modes",
                                 s.config.source, fe.mesh().nodes.size()));
  fmt::print(stderr, "beamsense: ccx {:.2f} s\n", seconds);
  finish(s, note);
  return exit_ok;
}

}  // namespace

void add_fe_modes(CLI::App& fe, Runner& runner) {
  add_command<ModesOptions>(fe, runner, "modes",
                            "Eigenfrequencies vs the analytical beam, and the extracted numerical shape functions",
                            setup_modes, run_modes);
}

}  // namespace beamsense::cli
