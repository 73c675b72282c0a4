#pragma once
/// @file simulation.hpp
/// Layer simulate: the analytical truth of a config, frame by frame. The one implementation
/// behind `beamsense simulate`, Python's `beamsense.simulate`, the studies and the FE
/// commands' shared rules (the material a simulation needs, where shapes are reported, the
/// time history of a load).
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "beamsense/io/config.hpp"
#include "beamsense/simulate/simulate.hpp"

namespace beamsense {

/// The config's material; `who` says what needs it ("simulate", "the studies", ...).
/// @throws ConfigError naming the config file when it has no `material` section
const Material& require_material(const Config& config, std::string_view who);

/// Where a truth or a shape is reported: the stations, then the config's output points, then
/// `at` (in that order: the order of the shape CSV rows).
/// @param option names `at` in messages (e.g. "--at"); `root_allowed` false excludes xi = 0
///        (the FE truth has no section fit at the clamped face)
/// @throws InputError for a point of `at` outside the beam
std::vector<double> report_points(const Config& config, std::span<const double> at, std::string_view option = "--at",
                                  bool root_allowed = true);
/// Appends `at` to `points` with the same check (for points that start elsewhere, e.g. a model's).
void append_report_points(const Config& config, std::span<const double> at, std::string_view option,
                          bool root_allowed, std::vector<double>& points);

/// Time history of a load: load(t) = amplitude * factor(t), 0 <= t <= duration.
struct LoadHistory {
  enum class Kind { step, sine } kind = Kind::sine;
  double period = 1.0;    ///< [s] sine: factor = sin(2 pi t / period)
  double duration = 1.0;  ///< [s]
  double factor(double t) const;
};

/// "sin:period=P,duration=D" or "step:duration=D" (seconds, positive, spaces allowed).
/// @throws InputError naming `option` and the expected form
LoadHistory parse_load_history(std::string_view text, std::string_view option = "--history");

/// What to simulate: fixed for the whole run.
struct SimulationOptions {
  TipLoad load;  ///< the tip load, or the amplitude of a history
  BeamTheory theory = BeamTheory::euler_bernoulli;
  StrainModel strain_model = StrainModel::linear;
  double noise = 0.0;         ///< eq. 5.1 amplitude (fraction); 0: none
  double noise_sigma = 0.0;   ///< additive Gaussian noise [strain], after eq. 5.1's; 0: none
  std::uint64_t seed = 1;     ///< noise seed
  std::int64_t frames = 1;    ///< without a history: frames at t = 0, 1, 2, ... s
  std::optional<LoadHistory> history;  ///< quasi-static history: frames at t = k dt, up to its duration
  double dt = 0.0;            ///< [s] time step of a history, > 0
};

/// The frames of a config's analytical cantilever: strains (canonical channel order, with
/// fresh eq. 5.1 noise per frame) and the truth at the report points.
class ConfigSimulation {
 public:
  /// @throws ConfigError (no material), InputError (bad options, e.g. a history without dt)
  ConfigSimulation(const Config& config, SimulationOptions options, std::vector<double> points);

  std::int64_t frame_count() const { return frames_; }
  /// [s] time of a frame
  double time(std::int64_t frame) const;
  /// The strains of `frame` into `out` (size: the layout's channel count). Noise is drawn
  /// in call order: call with frame = 0, 1, 2, ... for the files `beamsense simulate` writes.
  void strains(std::int64_t frame, Eigen::Ref<Eigen::VectorXd> out);
  /// The truth of `frame` at report point `point` (linear elasticity: scaled with the load).
  TruthPoint truth(std::int64_t frame, std::size_t point) const;
  const std::vector<double>& points() const { return points_; }
  const std::vector<std::string>& channel_names() const { return names_; }

 private:
  const Config* config_;
  SimulationOptions options_;
  std::vector<double> points_;
  std::vector<std::string> names_;
  std::int64_t frames_ = 1;
  AnalyticalCantilever cantilever_;
  std::vector<TruthPoint> truth_;  // at the points, for the full load
  Eigen::VectorXd clean_;          // strains of the full load
  NoiseGenerator noise_;
};

}  // namespace beamsense
