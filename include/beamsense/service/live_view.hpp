#pragma once
/// @file live_view.hpp
/// The live view of a running reconstruction: a small HTTP/1.1 server (POSIX sockets, its
/// own thread) that serves a web page showing, for every blade, the chordwise v, flapwise w
/// and twist phi along the span and their time histories at every point, with truth
/// overlaid when the input carries it.
///
/// Endpoints (docs/live-view.md):
///   GET /          the page (embedded in the binary at build time; nothing is read at run time)
///   GET /events    Server-Sent Events: one `meta` event (blades, points, rotor), then one JSON
///                  message per sampled frame per blade (~30 Hz per blade), and with a rotor
///                  one `rotor` event per sampled rotor frame
///   GET /stats     the JSON object returned by the set_stats callback
///   anything else  404 (405 for methods other than GET/HEAD)
///
/// Real time: `publish` is called by the reconstruction loop (up to 10 kHz per blade). It
/// never blocks and never allocates: it copies the frame into a preallocated per-blade slot
/// guarded by a seqlock. The server thread samples the latest frame of each slot at ~30 Hz;
/// a slow viewer gets messages dropped (bounded buffers), the loop is never held up.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace beamsense {

struct LiveViewOptions {
  std::string host = "127.0.0.1";  ///< numeric address or host name to bind
  int port = 8080;                 ///< 0: an ephemeral port (read it back with LiveView::port())
};

/// One blade as the page draws it.
struct LiveBlade {
  std::string name;
  double length = 0;           ///< [m] span (the axis range of the span plots)
  std::vector<double> points;  ///< [m] span positions of the values published: Model::points
  /// How many leading `points` are sensor stations (marked on the span plots); the rest are
  /// output points (the tip, ...). -1: Model::points convention unknown, every point before
  /// `length` is taken as a station.
  int stations = -1;
};

/// The rotor the blades make (serve --rotor), drawn as a disc (docs/live-view.md).
struct LiveRotor {
  int blades = 0;            ///< 0: no rotor panel; else the number of blades (the first `blades` LiveBlade)
  double hub_radius = 0.0;   ///< [m] rotation axis to blade root
  double blade_length = 0.0; ///< [m]
};

/// Counters of the live view itself (the page shows them too).
struct LiveViewCounters {
  std::uint64_t published = 0;    ///< publish() calls accepted, all blades
  std::uint64_t contended = 0;    ///< publish() calls dropped because another thread was writing the same blade
  std::uint64_t rejected = 0;     ///< publish() calls with a blade index out of range
  std::uint64_t sampled = 0;      ///< frames sampled by the server thread (messages built)
  std::uint64_t sse_sent = 0;     ///< messages queued to SSE clients
  std::uint64_t sse_dropped = 0;  ///< messages not queued because a client was too slow
  std::uint64_t requests = 0;     ///< HTTP requests parsed
  std::uint64_t bad_requests = 0; ///< malformed, oversized or timed-out requests
  int clients = 0;                ///< open connections now
  int sse_clients = 0;            ///< of which /events streams
};

class LiveView {
 public:
  /// Binds and starts the HTTP server thread.
  /// @throws InputError naming host:port if it cannot bind; InputError if a blade has no
  /// points or more than 4096, or a rotor of more blades than given (or more than 64).
  LiveView(LiveViewOptions options, std::vector<LiveBlade> blades, LiveRotor rotor = {});
  ~LiveView();  ///< stops and joins the server thread, closes every connection
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  int port() const;  ///< the bound port

  /// Real-time safe: never blocks, never allocates, noexcept. Copies blades[blade].points.size()
  /// values from each array into the blade's preallocated slot (seqlock). truth_* may be
  /// nullptr when the input carries no truth (all three or none are used: truth is shown
  /// only if truth_v, truth_w and truth_phi are all non-null). A blade index out of range is
  /// counted and ignored; a concurrent publish to the same blade from another thread is dropped.
  void publish(int blade, double time, const double* v, const double* w, const double* phi,
               const double* truth_v, const double* truth_w, const double* truth_phi) noexcept;

  /// Real-time safe like publish: the latest rotor frame (blade 1's azimuth psi_1 [rad], the
  /// tip flap w [m] of each of LiveRotor::blades blades, the tip-path plane [rad]), sent as a
  /// `rotor` event at ~30 Hz. Ignored (counted as rejected) without a rotor.
  void publish_rotor(double time, double azimuth, const double* tip_flap, double coning, double longitudinal,
                     double lateral) noexcept;

  /// Called on the server thread for GET /stats (must return a JSON object text). The page
  /// polls it once a second and shows every number in it; it highlights the keys
  /// `drops`, `bad_frames` and `latency_us.p99` (see docs/live-view.md). Thread-safe.
  void set_stats(std::function<std::string()> stats_json);

  LiveViewCounters counters() const;  ///< thread-safe snapshot

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace beamsense
