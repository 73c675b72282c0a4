#pragma once
/// @file config.hpp
/// Layer io: the YAML configuration (see docs/config.md for every key), parsed into the
/// library's types. Every error names the file, the key path and the line.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "beamsense/core/geometry.hpp"
#include "beamsense/core/model.hpp"
#include "beamsense/core/modes.hpp"
#include "beamsense/core/sensors.hpp"
#include "beamsense/core/material.hpp"
#include "beamsense/faults/monitor.hpp"
#include "beamsense/frontend/sensor_front_end.hpp"

namespace beamsense {

/// Where one direction's modes come from.
struct ModeSource {
  enum class Kind { analytic, file } kind = Kind::analytic;
  int count = 0;  ///< vibration modes (analytic or from the file)
  std::filesystem::path path;  ///< kind == file: a modes YAML (docs/config.md), relative to the config
  /// kind == file: "<config>:<line>: modes.<direction>.path", where a missing file is reported
  /// (by make_modes: the file may be written after the config is read, e.g. by `modes extract`).
  std::string where;
  int line = 0;
  /// `static`: static load shapes of the cantilever (CantileverStaticShapes), placed before the
  /// `count` modes; 0 for none. (Last, so that aggregate initialisers written before it stay valid.)
  int static_shapes = 0;
  /// torsion `root: restrained`: the clamp holds the root section's warping, so the shapes are
  /// WarpingRestrainedTorsion of the free-warping ones (k from the section analysis); default free.
  bool restrained_root = false;
};

/// Where a config section's properties and torsion coefficients come from (`section.coefficients`).
enum class SectionCoefficients {
  numerical,    ///< the cross-section analysis (section layer's AnalysedSection): the default
  closed_form,  ///< the section type's closed forms and estimates (geometry.hpp); not for polygons
};
inline constexpr EnumNameTable<SectionCoefficients, 2> kSectionCoefficientNames{
    {{SectionCoefficients::numerical, "numerical"}, {SectionCoefficients::closed_form, "closed_form"}}};

/// The config's `rotor:` block (docs/config.md): how the blade is mounted and driven. Plain
/// data; the rotor layer's RotorState / MultibladeOptions are made from it by the CLI.
struct RotorConfig {
  double omega = 0.0;       ///< rotor speed [rad/s], >= 0
  double hub_radius = 0.0;  ///< rotation axis to blade root [m], >= 0
  int blades = 0;           ///< number of blades, >= 1; 0 when the block does not give it
  double precone = 0.0;     ///< [rad] (the config gives `precone_deg`), |precone| < 90 deg
};

/// The config's `blade_properties:` block: span-wise structural properties of a non-uniform
/// blade, one entry per row of `xi` (the columns of rotor/rotating_beam.hpp's BladeSection).
/// Checked here: equal lengths, xi strictly increasing from 0 to beam.length, stiffness and
/// mass > 0, inertias and the optional cg offset finite (inertias >= 0).
struct BladePropertyTable {
  std::vector<double> xi;         ///< [m]
  std::vector<double> ei_flap;    ///< [N m^2]
  std::vector<double> ei_lag;     ///< [N m^2]
  std::vector<double> gj;         ///< [N m^2]
  std::vector<double> mass;       ///< [kg/m]
  std::vector<double> i_flap;     ///< [kg m]
  std::vector<double> i_lag;      ///< [kg m]
  std::vector<double> cg_offset;  ///< [m] (all 0 when not given)
};

struct Config {
  std::string source;  ///< file the config was read from ("<string>" when parsed from text)
  Beam beam;
  /// `section:`: an AnalysedSection around the type's section unless `coefficients: closed_form`
  /// (then the geometry.hpp section itself); `section->geometry()` is the type's section.
  std::shared_ptr<const Section> section;
  std::optional<Material> material;  ///< required by simulate only (and its density by `modes rotating`)
  std::optional<RotorConfig> rotor;  ///< the `rotor:` block
  /// `blade_properties:`; without it the blade is uniform, its properties from the section
  /// and the material (E, G, density).
  std::optional<BladePropertyTable> blade_properties;
  SensorLayout layout;               ///< sensors resolved to positions, tangents and g
  ModeSource chordwise, flapwise, torsion;
  /// `modes.classification`: FE mode number -> direction, overriding the automatic
  /// classification of `modes extract` and of the FE commands' extracted modes.
  std::map<int, ModeDirection> classification;
  ModelOptions options;              ///< allow_underdetermined, kinematics, ...
  /// Optional explicit channel order (`channels:` list of canonical names, e.g. for a
  /// stream whose order differs); empty means the canonical order.
  std::vector<std::string> channels;
  /// The `faults:` block (docs/faults.md): the fault monitor's noise and tests; absent: no
  /// monitor unless a command asks for one (then FaultOptions' defaults).
  std::optional<FaultOptions> faults;
  /// What the acquisition delivers per sensor (legs, bridges, wavelengths) and the `raw:`
  /// block; `front_end.raw()` false: the files carry strains (docs/config.md "Raw channels").
  FrontEndSpec front_end;
};

/// @throws ConfigError naming the file, key and line for any missing, mistyped or invalid key
Config load_config(const std::filesystem::path& path);
/// Same, from YAML text; `source` names it in messages.
/// @throws ConfigError
Config parse_config(const std::string& yaml, const std::string& source = "<string>");

/// The config as the thesis's chapter 5 computed it: the shear gauges read gamma = g phi' (every
/// sensor's h set to zero, options.shear_model torsion-only: the thesis's strains had no
/// transverse-shear part) and 5 analytic cantilever modes in every direction, without static
/// shapes (the shipped examples now use a static torsion shape, docs/config.md). `report`
/// reproduces chapter 5 with it.
Config with_thesis_model(Config config);

/// Makes the three mode sets of a config (analytic cantilever modes, or tabulated modes
/// loaded from a modes file).
/// @throws InputError / ConfigError for a missing or malformed modes file
ModeSets make_modes(const Config& config);

/// Builds the reconstruction model of a config; extra output points are appended to
/// config.options.output_points.
/// @throws ModelError, InputError
Model build_model(const Config& config, const std::vector<double>& extra_points = {});

}  // namespace beamsense
