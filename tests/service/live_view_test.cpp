// The live view's HTTP server: binding, the page, /stats, /events, errors, hostile clients,
// slow viewers, and that publish() neither allocates nor tears frames.
#include "beamsense/service/live_view.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "beamsense/core/error.hpp"

// Allocation counter per thread (the server thread allocates freely while it formats
// messages; only the publishing thread must not allocate).
namespace {
thread_local long t_allocations = 0;
}
void* operator new(std::size_t n) {
  ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace beamsense {
namespace {

using json = nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// ---- a minimal blocking HTTP client ----------------------------------------------
int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void send_all(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return;
    off += static_cast<std::size_t>(n);
  }
}

// Reads until EOF or the deadline.
std::string read_until_eof(int fd, std::chrono::milliseconds timeout = 3000ms) {
  std::string out;
  const auto deadline = Clock::now() + timeout;
  char buf[4096];
  while (Clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

std::string raw_request(int port, const std::string& request) {
  const int fd = connect_to(port);
  if (fd < 0) return {};
  send_all(fd, request);
  std::string r = read_until_eof(fd);
  ::close(fd);
  return r;
}

struct Response {
  int status = 0;
  std::string headers, body;
};

Response parse_response(const std::string& raw) {
  Response r;
  const std::size_t end = raw.find("\r\n\r\n");
  if (raw.rfind("HTTP/1.1 ", 0) != 0 || end == std::string::npos) return r;
  r.status = std::stoi(raw.substr(9, 3));
  r.headers = raw.substr(0, end);
  r.body = raw.substr(end + 4);
  return r;
}

Response get(int port, const std::string& path) {
  return parse_response(raw_request(port, "GET " + path + " HTTP/1.1\r\nHost: localhost\r\n\r\n"));
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- a Server-Sent Events reader -----------------------------------------------------
struct Event {
  std::string type = "message";
  std::string data;
};

class EventStream {
 public:
  explicit EventStream(int port, int rcvbuf = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    send_all(fd_, "GET /events HTTP/1.1\r\nHost: localhost\r\nAccept: text/event-stream\r\n\r\n");
  }
  ~EventStream() { ::close(fd_); }
  bool connected() const { return connected_; }
  const std::string& headers() const { return headers_; }
  bool eof() const { return eof_; }

  // Next event (comments skipped), or nothing by the deadline.
  std::optional<Event> next(std::chrono::milliseconds timeout = 3000ms) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (auto e = take()) return e;
      if (eof_) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, Clock::now() >= deadline ? 0 : 20) <= 0) {
        if (Clock::now() >= deadline) return std::nullopt;
        continue;
      }
      char buf[65536];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        eof_ = true;
        continue;
      }
      buffer_.append(buf, static_cast<std::size_t>(n));
    }
  }
  // Next default-type (frame) message as JSON.
  std::optional<json> next_frame(std::chrono::milliseconds timeout = 3000ms) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      const auto left = std::max(deadline - Clock::now(), Clock::duration::zero());
      auto e = next(std::chrono::duration_cast<std::chrono::milliseconds>(left));
      if (!e) return std::nullopt;
      if (e->type == "message") return json::parse(e->data);
    }
  }

 private:
  std::optional<Event> take() {
    if (headers_.empty()) {
      const std::size_t end = buffer_.find("\r\n\r\n");
      if (end == std::string::npos) return std::nullopt;
      headers_ = buffer_.substr(0, end);
      buffer_.erase(0, end + 4);
    }
    for (;;) {
      const std::size_t end = buffer_.find("\n\n");
      if (end == std::string::npos) return std::nullopt;
      const std::string block = buffer_.substr(0, end);
      buffer_.erase(0, end + 2);
      Event e;
      bool any = false;
      std::istringstream lines(block);
      for (std::string line; std::getline(lines, line);) {
        if (line.rfind("event: ", 0) == 0) e.type = line.substr(7);
        if (line.rfind("data: ", 0) == 0) {
          e.data += line.substr(6);
          any = true;
        }
      }
      if (any) return e;
    }
  }
  int fd_ = -1;
  bool connected_ = false, eof_ = false;
  std::string buffer_, headers_;
};

std::vector<LiveBlade> two_blades() {
  return {LiveBlade{"blade A", 2.0, {0.5, 1.0, 1.5, 2.0}, 3}, LiveBlade{"blade \"B\"", 1.0, {0.25, 1.0}, -1}};
}

LiveViewOptions ephemeral() { return LiveViewOptions{"127.0.0.1", 0}; }

// ---- tests -------------------------------------------------------------------------
TEST(LiveView, BindsAnEphemeralPortAndServesTheEmbeddedPage) {
  LiveView view(ephemeral(), two_blades());
  ASSERT_GT(view.port(), 0);
  const Response page = get(view.port(), "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.headers.find("Content-Type: text/html"), std::string::npos);
  // Byte for byte the file of the source tree (the library embeds it at build time).
  EXPECT_EQ(page.body, read_file(std::string(BEAMSENSE_SOURCE_DIR) + "/web/index.html"));
  const Response js = get(view.port(), "/live.js?v=1");
  EXPECT_EQ(js.status, 200);
  EXPECT_NE(js.headers.find("Content-Type: text/javascript"), std::string::npos);
  EXPECT_EQ(js.body, read_file(std::string(BEAMSENSE_SOURCE_DIR) + "/web/live.js"));
  EXPECT_EQ(get(view.port(), "/live.css").status, 200);
  // HEAD: same headers, no body.
  const Response head = parse_response(raw_request(view.port(), "HEAD / HTTP/1.1\r\n\r\n"));
  EXPECT_EQ(head.status, 200);
  EXPECT_TRUE(head.body.empty());
  EXPECT_NE(head.headers.find("Content-Length: " + std::to_string(page.body.size())), std::string::npos);
}

TEST(LiveView, BindFailureNamesHostAndPort) {
  LiveView first(ephemeral(), two_blades());
  const std::string where = "127.0.0.1:" + std::to_string(first.port());
  try {
    LiveView second(LiveViewOptions{"127.0.0.1", first.port()}, two_blades());
    FAIL() << "a second server bound the same port";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("in use"), std::string::npos) << e.what();
  }
  try {
    LiveView bad(LiveViewOptions{"no-such-host.invalid", 0}, two_blades());
    FAIL() << "bound an unresolvable host";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-host.invalid:0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LiveView(LiveViewOptions{"127.0.0.1", 70000}, two_blades()), InputError);
  EXPECT_THROW(LiveView(ephemeral(), {}), InputError);
  EXPECT_THROW(LiveView(ephemeral(), {LiveBlade{"empty", 1.0, {}, -1}}), InputError);
  EXPECT_THROW(LiveView(ephemeral(), {LiveBlade{"x", 1.0, {1.0}, 2}}), InputError);
}

TEST(LiveView, StatsReturnsTheCallbacksJson) {
  LiveView view(ephemeral(), two_blades());
  Response r = get(view.port(), "/stats");
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.headers.find("Content-Type: application/json"), std::string::npos);
  EXPECT_EQ(json::parse(r.body), json::object());  // no callback yet

  std::atomic<int> calls{0};
  view.set_stats([&calls] {
    ++calls;
    return std::string(R"({"frames":12,"drops":3,"latency_us":{"p99":42.5}})");
  });
  r = get(view.port(), "/stats");
  EXPECT_EQ(r.status, 200);
  const json stats = json::parse(r.body);
  EXPECT_EQ(stats["drops"], 3);
  EXPECT_DOUBLE_EQ(stats["latency_us"]["p99"].get<double>(), 42.5);
  EXPECT_EQ(calls.load(), 1);

  view.set_stats([]() -> std::string { throw std::runtime_error("stats \"broken\""); });
  r = get(view.port(), "/stats");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(json::parse(r.body)["error"], "stats \"broken\"");
}

TEST(LiveView, EventsCarryTheMetaThenEveryBladesLatestFrame) {
  LiveView view(ephemeral(), two_blades());
  EventStream stream(view.port());
  ASSERT_TRUE(stream.connected());
  auto meta = stream.next();
  ASSERT_TRUE(meta);
  EXPECT_NE(stream.headers().find("Content-Type: text/event-stream"), std::string::npos);
  EXPECT_EQ(meta->type, "meta");
  const json m = json::parse(meta->data);
  ASSERT_EQ(m["blades"].size(), 2u);
  EXPECT_EQ(m["blades"][0]["name"], "blade A");
  EXPECT_EQ(m["blades"][1]["name"], "blade \"B\"");
  EXPECT_EQ(m["blades"][0]["points"], json::array({0.5, 1.0, 1.5, 2.0}));
  EXPECT_EQ(m["blades"][0]["stations"], 3);
  EXPECT_EQ(m["blades"][1]["stations"], 1);  // -1: every point before the length (1.0 m)
  EXPECT_DOUBLE_EQ(m["blades"][0]["length"].get<double>(), 2.0);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double v[] = {1e-3, 2.5e-3, 0.1 + 0.2, -7.0}, w[] = {0, -1e-300, 3, 4}, phi[] = {0.01, nan, 0.03, 0.04};
  const double tv[] = {1, 2, 3, 4}, tw[] = {5, 6, 7, 8}, tphi[] = {9, 10, 11, 12};
  view.publish(0, 1.25, v, w, phi, tv, tw, tphi);
  const double v1[] = {-1, 1}, w1[] = {-2, 2}, phi1[] = {-3, 3};
  view.publish(1, 0.5, v1, w1, phi1, nullptr, nullptr, nullptr);

  json frame[2];
  for (int k = 0; k < 2; ++k) {
    auto f = stream.next_frame();
    ASSERT_TRUE(f) << "no frame " << k;
    frame[(*f)["blade"].get<int>()] = *f;
  }
  const json& a = frame[0];
  EXPECT_EQ(a["seq"], 1);
  EXPECT_EQ(a["t"].get<double>(), 1.25);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a["v"][i].get<double>(), v[i]) << i;  // shortest round-trip: exact
    EXPECT_EQ(a["w"][i].get<double>(), w[i]) << i;
    EXPECT_EQ(a["truth"]["v"][i].get<double>(), tv[i]);
    EXPECT_EQ(a["truth"]["w"][i].get<double>(), tw[i]);
    EXPECT_EQ(a["truth"]["phi"][i].get<double>(), tphi[i]);
  }
  EXPECT_TRUE(a["phi"][1].is_null());  // NaN (a flagged frame) is JSON null
  EXPECT_EQ(a["phi"][2].get<double>(), 0.03);
  const json& b = frame[1];
  EXPECT_EQ(b["v"], json::array({-1.0, 1.0}));
  EXPECT_EQ(b["phi"], json::array({-3.0, 3.0}));
  EXPECT_FALSE(b.contains("truth"));

  // No new publish: nothing more is sent (only the latest frame per blade is sampled).
  EXPECT_FALSE(stream.next_frame(300ms));
  // A viewer that joins later gets the latest frame of each blade at once.
  EventStream late(view.port());
  ASSERT_TRUE(late.next());  // meta
  auto f = late.next_frame(1000ms);
  ASSERT_TRUE(f);
  EXPECT_EQ((*f)["seq"], 1);
}

TEST(LiveView, SamplesOnlyTheLatestFrameAtAboutThirtyHertz) {
  LiveView view(ephemeral(), two_blades());
  EventStream stream(view.port());
  ASSERT_TRUE(stream.next());  // meta
  const auto start = Clock::now();
  std::vector<json> frames;
  double v[4] = {0, 0, 0, 0};
  int published = 0;
  while (Clock::now() - start < 1000ms) {  // ~10 kHz publisher
    v[0] = published;
    view.publish(0, published * 1e-4, v, v, v, nullptr, nullptr, nullptr);
    ++published;
    std::this_thread::sleep_for(100us);
  }
  while (auto f = stream.next_frame(200ms)) frames.push_back(*f);
  ASSERT_GE(frames.size(), 8u);   // ~30 expected; fewer on a loaded machine or under a sanitizer
  EXPECT_LE(frames.size(), 45u);  // never more than the sampling rate, whatever the publish rate
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_GT(frames[i]["seq"].get<long>(), frames[i - 1]["seq"].get<long>());
    // each message is one consistent frame: v[0] was set to seq - 1
    EXPECT_EQ(frames[i]["v"][0].get<double>(), frames[i]["seq"].get<double>() - 1);
  }
  EXPECT_EQ(frames.back()["seq"].get<long>(), published);
  EXPECT_EQ(view.counters().published, static_cast<std::uint64_t>(published));
}

TEST(LiveView, UnknownPathsAndMethodsAreRefused) {
  LiveView view(ephemeral(), two_blades());
  EXPECT_EQ(get(view.port(), "/nope").status, 404);
  EXPECT_EQ(get(view.port(), "/../etc/passwd").status, 404);
  EXPECT_EQ(get(view.port(), "/events/x").status, 404);
  const Response post = parse_response(raw_request(view.port(), "POST /stats HTTP/1.1\r\nContent-Length: 0\r\n\r\n"));
  EXPECT_EQ(post.status, 405);
  EXPECT_NE(post.headers.find("Allow: GET, HEAD"), std::string::npos);
  EXPECT_EQ(parse_response(raw_request(view.port(), "GET / HTTP/2.0\r\n\r\n")).status, 505);
}

// Found by fuzz/fuzz_http.cpp: a request target that is not a path ("?x", "#f", "*",
// "index.html") was accepted as a request with an empty or relative path (a 404 or, for the
// empty path, whatever an empty lookup gave); it is a bad request line. Fails on the old code
// (404 instead of 400).
TEST(LiveView, ARequestTargetThatIsNotAPathIsABadRequest) {
  LiveView view(ephemeral(), two_blades());
  for (const char* target : {"?jx=s.e1#f", "#f", "*", "index.html", "http:x"})
    EXPECT_EQ(parse_response(raw_request(view.port(), std::string("HEAD ") + target + " HTTP/1.0\r\n\r\n")).status,
              400)
        << target;
  EXPECT_EQ(parse_response(raw_request(view.port(), "GET http://host HTTP/1.1\r\n\r\n")).status, 200);
  EXPECT_EQ(parse_response(raw_request(view.port(), "GET /?x=1 HTTP/1.1\r\n\r\n")).status, 200);
}

TEST(LiveView, GarbageAndHostileClientsDoNotStopTheServer) {
  LiveView view(ephemeral(), two_blades());
  view.set_stats([] { return std::string("{\"ok\":true}"); });
  const char tls_hello[] = "\x16\x03\x01\x02\x00garbage\r\n\r\n";  // contains a NUL byte
  EXPECT_EQ(parse_response(raw_request(view.port(), std::string(tls_hello, sizeof tls_hello - 1))).status, 400);
  EXPECT_EQ(parse_response(raw_request(view.port(), "GET\r\n\r\n")).status, 400);
  EXPECT_EQ(parse_response(raw_request(view.port(), "GET  / HTTP/1.1\r\n\r\n")).status, 400);
  std::string binary(3000, '\0');
  for (std::size_t i = 0; i < binary.size(); ++i) binary[i] = static_cast<char>((i * 7919) % 251);
  EXPECT_EQ(parse_response(raw_request(view.port(), binary + "\n\n")).status, 400);
  // An endless header: refused once it passes the bound.
  EXPECT_EQ(parse_response(raw_request(view.port(), "GET / HTTP/1.1\r\nX: " + std::string(20000, 'a'))).status, 431);
  // Half a request, then the peer goes away; a peer that connects and never sends.
  {
    const int fd = connect_to(view.port());
    send_all(fd, "GET /sta");
    ::close(fd);
  }
  const int silent = connect_to(view.port());
  ASSERT_GE(silent, 0);
  // A reset mid-response.
  {
    const int fd = connect_to(view.port());
    linger l{1, 0};
    setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
    send_all(fd, "GET /live.js HTTP/1.1\r\n\r\n");
    ::close(fd);  // RST
  }
  // Everyone else is still served while the silent peer holds its connection.
  const Response r = get(view.port(), "/stats");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(json::parse(r.body)["ok"], true);
  EXPECT_GE(view.counters().bad_requests, 5u);
  ::close(silent);
}

TEST(LiveView, SeveralViewersAllReceiveFrames) {
  LiveView view(ephemeral(), two_blades());
  std::vector<std::unique_ptr<EventStream>> viewers;
  for (int i = 0; i < 5; ++i) viewers.push_back(std::make_unique<EventStream>(view.port()));
  for (auto& s : viewers) ASSERT_TRUE(s->next());  // meta
  const double v[] = {1, 2, 3, 4};
  view.publish(0, 0.0, v, v, v, nullptr, nullptr, nullptr);
  for (auto& s : viewers) {
    auto f = s->next_frame();
    ASSERT_TRUE(f);
    EXPECT_EQ((*f)["v"][2].get<double>(), 3.0);
  }
  EXPECT_EQ(view.counters().sse_clients, 5);
}

TEST(LiveView, ASlowViewerGetsMessagesDroppedAndNeverHoldsUpPublish) {
  // Big frames (4000 points) and a viewer that never reads: its kernel buffers and then
  // the server's bounded buffer fill; messages are dropped for it; another viewer and the
  // publisher carry on.
  std::vector<double> points(4000);
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = 0.001 * static_cast<double>(i + 1);
  LiveView view(ephemeral(), {LiveBlade{"big", 4.0, points, -1}});
  EventStream stuck(view.port(), 4096);
  EventStream reader(view.port());
  ASSERT_TRUE(reader.next());
  std::vector<double> v(points.size(), 0.123456789012345);
  const auto start = Clock::now();
  int published = 0, received = 0;
  double worst_publish_us = 0;
  while (Clock::now() - start < 2500ms) {
    const auto t0 = Clock::now();
    view.publish(0, published * 1e-3, v.data(), v.data(), v.data(), v.data(), v.data(), v.data());
    worst_publish_us =
        std::max(worst_publish_us, std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    ++published;
    while (auto e = reader.next(0ms)) received += e->type == "message";  // not parsed: keep up
    std::this_thread::sleep_for(1ms);
  }
  const LiveViewCounters c = view.counters();
  EXPECT_GT(c.sse_dropped, 0u);
  EXPECT_EQ(c.published, static_cast<std::uint64_t>(published));
  EXPECT_GE(received, 5) << "sent " << c.sse_sent << " dropped " << c.sse_dropped << " sampled " << c.sampled;
  // Generous: copying 24000 doubles; anything like a blocking send would take ~seconds.
  EXPECT_LT(worst_publish_us, 50000.0);
}

TEST(LiveView, ARotorGetsItsMetaAndRotorEventsWithoutAllocating) {
  LiveView view(ephemeral(), two_blades(), LiveRotor{2, 0.25, 2.0});
  EventStream stream(view.port());
  auto meta = stream.next();
  ASSERT_TRUE(meta);
  const json m = json::parse(meta->data);
  ASSERT_TRUE(m.contains("rotor"));
  EXPECT_EQ(m["rotor"]["blades"], 2);
  EXPECT_EQ(m["rotor"]["hub_radius"].get<double>(), 0.25);
  EXPECT_EQ(m["rotor"]["blade_length"].get<double>(), 2.0);
  const double tips[] = {0.125, -0.0625};
  const long before = t_allocations;
  for (int i = 0; i < 5000; ++i) view.publish_rotor(i * 1e-4, 0.1 * i, tips, 0.01, std::nan(""), -0.02);
  EXPECT_EQ(t_allocations - before, 0);
  // The sampler may have caught the loop half way: read rotor events until the latest.
  json r;
  for (int i = 0; i < 20 && !(r.contains("seq") && r["seq"] == 5000); ++i) {
    const std::optional<Event> e = stream.next();
    ASSERT_TRUE(e) << "no rotor event with seq 5000";
    if (e->type == "rotor") r = json::parse(e->data);
  }
  ASSERT_EQ(r["seq"], 5000);  // the latest
  EXPECT_EQ(r["azimuth"].get<double>(), 0.1 * 4999);
  EXPECT_EQ(r["tip_w"], json::array({0.125, -0.0625}));
  EXPECT_EQ(r["coning"].get<double>(), 0.01);
  EXPECT_TRUE(r["longitudinal"].is_null());  // NaN (two blades have no tilt) is null
  EXPECT_EQ(r["lateral"].get<double>(), -0.02);
  // A live view without a rotor ignores rotor frames; a rotor of more blades than given is refused.
  LiveView plain(ephemeral(), two_blades());
  plain.publish_rotor(0, 0, tips, 0, 0, 0);
  EXPECT_EQ(plain.counters().rejected, 1u);
  EXPECT_THROW(LiveView(ephemeral(), two_blades(), LiveRotor{3, 0, 1}), InputError);
}

TEST(LiveView, PublishAllocatesNothing) {
  LiveView view(ephemeral(), two_blades());
  EventStream stream(view.port());
  ASSERT_TRUE(stream.next());
  const double v[] = {1, 2, 3, 4}, w[] = {5, 6, 7, 8}, phi[] = {9, 10, 11, 12};
  const long before = t_allocations;
  for (int i = 0; i < 20000; ++i) {
    view.publish(i % 2, i * 1e-4, v, w, phi, i % 3 ? v : nullptr, w, phi);
    view.publish(7, 0.0, v, w, phi, nullptr, nullptr, nullptr);  // out of range: counted
  }
  EXPECT_EQ(t_allocations - before, 0);
  EXPECT_EQ(view.counters().rejected, 20000u);
  EXPECT_TRUE(stream.next_frame());  // and the frames did go out
}

TEST(LiveView, FramesAreNeverTornUnderConcurrentPublishers) {
  // Every frame publishes the same value k everywhere; a message mixing two frames would
  // show two different values. Two threads publish the same blade at ~100 kHz each, 10
  // times the real rate (one of a pair may be dropped as contended, never half-written).
  LiveView view(ephemeral(), {LiveBlade{"b", 1.0, std::vector<double>(64, 0.5), -1}});
  EventStream stream(view.port());
  ASSERT_TRUE(stream.next());
  std::atomic<bool> stop{false};
  auto writer = [&](double sign) {
    std::vector<double> x(64);
    for (long k = 1; !stop.load(); ++k) {
      std::fill(x.begin(), x.end(), sign * static_cast<double>(k));
      view.publish(0, static_cast<double>(k), x.data(), x.data(), x.data(), x.data(), x.data(), x.data());
      // Sleep rather than spin: two spinning writers took both cores of the test machine from
      // the server and the reader (1 frame in 1.5 s under ASan); the publishers still collide.
      std::this_thread::sleep_for(5us);
    }
  };
  std::thread a(writer, 1.0), b(writer, -1.0);
  int checked = 0;
  const auto start = Clock::now();
  while (Clock::now() - start < 1500ms) {
    auto f = stream.next_frame(500ms);
    if (!f) continue;  // a late frame on a loaded machine is not a torn one
    const double k = (*f)["v"][0].get<double>();
    for (const char* key : {"v", "w", "phi"}) {
      for (const auto& x : (*f)[key]) ASSERT_EQ(x.get<double>(), k);
      for (const auto& x : (*f)["truth"][key]) ASSERT_EQ(x.get<double>(), k);
    }
    EXPECT_EQ((*f)["t"].get<double>(), std::abs(k));
    ++checked;
  }
  stop = true;
  a.join();
  b.join();
  EXPECT_GE(checked, 10);  // ~45 expected; fewer on a loaded machine or under a sanitizer
}

TEST(LiveView, DestructionClosesTheStreams) {
  auto view = std::make_unique<LiveView>(ephemeral(), two_blades());
  EventStream stream(view->port());
  ASSERT_TRUE(stream.next());
  view.reset();
  EXPECT_FALSE(stream.next(2000ms));
  EXPECT_TRUE(stream.eof());
}

}  // namespace
}  // namespace beamsense
