#pragma once
/// @file rotor_common.hpp
/// The CLI's bridge from a configuration (io) to the rotor layer: the io layer keeps the
/// `rotor:` and `blade_properties:` blocks as plain data (it may use core only) and the rotor
/// layer knows nothing of configs, so the conversion lives here, beside its two users
/// (`modes rotating`, `multiblade`), with the azimuth CSV reader of `multiblade` and `replay`.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "beamsense/io/config.hpp"
#include "beamsense/rotor/rotating_beam.hpp"

namespace beamsense::cli {

/// The blade of a config: `blade_properties` if given (twist from beam.twist at each row),
/// else the uniform blade of the section and material (EI = E I_zeta flapwise, E I_eta
/// lagwise, both about the section's centroid, GJ, m = rho A, i = rho I, cg offset = the centroid's eta), sampled at 41 rows for
/// the built-in twist. @throws InputError naming the config when material (E, G, density)
/// is missing for a uniform blade.
BladeProperties blade_of(const Config& config);

/// The config's rotor block as a RotorState (all zero without a block).
RotorState rotor_state_of(const Config& config);

/// rotor_state_of, with the rotor speed of `--omega` when given.
/// @throws InputError for a given omega that is not a finite number >= 0
RotorState rotor_state_with(const Config& config, const std::optional<double>& omega);

/// Two times or span positions of the rotor's files are the same: equal to 1e-12 relative
/// (as shortest round-trip numbers written by different programs may differ in the last digit).
inline bool same(double a, double b) { return a == b || std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }

/// Blade 1's azimuth [rad] per frame from a `time,azimuth` CSV with one row per frame at
/// `times` (those of the file `timed`, named in messages), finite; with `unwrap`, a step of
/// more than pi backwards is taken as a wrap (`multiblade`), else the values are as written
/// (`replay --azimuth`). @throws CsvError naming the file and row
Eigen::VectorXd read_azimuth(const std::string& path, const std::vector<double>& times, const std::string& timed,
                             bool unwrap);

}  // namespace beamsense::cli
