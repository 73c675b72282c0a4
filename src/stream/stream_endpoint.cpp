// Stream layer: URIs, the UDP datagram codec and the latency histogram (the sockets: transport.cpp).
#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <algorithm>
#include <cstring>
#include <string>

#include <fmt/core.h>

#include "beamsense/io/text.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/stream/stream.hpp"
#include "beamsense/stream/transport.hpp"

namespace beamsense::stream {
namespace {

constexpr std::string_view kForms =
    "expected mbdyn://HOST:PORT[?listen][&time][&dt=S], mbdyn+unix://PATH[?listen][&time][&dt=S], "
    "udp://HOST:PORT or replay:FILE.csv[?rate=FRAMES_PER_S]";

[[noreturn]] void bad(std::string_view uri, std::string_view problem) {
  throw InputError(fmt::format("'{}': {}; {}", quoted_excerpt(uri), problem, kForms));
}

double positive_number(std::string_view uri, std::string_view key, std::string_view text) {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(value) || value <= 0.0)
    bad(uri, fmt::format("{}='{}' is not a positive number", quoted_excerpt(key), quoted_excerpt(text)));
  return value;
}

void parse_host_port(std::string_view uri, std::string_view rest, Endpoint& e) {
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos || colon == 0) bad(uri, "no HOST:PORT");
  e.host = std::string(rest.substr(0, colon));
  const std::string_view port = rest.substr(colon + 1);
  int value = -1;
  const auto [ptr, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc() || ptr != port.data() + port.size() || value < 0 || value > 65535)
    bad(uri, fmt::format("port '{}' is not an integer in [0, 65535]", quoted_excerpt(port)));
  e.port = value;
}

template <class T>
void put(unsigned char* out, T value) noexcept {
  if constexpr (std::endian::native == std::endian::big) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T); ++i) out[i] = b[sizeof(T) - 1 - i];
  } else {
    std::memcpy(out, &value, sizeof(T));
  }
}

template <class T>
T get(const unsigned char* in) noexcept {
  T value;
  if constexpr (std::endian::native == std::endian::big) {
    unsigned char b[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = in[sizeof(T) - 1 - i];
    std::memcpy(&value, b, sizeof(T));
  } else {
    std::memcpy(&value, in, sizeof(T));
  }
  return value;
}

constexpr unsigned char kMagic[4] = {'B', 'S', 'N', 'S'};

}  // namespace

Endpoint parse_endpoint(std::string_view uri) {
  Endpoint e;
  e.text = std::string(uri);
  std::string_view rest;
  auto strip = [&](std::string_view prefix) {
    if (uri.substr(0, prefix.size()) != prefix) return false;
    rest = uri.substr(prefix.size());
    return true;
  };
  if (strip("mbdyn+unix://")) e.kind = Endpoint::Kind::mbdyn_unix;
  else if (strip("mbdyn://")) e.kind = Endpoint::Kind::mbdyn_tcp;
  else if (strip("udp://")) e.kind = Endpoint::Kind::udp;
  else if (strip("replay:")) e.kind = Endpoint::Kind::replay;
  else bad(uri, "unknown scheme");

  std::string_view query;
  if (const std::size_t q = rest.find('?'); q != std::string_view::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  switch (e.kind) {
    case Endpoint::Kind::mbdyn_tcp:
    case Endpoint::Kind::udp: parse_host_port(uri, rest, e); break;
    case Endpoint::Kind::mbdyn_unix:
      if (rest.empty()) bad(uri, "no socket path");
      if (rest.size() >= sizeof(sockaddr_un::sun_path))
        bad(uri, fmt::format("socket path longer than {} bytes", sizeof(sockaddr_un::sun_path) - 1));
      e.path = std::string(rest);
      break;
    case Endpoint::Kind::replay:
      if (rest.empty()) bad(uri, "no CSV file");
      e.path = std::string(rest);
      break;
  }
  const bool is_mbdyn = e.kind == Endpoint::Kind::mbdyn_tcp || e.kind == Endpoint::Kind::mbdyn_unix;
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const std::size_t eq = item.find('=');
    const std::string_view key = item.substr(0, eq);
    const std::string_view value = eq == std::string_view::npos ? std::string_view{} : item.substr(eq + 1);
    if (is_mbdyn && key == "listen" && eq == std::string_view::npos) e.listen = true;
    else if (is_mbdyn && key == "time" && eq == std::string_view::npos) e.with_time = true;
    else if (is_mbdyn && key == "dt") e.dt = positive_number(uri, key, value);
    else if (e.kind == Endpoint::Kind::replay && key == "rate") e.rate = positive_number(uri, key, value);
    else bad(uri, fmt::format("unknown or misplaced option '{}'", quoted_excerpt(item)));
  }
  if (e.port == 0 && !e.listen && e.kind == Endpoint::Kind::mbdyn_tcp)
    bad(uri, "port 0 (ephemeral) only makes sense with ?listen");
  return e;
}

// ---- UDP codec ---------------------------------------------------------------------------

std::size_t encode_datagram(unsigned char* out, std::size_t capacity, const UdpHeader& h,
                            const double* values) noexcept {
  const std::size_t size = udp_header_size + 8 * static_cast<std::size_t>(h.count);
  if (size > capacity) return 0;
  std::memcpy(out, kMagic, 4);
  put<std::uint16_t>(out + 4, h.version);
  put<std::uint16_t>(out + 6, h.flags);
  put<std::uint64_t>(out + 8, h.sequence);
  put<double>(out + 16, h.time);
  put<std::uint32_t>(out + 24, h.count);
  put<std::uint32_t>(out + 28, 0);
  for (std::uint32_t i = 0; i < h.count; ++i) put<double>(out + udp_header_size + 8 * i, values[i]);
  return size;
}

bool decode_header(const unsigned char* data, std::size_t size, UdpHeader& h) noexcept {
  if (size < udp_header_size || std::memcmp(data, kMagic, 4) != 0) return false;
  h.version = get<std::uint16_t>(data + 4);
  if (h.version != udp_version) return false;
  h.flags = get<std::uint16_t>(data + 6);
  h.sequence = get<std::uint64_t>(data + 8);
  h.time = get<double>(data + 16);
  h.count = get<std::uint32_t>(data + 24);
  return true;
}

double datagram_value(const unsigned char* data, std::size_t i) noexcept {
  return get<double>(data + udp_header_size + 8 * i);
}

// ---- latency histogram ---------------------------------------------------------------------

void LatencyHistogram::record(std::int64_t ns) noexcept {
  if (ns < 0) ns = 0;
  const std::int64_t bin = ns / 1000;
  counts_[static_cast<std::size_t>(bin < bins ? bin : bins)].fetch_add(1, std::memory_order_relaxed);
  std::int64_t seen = max_ns_.load(std::memory_order_relaxed);
  while (ns > seen && !max_ns_.compare_exchange_weak(seen, ns, std::memory_order_relaxed)) {
  }
}

std::uint64_t LatencyHistogram::count() const noexcept {
  std::uint64_t n = 0;
  for (const auto& c : counts_) n += c.load(std::memory_order_relaxed);
  return n;
}

void LatencyHistogram::merge_into(std::vector<std::uint64_t>& counts) const {
  counts.resize(counts_.size(), 0);
  for (std::size_t i = 0; i < counts_.size(); ++i) counts[i] += counts_[i].load(std::memory_order_relaxed);
}

double LatencyHistogram::quantile_us(const std::vector<std::uint64_t>& counts, double q) {
  std::uint64_t total = 0;
  for (const std::uint64_t c : counts) total += c;
  if (total == 0) return 0.0;
  // The smallest bin whose cumulative count reaches ceil(q * total).
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    seen += counts[i];
    // The overflow bin has no upper edge: infinity (callers clamp to the exact maximum).
    if (seen >= target && seen > 0) return i + 1 == counts.size() ? HUGE_VAL : static_cast<double>(i + 1);
  }
  return static_cast<double>(counts.size());
}

double LatencyHistogram::quantile_us(double q) const noexcept {
  // Two passes over the atomics, no allocation.
  std::uint64_t total = 0;
  for (const auto& c : counts_) total += c.load(std::memory_order_relaxed);
  if (total == 0) return 0.0;
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    seen += counts_[i].load(std::memory_order_relaxed);
    if (seen >= target && seen > 0) return i == bins ? max_us() : std::min(static_cast<double>(i + 1), max_us());
  }
  return max_us();
}

double LatencyHistogram::max_us() const noexcept {
  return static_cast<double>(max_ns_.load(std::memory_order_relaxed)) / 1000.0;
}

// ---- sockets ----------------------------------------------------------------------------------

}  // namespace beamsense::stream
