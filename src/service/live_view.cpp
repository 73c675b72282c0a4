// The live view's HTTP/1.1 server (see live_view.hpp and docs/live-view.md).
//
// One thread runs a poll() loop over a non-blocking listening socket, the connections and a
// wake-up pipe. Requests are parsed from a bounded buffer (RFC 9112: request line, header
// fields, CRLF CRLF); each response is written without blocking from a per-connection
// buffer and the connection is closed after it (`Connection: close`). /events answers
// with a text/event-stream (WHATWG HTML, "Server-sent events": `event:`/`data:` lines, a
// blank line ends a message) that stays open; every ~33 ms the thread samples the latest
// frame of each blade and queues one message to every stream whose pending output stays
// below a bound, otherwise the message is dropped for that viewer.
#include "beamsense/service/live_view.hpp"

#include "beamsense/stream/transport.hpp"
#include "http.hpp"
#include "json_text.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string_view>
#include <thread>

#include "beamsense/core/error.hpp"
#include "live_view_assets.hpp"

namespace beamsense {
namespace {

using namespace service_detail;

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr auto kSamplePeriod = std::chrono::microseconds(1'000'000 / 30);  // ~30 Hz
constexpr auto kHeartbeatPeriod = 10s;       // SSE comment so that idle proxies keep the stream
constexpr auto kRequestTimeout = 5s;         // whole request head must arrive within this
constexpr auto kStallTimeout = 20s;          // no write progress with output pending: give up
constexpr std::size_t kMaxRequestHead = 8192;
constexpr std::size_t kMaxPending = 1u << 20;  // per connection: ~3 s of 4 blades x 20 points
constexpr std::size_t kMaxConnections = 64;
constexpr int kMaxPoints = 4096;

// ---- the per-blade seqlock slot ------------------------------------------------------
// Writer (publish): CAS seq even -> odd (a second concurrent writer fails and drops its
// frame: try-lock, never waits), release fence, relaxed stores of the data, seq = odd + 1
// with release. Reader: acquire seq, relaxed loads, acquire fence, reload seq; retry on a
// change (H.-J. Boehm, "Can seqlocks get along with programming language memory models?",
// MSPC 2012). The values are std::atomic<double> so the racing reads are not data races.
struct alignas(64) Slot {
  explicit Slot(int n) : points(n), data(new std::atomic<double>[6 * static_cast<std::size_t>(n)]) {
    for (std::size_t i = 0; i < 6 * static_cast<std::size_t>(n); ++i) data[i].store(0.0, std::memory_order_relaxed);
  }
  std::atomic<std::uint32_t> seq{0};
  std::atomic<std::uint64_t> count{0};  // frames published into this slot
  std::atomic<double> time{0.0};
  std::atomic<bool> truth{false};
  const int points;
  std::unique_ptr<std::atomic<double>[]> data;  // v, w, phi, truth v, truth w, truth phi
};

struct Sample {
  std::uint64_t count = 0;
  double time = 0;
  bool truth = false;
  std::vector<double> data;
};

/// The writer's side: try-lock (a concurrent writer makes this return false: the frame is
/// dropped), store the data with `store_data`, the time and the count, publish.
template <class StoreData>
bool write_slot(Slot& s, double time, StoreData store_data) noexcept {
  std::uint32_t seq = s.seq.load(std::memory_order_relaxed);
  if ((seq & 1u) || !s.seq.compare_exchange_strong(seq, seq + 1, std::memory_order_relaxed)) return false;
  std::atomic_thread_fence(std::memory_order_release);
  store_data();
  s.time.store(time, std::memory_order_relaxed);
  s.count.store(s.count.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  s.seq.store(seq + 2, std::memory_order_release);
  return true;
}

bool read_slot(const Slot& slot, Sample& out) {
  const std::size_t n = 6 * static_cast<std::size_t>(slot.points);
  for (int attempt = 0; attempt < 64; ++attempt) {
    const std::uint32_t before = slot.seq.load(std::memory_order_acquire);
    if (before & 1u) {
      std::this_thread::yield();
      continue;
    }
    out.count = slot.count.load(std::memory_order_relaxed);
    out.time = slot.time.load(std::memory_order_relaxed);
    out.truth = slot.truth.load(std::memory_order_relaxed);
    for (std::size_t i = 0; i < n; ++i) out.data[i] = slot.data[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot.seq.load(std::memory_order_relaxed) == before) return true;
  }
  return false;  // the writer kept overlapping: try again at the next tick
}

// ---- connections -------------------------------------------------------------------
struct Connection {
  int fd = -1;
  enum class State { reading, responding, streaming } state = State::reading;
  std::string in;
  std::string out;
  std::size_t out_offset = 0;
  Clock::time_point since;          // accepted (reading) / last write progress (others)
  bool peer_closed = false;         // read side reached EOF
  std::uint64_t dropped = 0;

  std::size_t pending() const { return out.size() - out_offset; }
};

}  // namespace

// ---- the server ----------------------------------------------------------------------
struct LiveView::Impl {
  LiveViewOptions options;
  std::vector<LiveBlade> blades;
  std::vector<std::unique_ptr<Slot>> slots;
  LiveRotor rotor;
  std::unique_ptr<Slot> rotor_slot;  // psi_1, beta_0, beta_1c, beta_1s, tip w[N]
  Sample rotor_sample;
  std::uint64_t rotor_last_count = 0;
  std::string rotor_message;         // latest, for viewers that join
  int listen_fd = -1;
  int wake_read = -1, wake_write = -1;
  int bound_port = 0;
  std::atomic<bool> stop{false};
  std::thread thread;

  std::mutex stats_mutex;
  std::shared_ptr<const std::function<std::string()>> stats;

  // counters (written by publish or the server thread, read by counters())
  std::atomic<std::uint64_t> contended{0}, rejected{0}, sampled{0}, sse_sent{0}, sse_dropped{0},
      requests{0}, bad_requests{0};
  std::atomic<int> n_connections{0}, n_streams{0};

  // server-thread state
  std::vector<Connection> connections;
  std::vector<pollfd> fds;
  std::vector<Sample> samples;
  std::vector<std::uint64_t> last_count;
  std::vector<std::string> last_message;  // latest message per blade, for viewers that join
  std::string meta_message;
  std::string message;
  char scratch[16384];

  void run();
  void accept_all();
  void on_readable(Connection& c);
  void handle_request(Connection& c);
  void flush(Connection& c);
  void close_connection(Connection& c);
  void sample_and_broadcast();
  void queue(Connection& c, const std::string& text);
  std::string stats_body();
};

LiveView::LiveView(LiveViewOptions options, std::vector<LiveBlade> blades, LiveRotor rotor)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (blades.empty()) throw InputError("live view: no blades to show");
  if (rotor.blades < 0 || rotor.blades > static_cast<int>(blades.size()) || rotor.blades > 64)
    throw InputError("live view: a rotor of " + std::to_string(rotor.blades) + " blades with " +
                     std::to_string(blades.size()) + " blades given; expected 0 to " +
                     std::to_string(std::min<std::size_t>(blades.size(), 64)));
  for (std::size_t b = 0; b < blades.size(); ++b) {
    const auto& blade = blades[b];
    const int n = static_cast<int>(blade.points.size());
    if (n == 0 || n > kMaxPoints)
      throw InputError("live view: blade " + std::to_string(b) + " ('" + blade.name + "') has " + std::to_string(n) +
                       " points; expected 1 to " + std::to_string(kMaxPoints));
    if (blade.stations < -1 || blade.stations > n)
      throw InputError("live view: blade " + std::to_string(b) + " ('" + blade.name + "'): stations = " +
                       std::to_string(blade.stations) + ", expected -1 or 0 to " + std::to_string(n));
  }
  if (options.port < 0 || options.port > 65535)
    throw InputError("live view: port " + std::to_string(options.port) + " out of range; expected 0 to 65535");
  if (options.host.empty()) throw InputError("live view: empty host; expected an address such as 127.0.0.1");
  m.options = std::move(options);
  m.blades = std::move(blades);
  for (auto& blade : m.blades) {
    const int n = static_cast<int>(blade.points.size());
    if (blade.stations < 0) {
      blade.stations = 0;
      while (blade.stations < n && blade.points[blade.stations] < blade.length) ++blade.stations;
    }
    m.slots.push_back(std::make_unique<Slot>(n));
    Sample s;
    s.data.assign(6 * static_cast<std::size_t>(n), 0.0);
    m.samples.push_back(std::move(s));
  }
  m.last_count.assign(m.blades.size(), 0);
  m.last_message.assign(m.blades.size(), std::string());
  m.rotor = rotor;
  if (rotor.blades > 0) {
    m.rotor_slot = std::make_unique<Slot>(4 + rotor.blades);
    m.rotor_sample.data.assign(6 * static_cast<std::size_t>(4 + rotor.blades), 0.0);
  }

  // The page's first SSE message: what it draws.
  m.meta_message = "retry: 2000\nevent: meta\ndata: {\"sample_hz\":30,\"blades\":[";
  for (std::size_t b = 0; b < m.blades.size(); ++b) {
    const auto& blade = m.blades[b];
    if (b) m.meta_message += ',';
    m.meta_message += "{\"name\":";
    append_json_string(m.meta_message, blade.name.empty() ? "blade " + std::to_string(b + 1) : blade.name);
    m.meta_message += ",\"length\":";
    append_json_number(m.meta_message, blade.length);
    m.meta_message += ",\"stations\":" + std::to_string(blade.stations) + ",\"points\":";
    append_json_array(m.meta_message, blade.points.data(), static_cast<int>(blade.points.size()));
    m.meta_message += '}';
  }
  m.meta_message += ']';
  if (rotor.blades > 0) {
    m.meta_message += ",\"rotor\":{\"blades\":" + std::to_string(rotor.blades) + ",\"hub_radius\":";
    append_json_number(m.meta_message, rotor.hub_radius);
    m.meta_message += ",\"blade_length\":";
    append_json_number(m.meta_message, rotor.blade_length);
    m.meta_message += '}';
  }
  m.meta_message += "}\n\n";

  m.listen_fd = stream::listen_tcp(m.options.host, m.options.port, 64, "live view");
  m.bound_port = stream::bound_port(m.listen_fd);
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_NONBLOCK | O_CLOEXEC) != 0) {
    ::close(m.listen_fd);
    throw InputError(std::string("live view: cannot create its wake-up pipe: ") + std::strerror(errno));
  }
  m.wake_read = pipe_fds[0];
  m.wake_write = pipe_fds[1];
  m.connections.reserve(kMaxConnections);
  m.thread = std::thread([&m] {
    pthread_setname_np(pthread_self(), "bs-live");
    m.run();
  });
}

LiveView::~LiveView() {
  Impl& m = *impl_;
  m.stop.store(true);
  const char byte = 1;
  [[maybe_unused]] auto ignored = ::write(m.wake_write, &byte, 1);
  if (m.thread.joinable()) m.thread.join();
  for (auto& c : m.connections) ::close(c.fd);
  ::close(m.listen_fd);
  ::close(m.wake_read);
  ::close(m.wake_write);
}

int LiveView::port() const { return impl_->bound_port; }

void LiveView::publish(int blade, double time, const double* v, const double* w, const double* phi,
                       const double* truth_v, const double* truth_w, const double* truth_phi) noexcept {
  Impl& m = *impl_;
  if (blade < 0 || blade >= static_cast<int>(m.slots.size()) || !v || !w || !phi) {
    m.rejected.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  Slot& s = *m.slots[static_cast<std::size_t>(blade)];
  const bool truth = truth_v && truth_w && truth_phi;
  if (!write_slot(s, time, [&] {
        const int n = s.points;
        const double* src[6] = {v, w, phi, truth_v, truth_w, truth_phi};
        for (int k = 0; k < (truth ? 6 : 3); ++k)
          for (int i = 0; i < n; ++i) s.data[k * n + i].store(src[k][i], std::memory_order_relaxed);
        s.truth.store(truth, std::memory_order_relaxed);
      }))
    m.contended.fetch_add(1, std::memory_order_relaxed);
}

void LiveView::publish_rotor(double time, double azimuth, const double* tip_flap, double coning, double longitudinal,
                             double lateral) noexcept {
  Impl& m = *impl_;
  if (!m.rotor_slot || !tip_flap) {
    m.rejected.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  Slot& s = *m.rotor_slot;
  if (!write_slot(s, time, [&] {
        const double head[4] = {azimuth, coning, longitudinal, lateral};
        for (int i = 0; i < 4; ++i) s.data[i].store(head[i], std::memory_order_relaxed);
        for (int k = 0; k < m.rotor.blades; ++k) s.data[4 + k].store(tip_flap[k], std::memory_order_relaxed);
      }))
    m.contended.fetch_add(1, std::memory_order_relaxed);
}

void LiveView::set_stats(std::function<std::string()> stats_json) {
  auto p = stats_json ? std::make_shared<const std::function<std::string()>>(std::move(stats_json)) : nullptr;
  std::lock_guard lock(impl_->stats_mutex);
  impl_->stats = std::move(p);
}

LiveViewCounters LiveView::counters() const {
  const Impl& m = *impl_;
  LiveViewCounters c;
  for (const auto& s : m.slots) c.published += s->count.load(std::memory_order_relaxed);
  if (m.rotor_slot) c.published += m.rotor_slot->count.load(std::memory_order_relaxed);
  c.contended = m.contended.load();
  c.rejected = m.rejected.load();
  c.sampled = m.sampled.load();
  c.sse_sent = m.sse_sent.load();
  c.sse_dropped = m.sse_dropped.load();
  c.requests = m.requests.load();
  c.bad_requests = m.bad_requests.load();
  c.clients = m.n_connections.load();
  c.sse_clients = m.n_streams.load();
  return c;
}

void LiveView::Impl::run() {
  auto next_sample = Clock::now() + kSamplePeriod;
  auto next_heartbeat = Clock::now() + kHeartbeatPeriod;
  while (!stop.load()) {
    fds.clear();
    fds.push_back({wake_read, POLLIN, 0});
    fds.push_back({listen_fd, static_cast<short>(connections.size() < kMaxConnections ? POLLIN : 0), 0});
    for (const auto& c : connections) {
      short events = 0;
      if (!c.peer_closed) events |= POLLIN;
      if (c.pending() > 0) events |= POLLOUT;
      fds.push_back({c.fd, events, 0});
    }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_sample - Clock::now()).count();
    const int rc = ::poll(fds.data(), fds.size(), static_cast<int>(std::clamp<long long>(wait, 0, 1000)));
    if (rc < 0 && errno != EINTR) break;  // cannot happen with valid fds; never spin
    if (stop.load()) break;
    if (rc > 0) {
      if (fds[0].revents & POLLIN) {
        while (::read(wake_read, scratch, sizeof scratch) > 0) {
        }
      }
      // Connections first (fds[2 + i] matches connections[i] as polled), then new ones.
      for (std::size_t i = 0; i < connections.size(); ++i) {
        Connection& c = connections[i];
        const short re = fds[2 + i].revents;
        if (re & POLLIN) on_readable(c);
        if (c.fd >= 0 && (re & POLLOUT)) flush(c);
        if (c.fd >= 0 && (re & (POLLERR | POLLNVAL))) close_connection(c);
        if (c.fd >= 0 && (re & POLLHUP) && c.pending() == 0) close_connection(c);
      }
      if (fds[1].revents & POLLIN) accept_all();
    }
    const auto now = Clock::now();
    if (now >= next_sample) {
      sample_and_broadcast();
      next_sample += kSamplePeriod;
      if (next_sample < now) next_sample = now + kSamplePeriod;  // fell behind: do not burst
    }
    if (now >= next_heartbeat) {
      static const std::string heartbeat = ": keep-alive\n\n";
      for (auto& c : connections)
        if (c.fd >= 0 && c.state == Connection::State::streaming) queue(c, heartbeat);
      next_heartbeat = now + kHeartbeatPeriod;
    }
    for (auto& c : connections) {  // timeouts: slow or silent peers
      if (c.fd < 0) continue;
      if (c.state == Connection::State::reading && now - c.since > kRequestTimeout) {
        bad_requests.fetch_add(1);
        c.out = error_response(400, "request not received in time");  // best effort, then close
        c.out_offset = 0;
        c.state = Connection::State::responding;
        c.since = now;
        flush(c);
      } else if (c.fd >= 0 && c.pending() > 0 && now - c.since > kStallTimeout) {
        close_connection(c);
      }
    }
    std::erase_if(connections, [](const Connection& c) { return c.fd < 0; });
    int streams = 0;
    for (const auto& c : connections) streams += c.state == Connection::State::streaming;
    n_connections.store(static_cast<int>(connections.size()));
    n_streams.store(streams);
  }
}

void LiveView::Impl::accept_all() {
  while (connections.size() < kMaxConnections) {
    const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN (no more), or a transient error (ECONNABORTED, EMFILE...): next poll
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    Connection c;
    c.fd = fd;
    c.since = Clock::now();
    connections.push_back(std::move(c));
  }
}

void LiveView::Impl::on_readable(Connection& c) {
  for (;;) {
    const ssize_t n = ::recv(c.fd, scratch, sizeof scratch, 0);
    if (n > 0) {
      if (c.state != Connection::State::reading) continue;  // after the request: discard
      c.in.append(scratch, static_cast<std::size_t>(n));
      if (c.in.find("\r\n\r\n") != std::string::npos || c.in.find("\n\n") != std::string::npos) {
        handle_request(c);
      } else if (c.in.size() > kMaxRequestHead) {
        bad_requests.fetch_add(1);
        c.out = error_response(431, "request head longer than 8192 bytes");
        c.state = Connection::State::responding;
        c.since = Clock::now();
        flush(c);
      }
      if (c.fd < 0) return;
      continue;
    }
    if (n == 0) {
      c.peer_closed = true;
      // A peer that went away before finishing its request, or a closed event stream.
      if (c.state != Connection::State::responding || c.pending() == 0) close_connection(c);
      return;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) close_connection(c);
    return;
  }
}

void LiveView::Impl::handle_request(Connection& c) {
  requests.fetch_add(1);
  c.state = Connection::State::responding;
  c.since = Clock::now();
  c.out_offset = 0;
  const HttpRequest request = parse_request_head(c.in);
  if (request.status == HttpRequest::Status::bad_request_line) {
    bad_requests.fetch_add(1);
    c.out = error_response(400, "expected a request line 'GET /path HTTP/1.1'");
  } else if (request.status == HttpRequest::Status::bad_version) {
    bad_requests.fetch_add(1);
    c.out = error_response(505, "only HTTP/1.0 and HTTP/1.1");
  } else if (request.status == HttpRequest::Status::bad_method) {
    c.out = response(405, "text/plain; charset=utf-8", "405 Method Not Allowed: only GET and HEAD\n", false,
                     "Allow: GET, HEAD\r\n");
  } else {
    const bool is_head = request.head;
    const std::string_view path = request.path;
    if (path == "/events") {
      c.out = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n"
              "X-Accel-Buffering: no\r\nConnection: keep-alive\r\n\r\n";
      if (!is_head) {
        c.state = Connection::State::streaming;
        c.out += meta_message;
        for (const auto& m : last_message) c.out += m;
        c.out += rotor_message;
      }
    } else if (path == "/stats") {
      c.out = response(200, "application/json", stats_body(), is_head);
    } else if (path == "/favicon.ico") {
      c.out = response(204, {}, {}, is_head);
    } else {
      c.out = error_response(404, "no such page; try / , /events or /stats");
      for (std::size_t i = 0; i < detail::embedded_web_file_count; ++i) {
        const detail::EmbeddedFile& f = detail::embedded_web_files[i];
        if (path == f.path) {
          c.out = response(200, content_type(path),
                           std::string_view(reinterpret_cast<const char*>(f.data), f.size), is_head);
          break;
        }
      }
    }
  }
  c.in.clear();
  c.in.shrink_to_fit();
  flush(c);
}

std::string LiveView::Impl::stats_body() {
  std::shared_ptr<const std::function<std::string()>> callback;
  {
    std::lock_guard lock(stats_mutex);
    callback = stats;
  }
  if (!callback) return "{}";
  try {
    std::string body = (*callback)();
    return body.empty() ? "{}" : body;
  } catch (const std::exception& e) {
    std::string body = "{\"error\":";
    append_json_string(body, e.what());
    return body + "}";
  } catch (...) {
    return "{\"error\":\"the stats callback threw\"}";
  }
}

void LiveView::Impl::flush(Connection& c) {
  while (c.pending() > 0) {
    const ssize_t n = ::send(c.fd, c.out.data() + c.out_offset, c.pending(), MSG_NOSIGNAL);
    if (n > 0) {
      c.out_offset += static_cast<std::size_t>(n);
      c.since = Clock::now();
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    close_connection(c);  // EPIPE, ECONNRESET...
    return;
  }
  if (c.pending() == 0) {
    c.out.clear();
    c.out_offset = 0;
    if (c.state == Connection::State::responding) {
      ::shutdown(c.fd, SHUT_WR);  // the response is complete: FIN after the last byte
      close_connection(c);
    }
  } else if (c.out_offset > kMaxPending) {
    c.out.erase(0, c.out_offset);  // keep the buffer bounded by about 2 x kMaxPending
    c.out_offset = 0;
  }
}

void LiveView::Impl::close_connection(Connection& c) {
  if (c.fd < 0) return;
  ::close(c.fd);
  c.fd = -1;
  c.out.clear();
  c.in.clear();
}

void LiveView::Impl::queue(Connection& c, const std::string& text) {
  if (c.pending() + text.size() > kMaxPending) {  // a slow viewer: drop, never wait
    ++c.dropped;
    sse_dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  c.out += text;
  sse_sent.fetch_add(1, std::memory_order_relaxed);
  flush(c);
}

void LiveView::Impl::sample_and_broadcast() {
  for (std::size_t b = 0; b < slots.size(); ++b) {
    Sample& s = samples[b];
    if (!read_slot(*slots[b], s) || s.count == last_count[b]) continue;
    last_count[b] = s.count;
    sampled.fetch_add(1, std::memory_order_relaxed);
    const int n = slots[b]->points;
    message.clear();
    message += "data: {\"blade\":" + std::to_string(b) + ",\"seq\":" + std::to_string(s.count) + ",\"t\":";
    append_json_number(message, s.time);
    static constexpr const char* names[3] = {"v", "w", "phi"};
    for (int k = 0; k < 3; ++k) {
      message += ",\"";
      message += names[k];
      message += "\":";
      append_json_array(message, s.data.data() + k * n, n);
    }
    if (s.truth) {
      message += ",\"truth\":{";
      for (int k = 0; k < 3; ++k) {
        if (k) message += ',';
        message += '"';
        message += names[k];
        message += "\":";
        append_json_array(message, s.data.data() + (3 + k) * n, n);
      }
      message += '}';
    }
    message += "}\n\n";
    last_message[b] = message;
    for (auto& c : connections)
      if (c.fd >= 0 && c.state == Connection::State::streaming) queue(c, message);
  }
  if (rotor_slot && read_slot(*rotor_slot, rotor_sample) && rotor_sample.count != rotor_last_count) {
    rotor_last_count = rotor_sample.count;
    sampled.fetch_add(1, std::memory_order_relaxed);
    const double* d = rotor_sample.data.data();
    message.clear();
    message += "event: rotor\ndata: {\"seq\":" + std::to_string(rotor_sample.count) + ",\"t\":";
    append_json_number(message, rotor_sample.time);
    static constexpr const char* names[4] = {"azimuth", "coning", "longitudinal", "lateral"};
    for (int k = 0; k < 4; ++k) {
      message += ",\"";
      message += names[k];
      message += "\":";
      append_json_number(message, d[k]);
    }
    message += ",\"tip_w\":";
    append_json_array(message, d + 4, rotor.blades);
    message += "}\n\n";
    rotor_message = message;
    for (auto& c : connections)
      if (c.fd >= 0 && c.state == Connection::State::streaming) queue(c, message);
  }
}

}  // namespace beamsense
