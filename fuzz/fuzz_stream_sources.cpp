// libFuzzer harness: the stream sources' record handling (src/stream/stream_source.cpp), which
// has no pure function: the bytes go through real loopback sockets into the sources that
// `beamsense serve` uses. The first byte picks the source and what happens after the input:
//   bit 0 clear: UDP (udp://127.0.0.1:0, 3 values per record): the rest is datagrams, each a
//                little-endian u16 length then that many bytes;
//   bit 0 set:   MBDyn over a UNIX stream socket (mbdyn+unix://...?listen&time, 2 values +
//                time per record): the rest is the byte stream; bit 1 set: the peer closes the
//                connection after it (a record cut mid-way) and connects again.
// After each input the source is drained (next(0) until idle). Invariants on every frame: the
// time is finite and increasing (MBDyn, within a connection), each checked value is NaN/Inf or
// within max_abs_value; the counters add up. The sources never throw (noexcept) once built.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>
#include <netinet/in.h>
#include <arpa/inet.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "beamsense/stream/stream.hpp"
#include "fuzz_common.hpp"

namespace bs = beamsense::stream;

namespace {

constexpr double kLimit = 1.0;

struct Udp {
  bs::StreamStats stats;
  std::unique_ptr<bs::Source> source;
  int tx = -1;
  sockaddr_in to{};
  Udp() {
    bs::SourceOptions o;
    o.values = 3;
    o.keep_running = true;  // an end datagram does not end the input
    o.idle_timeout = o.connect_timeout = 1e9;
    o.max_abs_value = kLimit;
    o.udp_receive_buffer = 1 << 20;
    source = bs::make_source(bs::parse_endpoint("udp://127.0.0.1:0"), o, stats);
    const std::string d = source->describe();  // "udp 127.0.0.1:PORT"
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(std::atoi(d.c_str() + d.rfind(':') + 1)));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    tx = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (tx < 0 || to.sin_port == 0) std::abort();
  }
};

struct Mbdyn {
  bs::StreamStats stats;
  std::unique_ptr<bs::Source> source;
  std::string path;
  int tx = -1;
  double last_time = -INFINITY;
  bool connected_once = false;
  Mbdyn() {
    path = beamsense::fuzz::input_file(".sock").string();
    ::unlink(path.c_str());
    bs::SourceOptions o;
    o.values = 2;
    o.idle_timeout = o.connect_timeout = 1e9;
    o.max_abs_value = kLimit;
    source = bs::make_source(bs::parse_endpoint("mbdyn+unix://" + path + "?listen&time"), o, stats);
    connect();
  }
  void connect() {
    tx = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    if (tx < 0 || ::connect(tx, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) std::abort();
    // The source accepts in next(): the connection is already queued on the listening socket,
    // so the first call accepts it at once and returns idle. (Waiting for a second idle cost
    // 10 ms per reconnect: the harness ran at 300 inputs/s.) A new connection is a new run
    // (times start again); from the second one on, the source counts it.
    const auto reconnects = stats.reconnects.load();
    for (int i = 0; i < 100; ++i) {
      const bs::ReadStatus s = source->next(10);
      if (s == bs::ReadStatus::failed) std::abort();
      if (s == bs::ReadStatus::idle) break;
    }
    if (connected_once && stats.reconnects.load() != reconnects + 1) std::abort();  // not accepted
    connected_once = true;
    last_time = -INFINITY;
  }
};

void check_values(const bs::Source& s, int n) {
  for (int i = 0; i < n; ++i) {
    const double v = s.values()[i];
    if (std::isfinite(v) && std::fabs(v) > kLimit) std::abort();  // an implausible value got through
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > 16384) return 0;
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  if ((mode & 1) == 0) {
    static Udp u;
    std::size_t i = 0;
    while (i + 2 <= size) {
      std::size_t n = data[i] | (std::size_t{data[i + 1]} << 8);
      i += 2;
      n = std::min(n, size - i);
      if (::sendto(u.tx, data + i, n, 0, reinterpret_cast<sockaddr*>(&u.to), sizeof u.to) < 0) std::abort();
      i += n;
    }
    for (int k = 0; k < 1000; ++k) {
      const bs::ReadStatus s = u.source->next(0);
      if (s == bs::ReadStatus::idle) break;
      if (s == bs::ReadStatus::failed || s == bs::ReadStatus::ended) std::abort();
      if (s == bs::ReadStatus::frame) {
        if (!std::isfinite(u.source->time())) std::abort();
        check_values(*u.source, 3);
      }
    }
    return 0;
  }
  static Mbdyn m;
  if (size > 0 && ::send(m.tx, data, size, MSG_NOSIGNAL) != static_cast<ssize_t>(size)) std::abort();
  const bool close_after = mode & 2;
  if (close_after) {
    ::close(m.tx);
    m.tx = -1;
  }
  bool ended = false;
  for (int k = 0; k < 10000 && !ended; ++k) {
    const bs::ReadStatus s = m.source->next(0);
    if (s == bs::ReadStatus::idle && !close_after) break;
    if (s == bs::ReadStatus::failed) std::abort();
    if (s == bs::ReadStatus::ended) ended = true;
    if (s == bs::ReadStatus::frame) {
      const double t = m.source->time();
      if (!std::isfinite(t) || !(t > m.last_time)) std::abort();
      m.last_time = t;
      check_values(*m.source, 2);
    }
  }
  if (close_after) {
    if (!ended) std::abort();  // the peer closed: the input ends
    m.connect();
  }
  const auto& st = m.stats;
  if (st.frames.load() > st.records.load()) std::abort();
  return 0;
}
