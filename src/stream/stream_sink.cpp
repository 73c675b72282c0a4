// Stream layer: the sinks (MBDyn-compatible output stream, UDP output, crash-safe shape log).
#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <cstdio>
#include <cstring>
#include <string_view>

#include <fmt/core.h>

#include "beamsense/io/text.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/stream/stream.hpp"
#include "beamsense/stream/transport.hpp"

namespace beamsense::stream {
namespace {


/// Fills `out` with [time,] v[P], w[P], phi[P], or [time,] record[...] for a record frame.
/// `capacity` (the record size, time excluded) bounds what is copied.
std::size_t pack(const OutFrame& f, bool with_time, double* out, std::size_t capacity) noexcept {
  std::size_t k = 0;
  if (with_time) out[k++] = f.time;
  if (f.record) {
    const std::size_t n = std::min(capacity, static_cast<std::size_t>(std::max(f.record_values, 0)));
    std::copy(f.record, f.record + n, out + k);
    std::fill(out + k + n, out + k + capacity, 0.0);
    return k + capacity;
  }
  for (const double* a : {f.v, f.w, f.phi})
    for (int i = 0; i < f.points; ++i) out[k++] = a[i];
  return k;
}

// ---- MBDyn-compatible stream (what an MBDyn `stream` file driver reads) -------------------------
class MbdynSink final : public Sink {
 public:
  MbdynSink(const Endpoint& e, int values, StreamStats& s)
      : peer_(e), stats_(s), values_(static_cast<std::size_t>(values)),
        record_(static_cast<std::size_t>(values + (e.with_time ? 1 : 0))) {}
  ~MbdynSink() override { close(); }

  void write(const OutFrame& f) noexcept override {
    if (closed_) return;
    if (!peer_.connected()) tick(Clock::now());
    if (!peer_.connected()) {
      stats_.output_skipped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const std::size_t n = pack(f, peer_.endpoint().with_time, record_.data(), values_);
    if (!send_all(peer_.fd(), record_.data(), n * sizeof(double))) {
      stats_.output_errors.fetch_add(1, std::memory_order_relaxed);
      peer_.drop(std::chrono::milliseconds(100));  // a broken peer: reconnect / accept again with back-off
    }
  }

  void tick(Clock::time_point) noexcept override {
    if (closed_ || peer_.connected()) return;
    if (peer_.establish(0, 20)) set_send_timeout(peer_.fd(), 100);
  }

  void close() noexcept override {
    if (closed_) return;
    closed_ = true;
    peer_.close();
  }

 private:
  StreamPeer peer_;
  StreamStats& stats_;
  std::size_t values_;
  std::vector<double> record_;
  bool closed_ = false;
};

// ---- UDP output --------------------------------------------------------------------------------
class UdpSink final : public Sink {
 public:
  UdpSink(const Endpoint& e, int values, StreamStats& s)
      : stats_(s), values_(static_cast<std::size_t>(values)), sender_(e, values_.size()) {}
  ~UdpSink() override { close(); }

  void write(const OutFrame& f) noexcept override {
    if (closed_) return;
    pack(f, false, values_.data(), values_.size());
    // ECONNREFUSED (nobody listening yet) is not an error worth more than a count.
    if (!sender_.send(f.time, values_.data())) stats_.output_skipped.fetch_add(1, std::memory_order_relaxed);
  }

  void close() noexcept override {
    if (closed_) return;
    closed_ = true;
    sender_.finish();
  }

 private:
  StreamStats& stats_;
  std::vector<double> values_;
  UdpSender sender_;
  bool closed_ = false;
};

// ---- the shape-CSV log -------------------------------------------------------------------------
// The blade thread formats rows into `front_`; at the flush deadline (or size) it hands the
// buffer to a writer thread by swapping it with the empty `back_`, so that a write(2) that the
// kernel stalls (dirty-page throttling) never holds up a frame. Both buffers are reserved once;
// the blade thread only waits if the writer is still busy when `front_` is half full.
class LogSink final : public Sink {
 public:
  LogSink(const std::string& path, LogOptions o, StreamStats& s) : path_(path), options_(o), stats_(s) {
    for (int k = 1; k <= std::max(o.keep, 1); ++k) rotated_.push_back(fmt::format("{}.{}", path, k));
    if (!o.columns.empty()) {
      header_ = o.xi_column ? "time,xi" : "time";
      for (const std::string& c : o.columns) header_ += "," + c;
    } else {
      header_ = "time,xi,v,w,phi";
      if (o.with_u) header_ += ",u";
      if (o.with_truth) header_ += ",v_truth,w_truth,phi_truth";
      if (o.with_excluded) header_ += ",excluded";
    }
    header_ += '\n';
    capacity_ = std::max<std::size_t>(8u << 20, 4 * o.flush_bytes);
    // Reserved and touched once: a page first used when a disk stall lets front_ grow further
    // than ever before would be a page fault on the frame loop, and resident memory that
    // grows in steps during a run (the soak's VmRSS check, docs/realtime.md).
    for (std::string* buffer : {&front_, &back_}) {
      buffer->reserve(capacity_);
      buffer->resize(capacity_);
      buffer->clear();  // keeps the capacity
    }
    time_text_.reserve(64);  // the shortest round-trip form of a double is at most 24 characters
    struct stat st{};
    if (::stat(path.c_str(), &st) == 0 && st.st_size > 0) rotate_files(path_, rotated_);  // keep what exists
    open();
    if (fd_ < 0)
      throw InputError(fmt::format("{} '{}': cannot create the file: {}", o.option, quoted_excerpt(path), std::strerror(errno)));
    writer_ = std::thread([this] { write_loop(); });
  }
  ~LogSink() override { close(); }

  void write(const OutFrame& f) noexcept override {
    if (closed_) return;
    rows_per_frame_.store(f.points, std::memory_order_relaxed);
    const std::size_t before = front_.size();
    time_text_.clear();  // the frame's time, formatted once for its P rows (capacity reserved)
    append_number(time_text_, f.time);
    if (options_.columns.empty()) write_shape_rows(f);
    else write_columns(f);
    if (before == 0) oldest_ = Clock::now();
    if (front_.size() >= options_.flush_bytes) hand_over(front_.size() >= capacity_ / 2);
    else tick(Clock::now());
  }

  void tick(Clock::time_point now) noexcept override {
    if (!closed_ && !front_.empty() && std::chrono::duration<double>(now - oldest_).count() >= options_.flush_interval)
      hand_over(front_.size() >= capacity_ / 2);
  }

  void close() noexcept override {
    if (closed_) return;
    closed_ = true;
    hand_over(true);
    {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return back_.empty(); });
      stop_ = true;
    }
    work_.notify_one();
    writer_.join();
    ::fsync(fd_);
    close_fd(fd_);
  }

 private:
  /// A shape log's rows: time,xi,v,w,phi[,u][,truth...][,excluded] per point.
  void write_shape_rows(const OutFrame& f) noexcept {
    for (int i = 0; i < f.points; ++i) {
      front_ += time_text_;
      front_ += ',';
      append_number(front_, f.xi[i]);
      for (const double* a : {f.v, f.w, f.phi}) {
        front_ += ',';
        append_number(front_, a[i]);
      }
      if (options_.with_u) {
        front_ += ',';
        append_number(front_, f.u ? f.u[i] : 0.0);
      }
      if (options_.with_truth)
        for (const double* a : {f.truth_v, f.truth_w, f.truth_phi}) {
          front_ += ',';
          if (a) append_number(front_, a[i]);
        }
      if (options_.with_excluded) {
        front_ += ',';
        append_number(front_, f.excluded);
      }
      front_ += '\n';
    }
  }

  /// A columns log's rows: column c of row i is record[c * points + i] (missing values empty).
  void write_columns(const OutFrame& f) noexcept {
    const auto columns = static_cast<int>(options_.columns.size());
    for (int i = 0; i < f.points; ++i) {
      front_ += time_text_;
      if (options_.xi_column) {
        front_ += ',';
        if (f.xi) append_number(front_, f.xi[i]);
      }
      for (int c = 0; c < columns; ++c) {
        front_ += ',';
        const int at = c * f.points + i;
        if (f.record && at < f.record_values) append_number(front_, f.record[at]);
      }
      front_ += '\n';
    }
  }

  /// Gives front_ to the writer if it is idle; with `wait`, waits for it to become idle.
  void hand_over(bool wait) noexcept {
    if (front_.empty()) return;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!back_.empty()) {
        if (!wait) return;  // the writer is busy: keep buffering (capacity permitting)
        done_.wait(lock, [this] { return back_.empty(); });
      }
      front_.swap(back_);  // no allocation: both keep their reserved capacity
    }
    work_.notify_one();
  }

  void write_loop() noexcept {
    pthread_setname_np(pthread_self(), "bs-log");
    if (options_.writer_priority > 0) {  // best effort: serve reports a refused priority already
      sched_param param{};
      param.sched_priority = options_.writer_priority;
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    }
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      work_.wait(lock, [this] { return stop_ || !back_.empty(); });
      if (back_.empty() && stop_) return;
      lock.unlock();
      write_out(back_);  // whole rows only: a kill -9 never cuts a row
      lock.lock();
      back_.clear();
      done_.notify_all();
    }
  }

  /// Opens a fresh log file and writes its header. Never truncates a file with content: after
  /// a rotation whose rename failed, the old file stays and the open fails (counted).
  void open() noexcept {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0 && errno == EEXIST) {
      struct stat st{};
      if (::stat(path_.c_str(), &st) == 0 && st.st_size == 0) fd_ = ::open(path_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
      if (fd_ < 0) errno = EEXIST;
    }
    file_bytes_ = 0;
    if (fd_ >= 0) raw_write(header_.data(), header_.size());
  }

  /// Writes n bytes (whole frames). On an error (disk full, ...) the file is cut back to where
  /// this chunk began, so that it never holds a torn row; the chunk is lost and counted.
  bool raw_write(const char* p, std::size_t n) noexcept {
    const std::size_t start = file_bytes_;
    while (n > 0) {
      const ssize_t k = ::write(fd_, p, n);
      if (k < 0) {
        if (errno == EINTR) continue;
        stats_.output_errors.fetch_add(1, std::memory_order_relaxed);
        if (file_bytes_ != start && ::ftruncate(fd_, static_cast<off_t>(start)) == 0)
          ::lseek(fd_, static_cast<off_t>(start), SEEK_SET);
        file_bytes_ = start;
        return false;
      }
      p += k;
      n -= static_cast<std::size_t>(k);
      file_bytes_ += static_cast<std::size_t>(k);
    }
    return true;
  }

  /// Length of the longest run of whole frames at the start of `rows` that fits in `room`
  /// bytes; `rows` starts at a frame boundary (the blade hands over whole frames only).
  std::size_t whole_frames(std::string_view rows, std::size_t room) const noexcept {
    const int per_frame = std::max(1, rows_per_frame_.load(std::memory_order_relaxed));
    std::size_t fit = 0;
    int rows_seen = 0;
    for (std::size_t i = 0; i < rows.size() && i < room; ++i)
      if (rows[i] == '\n' && ++rows_seen % per_frame == 0) fit = i + 1;
    return fit;
  }

  /// Writes whole frames, rotating before a frame would take the file beyond max_mb, so that
  /// every part is a complete shape CSV of whole frames. A log whose file could not be opened
  /// (after a failed rotation) retries at each hand-over.
  void write_out(const std::string& rows) noexcept {
    if (fd_ < 0) {
      open();
      if (fd_ < 0) {
        stats_.output_errors.fetch_add(1, std::memory_order_relaxed);
        return;
      }
    }
    const auto limit = static_cast<std::size_t>(options_.max_mb * 1024.0 * 1024.0);
    const char* p = rows.data();
    std::size_t n = rows.size();
    while (n > 0 && fd_ >= 0) {
      std::size_t take = n;
      if (limit > 0 && file_bytes_ + n > limit) {
        const std::size_t room = limit > file_bytes_ ? limit - file_bytes_ : 0;
        take = whole_frames(std::string_view(p, n), room);
        // A fresh file takes at least one frame, however large.
        if (take == 0 && file_bytes_ <= header_.size()) take = whole_frames(std::string_view(p, n), n);
        if (take == 0 && file_bytes_ <= header_.size()) take = n;  // no frame end at all: a bug, keep the bytes
      }
      raw_write(p, take);
      p += take;
      n -= take;
      if (n > 0) {
        close_fd(fd_);
        rotate_files(path_, rotated_);
        open();
        if (fd_ < 0) stats_.output_errors.fetch_add(1, std::memory_order_relaxed);
      }
    }
  }

  std::string path_;
  LogOptions options_;
  StreamStats& stats_;
  std::vector<std::string> rotated_;
  std::string header_, front_, back_;
  std::string time_text_;  // one frame's formatted time (reserved: no allocation per frame)
  std::size_t capacity_ = 0;
  std::atomic<int> rows_per_frame_{1};  // set by the blade thread, read by the writer
  int fd_ = -1;
  std::size_t file_bytes_ = 0;  // writer thread only (and construction)
  Clock::time_point oldest_{};
  bool closed_ = false, stop_ = false;
  std::mutex mutex_;
  std::condition_variable work_, done_;
  std::thread writer_;
};

}  // namespace

void rotate_files(const std::string& path, const std::vector<std::string>& rotated) noexcept {
  if (rotated.empty()) return;
  for (std::size_t k = rotated.size() - 1; k > 0; --k) std::rename(rotated[k - 1].c_str(), rotated[k].c_str());
  std::rename(path.c_str(), rotated[0].c_str());
}

std::unique_ptr<Sink> make_output(const Endpoint& e, int points, StreamStats& stats) {
  return make_record_output(e, 3 * points, stats);
}

std::unique_ptr<Sink> make_record_output(const Endpoint& e, int values, StreamStats& stats) {
  switch (e.kind) {
    case Endpoint::Kind::mbdyn_tcp:
    case Endpoint::Kind::mbdyn_unix: return std::make_unique<MbdynSink>(e, values, stats);
    case Endpoint::Kind::udp:
      if (e.port == 0) throw InputError(fmt::format("'{}': an output needs a port other than 0", quoted_excerpt(e.text)));
      return std::make_unique<UdpSink>(e, values, stats);
    case Endpoint::Kind::replay: break;
  }
  throw InputError(fmt::format("'{}': replay: is an input, not an output", quoted_excerpt(e.text)));
}

std::unique_ptr<Sink> make_log(const std::string& path, LogOptions options, StreamStats& stats) {
  return std::make_unique<LogSink>(path, options, stats);
}

}  // namespace beamsense::stream
