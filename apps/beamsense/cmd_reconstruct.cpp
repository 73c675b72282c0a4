// beamsense reconstruct: strain CSV in, shape CSV out, one solve per frame.
// Exit status 0 when every frame solved, 3 when some were flagged (written as NaN, or solved
// without a failed reading; reported on stderr), 2 on bad input (then the output path is left
// untouched). --faults runs the fault monitor (docs/faults.md) and writes its log.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <fmt/core.h>

#include "beamsense/core/error.hpp"
#include "beamsense/io/config.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/core/model.hpp"
#include "beamsense/core/solve.hpp"
#include "beamsense/faults/monitor.hpp"
#include "common.hpp"

namespace beamsense::cli {
namespace {

struct ReconstructOptions {
  std::string config, strains, out;
  std::vector<double> at;
  Kinematics kinematics = Kinematics::exact;
  CLI::Option* kinematics_option = nullptr;  // given on the command line?
  bool microstrain = false;
  bool faults = false;
  std::string fault_log;
};

void setup(CLI::App& sub, ReconstructOptions& o) {
  add_config_option(sub, o.config);
  sub.add_option("--strains", o.strains,
                 "strain CSV to read: a time [s] column and one column per channel, matched by name "
                 "(dimensionless strain unless --microstrain)")
      ->required();
  sub.add_option("--out,-o", o.out,
                 "shape CSV to write: time [s], xi [m], v [m], w [m], phi [rad] (and u [m] with exact "
                 "kinematics) at the stations, the config's output points and --at; written atomically")
      ->required();
  add_at_option(sub, o.at);
  o.kinematics_option = add_enum_option(
      sub, "--kinematics", o.kinematics, kKinematicsNames,
      "how curvatures map to the axis position: small-slope (the thesis, v = n_v r_v) or exact "
      "(curvatures integrated from the root, adds u); default: the config's");
  sub.add_flag("--microstrain", o.microstrain, "the strain CSV is in microstrain (values are multiplied by 1e-6)");
  sub.add_flag("--faults", o.faults,
               "run the fault monitor (the config's `faults:` block, or its defaults; docs/faults.md): failed "
               "channels are detected, isolated and left out, and the shape CSV gains a column `excluded`");
  sub.add_option("--fault-log", o.fault_log,
                 "with --faults: fault log CSV to write (time,channel,event,statistic,cause; written atomically); "
                 "default: <out without .csv>.faults.csv");
}

std::string fault_log_path(const ReconstructOptions& o) {
  if (!o.fault_log.empty()) return o.fault_log;
  const std::string stem = o.out.size() > 4 && o.out.ends_with(".csv") ? o.out.substr(0, o.out.size() - 4) : o.out;
  return stem + ".faults.csv";
}

int run(const ReconstructOptions& o) {
  if (!o.fault_log.empty() && !o.faults) throw InputError("--fault-log needs --faults");
  Config config = load_config(o.config);
  if (o.kinematics_option->count() > 0) config.options.kinematics = o.kinematics;
  const Model model = build_model(config, o.at);
  for (const std::string& note : model.notes) fmt::print(stderr, "beamsense: note: {}\n", note);

  // Columns are matched by name, so the canonical names serve whatever the file's order
  // (config.channels only matters to header-less streams).
  const std::vector<std::string> names = model.layout.channel_names();
  StrainCsvReader reader(o.strains, names,
                         StrainCsvOptions{o.microstrain ? StrainUnit::microstrain : StrainUnit::strain});
  std::size_t warnings_printed = 0;
  print_new_warnings(reader.warnings(), warnings_printed);

  ShapeCsvWriter writer(o.out, model.options.kinematics == Kinematics::exact, o.faults);
  std::optional<FaultMonitor> monitor;
  std::optional<FaultLogWriter> log;
  if (o.faults) {
    monitor.emplace(model, config.faults.value_or(FaultOptions{}));
    log.emplace(fault_log_path(o), names);
  }
  Workspace ws(model);
  Eigen::VectorXd frame(model.n_channels);
  double time = 0.0;
  std::int64_t frames = 0, flagged = 0, events = 0;
  // Per-frame loop: no allocation (reader, workspace, monitor and writer reuse their buffers).
  while (reader.next(time, frame)) {
    ++frames;
    const SolveSummary summary = monitor ? monitor->process(ws, frame, time) : solve(model, ws, frame, time);
    writer.write(ws.shape, model.points, summary.excluded);
    if (monitor) {
      for (const FaultEvent& e : monitor->events()) log->write(e);
      events += static_cast<std::int64_t>(monitor->events().size());
      if (monitor->needs_reconfiguration()) monitor->reconfigure();  // a second fault: between frames
    }
    const bool failed_reading = summary.bad_channel >= 0 && summary.bad_channel < model.n_channels;
    if (!summary.ok() || (failed_reading && !monitor)) {
      ++flagged;
      // Two plain prints (no temporary strings): a flagged frame allocates nothing either.
      if (failed_reading)
        fmt::print(stderr, "beamsense: warning: {}:{}: frame at time {} flagged: channel {} is {} ({}); {}\n",
                   reader.source(), reader.row(), time, names[static_cast<std::size_t>(summary.bad_channel)],
                   frame[summary.bad_channel], summary.ok() ? "left out" : summary.message(),
                   summary.ok() ? "solved without it" : "written as NaN");
      else
        fmt::print(stderr, "beamsense: warning: {}:{}: frame at time {} flagged ({}); written as NaN\n",
                   reader.source(), reader.row(), time, summary.message());
    }
    print_new_warnings(reader.warnings(), warnings_printed);
  }
  writer.commit();
  if (log) {
    log->commit();
    fmt::print(stderr, "beamsense: fault monitor: {} event{} written to {}; {} channel{} left out at the end\n",
               events, events == 1 ? "" : "s", fault_log_path(o), monitor->excluded().size(),
               monitor->excluded().size() == 1 ? "" : "s");
  }
  fmt::print(stderr, "beamsense: reconstructed {} frame{}, {} flagged\n", frames, frames == 1 ? "" : "s", flagged);
  return flagged == 0 ? exit_ok : exit_flagged;
}

}  // namespace

void add_reconstruct(CLI::App& app, Runner& runner) {
  add_command<ReconstructOptions>(
      app, runner, "reconstruct",
      "Reconstruct the shape (v, w, phi) of every frame of a strain CSV. Exit status 0 when every frame "
      "solved, 3 when some frames were flagged (non-finite readings: written as NaN, reported on stderr)",
      setup, run);
}

}  // namespace beamsense::cli
