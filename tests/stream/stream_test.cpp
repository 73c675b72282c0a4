// Unit tests of the stream layer and of Blade (include/beamsense/stream.hpp, service.hpp):
// URIs, the UDP datagram format, the latency histogram, each source's handling of
// malformed / cut / duplicate / late records, the log (flush deadline, rotation), and the
// allocation-free per-frame path (counting operator new).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "beamsense/io/config.hpp"
#include "beamsense/simulate/simulate.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/service/service.hpp"
#include "beamsense/stream/stream.hpp"
#include "error_message.hpp"
#include "loopback.hpp"
#include "beamsense/stream/transport.hpp"  // the socket helpers (descriptor and path tests)

namespace {

namespace fs = std::filesystem;
using namespace beamsense;
using namespace beamsense::stream;
using beamsense::testing::error_message;

const std::string kExample = BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml";

struct TempDir {
  fs::path path;
  TempDir() {
    char name[] = "/tmp/beamsense-stream-XXXXXX";
    path = ::mkdtemp(name);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int free_udp_port() { return beamsense::test::free_port(SOCK_DGRAM); }

/// A UDP sender to 127.0.0.1:port (the test plays the DAQ).
struct UdpSender {
  int fd;
  std::vector<unsigned char> buffer = std::vector<unsigned char>(udp_max_datagram);
  explicit UdpSender(int port) {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    const sockaddr_in a = beamsense::test::loopback(port);
    ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  }
  ~UdpSender() { ::close(fd); }
  void send(std::uint64_t seq, double time, const double* v, std::uint32_t n, std::uint16_t flags = 0) {
    UdpHeader h;
    h.sequence = seq;
    h.time = time;
    h.count = n;
    h.flags = flags;
    const std::size_t size = encode_datagram(buffer.data(), buffer.size(), h, v);
    ::send(fd, buffer.data(), size, 0);
  }
  void send_raw(const void* p, std::size_t n) { ::send(fd, p, n, 0); }
};

/// Steps the blade until it returns a frame, the end or a failure (bounded); counts the
/// records it dropped on the way in `dropped`, when given.
ReadStatus step_until_event(Blade& blade, int max_ms = 3000, int* dropped = nullptr) {
  const auto until = Clock::now() + std::chrono::milliseconds(max_ms);
  while (Clock::now() < until) {
    const ReadStatus s = blade.step(20);
    if (s == ReadStatus::dropped && dropped) ++*dropped;
    if (s != ReadStatus::idle && s != ReadStatus::dropped) return s;
  }
  return ReadStatus::idle;
}

/// A strain frame of the example from the analytical cantilever, scaled. No torque: the
/// reconstruction is then linear in the strains (no second-order twist terms).
Eigen::VectorXd example_strains(double scale) {
  const Config config = load_config(kExample);
  const AnalyticalCantilever c(config.beam, *config.section, *config.material, TipLoad{-10000, -15000, 0});
  Eigen::VectorXd e(static_cast<Eigen::Index>(config.layout.channel_names().size()));
  c.strains(config.layout, StrainModel::linear, e);
  return scale * e;
}

// ---- endpoints -------------------------------------------------------------------------

TEST(Endpoint, ParsesEveryForm) {
  Endpoint e = parse_endpoint("mbdyn://127.0.0.1:9011");
  EXPECT_EQ(e.kind, Endpoint::Kind::mbdyn_tcp);
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 9011);
  EXPECT_FALSE(e.listen);
  EXPECT_FALSE(e.with_time);
  EXPECT_EQ(e.dt, 1.0);
  e = parse_endpoint("mbdyn://localhost:0?listen&time");
  EXPECT_TRUE(e.listen);
  EXPECT_TRUE(e.with_time);
  EXPECT_EQ(e.port, 0);
  e = parse_endpoint("mbdyn+unix:///tmp/x.sock?dt=0.001");
  EXPECT_EQ(e.kind, Endpoint::Kind::mbdyn_unix);
  EXPECT_EQ(e.path, "/tmp/x.sock");
  EXPECT_EQ(e.dt, 0.001);
  e = parse_endpoint("udp://127.0.0.1:5000");
  EXPECT_EQ(e.kind, Endpoint::Kind::udp);
  EXPECT_EQ(e.port, 5000);
  e = parse_endpoint("replay:data/s.csv?rate=1000");
  EXPECT_EQ(e.kind, Endpoint::Kind::replay);
  EXPECT_EQ(e.path, "data/s.csv");
  EXPECT_EQ(e.rate, 1000.0);
}

TEST(Endpoint, RejectsBadUrisNamingThem) {
  EXPECT_NE(error_message([] { parse_endpoint("tcp://1.2.3.4:5"); }).find("'tcp://1.2.3.4:5': unknown scheme"),
            std::string::npos);
  EXPECT_NE(error_message([] { parse_endpoint("mbdyn://host"); }).find("no HOST:PORT"), std::string::npos);
  EXPECT_NE(error_message([] { parse_endpoint("mbdyn://h:70000"); }).find("port '70000'"), std::string::npos);
  EXPECT_NE(error_message([] { parse_endpoint("mbdyn://h:1?fast"); }).find("unknown or misplaced option 'fast'"),
            std::string::npos);
  EXPECT_NE(error_message([] { parse_endpoint("replay:x.csv?rate=-1"); }).find("rate='-1' is not a positive"),
            std::string::npos);
  EXPECT_NE(error_message([] { parse_endpoint("udp://h:1?listen"); }).find("misplaced option 'listen'"),
            std::string::npos);
  EXPECT_NE(error_message([] { parse_endpoint("mbdyn://h:0"); }).find("only makes sense with ?listen"),
            std::string::npos);
}

// Pins: a long URI was echoed whole into the message (and every later message about it);
// it is cut with "..." (quoted_excerpt), the problem still named.
TEST(Endpoint, LongUrisAreCutInMessages) {
  const std::string long_host(100000, 'h');
  for (const std::string& uri : {"tcp://" + long_host, "mbdyn://h:1?" + long_host, "mbdyn://h:" + long_host,
                                 "replay:x.csv?rate=" + long_host}) {
    const std::string m = error_message([&] { parse_endpoint(uri); });
    EXPECT_LT(m.size(), 700u) << m.substr(0, 700);
    EXPECT_NE(m.find("...'"), std::string::npos) << m.substr(0, 700);
  }
}

// ---- UDP format -------------------------------------------------------------------------

TEST(UdpFormat, LayoutIsTheDocumentedLittleEndianOne) {
  unsigned char buf[udp_header_size + 16];
  const double values[2] = {1.5, -2.0};
  UdpHeader h;
  h.sequence = 0x0102030405060708ull;
  h.time = 0.25;
  h.count = 2;
  ASSERT_EQ(encode_datagram(buf, sizeof buf, h, values), sizeof buf);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(buf), 4), "BSNS");
  EXPECT_EQ(buf[4], 1);  // version 1, little-endian
  EXPECT_EQ(buf[5], 0);
  EXPECT_EQ(buf[8], 0x08);  // sequence, least significant byte first
  EXPECT_EQ(buf[15], 0x01);
  EXPECT_EQ(buf[24], 2);  // count
  // 0.25 = 0x3FD0000000000000: the last byte of the field is 0x3F.
  EXPECT_EQ(buf[23], 0x3F);
  EXPECT_EQ(buf[22], 0xD0);
  // 1.5 = 0x3FF8000000000000
  EXPECT_EQ(buf[udp_header_size + 7], 0x3F);
  EXPECT_EQ(buf[udp_header_size + 6], 0xF8);
  UdpHeader back;
  ASSERT_TRUE(decode_header(buf, sizeof buf, back));
  EXPECT_EQ(back.sequence, h.sequence);
  EXPECT_EQ(back.time, 0.25);
  EXPECT_EQ(back.count, 2u);
  EXPECT_EQ(datagram_value(buf, 1), -2.0);
  EXPECT_EQ(encode_datagram(buf, sizeof buf - 1, h, values), 0u);  // does not fit
  EXPECT_FALSE(decode_header(buf, udp_header_size - 1, back));     // short
  buf[0] = 'X';
  EXPECT_FALSE(decode_header(buf, sizeof buf, back));  // magic
}

// ---- latency histogram -----------------------------------------------------------------------

TEST(LatencyHistogram, QuantilesOfKnownSamples) {
  LatencyHistogram h;
  EXPECT_EQ(h.quantile_us(0.5), 0.0);
  for (int us = 1; us <= 100; ++us) h.record(us * 1000 - 500);  // 0.5, 1.5, ..., 99.5 us
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.quantile_us(0.5), 50.0);   // 50th sample 49.5 us lies in bin [49, 50)
  EXPECT_EQ(h.quantile_us(0.99), 99.0);  // 99th sample 98.5 us in [98, 99)
  EXPECT_DOUBLE_EQ(h.max_us(), 99.5);
  h.record(50'000'000);  // 50 ms: overflow bin, exact maximum
  EXPECT_DOUBLE_EQ(h.max_us(), 50000.0);
  EXPECT_EQ(h.quantile_us(1.0), 50000.0);
}

// ---- blades with in-process inputs ----------------------------------------------------------------

TEST(BladeUdp, DuplicateLateShortAndForeignDatagramsAreCountedAndDropped) {
  TempDir dir;
  const int port = free_udp_port();
  BladeSpec spec{"b", kExample, fmt::format("udp://127.0.0.1:{}", port), "", (dir.path / "log.csv").string()};
  ServiceOptions options;
  options.idle_timeout = 5;
  Blade blade(0, spec, options);
  const int n = blade.model().n_channels;
  UdpSender tx(port);
  const Eigen::VectorXd e = example_strains(1.0);
  const double order[] = {0, 1, 2, 2, 4, 3, 5};  // a duplicate (2), a gap (3 missing at 4), 3 late
  for (const double seq : order) tx.send(static_cast<std::uint64_t>(seq), seq * 0.1, e.data(), n);
  tx.send(6, 0.6, e.data(), n - 1);  // wrong channel count
  unsigned char shortdg[10] = {'B', 'S', 'N', 'S', 1, 0};
  tx.send_raw(shortdg, sizeof shortdg);
  const char foreign[64] = "hello, not a beamsense datagram";
  tx.send_raw(foreign, sizeof foreign);
  Eigen::VectorXd huge = e;
  huge[3] = 5.0;  // 500 % strain: implausible
  tx.send(7, 0.7, huge.data(), n);
  tx.send(8, 0.8, e.data(), n);
  tx.send(9, 0.0, nullptr, 0, udp_flag_end);

  std::vector<double> times;
  for (int i = 0; i < 100; ++i) {
    const ReadStatus s = step_until_event(blade);
    if (s == ReadStatus::frame) times.push_back(blade.source().time());
    if (s != ReadStatus::frame) {
      EXPECT_EQ(s, ReadStatus::ended);
      break;
    }
  }
  blade.close();
  EXPECT_EQ(times, (std::vector<double>{0.0, 0.1, 0.2, 0.4, 0.5, 0.8}));
  const StreamStats& s = blade.stats();
  EXPECT_EQ(s.frames.load(), 6u);
  EXPECT_EQ(s.duplicates.load(), 1u);
  EXPECT_EQ(s.out_of_order.load(), 1u);  // seq 3 after 4
  EXPECT_EQ(s.drops.load(), 3u);         // 3 (gap at 4), 6 and 7 (gap at 8)
  EXPECT_EQ(s.bad_frames.load(), 4u);    // wrong count, short, foreign, implausible
  const ShapeCsv log = read_shape_csv(dir.path / "log.csv");
  ASSERT_EQ(log.rows.size(), 6u * static_cast<std::size_t>(blade.model().n_points()));
  EXPECT_EQ(log.rows.back().time, 0.8);
}

// A DAQ that restarts without its end datagram (a crash) begins again at sequence 0: the
// receiver resynchronises instead of dropping everything as late until the old maximum.
TEST(BladeUdp, ASenderRestartingWithoutItsEndDatagramIsResynchronised) {
  const int port = free_udp_port();
  BladeSpec spec{"b", kExample, fmt::format("udp://127.0.0.1:{}", port)};
  ServiceOptions options;
  options.idle_timeout = 5;
  Blade blade(0, spec, options);
  const int n = blade.model().n_channels;
  UdpSender tx(port);
  const Eigen::VectorXd e = example_strains(1.0);
  int frames = 0;
  for (std::uint64_t seq = 0; seq < 1100; ++seq) {  // one at a time: no receive-buffer overflow
    tx.send(seq, 0.001 * static_cast<double>(seq), e.data(), n);
    if (step_until_event(blade) == ReadStatus::frame) ++frames;
  }
  ASSERT_EQ(frames, 1100);
  for (std::uint64_t seq = 0; seq < 10; ++seq) tx.send(seq, 0.001 * static_cast<double>(seq), e.data(), n);  // restarted
  tx.send(10, 0.0, nullptr, 0, udp_flag_end);
  int after = 0;
  for (int i = 0; i < 100; ++i) {
    const ReadStatus st = step_until_event(blade);
    if (st != ReadStatus::frame) break;
    ++after;
  }
  EXPECT_EQ(after, 10);
  EXPECT_EQ(blade.stats().reconnects.load(), 1u);
  EXPECT_EQ(blade.stats().out_of_order.load(), 0u);
  blade.close();
}

// The plausibility limit (--max-strain) is for strains: a truth of 2 m (a large blade's tip)
// after them is not a malformed record; a strain of 2 still is.
// Pins: serve's --max-strain (ServiceOptions::max_abs_strain) and the config's
// options.max_strain (ModelOptions::max_abs_strain) were two settings; one now drives both the
// record check of the stream and the solve: the option when given, else the config's.
TEST(BladeUdp, OneStrainLimitForTheStreamAndTheSolve) {
  TempDir dir;
  std::string yaml = read_text(kExample);
  yaml.replace(yaml.find("options:\n"), 9, "options:\n  max_strain: 0.25\n");
  const fs::path config = dir.path / "limit.yaml";
  std::ofstream(config) << yaml;
  const auto limit_of = [&](std::optional<double> option) {
    BladeSpec spec{"b", config.string(), fmt::format("udp://127.0.0.1:{}", free_udp_port())};
    ServiceOptions options;
    options.max_abs_strain = option;
    Blade blade(0, spec, options);
    const double limit = blade.model().options.max_abs_strain;
    blade.close();
    return limit;
  };
  EXPECT_EQ(limit_of(std::nullopt), 0.25);  // the config's
  EXPECT_EQ(limit_of(2.0), 2.0);            // --max-strain overrides it
}

TEST(BladeUdp, TruthValuesAreNotHeldToTheStrainLimit) {
  const int port = free_udp_port();
  BladeSpec spec{"b", kExample, fmt::format("udp://127.0.0.1:{}", port)};
  spec.truth = true;
  ServiceOptions options;
  options.idle_timeout = 5;
  Blade blade(0, spec, options);
  const int n = blade.model().n_channels, P = blade.model().n_points();
  UdpSender tx(port);
  Eigen::VectorXd record = Eigen::VectorXd::Zero(n + 3 * P);
  record.head(n) = example_strains(1.0);
  record.tail(3 * P).setConstant(2.0);  // v, w, phi truth beyond 1
  tx.send(0, 0.0, record.data(), static_cast<std::uint32_t>(record.size()));
  record[0] = 2.0;  // an implausible strain
  tx.send(1, 0.1, record.data(), static_cast<std::uint32_t>(record.size()));
  tx.send(2, 0.0, nullptr, 0, udp_flag_end);
  int frames = 0;
  for (int i = 0; i < 10; ++i) {
    const ReadStatus st = step_until_event(blade);
    if (st != ReadStatus::frame) break;
    ++frames;
  }
  EXPECT_EQ(frames, 1);
  EXPECT_EQ(blade.stats().bad_frames.load(), 1u);
  blade.close();
}

/// The test plays MBDyn: serve's blade listens on a UNIX socket, the test connects.
int connect_unix(const fs::path& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strcpy(a.sun_path, path.c_str());
  for (int i = 0; i < 200; ++i) {
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::close(fd);
  return -1;
}

/// A blade of the example that listens on the UNIX socket `sock` (records with times) and logs
/// to `log`; 5 s idle timeout.
std::unique_ptr<Blade> listening_blade(const fs::path& sock, const fs::path& log) {
  BladeSpec spec{"b", kExample, "mbdyn+unix://" + sock.string() + "?listen&time", "", log.string()};
  ServiceOptions options;
  options.idle_timeout = 5;
  return std::make_unique<Blade>(0, spec, options);
}

TEST(BladeMbdyn, RecordsSplitAcrossReadsGarbageOutOfOrderAndACutRecord) {
  TempDir dir;
  const fs::path sock = dir.path / "in.sock";
  const std::unique_ptr<Blade> listening = listening_blade(sock, dir.path / "log.csv");
  Blade& blade = *listening;
  const int n = blade.model().n_channels;
  const Eigen::VectorXd e = example_strains(1.0);
  std::vector<double> record(static_cast<std::size_t>(n + 1));
  auto make = [&](double t, double scale) {
    record[0] = t;
    for (int i = 0; i < n; ++i) record[static_cast<std::size_t>(i) + 1] = scale * e[i];
    return std::string(reinterpret_cast<const char*>(record.data()), record.size() * sizeof(double));
  };
  std::thread peer([&] {
    const int fd = connect_unix(sock);
    ASSERT_GE(fd, 0);
    std::string bytes = make(0.0, 1.0);
    ::send(fd, bytes.data(), 13, 0);  // a record in two pieces
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    ::send(fd, bytes.data() + 13, bytes.size() - 13, 0);
    bytes = make(0.1, 0.5);
    ::send(fd, bytes.data(), bytes.size(), 0);
    const std::string garbage(bytes.size(), '\x7f');  // doubles of ~1.4e306
    ::send(fd, garbage.data(), garbage.size(), 0);
    bytes = make(0.05, 0.5);  // time goes back: out of order
    ::send(fd, bytes.data(), bytes.size(), 0);
    bytes = make(0.2, 0.25);
    ::send(fd, bytes.data(), bytes.size(), 0);
    bytes = make(0.3, 0.25);
    ::send(fd, bytes.data(), bytes.size() / 2, 0);  // cut mid-way, then the peer goes away
    ::close(fd);
  });
  std::vector<double> times;
  ReadStatus s = ReadStatus::idle;
  int dropped = 0;
  for (int i = 0; i < 20 && (s = step_until_event(blade, 3000, &dropped)) == ReadStatus::frame; ++i)
    times.push_back(blade.source().time());
  peer.join();
  EXPECT_EQ(s, ReadStatus::ended);
  EXPECT_EQ(dropped, 2);  // the garbage and the late record came back as ReadStatus::dropped, not idle
  blade.close();
  EXPECT_EQ(times, (std::vector<double>{0.0, 0.1, 0.2}));
  EXPECT_EQ(blade.stats().bad_frames.load(), 2u);  // the garbage and the cut record
  EXPECT_EQ(blade.stats().out_of_order.load(), 1u);
  EXPECT_EQ(blade.stats().frames.load(), 3u);
  // Reconstruction is nearly linear in the strains: frame 1 (strains x 0.5) is half of frame 0 (up
  // to the second-order twist the transverse-shear passes leave: the rotation by phi).
  const ShapeCsv log = read_shape_csv(dir.path / "log.csv");
  const auto P = static_cast<std::size_t>(blade.model().n_points());
  ASSERT_EQ(log.rows.size(), 3 * P);
  for (std::size_t p = 0; p < P; ++p) {
    EXPECT_NEAR(log.rows[P + p].w, 0.5 * log.rows[p].w, 1e-4 * std::fabs(log.rows[p].w) + 1e-18);
    EXPECT_NEAR(log.rows[2 * P + p].v, 0.25 * log.rows[p].v, 1e-4 * std::fabs(log.rows[p].v) + 1e-18);
  }
}

// A burst: 150 records and a partial one in one send (ending mid-record), then the rest of
// the last record: every record comes out once, in order, with its own values.
TEST(BladeMbdyn, ABurstOfRecordsComesOutWholeOnceAndInOrder) {
  TempDir dir;
  const fs::path sock = dir.path / "in.sock";
  const std::unique_ptr<Blade> listening = listening_blade(sock, dir.path / "log.csv");
  Blade& blade = *listening;
  const int n = blade.model().n_channels;
  const Eigen::VectorXd e = example_strains(1.0);
  const int records = 151;
  std::vector<double> all;
  for (int k = 0; k < records; ++k) {
    all.push_back(0.001 * k);
    for (int i = 0; i < n; ++i) all.push_back((1.0 + 0.01 * k) * e[i]);
  }
  const std::size_t bytes = all.size() * sizeof(double), record_bytes = bytes / records;
  std::thread peer([&] {
    const int fd = connect_unix(sock);
    ASSERT_GE(fd, 0);
    const char* data = reinterpret_cast<const char*>(all.data());
    const std::size_t first = 150 * record_bytes + 7;
    for (std::size_t sent = 0; sent < first;) sent += static_cast<std::size_t>(::send(fd, data + sent, first - sent, 0));
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    ::send(fd, data + first, bytes - first, 0);
    ::close(fd);
  });
  std::vector<double> times;
  ReadStatus s = ReadStatus::idle;
  while ((s = step_until_event(blade, 3000)) == ReadStatus::frame) times.push_back(blade.source().time());
  peer.join();
  blade.close();
  EXPECT_EQ(s, ReadStatus::ended);
  ASSERT_EQ(times.size(), static_cast<std::size_t>(records));
  for (int k = 0; k < records; ++k) EXPECT_DOUBLE_EQ(times[static_cast<std::size_t>(k)], 0.001 * k) << k;
  EXPECT_EQ(blade.stats().bad_frames.load(), 0u);
  // Each frame is its own record's: w scales with (1 + 0.01 k) (nearly linear reconstruction).
  const ShapeCsv log = read_shape_csv(dir.path / "log.csv");
  const auto P = static_cast<std::size_t>(blade.model().n_points());
  ASSERT_EQ(log.rows.size(), records * P);
  for (std::size_t k : {std::size_t{63}, std::size_t{64}, std::size_t{128}, std::size_t{150}})
    EXPECT_NEAR(log.rows[k * P].w, (1.0 + 0.01 * static_cast<double>(k)) * log.rows[0].w, 1e-3 * std::fabs(log.rows[0].w)) << k;
}

TEST(BladeMbdyn, APeerThatNeverConnectsTimesOut) {
  TempDir dir;
  BladeSpec spec{"b", kExample, "mbdyn+unix://" + (dir.path / "never.sock").string() + "?listen"};
  ServiceOptions options;
  options.connect_timeout = 0.3;
  Blade blade(0, spec, options);
  const auto start = Clock::now();
  EXPECT_EQ(step_until_event(blade, 5000), ReadStatus::failed);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 3.0);
  EXPECT_NE(blade.source().error().find("no peer connected within 0.3 s"), std::string::npos)
      << blade.source().error();
  EXPECT_EQ(blade.stats().timeouts.load(), 1u);
}

/// The test plays MBDyn `create, yes`: a listening UNIX socket at `path` (-1 on failure).
int listening_unix_socket(const fs::path& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strcpy(a.sun_path, path.c_str());
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 1) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

TEST(BladeMbdyn, ConnectsToAPeerThatComesUpLaterAndReconnectsWithKeepRunning) {
  TempDir dir;
  const fs::path sock = dir.path / "mbdyn.sock";  // MBDyn `create, yes`: the peer listens
  BladeSpec spec{"b", kExample, "mbdyn+unix://" + sock.string()};
  ServiceOptions options;
  options.keep_running = true;
  Blade blade(0, spec, options);
  const int n = blade.model().n_channels;
  const Eigen::VectorXd e = example_strains(1.0);
  EXPECT_EQ(blade.step(30), ReadStatus::idle);  // nobody there yet
  const int lfd = listening_unix_socket(sock);
  ASSERT_GE(lfd, 0);
  std::thread peer([&] {
    for (int round = 0; round < 2; ++round) {
      const int fd = ::accept(lfd, nullptr, nullptr);
      ::send(fd, e.data(), static_cast<std::size_t>(n) * sizeof(double), 0);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ::close(fd);
    }
  });
  int frames = 0;
  for (int i = 0; i < 300 && frames < 2; ++i)
    if (blade.step(20) == ReadStatus::frame) ++frames;
  peer.join();
  ::close(lfd);
  EXPECT_EQ(frames, 2);
  EXPECT_EQ(blade.stats().reconnects.load(), 1u);
}

// With ?time and --keep-running, a restarted run (t from 0 again) is a new run: its records
// are not dropped as out of order against the previous run's times.
TEST(BladeMbdyn, AReconnectedRunStartsItsTimesAfresh) {
  TempDir dir;
  const fs::path sock = dir.path / "mbdyn.sock";
  BladeSpec spec{"b", kExample, "mbdyn+unix://" + sock.string() + "?time"};
  ServiceOptions options;
  options.keep_running = true;
  Blade blade(0, spec, options);
  const int n = blade.model().n_channels;
  const Eigen::VectorXd e = example_strains(1.0);
  const int lfd = listening_unix_socket(sock);
  ASSERT_GE(lfd, 0);
  std::thread peer([&] {
    std::vector<double> record(static_cast<std::size_t>(n) + 1);
    std::copy(e.data(), e.data() + n, record.begin() + 1);
    for (int run = 0; run < 2; ++run) {
      const int fd = ::accept(lfd, nullptr, nullptr);
      for (int k = 0; k < 5; ++k) {
        record[0] = (run == 0 ? 10.0 : 0.0) + 0.1 * k;  // the second run starts below the first's end
        ::send(fd, record.data(), record.size() * sizeof(double), 0);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ::close(fd);
    }
  });
  std::vector<double> times;
  for (int i = 0; i < 400 && times.size() < 10; ++i)
    if (blade.step(20) == ReadStatus::frame) times.push_back(blade.source().time());
  peer.join();
  ::close(lfd);
  ASSERT_EQ(times.size(), 10u);
  EXPECT_EQ(times[5], 0.0);
  EXPECT_EQ(blade.stats().out_of_order.load(), 0u);
}

// A name that does not resolve must not leak the socket of each attempt (a sink retries
// every 2 s for as long as the service runs).
TEST(Endpoint, FailedConnectsLeakNoDescriptor) {
  const Endpoint e = parse_endpoint("mbdyn://no-such-host.invalid:9000");
  auto open_fds = [] {
    return std::distance(fs::directory_iterator("/proc/self/fd"), fs::directory_iterator());
  };
  const auto before = open_fds();
  std::string why;
  for (int i = 0; i < 5; ++i) EXPECT_LT(stream::connect_stream(e, 10, why), 0);
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(open_fds(), before);
}

// A listening UNIX input removes a stale socket file, but neither a regular file nor the
// socket of a running process.
TEST(Endpoint, ListeningUnixSocketKeepsOthersFiles) {
  TempDir dir;
  const fs::path file = dir.path / "not-a-socket";
  std::ofstream(file) << "data";
  EXPECT_NE(error_message<InputError>([&] { stream::listen_socket(parse_endpoint("mbdyn+unix://" + file.string() + "?listen")); })
                .find("exists and is not a socket"),
            std::string::npos);
  EXPECT_EQ(read_text(file), "data");
  const fs::path sock = dir.path / "live.sock";
  int first = stream::listen_socket(parse_endpoint("mbdyn+unix://" + sock.string() + "?listen"));
  EXPECT_NE(error_message<InputError>([&] { stream::listen_socket(parse_endpoint("mbdyn+unix://" + sock.string() + "?listen")); })
                .find("another process is listening"),
            std::string::npos);
  stream::close_fd(first);  // now stale: a new listener may take the path
  int second = stream::listen_socket(parse_endpoint("mbdyn+unix://" + sock.string() + "?listen"));
  EXPECT_GE(second, 0);
  stream::close_fd(second);
}

// ---- the log ----------------------------------------------------------------------------------

OutFrame frame_of(double t, const std::vector<double>& xi, const std::vector<double>& val) {
  OutFrame f;
  f.time = t;
  f.points = static_cast<int>(xi.size());
  f.xi = xi.data();
  f.v = f.w = f.phi = val.data();
  return f;
}

TEST(Log, RowsReachTheFileWithinTheFlushIntervalWithoutClosing) {
  TempDir dir;
  StreamStats stats;
  LogOptions o;
  o.flush_interval = 0.05;
  auto log = make_log((dir.path / "l.csv").string(), o, stats);
  const std::vector<double> xi{0.1, 0.2}, val{1.0, 2.0};
  log->write(frame_of(0.0, xi, val));
  EXPECT_EQ(read_text(dir.path / "l.csv"), "time,xi,v,w,phi\n");  // still buffered
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  log->tick(Clock::now());  // hands the rows to the writer thread, which writes them at once
  const std::string expected = "time,xi,v,w,phi\n0,0.1,1,1,1\n0,0.2,2,2,2\n";
  for (int i = 0; i < 100 && read_text(dir.path / "l.csv") != expected; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(read_text(dir.path / "l.csv"), expected);
  log->close();
}

TEST(Log, BufferingRowsTouchesNoNewPageOnTheFrameThread) {
  // Both log buffers are touched when the log opens: rows buffered while the writer is slow
  // (here: no hand-over before 4 MiB) cause no page fault on the blade's thread, so resident
  // memory does not grow in steps during a run. Before, each new 4 KiB of buffer faulted once.
  TempDir dir;
  StreamStats stats;
  LogOptions o;
  o.flush_interval = 1000.0;
  o.flush_bytes = 4u << 20;
  auto log = make_log((dir.path / "l.csv").string(), o, stats);
  const std::vector<double> xi{0.125, 0.25}, val{1.0, 2.0};
  for (int f = 0; f < 1000; ++f) log->write(frame_of(f, xi, val));  // the code paths, once
  rusage before{}, after{};
  ::getrusage(RUSAGE_THREAD, &before);
  for (int f = 1000; f < 101000; ++f) log->write(frame_of(f, xi, val));  // about 3 MB of rows
  ::getrusage(RUSAGE_THREAD, &after);
  EXPECT_LT(after.ru_minflt - before.ru_minflt, 50) << "minor page faults while buffering about 3 MB";
  log->close();
  EXPECT_EQ(read_shape_csv(dir.path / "l.csv").rows.size(), 2u * 101000);
}

TEST(Log, RotatesBySizeKeepsEveryRowAndMovesAnExistingFileAside) {
  TempDir dir;
  const fs::path path = dir.path / "l.csv";
  std::ofstream(path) << "an earlier log\n";
  StreamStats stats;
  LogOptions o;
  o.max_mb = 2000.0 / (1024 * 1024);  // ~2000 bytes per file
  o.keep = 50;
  o.flush_bytes = 100;  // flush (and so maybe rotate) after every frame
  auto log = make_log(path.string(), o, stats);
  EXPECT_EQ(read_text(dir.path / "l.csv.1"), "an earlier log\n");
  const std::vector<double> xi{0.25, 0.5, 0.75}, val{0.125, 0.25, 0.5};  // 3 rows per frame
  for (int f = 0; f < 300; ++f) log->write(frame_of(f, xi, val));
  log->close();
  std::vector<double> times;
  int files = 0;
  for (int k = 49; k >= 0; --k) {
    const fs::path p = k == 0 ? path : fs::path(path.string() + "." + std::to_string(k));
    if (!fs::exists(p) || read_text(p) == "an earlier log\n") continue;
    ++files;
    EXPECT_LE(fs::file_size(p), 2000u) << p;
    const ShapeCsv part = read_shape_csv(p);  // each part is a complete shape CSV of whole frames
    EXPECT_EQ(part.rows.size() % 3, 0u) << p << ": a frame split across files";
    for (std::size_t r = 0; r < part.rows.size(); r += 3) times.push_back(part.rows[r].time);
    for (std::size_t r = 0; r < part.rows.size(); ++r) EXPECT_EQ(part.rows[r].time, part.rows[r - r % 3].time);
  }
  EXPECT_GT(files, 3);
  ASSERT_EQ(times.size(), 300u);
  for (int f = 0; f < 300; ++f) EXPECT_EQ(times[static_cast<std::size_t>(f)], f);
}

// ---- the per-frame path allocates nothing ------------------------------------------------------------

TEST(Blade, PerFramePathAllocatesNothing) {
  TempDir dir;
  const int in_port = free_udp_port(), out_port = free_udp_port();
  // An MBDyn-side listener for the stream output (MBDyn `create, yes`).
  const fs::path out_sock = dir.path / "out.sock";
  const int lfd = listening_unix_socket(out_sock);
  ASSERT_GE(lfd, 0);

  ServiceOptions options;
  BladeSpec udp_spec{"udp", kExample, fmt::format("udp://127.0.0.1:{}", in_port),
                     fmt::format("udp://127.0.0.1:{}", out_port), (dir.path / "a.csv").string()};
  Blade blade(0, udp_spec, options);
  const int in2_port = free_udp_port();
  BladeSpec sock_spec{"sock", kExample, fmt::format("udp://127.0.0.1:{}", in2_port),
                      "mbdyn+unix://" + out_sock.string() + "?time", ""};
  Blade second(1, sock_spec, options);
  const int n = blade.model().n_channels;
  const Eigen::VectorXd e = example_strains(1.0);
  UdpSender tx(in_port), tx2(in2_port);
  const int peer = [&] {  // accept the output connection once it is made
    tx2.send(0, 0.0, e.data(), n);
    EXPECT_EQ(step_until_event(second), ReadStatus::frame);
    return ::accept(lfd, nullptr, nullptr);
  }();
  ASSERT_GE(peer, 0);
  std::vector<double> drained(4096);
  // Warm up: connections, first flushes.
  for (int f = 0; f < 20; ++f) {
    tx.send(static_cast<std::uint64_t>(f), f * 1e-3, e.data(), n);
    ASSERT_EQ(step_until_event(blade), ReadStatus::frame);
  }
  const long before = beamsense::test::allocations();
  int frames = 0, frames2 = 0;
  for (int f = 20; f < 520; ++f) {
    tx.send(static_cast<std::uint64_t>(f), f * 1e-3, e.data(), n);
    tx2.send(static_cast<std::uint64_t>(f), f * 1e-3, e.data(), n);
    for (int k = 0; k < 1000; ++k)
      if (blade.step(20) == ReadStatus::frame) {
        ++frames;
        break;
      }
    for (int k = 0; k < 1000; ++k)
      if (second.step(20) == ReadStatus::frame) {
        ++frames2;
        break;
      }
    (void)::recv(peer, drained.data(), drained.size() * sizeof(double), MSG_DONTWAIT);
  }
  const long during = beamsense::test::allocations() - before;
  EXPECT_EQ(frames, 500);
  EXPECT_EQ(frames2, 500);
  EXPECT_EQ(during, 0) << "allocations in 2 x 500 frames (UDP in; UDP out + log; MBDyn stream out)";
  EXPECT_EQ(second.stats().output_errors.load(), 0u);
  ::close(peer);
  ::close(lfd);
  blade.close();
  second.close();
}

}  // namespace
