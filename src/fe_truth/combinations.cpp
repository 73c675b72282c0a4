// The reconstruction combinations of the FE tables (combinations.hpp).
#include "beamsense/fe_truth/combinations.hpp"

#include <fmt/format.h>

#include "beamsense/core/error.hpp"
#include "beamsense/fe/fe.hpp"

namespace beamsense {

ExtractedModes fe_shape_functions(const Config& config, const FeCantilever& fe, int modal_count, int sections,
                                  double& seconds, const FeSpin& spin) {
  FeCase c;
  c.kind = FeCaseKind::frequency;
  c.modes = modal_count;
  c.spin = spin;
  const FeRun run = fe.run(c, "modes");
  seconds = run.seconds;
  ModeExtractionOptions x;
  x.length = config.beam.length;
  std::vector<double> stations;
  for (const Station& st : config.layout.stations) stations.push_back(st.xi);
  x.points = span_points(x.length, sections + 1, stations);
  x.classification = config.classification;
  return extract_modes(read_frd(run.frd), x);
}

Config config_with_fe_modes(const Config& config, const ExtractedModes& modes, int modal_count,
                            const std::filesystem::path& modes_file) {
  Config f = config;
  const std::pair<ModeDirection, ModeSource*> wanted[] = {{ModeDirection::chordwise, &f.chordwise},
                                                          {ModeDirection::flapwise, &f.flapwise},
                                                          {ModeDirection::torsion, &f.torsion}};
  for (const auto& [direction, source] : wanted) {
    int have = 0;
    for (const ExtractedMode& m : modes.modes) have += m.direction == direction ? 1 : 0;
    if (source->count > have)
      throw InputError(fmt::format("the modal analysis of {} modes gave {} {} modes, the config asks for {}: raise "
                                   "--modal-count (or 0 for the config's modes only)",
                                   modal_count, have, to_string(direction), source->count));
    source->kind = ModeSource::Kind::file;
    source->path = std::filesystem::absolute(modes_file);
  }
  f.torsion.restrained_root = false;  // the FE's own modes have the clamp's warping restraint already
  return f;
}

Combinations make_combinations(const Config& config, const FeCantilever& fe, const CombinationOptions& options,
                               const std::vector<double>& at, const std::filesystem::path& modes_file) {
  Combinations out;
  auto add = [&](const std::string& modes, Config c) {
    for (const Kinematics k : {Kinematics::small_slope, Kinematics::exact}) {
      c.options.kinematics = k;
      out.all.push_back(std::make_unique<Combination>(modes, k, build_model(c, at)));
    }
  };
  const bool config_from_file = config.chordwise.kind == ModeSource::Kind::file ||
                                config.flapwise.kind == ModeSource::Kind::file ||
                                config.torsion.kind == ModeSource::Kind::file;
  add(config_from_file ? "config" : "analytic", config);
  if (options.modal_count <= 0) return out;
  const ExtractedModes modes = fe_shape_functions(config, fe, options.modal_count, options.sections, out.modal_seconds);
  write_modes_yaml(modes_file, modes,
                   fmt::format("CalculiX C3D20R modal analysis ({} modes) of {} ({} nodes), beamsense fe",
                               options.modal_count, config.source, fe.mesh().nodes.size()));
  add("fe", config_with_fe_modes(config, modes, options.modal_count, modes_file));
  return out;
}

}  // namespace beamsense
