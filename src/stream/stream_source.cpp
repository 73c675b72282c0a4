// Stream layer: the sources (MBDyn stream over TCP/UNIX, UDP datagrams, CSV replay).
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <thread>

#include <Eigen/Core>
#include <fmt/core.h>

#include "beamsense/io/text.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/stream/stream.hpp"
#include "beamsense/stream/transport.hpp"

namespace beamsense::stream {

Source::Source(const SourceOptions& options, StreamStats& stats)
    : options_(options), stats_(stats), values_(static_cast<std::size_t>(std::max(options.values, 0)), 0.0) {}

namespace {


double seconds_since(Clock::time_point t, Clock::time_point now) {
  return std::chrono::duration<double>(now - t).count();
}

/// Any finite value beyond the plausible range marks the record malformed (NaN/Inf are left
/// for solve to flag, frame by frame).
bool plausible(const double* v, std::size_t n, double limit) noexcept {
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(v[i]) && std::fabs(v[i]) > limit) return false;
  return true;
}

// ---- MBDyn stream (TCP or UNIX): N native doubles per record, no header ------------------------
// MBDyn input manual, "Stream output" (manual/input/elements.tex): the element sends the values of
// its channels at every time step through a `local` (UNIX) or `inet` socket; `create, yes` makes
// MBDyn create the socket (we connect), `create, no` makes it connect to ours (we listen).
class MbdynSource final : public Source {
 public:
  MbdynSource(const Endpoint& e, const SourceOptions& o, StreamStats& s)
      : Source(o, s), endpoint_(e), peer_(e), record_doubles_(static_cast<std::size_t>(o.values) + (e.with_time ? 1 : 0)),
        buffer_(record_doubles_, 0.0) {
    started_ = Clock::now();
  }

  std::string describe() const override { return peer_.describe(); }
  int wait_fd() const noexcept override { return peer_.connected() ? peer_.fd() : -1; }

  ReadStatus next(int timeout_ms) noexcept override {
    if (!peer_.connected()) return establish(timeout_ms);
    const int fd = peer_.fd();
    const std::size_t bytes = record_doubles_ * sizeof(double);
    auto* dst = reinterpret_cast<char*>(buffer_.data());
    // Read without waiting first: at 10 kHz the next record is usually there already.
    ssize_t n = ::recv(fd, dst + filled_, bytes - filled_, MSG_DONTWAIT);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      pollfd p{fd, POLLIN, 0};
      const int ready = timeout_ms > 0 ? ::poll(&p, 1, timeout_ms) : 0;  // 0: recv has just said
      if (ready <= 0) {
        if (seconds_since(last_data_, Clock::now()) > options_.idle_timeout) {
          stats_.timeouts.fetch_add(1, std::memory_order_relaxed);
          return lost(fmt::format("{}: no data for {} s (idle timeout)", endpoint_.text, options_.idle_timeout));
        }
        return ReadStatus::idle;
      }
      n = ::recv(fd, dst + filled_, bytes - filled_, MSG_DONTWAIT);
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return ReadStatus::idle;
    }
    if (n <= 0) {  // 0: the peer closed; < 0: the connection broke
      if (filled_ > 0) stats_.bad_frames.fetch_add(1, std::memory_order_relaxed);  // a record cut mid-way
      filled_ = 0;
      if (n < 0) return lost(fmt::format("{}: {}", endpoint_.text, std::strerror(errno)));
      peer_.drop();
      if (options_.keep_running) return reconnect_later();
      return ReadStatus::ended;
    }
    last_data_ = Clock::now();
    filled_ += static_cast<std::size_t>(n);
    if (filled_ < bytes) return ReadStatus::idle;  // the rest of the record comes with the next read
    filled_ = 0;
    received_ = last_data_;
    stats_.records.fetch_add(1, std::memory_order_relaxed);
    const double* v = buffer_.data() + (endpoint_.with_time ? 1 : 0);
    const double t = endpoint_.with_time ? buffer_[0] : static_cast<double>(index_) * endpoint_.dt;
    ++index_;
    if (endpoint_.with_time && (!std::isfinite(t) || (have_time_ && !(t > last_time_)))) {
      (std::isfinite(t) ? stats_.out_of_order : stats_.bad_frames).fetch_add(1, std::memory_order_relaxed);
      return ReadStatus::dropped;
    }
    if (!plausible(v, checked(), options_.max_abs_value)) {
      stats_.bad_frames.fetch_add(1, std::memory_order_relaxed);
      return ReadStatus::dropped;
    }
    have_time_ = true;
    last_time_ = t;
    time_ = t;
    std::copy(v, v + values_.size(), values_.begin());
    return ReadStatus::frame;
  }

 private:
  ReadStatus establish(int timeout_ms) noexcept {
    if (peer_.establish(timeout_ms, std::min(timeout_ms, 1000))) return connected();
    if (!options_.keep_running && seconds_since(waiting_since(), Clock::now()) > options_.connect_timeout) {
      stats_.timeouts.fetch_add(1, std::memory_order_relaxed);
      error_ = endpoint_.listen
                   ? fmt::format("{}: no peer connected within {} s", endpoint_.text, options_.connect_timeout)
                   : fmt::format("{}: cannot connect within {} s: {}", endpoint_.text, options_.connect_timeout,
                                 peer_.last_error());
      return ReadStatus::failed;
    }
    return ReadStatus::idle;
  }

  Clock::time_point waiting_since() const { return ever_connected_ ? lost_at_ : started_; }

  ReadStatus connected() noexcept {
    if (ever_connected_) stats_.reconnects.fetch_add(1, std::memory_order_relaxed);
    ever_connected_ = true;
    filled_ = 0;
    // A new connection is a new run (a restarted MBDyn starts at t = 0 again): its times are
    // ordered among themselves, not after the previous run's.
    have_time_ = false;
    index_ = 0;
    last_data_ = Clock::now();
    return ReadStatus::idle;
  }

  ReadStatus reconnect_later() noexcept {
    lost_at_ = Clock::now();
    peer_.drop(std::chrono::milliseconds(50));
    return ReadStatus::idle;
  }

  ReadStatus lost(std::string why) noexcept {
    peer_.drop();
    filled_ = 0;
    if (options_.keep_running) return reconnect_later();
    error_ = std::move(why);
    return ReadStatus::failed;
  }

  Endpoint endpoint_;
  StreamPeer peer_;
  std::size_t record_doubles_;
  std::vector<double> buffer_;
  std::size_t filled_ = 0;
  std::int64_t index_ = 0;
  bool have_time_ = false, ever_connected_ = false;
  double last_time_ = 0.0;
  Clock::time_point started_{}, lost_at_{}, last_data_{};
};

// ---- UDP: beamsense header + little-endian doubles ------------------------------------------------
class UdpSource final : public Source {
 public:
  UdpSource(const Endpoint& e, const SourceOptions& o, StreamStats& s)
      : Source(o, s), endpoint_(e), datagram_(udp_max_datagram + 1) {
    fd_ = bound_udp_socket(e, o.udp_receive_buffer);
    last_data_ = Clock::now();
  }
  ~UdpSource() override { close_fd(fd_); }
  std::string describe() const override { return "udp " + bound_name(fd_, endpoint_); }
  int wait_fd() const noexcept override { return fd_; }

  ReadStatus next(int timeout_ms) noexcept override {
    ssize_t n = ::recv(fd_, datagram_.data(), datagram_.size(), MSG_DONTWAIT);
    if (n < 0) {
      pollfd p{fd_, POLLIN, 0};
      if (timeout_ms <= 0 || ::poll(&p, 1, timeout_ms) <= 0) {  // timeout 0: recv has just said
        if (seconds_since(last_data_, Clock::now()) > (got_any_ ? options_.idle_timeout : options_.connect_timeout)) {
          stats_.timeouts.fetch_add(1, std::memory_order_relaxed);
          last_data_ = Clock::now();
          if (!options_.keep_running) {
            error_ = fmt::format("{}: no datagram for {} s", endpoint_.text,
                                 got_any_ ? options_.idle_timeout : options_.connect_timeout);
            return ReadStatus::failed;
          }
        }
        return ReadStatus::idle;
      }
      n = ::recv(fd_, datagram_.data(), datagram_.size(), MSG_DONTWAIT);
      if (n < 0) return ReadStatus::idle;
    }
    last_data_ = Clock::now();
    const auto size = static_cast<std::size_t>(n);
    UdpHeader h;
    if (!decode_header(datagram_.data(), size, h)) {
      stats_.bad_frames.fetch_add(1, std::memory_order_relaxed);
      return ReadStatus::dropped;
    }
    if (h.flags & udp_flag_end) {
      if (options_.keep_running) {
        got_any_ = false;  // the next sender may start again at sequence 0
        return ReadStatus::idle;
      }
      return ReadStatus::ended;
    }
    if (h.count != values_.size() || size != udp_header_size + 8 * static_cast<std::size_t>(h.count)) {
      stats_.bad_frames.fetch_add(1, std::memory_order_relaxed);  // short, oversized or wrong channel count
      return ReadStatus::dropped;
    }
    for (std::size_t i = 0; i < values_.size(); ++i) values_[i] = datagram_value(datagram_.data(), i);
    if (!plausible(values_.data(), checked(), options_.max_abs_value)) {
      stats_.bad_frames.fetch_add(1, std::memory_order_relaxed);  // its sequence number counts as missing
      return ReadStatus::dropped;
    }
    if (!std::isfinite(h.time)) {
      stats_.bad_frames.fetch_add(1, std::memory_order_relaxed);
      return ReadStatus::dropped;
    }
    // A sender that restarts without its end datagram (a crash), or a stray sequence number,
    // shows as a jump no reordering explains: resynchronise on it as a new sender, so that its
    // datagrams are not all dropped as late (or billions counted as drops).
    constexpr std::uint64_t kLateWindow = 1000, kGapWindow = std::uint64_t{1} << 20;
    const bool resync = got_any_ && (h.sequence + kLateWindow < last_sequence_ ||
                                     h.sequence > last_sequence_ + kGapWindow);
    if (got_any_ && !resync) {
      if (h.sequence == last_sequence_) {
        stats_.duplicates.fetch_add(1, std::memory_order_relaxed);
        return ReadStatus::dropped;
      }
      if (h.sequence < last_sequence_) {
        stats_.out_of_order.fetch_add(1, std::memory_order_relaxed);  // late: its slot has passed
        return ReadStatus::dropped;
      }
      stats_.drops.fetch_add(h.sequence - last_sequence_ - 1, std::memory_order_relaxed);
    } else if (ever_) {
      stats_.reconnects.fetch_add(1, std::memory_order_relaxed);
    }
    got_any_ = ever_ = true;
    last_sequence_ = h.sequence;
    received_ = last_data_;
    time_ = h.time;
    stats_.records.fetch_add(1, std::memory_order_relaxed);
    return ReadStatus::frame;
  }

 private:
  Endpoint endpoint_;
  std::vector<unsigned char> datagram_;
  int fd_ = -1;
  bool got_any_ = false, ever_ = false;
  std::uint64_t last_sequence_ = 0;
  Clock::time_point last_data_{};
};

// ---- replay: a strain CSV, paced or as fast as possible -----------------------------------------
class ReplaySource final : public Source {
 public:
  ReplaySource(const Endpoint& e, const SourceOptions& o, StreamStats& s, const std::vector<std::string>& channels)
      : Source(o, s), endpoint_(e), reader_(e.path, channels), row_(static_cast<Eigen::Index>(channels.size())) {
    if (static_cast<int>(channels.size()) != o.values)
      throw InputError(fmt::format("'{}': a replay input carries {} strain channels and no truth; the input "
                                   "was declared with {} values per record (drop truth=yes)",
                                   quoted_excerpt(e.text), channels.size(), o.values));
    start_ = Clock::now();
  }
  std::string describe() const override { return endpoint_.path; }
  const std::vector<std::string>& warnings() const { return reader_.warnings(); }

  ReadStatus next(int timeout_ms) noexcept override {
    if (endpoint_.rate > 0.0) {
      const auto due = start_ + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(static_cast<double>(index_) / endpoint_.rate));
      const auto now = Clock::now();
      if (now < due) {
        const auto limit = now + std::chrono::milliseconds(timeout_ms);
        std::this_thread::sleep_until(std::min(due, limit));
        if (Clock::now() < due) return ReadStatus::idle;
      }
    }
    try {
      double t = 0.0;
      if (!reader_.next(t, row_)) return ReadStatus::ended;
      ++index_;
      received_ = Clock::now();
      time_ = t;
      std::copy(row_.data(), row_.data() + row_.size(), values_.begin());
      stats_.records.fetch_add(1, std::memory_order_relaxed);
      return ReadStatus::frame;
    } catch (const std::exception& ex) {
      error_ = ex.what();
      input_error_ = true;
      return ReadStatus::failed;
    }
  }

 private:
  Endpoint endpoint_;
  StrainCsvReader reader_;
  Eigen::VectorXd row_;
  std::int64_t index_ = 0;
  Clock::time_point start_{};
};

}  // namespace

std::unique_ptr<Source> make_source(const Endpoint& e, const SourceOptions& o, StreamStats& s,
                                    const std::vector<std::string>& replay_channels) {
  switch (e.kind) {
    case Endpoint::Kind::mbdyn_tcp:
    case Endpoint::Kind::mbdyn_unix: return std::make_unique<MbdynSource>(e, o, s);
    case Endpoint::Kind::udp: return std::make_unique<UdpSource>(e, o, s);
    case Endpoint::Kind::replay: return std::make_unique<ReplaySource>(e, o, s, replay_channels);
  }
  throw InputError(fmt::format("'{}': not an input", quoted_excerpt(e.text)));
}

}  // namespace beamsense::stream
