// beamsense fe dynamic: a time-varying tip load by modal superposition (docs/fe-truth.md).
#include "fe_common.hpp"

namespace beamsense::cli {
namespace {

using namespace fe_cmd;

// ---- fe dynamic ---------------------------------------------------------------------------

struct DynamicOptions {
  FeCommon common;
  std::string load, history = "sin:period=20,duration=40";
  std::optional<double> force, angle_deg;
  double dt = 1e-3;
  int modes = 12;
  int output_every = 0;
  double damping = 0.0;
  std::string strains, truth;
};

void setup_dynamic(CLI::App& sub, DynamicOptions& o) {
  add_common(sub, o.common);
  add_load_options(sub, o.load, o.force, o.angle_deg);
  sub.add_option("--history", o.history,
                 "time history of the tip load: sin:period=P,duration=D (load x sin(2 pi t / P)) or "
                 "step:duration=D [s] (default sin:period=20,duration=40)");
  sub.add_option("--dt", o.dt, "time increment of the modal dynamic step [s] (default 1e-3)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--modes", o.modes, "eigenmodes of the modal superposition (default 12)")
      ->check(CLI::Range(1, 3 * limits::max_modes_per_direction));
  sub.add_option("--output-every", o.output_every,
                 "write a frame every n increments (default: at most 1000 frames)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--damping", o.damping, "modal damping ratio of every mode (default 0)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--strains", o.strains, "strain CSV to write: one frame per output time")->required();
  sub.add_option("--truth", o.truth, "shape CSV to write: the truth at every output time");
}

int run_dynamic(const DynamicOptions& o) {
  const TipLoad load = load_of(o.load, o.force, o.angle_deg);
  const LoadHistory history = parse_load_history(o.history, "--history");
  const Setup s = prepare(o.common, "dynamic");
  WorkNote note(s);
  const FeCantilever fe = make_cantilever(o.common, s);
  FeCase c;
  c.kind = FeCaseKind::modal_dynamic;
  c.load = load;
  c.history = history;
  c.dt = o.dt;
  c.modes = o.modes;
  c.damping = o.damping;
  const long increments = std::lround(history.duration / o.dt);
  c.output_every = o.output_every > 0 ? o.output_every : static_cast<int>(std::max(1L, (increments + 999) / 1000));
  c.output_nodes = fe.result_nodes();
  const FeRun run = fe.run(c, "dynamic");
  StrainCsvWriter out(o.strains, s.config.layout.channel_names());
  std::optional<ShapeCsvWriter> truth_out;
  if (!o.truth.empty()) truth_out.emplace(o.truth, true);
  for (std::size_t f = 0; f < run.displacement.size(); ++f) {
    out.write(run.value[f], fe.strains(run, f, false));
    if (truth_out) write_truth(*truth_out, run.value[f], fe.truth(run.displacement[f]));
  }
  out.commit();
  if (truth_out) truth_out->commit();
  fmt::print(stderr, "beamsense: ccx {:.2f} s, {} frames\n", run.seconds, run.displacement.size());
  finish(s, note);
  return exit_ok;
}

}  // namespace

void add_fe_dynamic(CLI::App& fe, Runner& runner) {
  add_command<DynamicOptions>(fe, runner, "dynamic",
                              "Time-varying tip load (modal superposition, *MODAL DYNAMIC): strain and truth time "
                              "histories",
                              setup_dynamic, run_dynamic);
}

}  // namespace beamsense::cli
