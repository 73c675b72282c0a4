// Stream layer: the transport (transport.hpp): sockets of endpoints, a peer connection with
// back-off, UDP datagrams with the end marker.
#include "beamsense/io/text.hpp"
#include "beamsense/stream/transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <thread>

#include <fmt/core.h>

#include "beamsense/core/error.hpp"

namespace beamsense::stream {
namespace {

sockaddr_in resolve_ipv4(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(e.port));
  if (inet_pton(AF_INET, e.host.c_str(), &a.sin_addr) == 1) return a;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* found = nullptr;
  if (const int rc = getaddrinfo(e.host.c_str(), nullptr, &hints, &found); rc != 0 || !found)
    throw InputError(fmt::format("'{}': cannot resolve host '{}': {}", quoted_excerpt(e.text), quoted_excerpt(e.host), gai_strerror(rc)));
  a.sin_addr = reinterpret_cast<sockaddr_in*>(found->ai_addr)->sin_addr;
  freeaddrinfo(found);
  return a;
}

/// resolve_ipv4, closing `fd` if it throws.
sockaddr_in resolve_or_close(int fd, const Endpoint& e) {
  try {
    return resolve_ipv4(e);
  } catch (...) {
    ::close(fd);
    throw;
  }
}

sockaddr_un unix_address(const Endpoint& e) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path, e.path.c_str(), e.path.size() + 1);
  return a;
}

}  // namespace

void close_fd(int& fd) noexcept {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

int listen_socket(const Endpoint& e) {
  const bool unix_socket = e.kind == Endpoint::Kind::mbdyn_unix;
  const int fd = ::socket(unix_socket ? AF_UNIX : AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw InputError(fmt::format("'{}': socket: {}", quoted_excerpt(e.text), std::strerror(errno)));
  int rc = 0;
  if (unix_socket) {
    // A stale socket file of an earlier run is removed; anything else at the path is not.
    struct stat st {};
    if (::lstat(e.path.c_str(), &st) == 0) {
      if (!S_ISSOCK(st.st_mode)) {
        ::close(fd);
        throw InputError(fmt::format("'{}': {} exists and is not a socket; expected a free path for the listening "
                                     "UNIX socket",
                                     quoted_excerpt(e.text), e.path));
      }
      // A socket that accepts a connection belongs to a running process: not ours to remove.
      const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
      const sockaddr_un pa = unix_address(e);
      const bool live = probe >= 0 && ::connect(probe, reinterpret_cast<const sockaddr*>(&pa), sizeof pa) == 0;
      if (probe >= 0) ::close(probe);
      if (live) {
        ::close(fd);
        throw InputError(fmt::format("'{}': another process is listening on {}; expected a free path for the "
                                     "listening UNIX socket",
                                     quoted_excerpt(e.text), e.path));
      }
      ::unlink(e.path.c_str());
    }
    const sockaddr_un a = unix_address(e);
    rc = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  } else {
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    const sockaddr_in a = resolve_or_close(fd, e);
    rc = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  }
  if (rc != 0 || ::listen(fd, 1) != 0) {
    const int err = errno;
    ::close(fd);
    throw InputError(fmt::format("'{}': cannot listen on {}: {}", quoted_excerpt(e.text),
                                 unix_socket ? e.path : fmt::format("{}:{}", e.host, e.port), std::strerror(err)));
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

namespace {

/// A UDP socket bound (bind) or addressed (connect) to the endpoint. @throws InputError
int udp_socket(const Endpoint& e, bool bind_it, int receive_buffer) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw InputError(fmt::format("'{}': socket: {}", quoted_excerpt(e.text), std::strerror(errno)));
  if (receive_buffer > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
  const sockaddr_in a = resolve_or_close(fd, e);
  const auto* address = reinterpret_cast<const sockaddr*>(&a);
  if ((bind_it ? ::bind(fd, address, sizeof a) : ::connect(fd, address, sizeof a)) != 0) {
    const int err = errno;
    ::close(fd);
    throw InputError(fmt::format("'{}': cannot {} {}:{}: {}", quoted_excerpt(e.text), bind_it ? "bind" : "address", e.host, e.port,
                                 std::strerror(err)));
  }
  return fd;
}

}  // namespace

int bound_udp_socket(const Endpoint& e, int receive_buffer) { return udp_socket(e, true, receive_buffer); }

int connected_udp_socket(const Endpoint& e) { return udp_socket(e, false, 0); }

int connect_stream(const Endpoint& e, int timeout_ms, std::string& error) noexcept {
  int fd = -1;  // closed on every failure path, the throwing resolve included
  try {
    const bool unix_socket = e.kind == Endpoint::Kind::mbdyn_unix;
    fd = ::socket(unix_socket ? AF_UNIX : AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) {
      error = std::strerror(errno);
      return -1;
    }
    int rc = 0;
    if (unix_socket) {
      const sockaddr_un a = unix_address(e);
      rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    } else {
      const sockaddr_in a = resolve_ipv4(e);
      rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    }
    if (rc != 0 && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, timeout_ms) == 1) {
        int so_error = 0;
        socklen_t len = sizeof so_error;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so_error, &len);
        rc = so_error == 0 ? 0 : -1;
        errno = so_error;
      } else {
        errno = ETIMEDOUT;
        rc = -1;
      }
    }
    if (rc != 0) {
      error = std::strerror(errno);
      ::close(fd);
      return -1;
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    if (!unix_socket) {
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, 1 /* TCP_NODELAY */, &one, sizeof one);
    }
    return fd;
  } catch (const std::exception& ex) {
    error = ex.what();
    close_fd(fd);
    return -1;
  }
}

int accept_peer(int listen_fd) noexcept {
  const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
  if (fd >= 0) {
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, 1 /* TCP_NODELAY */, &one, sizeof one);  // harmless error on UNIX
  }
  return fd;
}

std::string bound_name(int fd, const Endpoint& e) {
  if (e.kind == Endpoint::Kind::mbdyn_unix) return e.path;
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) return fmt::format("{}:{}", e.host, e.port);
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
  return fmt::format("{}:{}", text, ntohs(a.sin_port));
}

bool send_all(int fd, const void* data, std::size_t size) noexcept {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::send(fd, p, size, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

void set_send_timeout(int fd, int ms) noexcept {
  timeval tv{ms / 1000, (ms % 1000) * 1000};
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}


int listen_tcp(const std::string& host, int port, int backlog, const std::string& what) {
  // getaddrinfo accepts numeric IPv4/IPv6 addresses and host names.
  const std::string where = host.find(':') != std::string::npos ? fmt::format("[{}]:{}", host, port)
                                                                 : fmt::format("{}:{}", host, port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* list = nullptr;
  const std::string service = std::to_string(port);
  if (int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &list); rc != 0)
    throw InputError(fmt::format("{}: cannot bind {}: {}", what, where, ::gai_strerror(rc)));
  std::string last_error = "no address";
  int listen_fd = -1;
  for (addrinfo* a = list; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      last_error = std::strerror(errno);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0 && ::listen(fd, backlog) == 0) {
      listen_fd = fd;
      break;
    }
    last_error = std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(list);
  if (listen_fd < 0) throw InputError(fmt::format("{}: cannot bind {}: {}", what, where, last_error));
  return listen_fd;
}

int bound_port(int fd) noexcept {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return -1;
  return addr.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port)
                                    : ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
}

// ---- Backoff, StreamPeer --------------------------------------------------------------------------

void Backoff::failed(Clock::time_point now) {
  next_ = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(delay_));
  delay_ = std::min(delay_ * 2.0, max_);
}

StreamPeer::StreamPeer(const Endpoint& endpoint, Backoff backoff) : endpoint_(endpoint), backoff_(backoff) {
  if (endpoint_.listen) listen_fd_ = listen_socket(endpoint_);
}

bool StreamPeer::establish(int wait_ms, int connect_ms) noexcept {
  if (fd_ >= 0) return true;
  if (listen_fd_ >= 0) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, std::max(wait_ms, 0)) == 1) fd_ = accept_peer(listen_fd_);
  } else if (endpoint_.listen) {
    return false;  // closed
  } else {
    const Clock::time_point now = Clock::now();
    if (backoff_.due(now)) {
      fd_ = connect_stream(endpoint_, connect_ms, last_error_);
      if (fd_ < 0) backoff_.failed(Clock::now());
    } else if (wait_ms > 0) {
      std::this_thread::sleep_for(
          std::min(backoff_.next_attempt() - now, Clock::duration(std::chrono::milliseconds(wait_ms))));
    }
  }
  if (fd_ >= 0) backoff_.succeeded();
  return fd_ >= 0;
}

void StreamPeer::drop(Clock::duration retry_after) noexcept {
  close_fd(fd_);
  if (retry_after > Clock::duration::zero()) backoff_.hold_until(Clock::now() + retry_after);
}

void StreamPeer::close() noexcept {
  close_fd(fd_);
  if (listen_fd_ >= 0) {
    close_fd(listen_fd_);
    if (endpoint_.kind == Endpoint::Kind::mbdyn_unix) ::unlink(endpoint_.path.c_str());
  }
}

std::string StreamPeer::describe() const {
  if (listen_fd_ >= 0) return "listening on " + bound_name(listen_fd_, endpoint_);
  return endpoint_.kind == Endpoint::Kind::mbdyn_unix ? endpoint_.path
                                                      : fmt::format("{}:{}", endpoint_.host, endpoint_.port);
}

// ---- UdpSender ------------------------------------------------------------------------------------

UdpSender::UdpSender(const Endpoint& endpoint, std::size_t values)
    : values_(values), datagram_(udp_header_size + 8 * values) {
  if (datagram_.size() > udp_max_datagram)
    throw InputError(fmt::format("'{}': {} values do not fit in one UDP datagram (at most {})", endpoint.text, values,
                                 (udp_max_datagram - udp_header_size) / 8));
  fd_ = connected_udp_socket(endpoint);
}

bool UdpSender::send(double time, const double* values, bool dont_wait) noexcept {
  if (fd_ < 0) return false;
  UdpHeader h;
  h.sequence = sequence_++;
  h.time = time;
  h.count = static_cast<std::uint32_t>(values_);
  const std::size_t n = encode_datagram(datagram_.data(), datagram_.size(), h, values);
  const int flags = MSG_NOSIGNAL | (dont_wait ? MSG_DONTWAIT : 0);
  return ::send(fd_, datagram_.data(), n, flags) == static_cast<ssize_t>(n);
}

void UdpSender::finish(int copies, int gap_ms) noexcept {
  if (fd_ < 0) return;
  UdpHeader h;
  h.flags = udp_flag_end;
  h.sequence = sequence_;
  const std::size_t n = encode_datagram(datagram_.data(), datagram_.size(), h, nullptr);
  for (int i = 0; i < copies; ++i) {
    (void)::send(fd_, datagram_.data(), n, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (gap_ms > 0 && i + 1 < copies) std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms));
  }
  close_fd(fd_);
}

}  // namespace beamsense::stream
