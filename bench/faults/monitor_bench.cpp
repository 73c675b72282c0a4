// The fault monitor's per-frame cost and its false-alarm rate (issue 10, docs/faults.md).
// Two layouts with three modes per direction on the circular beam's five stations:
// examples/circular-beam.yaml (the thesis's 2 rosettes + 1 fibre: 25 channels) and
// examples/circular-beam-5-sensors.yaml (3 rosettes + 2 fibres: 40 channels). Frames: the
// analytical cantilever (`simulate` layer) under a static tip load with eq. 5.1 noise (1 %)
// and an additive noise floor (2e-6), a ring of 1024 precomputed frames.
//
//   build/bin/monitor_bench [--false_alarm_frames=N] [Google Benchmark flags]
//
// BM_Solve is the solve alone, BM_Monitor the monitor's process() (the same solve plus the
// tests); the difference is the monitor's cost. Then N fresh frames (default 1e6; the
// noise differs in every frame, no ring) of each layout through a monitor, printing the
// detections and isolations counted: false alarms, since the data are clean.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/core.h>

#include "alloc_counter.hpp"
#include "beamsense/faults/monitor.hpp"
#include "beamsense/io/config.hpp"
#include "beamsense/simulate/simulation.hpp"
#include "bench_case.hpp"

using namespace beamsense;

namespace {

constexpr int kRing = 1024;
constexpr double kFloor = 2e-6;

struct Case {
  std::string name;
  Config config;
  Model model;
  FaultOptions options;
  Eigen::MatrixXd frames;
};

SimulationOptions simulation(std::int64_t frames, std::uint64_t seed) {
  SimulationOptions o;
  o.load = TipLoad{60.0, 150.0, 40.0};
  o.noise = bench::kNoise;
  o.noise_sigma = kFloor;
  o.frames = frames;
  o.seed = seed;
  return o;
}

Case make_case(const std::string& name, const char* path) {
  Case c{name, load_config(path), {}, {}, {}};
  c.config.chordwise.count = c.config.flapwise.count = c.config.torsion.count = 3;
  c.model = build_model(c.config.beam, c.config.layout, make_modes(c.config), c.config.options);
  ConfigSimulation clean(c.config, simulation(1, 1), report_points(c.config, {}));
  Eigen::VectorXd y(c.model.n_channels);
  clean.strains(0, y);
  c.options.sigma.resize(static_cast<std::size_t>(c.model.n_channels));
  for (int j = 0; j < c.model.n_channels; ++j)
    c.options.sigma[static_cast<std::size_t>(j)] =
        std::sqrt(bench::kNoise * bench::kNoise / 3.0 * y[j] * y[j] + kFloor * kFloor);
  ConfigSimulation sim(c.config, simulation(kRing, bench::kNoiseSeed), report_points(c.config, {}));
  c.frames.resize(c.model.n_channels, kRing);
  for (int i = 0; i < kRing; ++i) sim.strains(i, c.frames.col(i));
  return c;
}

std::vector<Case> g_cases;

void BM_Solve(benchmark::State& state, int which) {
  const Case& c = g_cases[static_cast<std::size_t>(which)];
  Workspace ws(c.model);
  int i = 0;
  const long before = test::allocations();
  for (auto _ : state) {
    solve(c.model, ws, c.frames.col(i), i);
    benchmark::DoNotOptimize(ws.shape.w.data());
    i = (i + 1) & (kRing - 1);
  }
  state.counters["allocs/frame"] =
      static_cast<double>(test::allocations() - before) / static_cast<double>(state.iterations());
}

void BM_Monitor(benchmark::State& state, int which) {
  const Case& c = g_cases[static_cast<std::size_t>(which)];
  Workspace ws(c.model);
  FaultMonitor monitor(c.model, c.options);
  int i = 0;
  long events = 0;
  const long before = test::allocations();
  for (auto _ : state) {
    monitor.process(ws, c.frames.col(i), i);
    events += static_cast<long>(monitor.events().size());
    benchmark::DoNotOptimize(ws.shape.w.data());
    i = (i + 1) & (kRing - 1);
  }
  state.counters["allocs/frame"] =
      static_cast<double>(test::allocations() - before) / static_cast<double>(state.iterations());
  state.counters["events"] = static_cast<double>(events);
}

}  // namespace

int main(int argc, char** argv) {
  const long frames = std::atol(bench::take_flag(argc, argv, "false_alarm_frames", "1000000").c_str());
  try {
    g_cases.push_back(make_case("25_channels", BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml"));
    g_cases.push_back(make_case("40_channels", BEAMSENSE_SOURCE_DIR "/examples/circular-beam-5-sensors.yaml"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "monitor_bench: %s\n", e.what());
    return 1;
  }
  for (std::size_t i = 0; i < g_cases.size(); ++i) {
    benchmark::RegisterBenchmark(("BM_Solve/" + g_cases[i].name).c_str(), BM_Solve, static_cast<int>(i))
        ->Unit(benchmark::kNanosecond);
    benchmark::RegisterBenchmark(("BM_Monitor/" + g_cases[i].name).c_str(), BM_Monitor, static_cast<int>(i))
        ->Unit(benchmark::kNanosecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (frames <= 0) return 0;

  fmt::print("\nfalse alarms on clean data: {} fresh frames per layout (eq. 5.1 noise {}, floor {}, "
             "static tip load), default FaultOptions with the true per-channel sigma\n",
             frames, bench::kNoise, kFloor);
  fmt::print("{:<12} {:>9} {:>4} {:>10} {:>10} {:>12} {:>14}\n", "layout", "channels", "dof", "detected",
             "isolated", "per_1e5", "mean_chi2/dof");
  int status = 0;
  for (const Case& c : g_cases) {
    ConfigSimulation sim(c.config, simulation(frames, 99), report_points(c.config, {}));
    FaultMonitor monitor(c.model, c.options);
    Workspace ws(c.model);
    Eigen::VectorXd y(c.model.n_channels);
    long detected = 0, isolated = 0;
    double chi2 = 0.0;
    for (long f = 0; f < frames; ++f) {
      sim.strains(f, y);
      monitor.process(ws, y, static_cast<double>(f));
      if (monitor.needs_reconfiguration()) monitor.reconfigure();
      chi2 += monitor.chi_square();
      for (const FaultEvent& e : monitor.events()) {
        detected += e.kind == FaultEventKind::detected;
        isolated += e.kind == FaultEventKind::isolated;
      }
    }
    const int dof = FaultMonitor(c.model, c.options).degrees_of_freedom();
    fmt::print("{:<12} {:>9} {:>4} {:>10} {:>10} {:>12.3g} {:>14.4f}\n", c.name, c.model.n_channels, dof, detected,
               isolated, 1e5 * static_cast<double>(detected) / static_cast<double>(frames),
               chi2 / static_cast<double>(frames) / std::max(dof, 1));
    if (1e5 * static_cast<double>(detected) / static_cast<double>(frames) >= 1.0) status = 1;
  }
  return status;
}
