#pragma once
/// @file service.hpp
/// Layer service: the real-time reconstruction service behind `beamsense serve` (docs/realtime.md).
/// One Blade per configuration: its Model, one Workspace allocated once, its input Source
/// and its Sinks (output stream, log). Blade::step pulls one record, solves it and pushes the
/// shape everywhere without allocating or throwing; Service runs one thread per blade.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "beamsense/core/model.hpp"
#include "beamsense/core/solve.hpp"
#include "beamsense/service/cpu_placement.hpp"
#include "beamsense/faults/monitor.hpp"
#include "beamsense/frontend/sensor_front_end.hpp"
#include "beamsense/io/config.hpp"
#include "beamsense/service/rotor_assembler.hpp"
#include "beamsense/stream/stream.hpp"

namespace beamsense {

/// One blade: `--blade config=C,input=URI[,output=URI][,log=FILE][,truth=yes][,name=N]
/// [,faults=yes|no][,fault_log=FILE][,tare=FILE]`.
struct BladeSpec {
  std::string name;    ///< shown in stats and the live view; default: the config file's stem
  std::string config;  ///< YAML configuration
  std::string input;   ///< input URI (stream.hpp)
  std::string output;  ///< output URI, optional
  std::string log;     ///< shape-CSV log file, optional
  /// Each input record carries, after the strain channels, the truth at Model::points:
  /// v[P], w[P], phi[P] (3 P more doubles). Logged as v_truth,w_truth,phi_truth.
  bool truth = false;
  /// The fault monitor (docs/faults.md): on when the config has a `faults:` block, or with
  /// faults=yes (then its defaults); faults=no turns it off.
  enum class Faults { config, yes, no } faults = Faults::config;
  /// Fault log CSV (time,channel,event,statistic,cause), flushed per event; default with a
  /// monitor and a log: <log without .csv>.faults.csv.
  std::string fault_log;
  /// Zero offsets of the raw channels, a tare file (channel,offset,unit; `reconstruct
  /// --tare-out`); with a config whose sensors are raw channels (docs/frontend.md) each record
  /// carries the raw channels in SensorFrontEnd order instead of strains.
  std::string tare;
};

struct ServiceOptions {
  std::vector<BladeSpec> blades;
  bool keep_running = false;      ///< reconnect / keep listening when an input ends
  double connect_timeout = 60.0;  ///< [s]
  double idle_timeout = 30.0;     ///< [s]
  /// A finite |strain| beyond this marks a record malformed (counted and dropped). One setting
  /// with the model's ModelOptions::max_abs_strain: when given, it overrides each blade's
  /// config (`options.max_strain`); when not, each blade uses its config's value (default 1).
  std::optional<double> max_abs_strain;
  double log_max_mb = 0.0;        ///< rotate logs beyond this size (0: never)
  int log_keep = 5;               ///< rotated logs kept
  double log_flush = 0.05;        ///< [s] longest a logged row waits in memory
  /// > 0: run the blade threads SCHED_FIFO at this priority (needs CAP_SYS_NICE; when refused,
  /// a note is added to RunResult::notes and the threads stay normal).
  int realtime_priority = 0;
  /// One thread runs every blade (an event loop polling all inputs together) instead of one
  /// thread per blade: fewer threads, wake-ups and context switches on a machine with few
  /// cores (docs/realtime.md "Latency without real-time priority").
  bool event_loop = false;
  /// With event_loop: the loop never sleeps in poll() but spins over the inputs, taking one
  /// core whole; the wake-up of a sleeping thread is gone from every record's path, but a
  /// sender or DAQ process on the same cores gets less CPU (docs/realtime.md: end to end).
  bool busy_poll = false;
  /// The CPUs of the frame threads (`--cpus`, cpu_placement.hpp): the event loop runs on these
  /// CPUs, or blade k's thread on cpus[k % size]. The constructor confines the calling thread
  /// to the other CPUs this process may use, so that every thread made after it (the logs'
  /// writers, the live view, ...) stays off them; where nothing is left they share (a note).
  /// Empty: no placement. Without real-time priority this is what keeps other threads from
  /// preempting the frames (docs/realtime.md "A core for the frames").
  std::vector<int> cpus;
  /// The blades are the N blades of one rotor, in order (blade k at psi_1 + 2 pi (k-1) / N):
  /// each record carries one more value after its strain (or raw) channels, before any truth:
  /// psi_1 [rad], blade 1's azimuth; a replay CSV carries it as a column `azimuth`. The frames
  /// of one sample time are assembled into multiblade coordinates and the tip-path plane
  /// (RotorAssembler) and written to these outputs.
  std::optional<RotorServiceSpec> rotor;
};

/// Something that shows frames live (the HTTP live view). Called on the blade's thread.
class FramePublisher {
 public:
  virtual ~FramePublisher() = default;
  virtual void publish(int blade, double time, const double* v, const double* w, const double* phi,
                       const double* truth_v, const double* truth_w, const double* truth_phi) noexcept = 0;
};

/// Parses "config=A.yaml,input=URI,output=URI,log=FILE,truth=yes,name=N".
/// @throws InputError naming the unknown key or the missing config/input
BladeSpec parse_blade_spec(const std::string& text);

class Blade {
 public:
  /// Loads the config, builds the model, opens the input, output and log.
  /// @throws InputError / ConfigError / ModelError
  Blade(int index, const BladeSpec& spec, const ServiceOptions& options);
  ~Blade();
  Blade(const Blade&) = delete;
  Blade& operator=(const Blade&) = delete;

  /// Pulls at most one record (waiting up to timeout_ms), solves it and pushes the shape to
  /// every sink and the publisher. Allocation-free and noexcept in the steady state.
  stream::ReadStatus step(int timeout_ms) noexcept;
  /// Flushes and closes the sinks (the log is complete afterwards).
  void close() noexcept;

  void set_publisher(FramePublisher* publisher) { publisher_ = publisher; }
  const std::string& name() const { return spec_.name; }
  const BladeSpec& spec() const { return spec_; }
  const Model& model() const { return *model_; }
  const stream::StreamStats& stats() const { return *stats_; }
  const stream::Source& source() const { return *source_; }
  /// The input is a replay: file (read as fast as the blade runs, or at ?rate=).
  bool replay_input() const { return replay_input_; }
  /// The config's rotor: block, if any (ServiceOptions::rotor checks the blades agree).
  const std::optional<RotorConfig>& rotor_config() const { return rotor_config_; }
  /// ServiceOptions::rotor: each record's azimuth goes with the shape to this assembler.
  void set_rotor(RotorAssembler* rotor) { rotor_ = rotor; }
  /// Doubles per input record (channels, or raw channels, [+ azimuth] + truth), time excluded.
  int record_values() const { return record_values_; }
  /// The fault monitor, or nullptr. Read from other threads only through the atomics below.
  bool monitored() const { return monitor_ != nullptr; }
  /// Whether channel c (canonical) is left out now; safe from any thread.
  bool excluded(int c) const { return excluded_flags_[static_cast<std::size_t>(c)].load(std::memory_order_relaxed) != 0; }
  /// Fault events so far, by kind (detected, isolated, restored); safe from any thread.
  std::uint64_t fault_events(FaultEventKind kind) const {
    return fault_events_[static_cast<std::size_t>(kind)].load(std::memory_order_relaxed);
  }

 private:
  void record_fault_events() noexcept;

  int index_;
  BladeSpec spec_;
  std::unique_ptr<Model> model_;
  std::unique_ptr<Workspace> ws_;
  std::unique_ptr<stream::StreamStats> stats_;
  std::unique_ptr<stream::Source> source_;
  std::vector<std::unique_ptr<stream::Sink>> sinks_;
  std::vector<int> canonical_of_record_;  ///< record position -> canonical channel index
  std::unique_ptr<SensorFrontEnd> front_end_;  ///< raw records: their conversion to strains
  Eigen::VectorXd raw_, offsets_;              ///< raw records: one record, the tare's offsets
  Eigen::VectorXd channels_;
  int record_values_ = 0;
  bool replay_input_ = false;
  int azimuth_at_ = -1;  ///< record position of the azimuth (ServiceOptions::rotor), else -1
  std::optional<RotorConfig> rotor_config_;
  RotorAssembler* rotor_ = nullptr;
  FramePublisher* publisher_ = nullptr;
  std::unique_ptr<FaultMonitor> monitor_;
  std::FILE* fault_log_ = nullptr;
  std::vector<std::string> channel_names_;
  std::string fault_line_;  ///< one fault-log row (io/csv.hpp append_fault_row)
  std::unique_ptr<std::atomic<std::uint8_t>[]> excluded_flags_;
  std::atomic<std::uint64_t> fault_events_[3] = {};
};

struct RunResult {
  bool failed = false;        ///< some input failed (timeout, unreachable, bad file)
  bool input_error = false;   ///< ... because of bad input (exit status 2 rather than 4)
  std::vector<std::string> errors;
  std::vector<std::string> notes;
};

class Service {
 public:
  /// @throws InputError (and subclasses) for any blade that cannot be set up, and with
  /// ServiceOptions::rotor for blades whose points or rotor: blocks differ (naming both configs)
  /// @throws InputError for ServiceOptions::cpus naming a CPU this process may not use
  explicit Service(ServiceOptions options);
  ~Service();
  void set_publisher(FramePublisher* publisher);
  /// The rotor output (ServiceOptions::rotor), or nullptr.
  RotorAssembler* rotor() const { return rotor_.get(); }
  /// One thread per blade (or one event loop for all: ServiceOptions::event_loop) until every
  /// input has ended or `stop` becomes true; then each blade drains what has already arrived
  /// (at most 1 s) and closes its sinks.
  RunResult run(const std::atomic<bool>& stop);
  /// {"uptime_s", "frames", "drops", "bad_frames", ..., "latency_us": {p50, p99, max}, "blades": [...]}
  std::string stats_json() const;
  /// A human-readable table of the same numbers (printed on exit).
  std::string stats_text() const;
  const std::vector<std::unique_ptr<Blade>>& blades() const { return blades_; }
  /// ServiceOptions::cpus as placed (both lists empty without it).
  const CpuPlacement& cpu_placement() const { return placement_; }

 private:
  RunResult run_event_loop(const std::atomic<bool>& stop);
  RunResult run_threads(const std::atomic<bool>& stop);
  void make_rotor();

  ServiceOptions options_;
  std::vector<std::unique_ptr<Blade>> blades_;
  std::unique_ptr<RotorAssembler> rotor_;
  stream::Clock::time_point started_;
  CpuPlacement placement_;                 ///< ServiceOptions::cpus against the allowed CPUs
  std::vector<std::string> placement_notes_;  ///< why a placement did not take (RunResult::notes)
};

}  // namespace beamsense
