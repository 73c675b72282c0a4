// Integration and fault-injection tests of `beamsense serve` and `beamsense replay` as
// separate processes on loopback (127.0.0.1, ephemeral ports, UNIX sockets in a temporary
// directory). Every process is bounded by a timeout and killed at the end of its test.
// Reconstructions are checked against the offline `beamsense reconstruct` of the same CSV.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/core.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "beamsense/io/config.hpp"
#include "beamsense/simulate/simulate.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/service/cpu_placement.hpp"
#include "beamsense/stream/stream.hpp"
#include "loopback.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace beamsense;
using Clock = std::chrono::steady_clock;

const std::string kCli = BEAMSENSE_CLI;
const std::string kExample = BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A child process with stdout/stderr in files; killed (SIGKILL) if still running at the end.
class Process {
 public:
  Process(std::vector<std::string> args, const fs::path& dir, const std::string& tag) {
    args.insert(args.begin(), kCli);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    err_ = dir / (tag + ".err");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, (dir / (tag + ".out")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, kCli.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Process() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }
  /// Exit status, or -1 after `seconds` (the process is then killed), -2 if killed by a signal.
  int wait(double seconds = 30) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (!status_) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -2;
        break;
      }
      if (Clock::now() > until) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &st, 0);
        status_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return *status_;
  }
  void signal(int sig) { ::kill(pid_, sig); }
  std::string err() const { return read_text(err_); }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  fs::path err_;
  std::optional<int> status_;
};

struct TempDir {
  fs::path path;
  TempDir() {
    char name[] = "/tmp/beamsense-serve-XXXXXX";
    path = ::mkdtemp(name);
  }
  ~TempDir() { fs::remove_all(path); }
};

using beamsense::test::free_port;
using beamsense::test::loopback;

int run(std::vector<std::string> args, const fs::path& dir, const std::string& tag = "run") {
  Process p(std::move(args), dir, tag);
  return p.wait(60);
}

/// Rows of a CSV after its header, as text (bitwise comparison of shortest round-trip numbers).
std::vector<std::string> rows(const fs::path& p) {
  std::vector<std::string> out;
  std::istringstream in(read_text(p));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

/// Strains (and truth) of a time-varying load (simulate --history) and their offline reconstruction.
struct Case {
  TempDir dir;
  fs::path strains, truth, offline;
  int frames = 0;
  explicit Case(const std::string& dt = "0.01", const std::string& duration = "2") {
    strains = dir.path / "s.csv";
    truth = dir.path / "t.csv";
    offline = dir.path / "offline.csv";
    EXPECT_EQ(run({"simulate", "-c", kExample, "--load", "Fy=-10000,Fz=-15000,Mt=800", "--history",
                   "sin:period=1,duration=" + duration, "--dt", dt, "--noise", "0.01", "--strains",
                   strains.string(), "--truth", truth.string()},
                  dir.path),
              0);
    EXPECT_EQ(run({"reconstruct", "-c", kExample, "--strains", strains.string(), "-o", offline.string()}, dir.path),
              0);
    frames = static_cast<int>(rows(strains).size());
  }
};

nlohmann::json stats_of(const fs::path& p) { return nlohmann::json::parse(read_text(p)); }

// ---- replay -> serve over each transport, compared with the offline reconstruction -----------------

TEST(ServeReplay, OverTcpEveryFrameEqualsTheOfflineReconstruction) {
  Case c;
  const int port = free_port(SOCK_STREAM);
  const fs::path log = c.dir.path / "log.csv", stats = c.dir.path / "stats.json";
  Process serve({"serve", "-c", kExample, "--input", fmt::format("mbdyn://127.0.0.1:{}?listen&time", port), "--log",
                 log.string(), "--stats-json", stats.string(), "--connect-timeout", "20"},
                c.dir.path, "serve");
  Process replay({"replay", "--strains", c.strains.string(), "--as", fmt::format("mbdyn://127.0.0.1:{}?time", port),
                  "--connect-timeout", "20"},
                 c.dir.path, "replay");
  EXPECT_EQ(replay.wait(), 0) << replay.err();
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  EXPECT_EQ(rows(log), rows(c.offline));  // bitwise: same doubles, same shortest round-trip text
  EXPECT_EQ(stats_of(stats)["frames"], c.frames);
  EXPECT_EQ(stats_of(stats)["bad_frames"], 0);
}

TEST(ServeReplay, RawRecordsWithATareFileEqualTheOfflineReconstruction) {
  // Raw channels (bridges, legs, wavelengths; offsets and a temperature ramp) replayed in the
  // front end's order and converted by serve with the tare file reconstruct wrote.
  TempDir dir;
  const std::string raw_config = BEAMSENSE_SOURCE_DIR "/examples/circular-beam-raw.yaml";
  const fs::path raw = dir.path / "r.csv", offline = dir.path / "offline.csv", log = dir.path / "log.csv";
  ASSERT_EQ(run({"simulate", "-c", raw_config, "--load", "Fy=-5000,Fz=-8000,Mt=800", "--history",
                 "sin:period=1,duration=1", "--dt", "0.01", "--noise", "0.01", "--tare-frames", "3", "--raw-offsets",
                 "--temperature-ramp", "4", "--raw", raw.string()},
                dir.path),
            0);
  ASSERT_EQ(run({"reconstruct", "-c", raw_config, "--strains", raw.string(), "--tare", "first:3", "-o",
                 offline.string()},
                dir.path),
            0);
  const int port = free_port(SOCK_STREAM);
  Process serve({"serve", "-c", raw_config, "--tare", (dir.path / "offline.tare.csv").string(), "--input",
                 fmt::format("mbdyn://127.0.0.1:{}?listen&time", port), "--log", log.string(), "--connect-timeout", "20"},
                dir.path, "serve");
  Process replay({"replay", "-c", raw_config, "--strains", raw.string(), "--as",
                  fmt::format("mbdyn://127.0.0.1:{}?time", port), "--connect-timeout", "20"},
                 dir.path, "replay");
  EXPECT_EQ(replay.wait(), 0) << replay.err();
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  EXPECT_NE(serve.err().find("(36 values per record)"), std::string::npos) << serve.err();  // the raw channels
  EXPECT_EQ(rows(log), rows(offline));
  // A tare file of another config is refused by name.
  EXPECT_EQ(run({"serve", "-c", raw_config, "--tare", offline.string(), "--input", "replay:" + raw.string()}, dir.path,
                "bad"),
            2);
}

TEST(ServeReplay, OverAUnixSocketWithReplayAsTheServerAndTimesFromDt) {
  Case c;
  const fs::path sock = c.dir.path / "mbdyn.sock", log = c.dir.path / "log.csv";
  // MBDyn `create, yes` (replay creates the socket), records without time: t = k dt.
  Process replay({"replay", "--strains", c.strains.string(), "--as", "mbdyn+unix://" + sock.string() + "?listen",
                  "--rate", "2000", "--connect-timeout", "20"},
                 c.dir.path, "replay");
  Process serve({"serve", "-c", kExample, "--input", "mbdyn+unix://" + sock.string() + "?dt=0.01", "--log",
                 log.string(), "--connect-timeout", "20"},
                c.dir.path, "serve");
  EXPECT_EQ(replay.wait(), 0) << replay.err();
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  EXPECT_EQ(rows(log), rows(c.offline));
}

TEST(ServeReplay, OverUdpEveryFrameArrivesAndEqualsTheOfflineReconstruction) {
  Case c;
  const int port = free_port(SOCK_DGRAM);
  const fs::path log = c.dir.path / "log.csv", stats = c.dir.path / "stats.json";
  Process serve({"serve", "-c", kExample, "--input", fmt::format("udp://127.0.0.1:{}", port), "--log", log.string(),
                 "--stats-json", stats.string(), "--connect-timeout", "20"},
                c.dir.path, "serve");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // UDP: the receiver must be bound first
  Process replay({"replay", "--strains", c.strains.string(), "--as", fmt::format("udp://127.0.0.1:{}", port),
                  "--rate", "2000"},
                 c.dir.path, "replay");
  EXPECT_EQ(replay.wait(), 0) << replay.err();
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  EXPECT_EQ(rows(log), rows(c.offline));
  EXPECT_EQ(stats_of(stats)["drops"], 0);
}

TEST(ServeReplay, TruthChannelsAreLoggedNextToTheReconstruction) {
  Case c;
  const int port = free_port(SOCK_STREAM);
  const fs::path log = c.dir.path / "log.csv";
  Process serve({"serve", "-c", kExample, "--truth", "--input", fmt::format("mbdyn://127.0.0.1:{}?listen&time", port),
                 "--log", log.string(), "--connect-timeout", "20"},
                c.dir.path, "serve");
  Process replay({"replay", "--strains", c.strains.string(), "--truth", c.truth.string(), "--as",
                  fmt::format("mbdyn://127.0.0.1:{}?time", port), "--connect-timeout", "20"},
                 c.dir.path, "replay");
  EXPECT_EQ(replay.wait(), 0) << replay.err();
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  const std::vector<std::string> logged = rows(log), offline = rows(c.offline), truth = rows(c.truth);
  ASSERT_EQ(logged.size(), offline.size());
  ASSERT_EQ(truth.size(), offline.size());
  EXPECT_EQ(read_text(log).substr(0, read_text(log).find('\n')), "time,xi,v,w,phi,v_truth,w_truth,phi_truth");
  for (std::size_t i = 0; i < logged.size(); ++i) {
    // time,xi,v,w,phi as offline, then the truth file's v,w,phi.
    const std::string truth_vwp = truth[i].substr(truth[i].find(',', truth[i].find(',') + 1) + 1);
    ASSERT_EQ(logged[i], offline[i] + "," + truth_vwp) << "row " << i;
  }
}

TEST(ServeReplay, SeveralBladesInOneProcess) {
  Case c;
  const fs::path a = c.dir.path / "a.csv", b = c.dir.path / "b.csv", stats = c.dir.path / "stats.json";
  const std::string input = "replay:" + c.strains.string();
  Process serve({"serve", "--blade", fmt::format("config={},input={},log={},name=A", kExample, input, a.string()),
                 "--blade", fmt::format("config={},input={}?rate=500,log={},name=B", kExample, input, b.string()),
                 "--stats-json", stats.string()},
                c.dir.path, "serve");
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  EXPECT_EQ(rows(a), rows(c.offline));
  EXPECT_EQ(rows(b), rows(c.offline));
  const nlohmann::json s = stats_of(stats);
  EXPECT_EQ(s["frames"], 2 * c.frames);
  EXPECT_EQ(s["blades"][1]["name"], "B");
}

// One event loop for all blades (--event-loop, with and without --busy-poll): a TCP input
// that waits for its peer, a UDP input and a paced replay on one thread, every frame of each
// equal to the offline reconstruction, bit for bit.
TEST(ServeEventLoop, TcpUdpAndReplayBladesOnOneThreadEqualTheOfflineReconstruction) {
  Case c;
  for (const bool busy : {false, true}) {
    const int tcp = free_port(SOCK_STREAM), udp = free_port(SOCK_DGRAM);
    const fs::path a = c.dir.path / "a.csv", b = c.dir.path / "b.csv", r = c.dir.path / "r.csv";
    const fs::path stats = c.dir.path / "stats.json";
    for (const fs::path& f : {a, b, r}) fs::remove(f);
    std::vector<std::string> args{
        "serve", "--event-loop", "--stats-json", stats.string(), "--connect-timeout", "20", "--blade",
        fmt::format("config={},input=mbdyn://127.0.0.1:{}?listen&time,log={},name=tcp", kExample, tcp, a.string()),
        "--blade", fmt::format("config={},input=udp://127.0.0.1:{},log={},name=udp", kExample, udp, b.string()),
        "--blade", fmt::format("config={},input=replay:{}?rate=500,log={},name=replay", kExample, c.strains.string(), r.string())};
    if (busy) args.push_back("--busy-poll");
    Process serve(args, c.dir.path, busy ? "serve-busy" : "serve");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // UDP: the receiver must be bound first
    Process to_tcp({"replay", "--strains", c.strains.string(), "--as", fmt::format("mbdyn://127.0.0.1:{}?time", tcp),
                    "--connect-timeout", "20"},
                   c.dir.path, "replay-tcp");
    Process to_udp({"replay", "--strains", c.strains.string(), "--as", fmt::format("udp://127.0.0.1:{}", udp), "--rate",
                    "2000"},
                   c.dir.path, "replay-udp");
    EXPECT_EQ(to_tcp.wait(), 0) << to_tcp.err();
    EXPECT_EQ(to_udp.wait(), 0) << to_udp.err();
    EXPECT_EQ(serve.wait(), 0) << serve.err();
    EXPECT_EQ(rows(a), rows(c.offline)) << "busy " << busy;
    EXPECT_EQ(rows(b), rows(c.offline)) << "busy " << busy;
    EXPECT_EQ(rows(r), rows(c.offline)) << "busy " << busy;
    const nlohmann::json st = stats_of(stats);
    EXPECT_EQ(st["frames"], 3 * c.frames);
    EXPECT_EQ(st["drops"], 0);
  }
}

// ---- fault injection ------------------------------------------------------------------------

/// The test plays MBDyn with `create, no`: it connects to serve's listening socket.
int connect_tcp(int port, double seconds = 20) {
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < until) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    const sockaddr_in a = loopback(port);
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) return fd;
    ::close(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

std::vector<double> strain_record(double time, double scale) {
  const Config config = load_config(kExample);
  const AnalyticalCantilever cantilever(config.beam, *config.section, *config.material, TipLoad{-10000, -15000, 0});
  Eigen::VectorXd e(static_cast<Eigen::Index>(config.layout.channel_names().size()));
  cantilever.strains(config.layout, StrainModel::linear, e);
  std::vector<double> r{time};
  for (Eigen::Index i = 0; i < e.size(); ++i) r.push_back(scale * e[i]);
  return r;
}

void send_bytes(int fd, const void* p, std::size_t n) { ASSERT_EQ(::send(fd, p, n, MSG_NOSIGNAL), static_cast<ssize_t>(n)); }
void send_record(int fd, const std::vector<double>& r) { send_bytes(fd, r.data(), r.size() * sizeof(double)); }

TEST(ServeFaults, GarbageBytesThenARecordCutMidWayThenADisconnect) {
  TempDir dir;
  const int port = free_port(SOCK_STREAM);
  const fs::path log = dir.path / "log.csv", stats = dir.path / "stats.json";
  Process serve({"serve", "-c", kExample, "--input", fmt::format("mbdyn://127.0.0.1:{}?listen&time", port), "--log",
                 log.string(), "--stats-json", stats.string()},
                dir.path, "serve");
  const int fd = connect_tcp(port);
  ASSERT_GE(fd, 0);
  for (int k = 0; k < 3; ++k) send_record(fd, strain_record(0.1 * k, 1.0));
  const std::vector<double> r = strain_record(0.0, 1.0);
  std::string garbage(r.size() * sizeof(double), '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>(0x7f ^ (i * 37 % 11));
  send_bytes(fd, garbage.data(), garbage.size());  // one record's worth of garbage: huge values
  for (int k = 3; k < 5; ++k) send_record(fd, strain_record(0.1 * k, 1.0));
  const std::vector<double> cut = strain_record(0.5, 1.0);
  send_bytes(fd, cut.data(), cut.size() * sizeof(double) / 2 + 3);  // cut mid-way ...
  ::close(fd);                                                       // ... and the peer goes away
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  const nlohmann::json s = stats_of(stats);
  EXPECT_EQ(s["frames"], 5);
  EXPECT_EQ(s["bad_frames"], 2);
  EXPECT_EQ(read_shape_csv(log).rows.size(), 5u * 6u);  // 5 stations + the tip
  EXPECT_NE(serve.err().find("serve statistics"), std::string::npos);
}

TEST(ServeFaults, APeerThatNeverSendsOrNeverComesTimesOut) {
  TempDir dir;
  // Never sends: the test accepts serve's connection (MBDyn `create, yes`) and stays silent.
  const int lfd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a = loopback(0);
  ASSERT_EQ(::bind(lfd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ::listen(lfd, 1);
  socklen_t len = sizeof a;
  ::getsockname(lfd, reinterpret_cast<sockaddr*>(&a), &len);
  const auto start = Clock::now();
  Process silent({"serve", "-c", kExample, "--input", fmt::format("mbdyn://127.0.0.1:{}", ntohs(a.sin_port)),
                  "--idle-timeout", "1"},
                 dir.path, "silent");
  EXPECT_EQ(silent.wait(20), 4) << silent.err();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 10.0);
  EXPECT_NE(silent.err().find("no data for 1 s"), std::string::npos) << silent.err();
  ::close(lfd);
  // Never comes: nobody connects to serve's listening socket, nobody listens where it connects.
  Process lonely({"serve", "-c", kExample, "--input",
                  "mbdyn+unix://" + (dir.path / "nobody.sock").string() + "?listen", "--connect-timeout", "1"},
                 dir.path, "lonely");
  Process unreachable({"serve", "-c", kExample, "--input",
                       fmt::format("mbdyn://127.0.0.1:{}", free_port(SOCK_STREAM)), "--connect-timeout", "1"},
                      dir.path, "unreachable");
  EXPECT_EQ(lonely.wait(20), 4) << lonely.err();
  EXPECT_EQ(unreachable.wait(20), 4) << unreachable.err();
  EXPECT_NE(unreachable.err().find("cannot connect within 1 s"), std::string::npos) << unreachable.err();
}

TEST(ServeFaults, DuplicateAndLateUdpDatagramsAreDropped) {
  TempDir dir;
  const int port = free_port(SOCK_DGRAM);
  const fs::path log = dir.path / "log.csv", stats = dir.path / "stats.json";
  Process serve({"serve", "-c", kExample, "--input", fmt::format("udp://127.0.0.1:{}", port), "--log", log.string(),
                 "--stats-json", stats.string(), "--idle-timeout", "10"},
                dir.path, "serve");
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  const sockaddr_in a = loopback(port);
  ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  std::vector<unsigned char> dg(stream::udp_max_datagram);
  auto send = [&](std::uint64_t seq, std::uint16_t flags = 0) {
    const std::vector<double> r = strain_record(0, 1.0);
    stream::UdpHeader h;
    h.sequence = seq;
    h.time = 0.01 * static_cast<double>(seq);
    h.flags = flags;
    h.count = flags ? 0 : static_cast<std::uint32_t>(r.size() - 1);
    ::send(fd, dg.data(), stream::encode_datagram(dg.data(), dg.size(), h, r.data() + 1), 0);
  };
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // serve must be bound
  for (const std::uint64_t seq : {0, 1, 1, 2, 5, 3, 4, 6, 6, 7}) send(seq);
  send(8, stream::udp_flag_end);
  ::close(fd);
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  const nlohmann::json s = stats_of(stats);
  EXPECT_EQ(s["frames"], 6);        // 0 1 2 5 6 7
  EXPECT_EQ(s["duplicates"], 2);    // 1, 6
  EXPECT_EQ(s["out_of_order"], 2);  // 3 and 4 after 5
  EXPECT_EQ(s["drops"], 2);         // 3 and 4 never used
  std::vector<double> times;
  const ShapeCsv shapes = read_shape_csv(log);
  for (std::size_t i = 0; i < shapes.rows.size(); i += 6) times.push_back(shapes.rows[i].time);
  EXPECT_EQ(times, (std::vector<double>{0.0, 0.01, 0.02, 0.05, 0.06, 0.07}));
}

TEST(ServeFaults, KillNineWhileLoggingLosesAtMost100Milliseconds) {
  TempDir dir;
  const int port = free_port(SOCK_STREAM);
  const fs::path log = dir.path / "log.csv";
  Process serve({"serve", "-c", kExample, "--input", fmt::format("mbdyn://127.0.0.1:{}?listen&time", port), "--log",
                 log.string()},
                dir.path, "serve");
  const int fd = connect_tcp(port);
  ASSERT_GE(fd, 0);
  // 1 kHz for 1.5 s; remember when each frame left.
  std::vector<Clock::time_point> sent;
  const auto start = Clock::now();
  for (int k = 0; k < 1500; ++k) {
    std::this_thread::sleep_until(start + std::chrono::microseconds(1000 * k));
    send_record(fd, strain_record(0.001 * k, 1.0));
    sent.push_back(Clock::now());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto killed = Clock::now();
  serve.signal(SIGKILL);
  EXPECT_EQ(serve.wait(), -2);
  ::close(fd);
  // Frames sent more than 100 ms before the kill must all be in the log.
  int old_enough = 0;
  for (const auto& t : sent)
    if (killed - t > std::chrono::milliseconds(100)) ++old_enough;
  const ShapeCsv shapes = read_shape_csv(log);  // readable: whole rows only
  ASSERT_EQ(shapes.rows.size() % 6, 0u);
  const auto logged = static_cast<int>(shapes.rows.size() / 6);
  EXPECT_GE(logged, old_enough) << "frames logged " << logged << ", frames older than 100 ms " << old_enough;
  EXPECT_LE(logged, 1500);
  for (int k = 0; k < logged; ++k) ASSERT_EQ(shapes.rows[static_cast<std::size_t>(6 * k)].time, 0.001 * k);
}

TEST(ServeFaults, SigtermDrainsAndClosesTheLog) {
  Case c("0.001", "20");  // 20001 frames, played at 2 kHz: far from done when SIGTERM comes
  const fs::path log = c.dir.path / "log.csv", stats = c.dir.path / "stats.json";
  Process serve({"serve", "-c", kExample, "--input", "replay:" + c.strains.string() + "?rate=2000", "--log",
                 log.string(), "--stats-json", stats.string()},
                c.dir.path, "serve");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  serve.signal(SIGTERM);
  EXPECT_EQ(serve.wait(), 0) << serve.err();
  const nlohmann::json s = stats_of(stats);
  const int frames = s["frames"];
  EXPECT_GT(frames, 0);
  EXPECT_LT(frames, c.frames);
  const std::vector<std::string> logged = rows(log), offline = rows(c.offline);
  ASSERT_EQ(logged.size(), static_cast<std::size_t>(frames) * 6);  // every solved frame is in the log
  EXPECT_TRUE(std::equal(logged.begin(), logged.end(), offline.begin()));
}

/// GET path from 127.0.0.1:port; the whole response (headers + body), "" on failure.
std::string http_get(int port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const sockaddr_in a = loopback(port);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return {};
  }
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string response;
  char buf[4096];
  ssize_t n = 0;
  while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) response.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return response;
}

TEST(ServeLiveView, StatsAreServedAtSlashStatsWhileFramesFlow) {
  Case c("0.001", "4");  // 4001 frames at 1 kHz: about 4 s of service
  Process serve({"serve", "-c", kExample, "--input", "replay:" + c.strains.string() + "?rate=1000", "--http",
                 "127.0.0.1:0"},
                c.dir.path, "serve");
  int port = -1;
  for (int i = 0; i < 300 && port < 0; ++i) {  // the bound port is printed on stderr
    const std::string err = serve.err();
    const std::size_t at = err.find("live view at http://127.0.0.1:");
    if (at != std::string::npos) port = std::stoi(err.substr(at + 30));
    else std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(port, 0) << serve.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string response = http_get(port, "/stats");
  const std::size_t body = response.find("\r\n\r\n");
  ASSERT_NE(body, std::string::npos) << response;
  EXPECT_EQ(response.substr(0, 12), "HTTP/1.1 200");
  const nlohmann::json s = nlohmann::json::parse(response.substr(body + 4));
  EXPECT_GT(s["frames"].get<int>(), 0);
  EXPECT_LT(s["frames"].get<int>(), c.frames);
  EXPECT_EQ(s["blades"][0]["name"], "circular-beam");
  EXPECT_TRUE(s["latency_us"].contains("p99"));
  // The merged quantiles are ordered, and with one blade they are that blade's own.
  const auto& lat = s["latency_us"];
  EXPECT_GT(lat["p50"].get<double>(), 0.0);
  EXPECT_LE(lat["p50"].get<double>(), lat["p99"].get<double>());
  EXPECT_LE(lat["p99"].get<double>(), lat["max"].get<double>());
  EXPECT_EQ(lat["max"].get<double>(), s["blades"][0]["latency_us"]["max"].get<double>());
  serve.signal(SIGINT);
  EXPECT_EQ(serve.wait(), 0) << serve.err();
}

// ---- --cpus: the frame threads on their CPUs, every other thread off them -------------------

/// Each thread of process `pid`: its name and the kernel's Cpus_allowed_list for it.
std::vector<std::pair<std::string, std::string>> threads_of(pid_t pid) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& task : fs::directory_iterator(fs::path("/proc") / std::to_string(pid) / "task")) {
    std::string name = read_text(task.path() / "comm");
    if (!name.empty() && name.back() == '\n') name.pop_back();
    std::istringstream status(read_text(task.path() / "status"));
    std::string line, cpus;
    while (std::getline(status, line))
      if (line.rfind("Cpus_allowed_list:", 0) == 0) cpus = line.substr(line.find_first_not_of(" \t", 18));
    out.emplace_back(name, cpus);
  }
  return out;
}

/// This process's CPUs, from the kernel (the same list serve starts with).
std::vector<int> test_cpus() {
  std::istringstream status(read_text("/proc/self/status"));
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("Cpus_allowed_list:", 0) == 0) return parse_cpu_list(line.substr(line.find_first_not_of(" \t", 18)));
  return {};
}

// With --cpus C (the last CPU here), the event loop's thread (bs-frames), or each blade's
// (bs-blade-k), runs on C alone while frames flow, and every other thread of serve (its main
// thread, the logs' writers bs-log, the live view bs-live) on the other CPUs; the frames are
// the offline reconstruction's, bit for bit, and /stats says where they run.
TEST(ServeCpus, FrameThreadsRunOnTheirCpuAndEveryOtherThreadOffIt) {
  const std::vector<int> cpus = test_cpus();
  if (cpus.size() < 2) GTEST_SKIP() << "needs two CPUs (this process may use " << cpus.size() << ")";
  const std::string frames_cpu = std::to_string(cpus.back());
  std::vector<int> rest(cpus.begin(), cpus.end() - 1);
  const std::string others = format_cpu_list(rest);
  Case c("0.001", "3");  // 3001 frames at 1 kHz: 3 s of service to look at
  for (const bool event_loop : {true, false}) {
    const fs::path a = c.dir.path / "a.csv", b = c.dir.path / "b.csv", stats = c.dir.path / "stats.json";
    for (const fs::path& f : {a, b, stats}) fs::remove(f);
    const std::string input = "replay:" + c.strains.string() + "?rate=1000";
    std::vector<std::string> args{"serve", "--cpus", frames_cpu, "--http", "127.0.0.1:0", "--stats-json", stats.string(),
                                  "--blade", fmt::format("config={},input={},log={},name=A", kExample, input, a.string()),
                                  "--blade", fmt::format("config={},input={},log={},name=B", kExample, input, b.string())};
    if (event_loop) args.push_back("--event-loop");
    Process serve(args, c.dir.path, event_loop ? "serve-loop" : "serve-threads");
    // Once the frames flow (the live view is up), look at every thread.
    std::vector<std::pair<std::string, std::string>> seen;
    for (int i = 0; i < 300; ++i) {
      seen = threads_of(serve.pid());
      const auto frame_threads = std::count_if(seen.begin(), seen.end(), [](const auto& t) {
        return t.first == "bs-frames" || t.first.rfind("bs-blade-", 0) == 0;
      });
      const bool live = std::any_of(seen.begin(), seen.end(), [](const auto& t) { return t.first == "bs-live"; });
      if (frame_threads == (event_loop ? 1 : 2) && live) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    int frame_threads = 0, logs = 0, live = 0;
    for (const auto& [name, allowed] : seen) {
      const bool frames = name == "bs-frames" || name.rfind("bs-blade-", 0) == 0;
      frame_threads += frames;
      logs += name == "bs-log";
      live += name == "bs-live";
      EXPECT_EQ(allowed, frames ? frames_cpu : others) << "thread " << name << (event_loop ? " (event loop)" : "");
    }
    EXPECT_EQ(frame_threads, event_loop ? 1 : 2);
    EXPECT_EQ(logs, 2);
    EXPECT_EQ(live, 1);
    EXPECT_NE(serve.err().find(fmt::format("other threads on CPU {}", others)), std::string::npos) << serve.err();
    // The live view keeps serve up after the replays end: stop it once both logs are complete.
    const std::size_t expected = rows(c.offline).size();
    for (int i = 0; i < 2000 && (rows(a).size() < expected || rows(b).size() < expected); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    serve.signal(SIGINT);
    EXPECT_EQ(serve.wait(), 0) << serve.err();
    EXPECT_EQ(rows(a), rows(c.offline));
    EXPECT_EQ(rows(b), rows(c.offline));
    const nlohmann::json st = stats_of(stats);
    EXPECT_EQ(st["cpus"]["frames"], frames_cpu);
    EXPECT_EQ(st["cpus"]["others"], others);
  }
}

TEST(ServeCpus, ACpuListThatIsWrongOrNotAllowedIsRefusedWithExitStatus2) {
  TempDir dir;
  const std::string allowed = format_cpu_list(test_cpus());
  const std::vector<std::pair<std::string, std::string>> cases{
      {"1-0", "--cpus '1-0': the range '1-0' runs backwards"},
      {"one", "--cpus 'one': 'one' is not a CPU number"},
      {"1000", "--cpus 1000: CPU 1000 is not one this process may run on (allowed: " + allowed + ")"}};
  for (const auto& [list, expected] : cases) {
    Process p({"serve", "-c", kExample, "--input", "udp://127.0.0.1:0", "--cpus", list}, dir.path, "p");
    EXPECT_EQ(p.wait(), 2) << list;
    EXPECT_NE(p.err().find(expected), std::string::npos) << p.err();
  }
}

// ---- sensor faults (issue 10) -------------------------------------------------------------

TEST(ServeSensorFaults, ABiasedChannelIsIsolatedLoggedAndShownInStats) {
  // The 5-sensor beam with 3 modes (redundancy everywhere) and a faults: block; a bias of 10
  // sigma on s3_sg1_axial from t = 200 s, replayed through serve with a shape log.
  TempDir dir;
  std::string text = read_text(BEAMSENSE_SOURCE_DIR "/examples/circular-beam-5-sensors.yaml");
  for (std::size_t at = text.find("count: 5"); at != std::string::npos; at = text.find("count: 5"))
    text.replace(at, 8, "count: 3");
  text += "\nfaults: {sigma_axial: 2.0e-6, sigma_shear: 2.0e-6}\n";
  const fs::path config = dir.path / "c.yaml", strains = dir.path / "s.csv", log = dir.path / "shape.csv";
  std::ofstream(config) << text;
  ASSERT_EQ(run({"simulate", "-c", config.string(), "--load", "Fy=60,Fz=150,Mt=40", "--noise-sigma", "2e-6",
                 "--frames", "400", "--strains", strains.string()}, dir.path), 0);
  // Add the bias with the CSV's own column order.
  std::vector<std::string> lines = rows(strains);
  std::vector<std::string> header;
  {
    std::stringstream h(read_text(strains).substr(0, read_text(strains).find('\n')));
    for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  }
  const auto column = static_cast<std::size_t>(std::find(header.begin(), header.end(), "s3_sg1_axial") - header.begin());
  ASSERT_LT(column, header.size());
  std::string out = read_text(strains).substr(0, read_text(strains).find('\n') + 1);
  for (const std::string& line : lines) {
    std::vector<std::string> cells;
    std::stringstream l(line);
    for (std::string cell; std::getline(l, cell, ',');) cells.push_back(cell);
    if (std::stod(cells[0]) >= 200.0) cells[column] = fmt::format("{:.17g}", std::stod(cells[column]) + 2e-5);
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    out += '\n';
  }
  std::ofstream(strains) << out;

  const fs::path stats = dir.path / "stats.json";
  Process serve({"serve", "--blade", fmt::format("config={},input=replay:{},log={},name=A", config.string(),
                                                 strains.string(), log.string()),
                 "--stats-json", stats.string()},
                dir.path, "serve");
  ASSERT_EQ(serve.wait(), 0) << serve.err();
  const std::vector<std::string> faults = rows(dir.path / "shape.faults.csv");
  ASSERT_GE(faults.size(), 2u) << read_text(dir.path / "shape.faults.csv");
  EXPECT_NE(faults[0].find(",s3_sg1_axial,detected,"), std::string::npos) << faults[0];
  EXPECT_NE(faults[1].find(",s3_sg1_axial,isolated,"), std::string::npos) << faults[1];
  EXPECT_GE(std::stod(faults[1]), 200.0);
  EXPECT_LE(std::stod(faults[1]), 250.0);
  const nlohmann::json s = stats_of(stats);
  EXPECT_EQ(s["blades"][0]["faults"]["excluded"], nlohmann::json::array({"s3_sg1_axial"}));
  EXPECT_EQ(s["blades"][0]["faults"]["isolated"], 1);
  EXPECT_EQ(s["frames"], 400);
  // The shape log's last column: the channels left out of each frame.
  const std::string shape = read_text(log);
  EXPECT_EQ(shape.substr(0, shape.find('\n')), "time,xi,v,w,phi,excluded");
  const std::vector<std::string> last = rows(log);
  EXPECT_EQ(last.back().substr(last.back().rfind(',') + 1), "1");
  EXPECT_EQ(last.front().substr(last.front().rfind(',') + 1), "0");
}

TEST(ServeCli, BadInputIsReportedWithExitStatus2) {
  TempDir dir;
  Process p({"serve", "-c", kExample, "--input", "tcp://127.0.0.1:1"}, dir.path, "p");
  EXPECT_EQ(p.wait(), 2);
  EXPECT_NE(p.err().find("'tcp://127.0.0.1:1': unknown scheme"), std::string::npos) << p.err();
  Process q({"serve", "--blade", "config=" + kExample + ",input=replay:x.csv,colour=red"}, dir.path, "q");
  EXPECT_EQ(q.wait(), 2);
  EXPECT_NE(q.err().find("unknown key or value 'colour=red'"), std::string::npos) << q.err();
  Process r({"serve", "-c", kExample, "--input", "replay:" + (dir.path / "missing.csv").string()}, dir.path, "r");
  EXPECT_EQ(r.wait(), 2);
  EXPECT_NE(r.err().find("missing.csv"), std::string::npos) << r.err();
  Process b({"serve", "-c", kExample, "--input", "udp://127.0.0.1:0", "--busy-poll"}, dir.path, "b");
  EXPECT_GE(b.wait(), 100);  // a malformed command line (main.cpp's exit statuses)
  EXPECT_NE(b.err().find("--busy-poll requires --event-loop"), std::string::npos) << b.err();
}

// ---- serve --rotor: four blades of one rotor, with an azimuth channel ------------------------------

/// Four blades of a rotor turning at 1 rev/s under a 1/rev flap-lag-torsion load: blade k's
/// strains at time t are those of the load history (sin 2 pi t') at t' = t + (k-1)/4, i.e. at
/// its own azimuth psi_k = psi_1 + 2 pi (k-1)/4, psi_1 = 2 pi t. Each blade's CSV carries the
/// column `azimuth` (psi_1); one azimuth CSV (time,azimuth) goes with it for replay/multiblade.
struct RotorCase {
  TempDir dir;
  std::vector<fs::path> blades;
  fs::path azimuth;
  int frames = 101;
  explicit RotorCase(int skip_blade = -1, int skip_row = -1, int frame_count = 101) : frames(frame_count) {
    const fs::path history = dir.path / "h.csv", truth = dir.path / "ht.csv";
    EXPECT_EQ(run({"simulate", "-c", kExample, "--load", "Fy=-10000,Fz=-15000,Mt=800", "--history",
                   fmt::format("sin:period=1,duration={}", frames / 100 + 1), "--dt", "0.01", "--strains", history.string(), "--truth",
                   truth.string()},
                  dir.path),
              0);
    std::istringstream in(read_text(history));
    std::string header, line;
    std::getline(in, header);
    std::vector<std::string> data;
    while (std::getline(in, line)) data.push_back(line);
    azimuth = dir.path / "azimuth.csv";
    std::ofstream az(azimuth);
    az << "time,azimuth\n";
    for (int k = 0; k < 4; ++k) {
      blades.push_back(dir.path / fmt::format("b{}.csv", k + 1));
      std::ofstream out(blades.back());
      out << header << ",azimuth\n";
      for (int i = 0; i < frames; ++i) {
        const std::string& own = data[static_cast<std::size_t>(i)];
        const std::string time = own.substr(0, own.find(','));
        const double psi = 2 * std::numbers::pi * std::stod(time);
        if (k == 0) az << time << ',' << fmt::format("{}", psi) << '\n';
        if (k == skip_blade && i == skip_row) continue;
        const std::string& shifted = data[static_cast<std::size_t>(i + 25 * k)];
        out << time << shifted.substr(shifted.find(',')) << ',' << fmt::format("{}", psi) << '\n';
      }
    }
  }
};

/// The shape CSV rows of one blade's log, frame by frame: [frame][point] = {v, w, phi}.
std::vector<std::vector<std::array<double, 3>>> frames_of(const fs::path& log, int points) {
  const ShapeCsv csv = read_shape_csv(log.string());
  std::vector<std::vector<std::array<double, 3>>> out;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    if (i % static_cast<std::size_t>(points) == 0) out.emplace_back();
    out.back().push_back({csv.rows[i].v, csv.rows[i].w, csv.rows[i].phi});
  }
  return out;
}

TEST(ServeRotor, FourReplayBladesGiveTheColemanCoordinatesOfTheirOwnShapes) {
  RotorCase c(-1, -1, 226);  // 2.25 revolutions from psi = 0: two are complete
  std::vector<std::string> args = {"serve", "--rotor", "--rotor-log", (c.dir.path / "mbc.csv").string(), "--rotor-tpp",
                                   (c.dir.path / "tpp.csv").string(), "--rotor-harmonics",
                                   (c.dir.path / "harmonics.csv").string(), "--harmonics", "2",
                                   "--stats-json", (c.dir.path / "stats.json").string()};
  for (int k = 0; k < 4; ++k) {
    args.push_back("--blade");
    args.push_back(fmt::format("config={},input=replay:{},log={},name=b{}", kExample, c.blades[k].string(),
                               (c.dir.path / fmt::format("b{}.log", k + 1)).string(), k + 1));
  }
  Process serve(args, c.dir.path, "serve");
  ASSERT_EQ(serve.wait(), 0) << serve.err();
  const nlohmann::json st = stats_of(c.dir.path / "stats.json");
  EXPECT_EQ(st["rotor"]["frames"], c.frames);
  EXPECT_EQ(st["rotor"]["incomplete"], 0);
  EXPECT_EQ(st["rotor"]["blades"], 4);

  // The Coleman sums evaluated here on the blades' own logs, with psi_k from the azimuth.
  const int P = 6;  // 5 stations + the tip
  std::vector<std::vector<std::vector<std::array<double, 3>>>> blades;
  for (int k = 0; k < 4; ++k) blades.push_back(frames_of(c.dir.path / fmt::format("b{}.log", k + 1), P));
  const StrainCsv az = read_strain_csv((c.azimuth).string(), {"azimuth"});
  std::istringstream mbc(read_text(c.dir.path / "mbc.csv"));
  std::string line;
  std::getline(mbc, line);
  EXPECT_EQ(line, "time,xi,v_0,v_1c,v_1s,v_d,w_0,w_1c,w_1s,w_d,phi_0,phi_1c,phi_1s,phi_d");
  double max_w = 0, max_other_w = 0;
  for (int f = 0; f < c.frames; ++f) {
    const double psi1 = az.values(f, 0);
    for (int j = 0; j < P; ++j) {
      ASSERT_TRUE(std::getline(mbc, line)) << "frame " << f;
      std::vector<double> got;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) got.push_back(std::stod(x));
      ASSERT_EQ(got.size(), 14u);
      EXPECT_DOUBLE_EQ(got[0], az.time[static_cast<std::size_t>(f)]);
      for (int q = 0; q < 3; ++q) {
        double c0 = 0, c1 = 0, s1 = 0, d = 0, scale = 0;
        for (int k = 0; k < 4; ++k) {
          const double x = blades[k][static_cast<std::size_t>(f)][static_cast<std::size_t>(j)][static_cast<std::size_t>(q)];
          const double psi = psi1 + 2 * std::numbers::pi * k / 4;
          c0 += x / 4;
          c1 += x * std::cos(psi) / 2;
          s1 += x * std::sin(psi) / 2;
          d += (k % 2 ? -x : x) / 4;
          scale = std::max(scale, std::abs(x));
        }
        const double tol = 1e-13 * scale + 1e-300;
        EXPECT_NEAR(got[2 + 4 * q], c0, tol);
        EXPECT_NEAR(got[3 + 4 * q], c1, tol);
        EXPECT_NEAR(got[4 + 4 * q], s1, tol);
        EXPECT_NEAR(got[5 + 4 * q], d, tol);
        if (q == 1 && j == P - 1) {
          max_w = std::max(max_w, std::abs(s1));
          max_other_w = std::max({max_other_w, std::abs(c0), std::abs(c1), std::abs(d)});
        }
      }
    }
  }
  EXPECT_FALSE(std::getline(mbc, line));
  // Byte for byte what the offline `beamsense multiblade` makes of the blades' logs.
  std::vector<std::string> offline = {"multiblade", "--azimuth", c.azimuth.string(), "--shapes", "", "--out",
                                      (c.dir.path / "offline.csv").string()};
  for (int k = 0; k < 4; ++k) offline[4] += (k ? "," : "") + (c.dir.path / fmt::format("b{}.log", k + 1)).string();
  ASSERT_EQ(run(offline, c.dir.path, "multiblade"), 0);
  EXPECT_EQ(read_text(c.dir.path / "mbc.csv"), read_text(c.dir.path / "offline.csv"));
  // A 1/rev sine load: the tip flap is all in w_1s (the rest is the 2nd-order kinematics).
  EXPECT_GT(max_w, 0.03);
  EXPECT_LT(max_other_w, 1e-3 * max_w);
  // The tip-path plane: beta_k = w_k(tip) / L (no hub radius, no precone in the config),
  // beta_0 = mean, beta_1c / beta_1s = (2/N) sum beta_k cos / sin psi_k.
  const StrainCsv tpp = read_strain_csv((c.dir.path / "tpp.csv").string(), {"azimuth", "coning", "longitudinal", "lateral"});
  ASSERT_EQ(tpp.time.size(), static_cast<std::size_t>(c.frames));
  const double L = 0.91;
  for (int f = 0; f < c.frames; ++f) {
    const double psi1 = az.values(f, 0);
    double b0 = 0, b1c = 0, b1s = 0;
    for (int k = 0; k < 4; ++k) {
      const double beta = blades[k][static_cast<std::size_t>(f)][P - 1][1] / L;
      const double psi = psi1 + 2 * std::numbers::pi * k / 4;
      b0 += beta / 4;
      b1c += beta * std::cos(psi) / 2;
      b1s += beta * std::sin(psi) / 2;
    }
    EXPECT_DOUBLE_EQ(tpp.values(f, 0), psi1);
    EXPECT_NEAR(tpp.values(f, 1), b0, 1e-14);
    EXPECT_NEAR(tpp.values(f, 2), b1c, 1e-14);
    EXPECT_NEAR(tpp.values(f, 3), b1s, 1e-14);
  }
  // Per-rev harmonics of revolutions 0 and 1 (frames 0..99 and 100..199, 100 equally spaced
  // samples each; psi_1 starts on a turn): the DFT of each blade's tip w, evaluated here at
  // the blade's own azimuth.
  const StrainCsv h = read_strain_csv((c.dir.path / "harmonics.csv").string(),
                                      {"revolution", "blade", "samples", "w_mean", "w_1c", "w_1s", "w_2c", "w_2s"});
  ASSERT_EQ(h.time.size(), 8u);
  for (int row = 0; row < 8; ++row) {
    const int rev = row / 4, k = row % 4;
    EXPECT_EQ(h.values(row, 0), rev);
    EXPECT_EQ(h.values(row, 1), k + 1.0);
    EXPECT_EQ(h.values(row, 2), 100.0);
    double mean = 0, a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
    for (int f = 100 * rev; f < 100 * rev + 100; ++f) {
      const double x = blades[k][static_cast<std::size_t>(f)][P - 1][1];
      const double psi = az.values(f, 0) + 2 * std::numbers::pi * k / 4;
      mean += x / 100;
      for (int n = 1; n <= 2; ++n) {
        a[n] += 2 * x * std::cos(n * psi) / 100;
        b[n] += 2 * x * std::sin(n * psi) / 100;
      }
    }
    EXPECT_NEAR(h.values(row, 3), mean, 1e-12);
    EXPECT_NEAR(h.values(row, 4), a[1], 1e-12);
    EXPECT_NEAR(h.values(row, 5), b[1], 1e-12);
    EXPECT_NEAR(h.values(row, 6), a[2], 1e-12);
    EXPECT_NEAR(h.values(row, 7), b[2], 1e-12);
  }
  EXPECT_GT(std::abs(h.values(0, 5)), 0.03);  // the 1/rev flap
}

TEST(ServeRotor, StreamedBladesWithTheAzimuthFromReplayAndOneRecordMissing) {
  // Blade 3 lacks the record of frame 40: that one time is given up (incomplete), every
  // other frame is written, the same as from the complete replay files.
  RotorCase full;
  RotorCase c(2, 40);
  std::vector<std::string> args = {"serve", "--rotor", "--rotor-log", (c.dir.path / "mbc.csv").string(), "--stats-json",
                                   (c.dir.path / "stats.json").string(), "--connect-timeout", "20"};
  std::vector<int> ports;
  for (int k = 0; k < 4; ++k) {
    ports.push_back(free_port(SOCK_STREAM));
    args.push_back("--blade");
    args.push_back(fmt::format("config={},input=mbdyn://127.0.0.1:{}?listen&time,name=b{}", kExample, ports.back(), k + 1));
  }
  Process serve(args, c.dir.path, "serve");
  std::vector<std::unique_ptr<Process>> replays;
  for (int k = 0; k < 4; ++k) {
    // Blade 3's file has no row 40, so its azimuth comes from its own column (the same psi_1).
    const fs::path own_azimuth = c.dir.path / fmt::format("az{}.csv", k + 1);
    {
      const StrainCsv a = read_strain_csv(c.blades[k].string(), {"azimuth"});
      std::ofstream out(own_azimuth);
      out << "time,azimuth\n";
      for (std::size_t i = 0; i < a.time.size(); ++i)
        out << fmt::format("{},{}\n", a.time[i], a.values(static_cast<Eigen::Index>(i), 0));
    }
    replays.push_back(std::make_unique<Process>(
        std::vector<std::string>{"replay", "--strains", c.blades[k].string(), "--config", kExample, "--azimuth",
                                 own_azimuth.string(), "--as", fmt::format("mbdyn://127.0.0.1:{}?time", ports[k]),
                                 "--rate", "1000", "--connect-timeout", "20"},
        c.dir.path, fmt::format("replay{}", k + 1)));
  }
  for (auto& r : replays) EXPECT_EQ(r->wait(), 0) << r->err();
  ASSERT_EQ(serve.wait(), 0) << serve.err();
  const nlohmann::json st = stats_of(c.dir.path / "stats.json");
  EXPECT_EQ(st["rotor"]["frames"], c.frames - 1);
  EXPECT_EQ(st["rotor"]["incomplete"], 1);

  // Reference: the complete files through replay inputs.
  std::vector<std::string> ref = {"serve", "--rotor", "--rotor-log", (full.dir.path / "mbc.csv").string()};
  for (int k = 0; k < 4; ++k) {
    ref.push_back("--blade");
    ref.push_back(fmt::format("config={},input=replay:{}", kExample, full.blades[k].string()));
  }
  ASSERT_EQ(run(ref, full.dir.path, "ref"), 0);
  std::vector<std::string> expected = rows(full.dir.path / "mbc.csv");
  const std::string missing_time = expected[40 * 6].substr(0, expected[40 * 6].find(','));
  std::erase_if(expected, [&](const std::string& r) { return r.substr(0, r.find(',')) == missing_time; });
  EXPECT_EQ(rows(c.dir.path / "mbc.csv"), expected);  // bit for bit
}

TEST(ServeRotor, BadRotorInputIsReportedWithTheFileAndField) {
  RotorCase c;
  // A replay file without the azimuth column.
  const fs::path no_azimuth = c.dir.path / "plain.csv";
  ASSERT_EQ(run({"simulate", "-c", kExample, "--load", "Fz=-100", "--strains", no_azimuth.string()}, c.dir.path), 0);
  std::vector<std::string> args = {"serve", "--rotor"};
  for (int k = 0; k < 4; ++k) {
    args.push_back("--blade");
    args.push_back(fmt::format("config={},input=replay:{}", kExample, (k == 1 ? no_azimuth : c.blades[k]).string()));
  }
  Process p(args, c.dir.path, "p");
  EXPECT_EQ(p.wait(), 2);
  EXPECT_NE(p.err().find("plain.csv"), std::string::npos) << p.err();
  EXPECT_NE(p.err().find("azimuth"), std::string::npos) << p.err();

  // Blades at other points.
  const fs::path other = c.dir.path / "other.yaml";
  {
    std::string text = read_text(kExample);
    const std::size_t at = text.find("length:");
    ASSERT_NE(at, std::string::npos);
    const std::size_t end = text.find('\n', at);
    text.replace(at, end - at, "length: 1.2");
    std::ofstream(other) << text;
  }
  args = {"serve", "--rotor"};
  for (int k = 0; k < 4; ++k) {
    args.push_back("--blade");
    args.push_back(fmt::format("config={},input=replay:{},name=b{}", (k == 3 ? other.string() : kExample),
                               c.blades[k].string(), k + 1));
  }
  Process q(args, c.dir.path, "q");
  EXPECT_EQ(q.wait(), 2);
  EXPECT_NE(q.err().find("other.yaml"), std::string::npos) << q.err();
  EXPECT_NE(q.err().find("expected one blade length"), std::string::npos) << q.err();

  // Replay files and streams in one rotor.
  args = {"serve", "--rotor", "--connect-timeout", "1"};
  for (int k = 0; k < 4; ++k) {
    args.push_back("--blade");
    args.push_back(k == 2 ? fmt::format("config={},input=udp://127.0.0.1:{},name=b3", kExample, free_port(SOCK_DGRAM))
                          : fmt::format("config={},input=replay:{},name=b{}", kExample, c.blades[k].string(), k + 1));
  }
  Process m(args, c.dir.path, "m");
  EXPECT_EQ(m.wait(), 2);
  EXPECT_NE(m.err().find("expected every blade of the rotor from replay: files or every blade from streams"),
            std::string::npos)
      << m.err();

  // Rotor outputs without --rotor.
  Process r({"serve", "-c", kExample, "--input", "replay:" + c.blades[0].string(), "--rotor-log", "x.csv"}, c.dir.path, "r");
  EXPECT_GE(r.wait(), 100);
  EXPECT_NE(r.err().find("--rotor-log requires --rotor"), std::string::npos) << r.err();

  // replay --azimuth with other times than the strains.
  const fs::path shifted = c.dir.path / "shifted.csv";
  std::ofstream(shifted) << "time,azimuth\n0.5,0\n";
  Process s({"replay", "--strains", no_azimuth.string(), "--azimuth", shifted.string(), "--as", "udp://127.0.0.1:9"},
            c.dir.path, "s");
  EXPECT_EQ(s.wait(), 2);
  EXPECT_NE(s.err().find("shifted.csv"), std::string::npos) << s.err();
}

// ---- simulate --history (the input of the figures 5.52-5.54 reproduction) -----------------------------

TEST(SimulateHistory, FramesFollowTheSineOfTheLoad) {
  TempDir dir;
  const fs::path hs = dir.path / "h.csv", ht = dir.path / "ht.csv", ss = dir.path / "s.csv", st = dir.path / "st.csv";
  const std::string load = "Fy=150000,Fz=150000,Mt=-10000";
  ASSERT_EQ(run({"simulate", "-c", kExample, "--load", load, "--history", "sin:period=20,duration=40", "--dt", "0.5",
                 "--strains", hs.string(), "--truth", ht.string()},
                dir.path),
            0);
  ASSERT_EQ(run({"simulate", "-c", kExample, "--load", load, "--strains", ss.string(), "--truth", st.string()},
                dir.path),
            0);
  const std::vector<std::string> names = load_config(kExample).layout.channel_names();
  const StrainCsv h = read_strain_csv(hs, names), s = read_strain_csv(ss, names);
  ASSERT_EQ(h.time.size(), 81u);  // t = 0, 0.5, ..., 40 s
  EXPECT_EQ(h.time[1], 0.5);
  EXPECT_EQ(h.time.back(), 40.0);
  for (Eigen::Index c = 0; c < s.values.cols(); ++c) {
    const double amplitude = s.values(0, c);
    EXPECT_EQ(h.values(0, c), 0.0);
    EXPECT_NEAR(h.values(10, c), amplitude, 1e-15 * std::fabs(amplitude));    // t = 5 s: sin = 1
    EXPECT_NEAR(h.values(30, c), -amplitude, 1e-15 * std::fabs(amplitude));   // t = 15 s: sin = -1
    EXPECT_NEAR(h.values(5, c), amplitude * std::sqrt(0.5), 1e-14 * std::fabs(amplitude));  // t = 2.5 s
    EXPECT_NEAR(h.values(20, c), 0.0, 1e-14 * std::fabs(amplitude));          // t = 10 s
  }
  const ShapeCsv ts = read_shape_csv(st), th = read_shape_csv(ht);
  const std::size_t P = ts.rows.size();
  ASSERT_EQ(th.rows.size(), 81 * P);
  for (std::size_t p = 0; p < P; ++p) {
    EXPECT_NEAR(th.rows[10 * P + p].w, ts.rows[p].w, 1e-15 * std::fabs(ts.rows[p].w));
    EXPECT_NEAR(th.rows[30 * P + p].phi, -ts.rows[p].phi, 1e-15 * std::fabs(ts.rows[p].phi));
    EXPECT_EQ(th.rows[30 * P + p].time, 15.0);
  }
  Process bad({"simulate", "-c", kExample, "--load", load, "--history", "sin:period=0", "--dt", "1", "--strains",
               (dir.path / "x.csv").string()},
              dir.path, "bad");
  EXPECT_EQ(bad.wait(), 2);
  EXPECT_NE(bad.err().find("--history 'sin:period=0': '0' is not a positive number"), std::string::npos) << bad.err();
  Process both({"simulate", "-c", kExample, "--load", load, "--history", "sin:period=1,duration=1", "--frames", "3",
                "--dt", "1", "--strains", (dir.path / "x.csv").string()},
               dir.path, "both");
  EXPECT_GE(both.wait(), 100);  // CLI11: --history excludes --frames
}

}  // namespace
