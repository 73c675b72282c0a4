// The fault monitor (issue 10) on the circular beam with five sensors per station and three
// modes per direction on its five stations (redundancy at every station and in every fit),
// fed by the `simulate` layer: a static tip load, eq. 5.1 noise and an additive noise floor.
// Each fault kind is injected on one channel at frame kOnset; the tests check the channel
// named, the delay, the shape error after reconfiguration and the frames lost.
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/faults/monitor.hpp"
#include "beamsense/io/config.hpp"
#include "beamsense/simulate/simulation.hpp"

using namespace beamsense;

namespace {

constexpr int kOnset = 300;
constexpr double kAmplitude = 0.01;   // eq. 5.1: +-1 %
constexpr double kFloor = 2e-6;       // additive noise [strain]

struct Scenario {
  Config config;
  Model model;
  std::vector<std::string> names;
  Eigen::VectorXd clean, sigma;

  explicit Scenario(int modes = 3) : config(load_config(BEAMSENSE_SOURCE_DIR "/examples/circular-beam-5-sensors.yaml")) {
    config.chordwise.count = config.flapwise.count = config.torsion.count = modes;
    model = build_model(config.beam, config.layout, make_modes(config), config.options);
    names = model.layout.channel_names();
    ConfigSimulation sim(config, options(0.0, 0.0, 1), report_points(config, {}));
    clean.resize(model.n_channels);
    sim.strains(0, clean);
    // The noise each channel carries: eq. 5.1's uniform +-a|x| and the floor.
    sigma = ((kAmplitude * kAmplitude / 3.0) * clean.array().square() + kFloor * kFloor).sqrt();
  }
  static SimulationOptions options(double noise, double floor, std::int64_t frames, std::uint64_t seed = 1) {
    SimulationOptions o;
    o.load = TipLoad{60.0, 150.0, 40.0};
    o.noise = noise;
    o.noise_sigma = floor;
    o.frames = frames;
    o.seed = seed;
    return o;
  }
  int channel(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return static_cast<int>(it - names.begin());
  }
  FaultOptions fault_options() const {
    FaultOptions o;
    o.sigma.assign(sigma.data(), sigma.data() + sigma.size());
    return o;
  }
};

/// What a run of the monitor saw.
struct MonitorRun {
  std::vector<FaultEvent> events;
  int lost = 0;                    ///< frames without a finite shape
  double rms_error_w = 0.0;        ///< RMS of w - truth over the stations, frames >= from
  std::vector<double> station_error;  ///< RMS |w - truth| per station, frames >= from
  std::vector<int> excluded_at_end;
};

/// `fault(frame, channel values)` alters the noisy frame in place.
MonitorRun run(const Scenario& sc, FaultMonitor& monitor, int frames, int from,
        const std::function<void(int, Eigen::VectorXd&)>& fault, std::uint64_t seed = 7) {
  ConfigSimulation sim(sc.config, Scenario::options(kAmplitude, kFloor, frames, seed), report_points(sc.config, {}));
  Workspace ws(sc.model);
  Eigen::VectorXd y(sc.model.n_channels);
  MonitorRun r;
  const int S = sc.model.n_stations;
  r.station_error.assign(static_cast<std::size_t>(S), 0.0);
  int counted = 0;
  for (int f = 0; f < frames; ++f) {
    sim.strains(f, y);
    if (fault) fault(f, y);
    const SolveSummary& s = monitor.process(ws, y, sim.time(f));
    if (monitor.needs_reconfiguration()) monitor.reconfigure();
    for (const FaultEvent& e : monitor.events()) r.events.push_back(e);
    if (!s.ok() || !ws.shape.w.allFinite()) {
      ++r.lost;
      continue;
    }
    if (f < from) continue;
    ++counted;
    for (int p = 0; p < S; ++p) {
      const double e = ws.shape.w[p] - sim.truth(f, static_cast<std::size_t>(p)).w;
      r.station_error[static_cast<std::size_t>(p)] += e * e;
      r.rms_error_w += e * e;
    }
  }
  for (double& e : r.station_error) e = std::sqrt(e / std::max(counted, 1));
  r.rms_error_w = std::sqrt(r.rms_error_w / std::max(counted * S, 1));
  r.excluded_at_end.assign(monitor.excluded().begin(), monitor.excluded().end());
  return r;
}

std::optional<FaultEvent> first(const MonitorRun& r, FaultEventKind kind) {
  for (const FaultEvent& e : r.events)
    if (e.kind == kind) return e;
  return std::nullopt;
}

/// The frame index of an event (times are 0, 1, 2, ... s).
int frame_of(const FaultEvent& e) { return static_cast<int>(std::lround(e.time)); }

class Monitor : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { sc_ = new Scenario(); }
  static void TearDownTestSuite() { delete sc_; }
  static Scenario* sc_;

  /// Injects `fault` on `name` from kOnset; expects isolation of that channel within
  /// `within` frames and the shape error afterwards within 2x of the fault-free one.
  void expect_isolated(const std::string& name, const std::function<void(int, double&)>& fault, int within,
                       FaultCause cause) {
    const int c = sc_->channel(name);
    FaultMonitor healthy(sc_->model, sc_->fault_options());
    const MonitorRun clean = run(*sc_, healthy, kOnset + 400, kOnset + within, nullptr);
    ASSERT_TRUE(clean.events.empty()) << "a false alarm on clean data";
    FaultMonitor monitor(sc_->model, sc_->fault_options());
    const MonitorRun r = run(*sc_, monitor, kOnset + 400, kOnset + within, [&](int f, Eigen::VectorXd& y) {
      if (f >= kOnset) fault(f - kOnset, y[c]);
    });
    const auto det = first(r, FaultEventKind::detected);
    const auto iso = first(r, FaultEventKind::isolated);
    ASSERT_TRUE(det && iso) << name << ": not isolated";
    EXPECT_EQ(det->channel, c) << sc_->names[static_cast<std::size_t>(det->channel)];
    EXPECT_EQ(iso->channel, c) << sc_->names[static_cast<std::size_t>(iso->channel)];
    EXPECT_EQ(iso->cause, cause);
    EXPECT_GE(frame_of(*det), kOnset) << "detected before the fault";
    EXPECT_LE(frame_of(*iso), kOnset + within) << name << " isolated after " << frame_of(*iso) - kOnset << " frames";
    EXPECT_EQ(r.excluded_at_end, std::vector<int>{c});
    EXPECT_EQ(r.lost, 0);
    for (std::size_t p = 0; p < r.station_error.size(); ++p)
      EXPECT_LE(r.station_error[p], 2.0 * clean.station_error[p] + 1e-12)
          << "station " << p + 1 << ": " << r.station_error[p] << " vs " << clean.station_error[p];
  }
};
Scenario* Monitor::sc_ = nullptr;

}  // namespace

TEST_F(Monitor, ABiasOfFiveSigmaIsIsolatedWithinFiftyFrames) {
  for (const std::string name : {"s3_sg1_axial", "s2_fo2_axial", "s4_sg2_shear", "s1_fo1_axial", "s5_sg3_shear"}) {
    const double s = sc_->sigma[sc_->channel(name)];
    expect_isolated(name, [s](int, double& y) { y += 5.0 * s; }, 50, FaultCause::bias);
  }
}

TEST_F(Monitor, AStuckChannelIsIsolated) {
  double held = 0.0;
  expect_isolated("s2_sg2_axial", [&](int k, double& y) {
    if (k == 0) held = y;
    y = held;
  }, 50, FaultCause::stuck);
}

TEST_F(Monitor, ADriftIsIsolated) {
  const double s = sc_->sigma[sc_->channel("s4_fo1_axial")];
  // 0.1 sigma per frame: 5 sigma after 50 frames.
  expect_isolated("s4_fo1_axial", [s](int k, double& y) { y += 0.1 * s * k; }, 50, FaultCause::bias);
}

TEST_F(Monitor, AGainChangeIsIsolated) {
  const int c = sc_->channel("s3_sg3_axial");
  const double gain = 5.0 * sc_->sigma[c] / std::abs(sc_->clean[c]);  // 5 sigma at this load
  expect_isolated("s3_sg3_axial", [gain](int, double& y) { y *= 1.0 + gain; }, 50, FaultCause::bias);
}

TEST_F(Monitor, ANoiseIncreaseIsIsolated) {
  const int c = sc_->channel("s2_sg1_shear");
  const double s = sc_->sigma[c];
  unsigned state = 12345u;
  expect_isolated("s2_sg1_shear", [&, s](int, double& y) {
    state = state * 1664525u + 1013904223u;  // a uniform draw of variance (6 s)^2: +-6 sqrt(3) s
    y += 6.0 * s * std::sqrt(3.0) * (2.0 * (state >> 8) / double(1u << 24) - 1.0);
  }, 200, FaultCause::variance);
}

TEST_F(Monitor, SpikesOfOneFrameDoNotIsolate) {
  FaultMonitor monitor(sc_->model, sc_->fault_options());
  const int c = sc_->channel("s3_sg1_axial");
  const double s = sc_->sigma[c];
  // 60 sigma every 37 frames on one channel, on another 1000 sigma every 101 frames.
  const MonitorRun r = run(*sc_, monitor, 3000, 0, [&](int f, Eigen::VectorXd& y) {
    if (f % 37 == 5) y[c] += 60.0 * s;
    if (f % 101 == 7) y[c + 1] -= 1000.0 * sc_->sigma[c + 1];
  });
  const auto iso = first(r, FaultEventKind::isolated);
  EXPECT_FALSE(iso) << "a spike isolated " << sc_->names[static_cast<std::size_t>(iso->channel)] << " at "
                    << iso->time << " (" << enum_name(kFaultCauseNames, iso->cause) << ", " << iso->statistic << ")";
  EXPECT_EQ(r.lost, 0);
}

TEST_F(Monitor, ADropoutLosesNoFrameAndTheChannelIsRestored) {
  FaultOptions o = sc_->fault_options();
  o.restore_frames = 100;
  for (int c = 0; c < sc_->model.n_channels; ++c) {
    FaultMonitor monitor(sc_->model, o);
    const MonitorRun r = run(*sc_, monitor, 500, 0, [&](int f, Eigen::VectorXd& y) {
      if (f >= 100 && f < 150) y[c] = (f % 2) ? std::nan("") : INFINITY;
    }, 100 + static_cast<std::uint64_t>(c));
    EXPECT_EQ(r.lost, 0) << sc_->names[static_cast<std::size_t>(c)];
    const auto iso = first(r, FaultEventKind::isolated);
    const auto back = first(r, FaultEventKind::restored);
    ASSERT_TRUE(iso && back) << sc_->names[static_cast<std::size_t>(c)];
    EXPECT_EQ(iso->cause, FaultCause::dropout);
    EXPECT_EQ(frame_of(*iso), 100);
    // Hysteresis: restored after restore_frames consistent frames in a row, not before (a
    // frame beyond restore_threshold sigma restarts the count).
    EXPECT_GE(frame_of(*back), 150 + o.restore_frames - 1) << sc_->names[static_cast<std::size_t>(c)];
    EXPECT_LT(frame_of(*back), 150 + 4 * o.restore_frames) << sc_->names[static_cast<std::size_t>(c)];
    EXPECT_TRUE(r.excluded_at_end.empty());
  }
}

TEST_F(Monitor, ABiasThatStopsIsRestoredAfterTheHoldTime) {
  FaultOptions o = sc_->fault_options();
  o.restore_frames = 200;
  FaultMonitor monitor(sc_->model, o);
  const int c = sc_->channel("s3_fo2_axial");
  const double s = sc_->sigma[c];
  const MonitorRun r = run(*sc_, monitor, 1000, 0, [&](int f, Eigen::VectorXd& y) {
    if (f >= 100 && f < 300) y[c] += 8.0 * s;
  });
  const auto iso = first(r, FaultEventKind::isolated);
  const auto back = first(r, FaultEventKind::restored);
  ASSERT_TRUE(iso && back);
  EXPECT_LT(frame_of(*iso), 150);
  EXPECT_GE(frame_of(*back), 300 + o.restore_frames - 1) << "restored while still biased";
  EXPECT_LT(frame_of(*back), 300 + 3 * o.restore_frames);
}

TEST_F(Monitor, TwoFaultsAtDifferentSensorsNeedAReconfigurationOutsideTheFrame) {
  FaultMonitor monitor(sc_->model, sc_->fault_options());
  const int a = sc_->channel("s2_sg1_axial"), b = sc_->channel("s4_fo2_axial");
  const double sa = sc_->sigma[a], sb = sc_->sigma[b];
  const MonitorRun r = run(*sc_, monitor, 800, 0, [&](int f, Eigen::VectorXd& y) {
    if (f >= 100) y[a] += 6.0 * sa;
    if (f >= 300) y[b] -= 6.0 * sb;
  });
  EXPECT_EQ(r.excluded_at_end, (std::vector<int>{a, b}));
  EXPECT_EQ(r.lost, 0);
}

TEST_F(Monitor, NoAllocationPerFrame) {
  FaultMonitor monitor(sc_->model, sc_->fault_options());
  ConfigSimulation sim(sc_->config, Scenario::options(kAmplitude, kFloor, 400), report_points(sc_->config, {}));
  Workspace ws(sc_->model);
  Eigen::VectorXd y(sc_->model.n_channels);
  const int c = sc_->channel("s1_sg2_axial");
  long allocs = 0;
  for (int f = 0; f < 400; ++f) {
    sim.strains(f, y);
    if (f >= 100) y[c] += 10.0 * sc_->sigma[c];     // isolation: a precomputed plan
    if (f == 250) y[c + 3] = std::nan("");           // dropout while another is out: pending
    const long before = beamsense::test::allocations();
    monitor.process(ws, y, f);
    allocs += beamsense::test::allocations() - before;
    if (monitor.needs_reconfiguration()) monitor.reconfigure();
  }
  EXPECT_EQ(allocs, 0);
  EXPECT_EQ(monitor.excluded().size(), 2u);
}

TEST_F(Monitor, RefusesBadOptions) {
  FaultOptions o;
  o.sigma = {1e-6, 2e-6};
  EXPECT_THROW(FaultMonitor(sc_->model, o), InputError);
  o = FaultOptions{};
  o.sigma_axial = 0.0;
  EXPECT_THROW(FaultMonitor(sc_->model, o), InputError);
  o = FaultOptions{};
  o.cusum_threshold = -1.0;
  EXPECT_THROW(FaultMonitor(sc_->model, o), InputError);
}

TEST(MonitorRedundancy, TheThesisLayoutHasNoneAtAStation) {
  // Three axial sensors per station and as many bending modes as stations: no channel's
  // bias moves any residual, so none is detectable (docs/faults.md).
  Config config = load_config(BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml");
  const Model model = build_model(config.beam, config.layout, make_modes(config), config.options);
  FaultMonitor monitor(model, FaultOptions{});
  const auto channels = model.layout.channels();
  for (int c = 0; c < model.n_channels; ++c)
    if (!channels[static_cast<std::size_t>(c)].shear) EXPECT_FALSE(monitor.detectable(c)) << c;
}
