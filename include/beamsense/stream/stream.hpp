#pragma once
/// @file stream.hpp
/// Layer stream: real-time streams (docs/realtime.md).
///  - Endpoint: the URIs of inputs and outputs (mbdyn://, mbdyn+unix://, udp://, replay:).
///  - Source: produces records (time + doubles) from MBDyn's `stream output` protocol (N native
///    doubles per record, no header), from UDP datagrams with the beamsense header, or from a
///    strain CSV played back; counts what it drops.
///  - Sink: takes reconstructed shapes: an MBDyn-compatible stream, UDP datagrams, a crash-safe
///    rotating shape-CSV log.
///  - StreamStats: lock-free counters and a latency histogram, readable from any thread.
/// Per record, sources and sinks allocate nothing and never throw (construction may throw
/// InputError for a bad URI, an address that cannot be bound, a file that cannot be opened).
#include <array>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace beamsense::stream {

using Clock = std::chrono::steady_clock;

// ---- endpoints ----------------------------------------------------------------------

/// A parsed input/output URI:
///   mbdyn://HOST:PORT[?listen][&time][&dt=S]   TCP, MBDyn stream protocol
///   mbdyn+unix://PATH[?listen][&time][&dt=S]   UNIX stream socket, same protocol
///   udp://HOST:PORT                            UDP datagrams with the beamsense header
///   replay:FILE.csv[?rate=R]                   a strain CSV played back (inputs only)
/// `listen`: beamsense creates the socket and waits for the peer (MBDyn `create, no`);
/// otherwise beamsense connects (MBDyn `create, yes`). `time`: the first double of each record
/// is the time [s]; otherwise records carry no time and frame k is stamped k * dt (dt default 1 s).
struct Endpoint {
  enum class Kind { mbdyn_tcp, mbdyn_unix, udp, replay };
  Kind kind = Kind::mbdyn_tcp;
  std::string text;      ///< the URI as given (for messages)
  std::string host;      ///< tcp/udp: numeric IPv4 address or host name
  int port = 0;          ///< tcp/udp: 0 = ephemeral (listening sockets only)
  std::string path;      ///< unix socket path, or replay CSV file
  bool listen = false;   ///< mbdyn*: create the socket and accept one peer at a time
  bool with_time = false;
  double dt = 1.0;       ///< [s] time step when records carry no time
  double rate = 0.0;     ///< replay: frames per second (0 = as fast as possible)
};

/// @throws InputError naming the URI and the expected forms
Endpoint parse_endpoint(std::string_view uri);

// ---- UDP datagram format ------------------------------------------------------------

/// Every UDP datagram (input or output): a 32-byte little-endian header, then `count`
/// little-endian IEEE-754 doubles.
///   offset  0  4 bytes  magic "BSNS"
///   offset  4  u16      version (1)
///   offset  6  u16      flags (bit 0: end of stream; such a datagram carries no values)
///   offset  8  u64      sequence number (0, 1, 2, ... per sender)
///   offset 16  f64      time [s]
///   offset 24  u32      count: doubles that follow
///   offset 28  u32      reserved (0)
inline constexpr std::size_t udp_header_size = 32;
inline constexpr std::uint16_t udp_version = 1;
inline constexpr std::uint16_t udp_flag_end = 1;
inline constexpr std::size_t udp_max_datagram = 65507;  ///< largest IPv4 UDP payload

struct UdpHeader {
  std::uint16_t version = udp_version;
  std::uint16_t flags = 0;
  std::uint64_t sequence = 0;
  double time = 0.0;
  std::uint32_t count = 0;
};

/// Writes header + values into `out` (capacity `capacity`). @returns the datagram size, or 0
/// if it does not fit.
std::size_t encode_datagram(unsigned char* out, std::size_t capacity, const UdpHeader& header,
                            const double* values) noexcept;
/// Reads a header. @returns false if `size` is too short or the magic/version is wrong.
bool decode_header(const unsigned char* data, std::size_t size, UdpHeader& header) noexcept;
/// Reads the i-th value of a datagram (little-endian).
double datagram_value(const unsigned char* data, std::size_t i) noexcept;

// ---- statistics -----------------------------------------------------------------------

/// Latency histogram: 1 us bins up to 20 ms, then an overflow bin; exact maximum. Lock-free.
class LatencyHistogram {
 public:
  static constexpr int bins = 20000;
  void record(std::int64_t nanoseconds) noexcept;
  std::uint64_t count() const noexcept;
  /// Upper edge [us] of the bin holding quantile q (0..1); 0 when empty.
  double quantile_us(double q) const noexcept;
  double max_us() const noexcept;
  void merge_into(std::vector<std::uint64_t>& counts) const;  ///< adds this histogram's bins
  static double quantile_us(const std::vector<std::uint64_t>& counts, double q);

 private:
  std::array<std::atomic<std::uint64_t>, bins + 1> counts_{};
  std::atomic<std::int64_t> max_ns_{0};
};

/// What one input/blade has seen. Written by its loop thread, read by anyone.
struct StreamStats {
  std::atomic<std::uint64_t> records{0};        ///< complete records received
  std::atomic<std::uint64_t> frames{0};         ///< frames solved and pushed to the sinks
  std::atomic<std::uint64_t> flagged{0};        ///< of which flagged by solve (NaN/Inf channel)
  std::atomic<std::uint64_t> bad_frames{0};     ///< malformed/short/oversized/cut/implausible: dropped
  std::atomic<std::uint64_t> out_of_order{0};   ///< time not increasing / late UDP datagram: dropped
  std::atomic<std::uint64_t> duplicates{0};     ///< UDP sequence number already seen: dropped
  std::atomic<std::uint64_t> drops{0};          ///< UDP sequence numbers never received (gaps)
  std::atomic<std::uint64_t> reconnects{0};     ///< connections (re)established after the first
  std::atomic<std::uint64_t> timeouts{0};       ///< idle / connect timeouts
  std::atomic<std::uint64_t> output_errors{0};  ///< sink failures (peer gone, write error)
  std::atomic<std::uint64_t> output_skipped{0}; ///< frames an output could not send (no peer yet)
  std::atomic<int> last_bad_channel{-1};        ///< canonical index of the last flagged channel
  LatencyHistogram latency;                     ///< receipt -> all sinks written
};

// ---- sources --------------------------------------------------------------------------

enum class ReadStatus {
  frame,    ///< a record is available: time(), values()
  dropped,  ///< a record arrived and was dropped (malformed, implausible, late, duplicate; counted): call again
  idle,     ///< nothing within the timeout: call again
  ended,   ///< the input ended normally (peer closed, end datagram, end of file)
  failed,  ///< the input cannot go on (timeout, unreachable, bad file): see error()
};

struct SourceOptions {
  int values = 0;               ///< doubles per record (channels + truth), time excluded
  bool keep_running = false;    ///< reconnect / keep listening instead of ending
  double connect_timeout = 60;  ///< [s] to reach the peer (MBDyn itself retries 60 s)
  double idle_timeout = 30;     ///< [s] without data on an open input before giving up
  double max_abs_value = 1.0;   ///< a finite |value| above this marks the record malformed
  /// How many leading values of a record max_abs_value applies to (the strain channels; the
  /// truth values after them are displacements and rotations); -1: all of them.
  int checked_values = -1;
  int udp_receive_buffer = 8 << 20;  ///< SO_RCVBUF requested for UDP inputs [bytes]
};

class Source {
 public:
  virtual ~Source() = default;
  /// Waits at most timeout_ms. Never throws, allocates nothing once connected.
  virtual ReadStatus next(int timeout_ms) noexcept = 0;
  double time() const { return time_; }
  const double* values() const { return values_.data(); }
  Clock::time_point received() const { return received_; }
  const std::string& error() const { return error_; }
  /// The failure is bad input (a malformed replay file) rather than a timeout/unreachable peer.
  bool input_error() const { return input_error_; }
  /// "127.0.0.1:PORT" or the socket path actually bound / connected, for messages.
  virtual std::string describe() const = 0;
  /// The descriptor that becomes readable when next() has something to do (the connection or
  /// the bound UDP socket), or -1 when there is none now (a replay, a peer not yet reached):
  /// the service's single event loop polls these together.
  virtual int wait_fd() const noexcept { return -1; }

 protected:
  Source(const SourceOptions& options, StreamStats& stats);
  /// The leading values the plausibility limit applies to (SourceOptions::checked_values).
  std::size_t checked() const noexcept {
    return options_.checked_values < 0 ? values_.size()
                                       : std::min(values_.size(), static_cast<std::size_t>(options_.checked_values));
  }
  SourceOptions options_;
  StreamStats& stats_;
  std::vector<double> values_;
  double time_ = 0.0;
  Clock::time_point received_{};
  std::string error_;
  bool input_error_ = false;
};

/// Makes the source of an input URI. `replay_channels` names the CSV columns to read, in
/// record order (replay only; truth is not carried by replay inputs).
/// @throws InputError for a URI that is not an input, a socket that cannot be bound, a
/// replay file that cannot be opened or lacks a channel.
std::unique_ptr<Source> make_source(const Endpoint& endpoint, const SourceOptions& options, StreamStats& stats,
                                    const std::vector<std::string>& replay_channels = {});

// ---- sinks ----------------------------------------------------------------------------

/// One reconstructed frame as the sinks see it (arrays of `points` values).
struct OutFrame {
  double time = 0.0;
  int points = 0;
  const double* xi = nullptr;
  const double *v = nullptr, *w = nullptr, *phi = nullptr, *u = nullptr;  ///< u may be null
  const double *truth_v = nullptr, *truth_w = nullptr, *truth_phi = nullptr;  ///< may be null
  int excluded = 0;  ///< channels left out of the frame (fault monitor; LogOptions::with_excluded)
  /// A frame of other values than one blade's shape (the rotor's multiblade coordinates,
  /// service/rotor_assembler.hpp): when set, a record output sends these `record_values`
  /// doubles as they are, and a columns log (LogOptions::columns) writes `points` rows whose
  /// column c, row i is record[c * points + i]. v, w, phi are then unused.
  const double* record = nullptr;
  int record_values = 0;
};

class Sink {
 public:
  virtual ~Sink() = default;
  /// Never throws, never blocks for long (sockets have a 100 ms send timeout).
  virtual void write(const OutFrame& frame) noexcept = 0;
  /// Housekeeping between frames (log flush deadline, accepting a peer, reconnecting).
  virtual void tick(Clock::time_point now) noexcept { (void)now; }
  /// Flushes and closes; further writes are ignored.
  virtual void close() noexcept {}
};

/// MBDyn-compatible output stream: per frame one record of [time,] v[P], w[P], phi[P]
/// (native doubles), what an MBDyn `stream` file driver with 3P (+1) channels reads.
/// Connects to the peer (MBDyn `create, yes`) with back-off, or listens (`?listen`).
/// UDP output: the datagram format above, values v[P], w[P], phi[P].
/// @throws InputError for a bad URI or an address that cannot be bound.
std::unique_ptr<Sink> make_output(const Endpoint& endpoint, int points, StreamStats& stats);

/// The same outputs for frames of `values` doubles given as OutFrame::record (the rotor's
/// multiblade output): per frame one record of [time,] record[values].
/// @throws InputError for a bad URI or an address that cannot be bound.
std::unique_ptr<Sink> make_record_output(const Endpoint& endpoint, int values, StreamStats& stats);

struct LogOptions {
  bool with_u = false;              ///< add the `u` column (exact kinematics)
  bool with_truth = false;          ///< add v_truth, w_truth, phi_truth columns
  bool with_excluded = false;       ///< add the `excluded` column (channels left out, docs/faults.md)
  double flush_interval = 0.05;     ///< [s] longest time a row waits in memory
  std::size_t flush_bytes = 256 * 1024;  ///< ... or this many buffered bytes
  double max_mb = 0.0;              ///< rotate when the file would exceed this (0: never)
  int keep = 5;                     ///< rotated files kept: FILE.1 (newest) .. FILE.keep
  int writer_priority = 0;          ///< > 0: the writer thread runs SCHED_FIFO at this priority
  /// A columns log instead of a shape log: header `time[,xi],<columns...>`, rows from
  /// OutFrame::record (OutFrame::points rows per frame; with_u/with_truth/with_excluded unused).
  std::vector<std::string> columns;
  bool xi_column = true;            ///< columns log: write the xi column (OutFrame::xi)
  std::string option = "--log";     ///< the option that named the file, for its error message
};

/// The shape-CSV log (docs/file-formats.md row format, shortest round-trip numbers):
/// `time,xi,v,w,phi[,u][,v_truth,w_truth,phi_truth]`, one row per frame and point. Rows are
/// handed at least every flush_interval to the log's writer thread, which writes them straight
/// to the final file with write(2) (whole rows only), so a kill -9 loses at most about that much
/// and a stalled disk never holds up the frame loop. An existing FILE is rotated to FILE.1 first
/// (nothing already written is lost).
/// @throws InputError if the file cannot be created
std::unique_ptr<Sink> make_log(const std::string& path, LogOptions options, StreamStats& stats);

/// Preformatted rotation names FILE.1 .. FILE.keep and the rename cascade (used by the log).
void rotate_files(const std::string& path, const std::vector<std::string>& rotated) noexcept;

}  // namespace beamsense::stream
