// beamsense simulate: strains and truth shape of the analytical tip-loaded cantilever
// (thesis sec. 2.3), with the multiplicative noise of eq. 5.1; with --history, a quasi-static
// time-varying load (thesis sec. 5.7): load(t) = --load * sin(2 pi t / period).
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <fmt/core.h>

#include "beamsense/io/config.hpp"
#include "beamsense/hdf5/hdf5_io.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/simulate/simulation.hpp"
#include "common.hpp"

namespace beamsense::cli {
namespace {

struct SimulateOptions {
  std::string config;
  std::string load;
  BeamTheory theory = BeamTheory::euler_bernoulli;
  StrainModel strain_model = StrainModel::linear;
  double noise = 0.0;
  double noise_sigma = 0.0;
  std::uint64_t seed = 1;
  std::int64_t frames = 1;
  std::string strains, truth;
  std::vector<double> at;
  std::string history;
  double dt = 0.0;
};

void setup(CLI::App& sub, SimulateOptions& o) {
  add_config_option(sub, o.config);
  sub.add_option("--load", o.load,
                 "tip load: Fy, Fz [N] forces along +Y (chordwise) and +Z (flapwise), Mt [N m] torque "
                 "about +xi, as key=value pairs, e.g. Fy=-10000,Fz=-10000,Mt=1000 (missing keys are 0)")
      ->required();
  add_enum_option(sub, "--theory", o.theory,
                  kBeamTheoryNames,
                  "beam theory of the truth and the strains (default euler-bernoulli)");
  add_enum_option(sub, "--strain-model", o.strain_model,
                  kStrainModelNames,
                  "what the sensors see: linear eps = -v'' Y - w'' Z (the thesis's figures), or the full "
                  "eq. 2.1 with the rotation by phi and 2nd-order terms (default linear)");
  sub.add_option("--noise", o.noise,
                 "noise amplitude a (a fraction, dimensionless): each reading x becomes x (1 + U(-a, a)), "
                 "thesis eq. 5.1; 0.05 = +-5 % (default 0, no noise)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--noise-sigma", o.noise_sigma,
                 "additive Gaussian noise, standard deviation [strain] (after --noise): a gauge's noise floor, "
                 "e.g. 2e-6 (default 0)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--seed", o.seed, "noise seed (integer); the same seed writes the same file (default 1)");
  CLI::Option* frames = sub.add_option("--frames", o.frames,
                                       "number of frames, at times 0, 1, 2, ... [s], each with fresh noise (default 1)")
                            ->check(CLI::PositiveNumber);
  CLI::Option* history =
      sub.add_option("--history", o.history,
                     "time-varying load (thesis sec. 5.7): sin:period=P,duration=D [s]: frame k at t = k dt carries "
                     "--load * sin(2 pi t / P), for t from 0 to D (quasi-static); needs --dt")
          ->excludes(frames);
  sub.add_option("--dt", o.dt, "time step [s] of --history (e.g. 1e-3)")->check(CLI::PositiveNumber)->needs(history);
  sub.add_option("--strains", o.strains,
                 "strains to write: a CSV (time [s] and every channel in canonical order, dimensionless strain) "
                 "or, by the extension .h5/.hdf5, an HDF5 file (/time, /strains with attribute `channels`; "
                 "docs/file-formats.md \"HDF5\")")
      ->required();
  sub.add_option("--truth", o.truth,
                 "shape CSV of the exact answer to write: time [s], xi [m], v [m], w [m], phi [rad] at the "
                 "stations, the config's output points and --at (optional)");
  add_at_option(sub, o.at);
}

int run(const SimulateOptions& o) {
  SimulationOptions options;
  options.load = parse_load(o.load);
  const Config config = load_config(o.config);
  require_material(config, "simulate");
  if (!o.truth.empty() && std::filesystem::absolute(o.truth) == std::filesystem::absolute(o.strains))
    throw InputError(fmt::format("--strains and --truth name the same file '{}'", o.strains));
  options.theory = o.theory;
  options.strain_model = o.strain_model;
  options.noise = o.noise;
  options.noise_sigma = o.noise_sigma;
  options.seed = o.seed;
  options.frames = o.frames;
  if (!o.history.empty()) {
    if (o.dt <= 0.0) throw InputError("--history needs --dt [s], e.g. --history sin:period=20,duration=40 --dt 1e-3");
    options.history = parse_load_history(o.history, "--history");
    options.dt = o.dt;
  }
  ConfigSimulation simulation(config, options, report_points(config, o.at, "--at"));

  // One interface for both formats: write(time, values) and commit().
  std::optional<StrainCsvWriter> csv;
  std::optional<StrainHdf5Writer> h5;
  if (is_hdf5_path(o.strains))
    h5.emplace(o.strains, simulation.channel_names());
  else
    csv.emplace(o.strains, simulation.channel_names());
  const auto write_strains = [&](double time, const Eigen::VectorXd& values) {
    if (h5)
      h5->write(time, values);
    else
      csv->write(time, values);
  };
  std::optional<ShapeCsvWriter> truth_out;
  if (!o.truth.empty()) truth_out.emplace(o.truth);
  Eigen::VectorXd frame(static_cast<Eigen::Index>(simulation.channel_names().size()));
  for (std::int64_t f = 0; f < simulation.frame_count(); ++f) {
    const double time = simulation.time(f);
    simulation.strains(f, frame);
    write_strains(time, frame);
    if (truth_out)
      for (std::size_t i = 0; i < simulation.points().size(); ++i) {
        const TruthPoint p = simulation.truth(f, i);
        truth_out->write(ShapeRow{time, p.xi, p.v, p.w, p.phi});
      }
  }
  if (h5)
    h5->commit();
  else
    csv->commit();
  if (truth_out) truth_out->commit();
  return exit_ok;
}

}  // namespace

void add_simulate(CLI::App& app, Runner& runner) {
  add_command<SimulateOptions>(app, runner, "simulate",
                               "Write the strains and the truth shape of the analytical tip-loaded cantilever "
                               "of a config (thesis sec. 2.3), optionally with noise (eq. 5.1)",
                               setup, run);
}

}  // namespace beamsense::cli
