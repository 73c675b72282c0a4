// beamsense modes extract: numerical shape functions from an FE modal analysis (CalculiX .frd,
// Nastran .f06 / .pch) into the modes YAML that a configuration loads with `source: file`.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "beamsense/io/config.hpp"
#include "beamsense/io/text.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/fe/fe.hpp"
#include "beamsense/fe/mode_extraction.hpp"
#include "common.hpp"

namespace beamsense::cli {
namespace {

struct ExtractOptions {
  std::string fe, geometry, config, out, description;
  int sections = 20;
  double slice = 0.0, h = 0.0, degenerate = 1e-3;
  int count = 0;
  std::vector<std::string> classify;
};

void setup(CLI::App& sub, ExtractOptions& o) {
  sub.add_option("--fe", o.fe,
                 "FE modal results: CalculiX .frd (ASCII), Nastran .f06 (SOL 103) or .pch (punch); model frame "
                 "X spanwise from the root, Y chordwise, Z flapwise, in m (docs/fe.md)")
      ->required();
  sub.add_option("--geometry", o.geometry,
                 "Nastran bulk data file with the GRID entries (for a .pch, or an .f06 without ECHO = SORT)");
  add_config_option(sub, o.config);
  sub.add_option("--out,-o", o.out, "modes YAML to write (docs/file-formats.md); written atomically")->required();
  sub.add_option("--sections", o.sections,
                 "number of evenly spaced span points over [0, L], merged with the config's stations")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  sub.add_option("--slice", o.slice,
                 "slice thickness [m]: a section takes the nodes within +-slice/2 (default: the node planes of a "
                 "layered mesh, else slice = h)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--h", o.h, "offset [m] of the sections j-1 and j+1 from j (default: L/50)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--count", o.count, "use the first N FE modes (default: all)")->check(CLI::PositiveNumber);
  add_list_option(sub, "--classify", o.classify,
                 "override the automatic classification: MODE=DIRECTION,... with DIRECTION one of chordwise, "
                 "flapwise, torsion, axial, skip (e.g. 4=torsion,7=skip); added to (and winning over) the "
                 "config's modes.classification table");
  sub.add_option("--degenerate-tolerance", o.degenerate,
                 "relative frequency gap below which two bending modes are a degenerate pair")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--description", o.description, "description written into the modes file (default: the FE file)");
}

std::map<int, ModeDirection> parse_classification(const std::vector<std::string>& items) {
  std::map<int, ModeDirection> out;
  for (const std::string& item : items) {
    const std::size_t eq = item.find('=');
    int mode = 0;
    bool ok = eq != std::string::npos && eq > 0;
    if (ok) {
      try {
        std::size_t used = 0;
        mode = std::stoi(item.substr(0, eq), &used);
        ok = used == eq && mode > 0;
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok)
      throw InputError(fmt::format("--classify '{}': expected MODE=DIRECTION with MODE an FE mode number "
                                   "(e.g. 4=torsion)",
                                   quoted_excerpt(item)));
    try {
      out[mode] = parse_mode_direction(item.substr(eq + 1));
    } catch (const InputError& e) {
      throw InputError(fmt::format("--classify '{}': {}", quoted_excerpt(item), e.what()));
    }
  }
  return out;
}

int run(const ExtractOptions& o) {
  const Config config = load_config(o.config);
  const FeModel model = read_fe(o.fe, o.geometry);
  for (const std::string& w : model.warnings) warn(w);

  std::vector<double> stations;
  for (const Station& s : config.layout.stations) stations.push_back(s.xi);
  ModeExtractionOptions options;
  options.length = config.beam.length;
  options.points = span_points(config.beam.length, o.sections, stations);
  options.h = o.h;
  options.slice = o.slice;
  options.count = o.count;
  options.degenerate_tolerance = o.degenerate;
  // The config's modes.classification table, then --classify on top of it.
  options.classification = config.classification;
  for (const auto& [mode, direction] : parse_classification(o.classify)) options.classification[mode] = direction;
  const ExtractedModes modes = extract_modes(model, options);

  fmt::print("FE model: {} ({} nodes, {} modes used); sections: {}, h = {} m\n", o.fe, model.nodes.size(),
             modes.modes.size(), modes.mesh, modes.h);
  fmt::print("span points: {} ({} evenly spaced over [0, {}] m merged with {} stations)\n", modes.xi.size(),
             o.sections, config.beam.length, stations.size());
  fmt::print("{:>7} {:>14} {:>7} {:>7} {:>7} {:>8}  {}\n", "FE mode", "frequency [Hz]", "u", "v", "w", "torsion",
             "direction");
  int counts[5] = {0, 0, 0, 0, 0};
  for (const ExtractedMode& e : modes.modes) {
    fmt::print("{:>7} {:>14.6g} {:>7.4f} {:>7.4f} {:>7.4f} {:>8.4f}  {}{}\n", e.fe_mode, e.frequency_hz, e.share[0],
               e.share[1], e.share[2], e.share[3], to_string(e.direction),
               e.overridden ? " (set by modes.classification or --classify)" : (e.pair_partner ? " (degenerate pair)" : ""));
    ++counts[static_cast<int>(e.direction)];
  }
  for (const std::string& n : modes.notes) fmt::print("note: {}\n", n);
  const std::string description = o.description.empty() ? fmt::format("extracted from {}", o.fe) : o.description;
  write_modes_yaml(o.out, modes, description);
  fmt::print("wrote {}: {} chordwise, {} flapwise, {} torsion modes ({} axial, {} skipped, not written)\n", o.out,
             counts[0], counts[1], counts[2], counts[3], counts[4]);
  return exit_ok;
}

}  // namespace

void add_modes(CLI::App& app, Runner& runner) {
  CLI::App* modes = app.add_subcommand("modes", "shape functions: from an FE modal analysis, or of the rotating blade");
  modes->require_subcommand(1);
  add_command<ExtractOptions>(*modes, runner, "extract",
                              "extract chordwise, flapwise and torsion shape functions from FE modes (thesis sec. "
                              "2.5) into a modes YAML for `modes: {<direction>: {source: file, path: ...}}`",
                              setup, run);
  add_modes_rotating(*modes, runner);
}

}  // namespace beamsense::cli
