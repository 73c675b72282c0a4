#pragma once
/// @file combinations.hpp
/// Layer fe_truth: the ways of reconstructing that every `beamsense fe` table compares: the
/// config's modes (analytic or a modes file) or the numerical shape functions of a CalculiX
/// modal analysis of the same mesh (docs/fe.md), each with small-slope and exact kinematics.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "beamsense/core/model.hpp"
#include "beamsense/core/solve.hpp"
#include "beamsense/fe/mode_extraction.hpp"
#include "beamsense/fe_truth/fe_truth.hpp"
#include "beamsense/io/config.hpp"

namespace beamsense {

/// The shape functions of a CalculiX modal analysis (`modal_count` eigenmodes) of the FE
/// model's mesh, extracted at `sections` + 1 span points merged with the stations, with the
/// config's classification override; with `spin.omega` > 0 the modes about the rotating
/// equilibrium (FeSpin). `seconds`: ccx's run time.
/// @throws InputError (ccx failed, extraction failed)
ExtractedModes fe_shape_functions(const Config& config, const FeCantilever& fe, int modal_count, int sections,
                                  double& seconds, const FeSpin& spin = {});

/// One way of reconstructing, with its own model and workspace.
struct Combination {
  std::string modes;  ///< "analytic", "config" (a modes file) or "fe"
  Kinematics kinematics;
  Model model;
  Workspace ws;
  Combination(std::string m, Kinematics k, Model mod)
      : modes(std::move(m)), kinematics(k), model(std::move(mod)), ws(model) {}
};

struct CombinationOptions {
  int modal_count = 40;  ///< eigenmodes of the modal run; 0: the config's modes only
  int sections = 20;     ///< span intervals of the extracted modes
};

struct Combinations {
  std::vector<std::unique_ptr<Combination>> all;  ///< {config, fe} x {small-slope, exact}
  double modal_seconds = 0.0;                     ///< ccx's time for the modal run (0 without)
};

/// The config with every direction's modes taken from `modes_file` (the FE-extracted `modes`
/// written there), the same counts and static shapes; the torsion root free (the FE modes carry
/// the clamp's warping restraint already, so `root: restrained` would count it twice).
/// @throws InputError when `modes` has fewer modes of a direction than the config asks for
Config config_with_fe_modes(const Config& config, const ExtractedModes& modes, int modal_count,
                            const std::filesystem::path& modes_file);

/// Builds {config modes, FE modes} x {small-slope, exact} for output points `at` (besides the
/// config's); the FE modes are written to `modes_file`.
/// @throws InputError when the modal run has too few modes of a direction the config asks for
Combinations make_combinations(const Config& config, const FeCantilever& fe, const CombinationOptions& options,
                               const std::vector<double>& at, const std::filesystem::path& modes_file);

}  // namespace beamsense
