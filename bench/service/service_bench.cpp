// service_bench: drives `beamsense serve` on loopback with several blades (default 4) at a
// given rate (default 10 kHz each) for a given time (default 60 s) and prints a table:
// frames sent / solved / output, drops, bad frames, latency from receipt to output
// (p50/p99/max, serve's own histogram) and serve's CPU use (getrusage of the child).
//
//   service_bench [--seconds 60] [--rate 10000] [--blades 4] [--transport tcp|udp] [--rt-priority N]
//                 [--event-loop] [--busy-poll] [--no-live-view] [--rotor] [--cpus LIST] [--cli PATH]
//
// --rotor: the blades are one rotor turning at 1 rev/s (the load's period): every record
// carries the azimuth psi_1 = 2 pi t, blade b's frames are the load at its own azimuth
// (shifted by b/N of a period), and serve runs --rotor with its multiblade output on UDP to
// the collector and the rotor logs. The table adds the rotor frames, the ones given up, the
// rotor output's latency, and how far the tip w_0/w_1c/w_1s/w_d of the rotor output are from
// the Coleman sums evaluated here on the blades' own output datagrams.
//
// Each blade: input mbdyn://127.0.0.1:P?listen&time (or udp://), output udp:// to a collector
// in this program, log to a temporary file (rotated at 16 MiB, one kept); serve runs the live
// view on an ephemeral port (every frame published to it) unless --no-live-view.
// --event-loop / --busy-poll are passed to serve.
// --cpus LIST is passed to serve (its frame threads on LIST, its other threads on the rest),
// and this program's own threads (the senders and the collector: the acquisition and the
// consumer) run on the rest too, as on a bench where the acquisition is kept off the
// service's cores (docs/realtime.md "A core for the frames").
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "beamsense/io/config.hpp"
#include "beamsense/service/cpu_placement.hpp"
#include "beamsense/simulate/simulate.hpp"
#include "beamsense/stream/stream.hpp"
#include "loopback.hpp"  // free_port, loopback

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace beamsense;

using beamsense::test::free_port;
using beamsense::test::loopback;

std::string arg(int argc, char** argv, const std::string& name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == name) return argv[i + 1];
  return fallback;
}

/// The driver's own threads: SCHED_FIFO just below serve's when --rt-priority is given, so that
/// the load on a shared machine does not starve the senders and the collector either.
void driver_priority(const std::string& rt_priority) {
  if (rt_priority.empty()) return;
  sched_param p{};
  p.sched_priority = std::max(1, std::stoi(rt_priority) - 1);
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = std::stod(arg(argc, argv, "--seconds", "60"));
  const double rate = std::stod(arg(argc, argv, "--rate", "10000"));
  const int blades = std::stoi(arg(argc, argv, "--blades", "4"));
  const std::string transport = arg(argc, argv, "--transport", "tcp");
  const std::string config_path = arg(argc, argv, "--config", BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml");
  std::string cli = arg(argc, argv, "--cli", (fs::read_symlink("/proc/self/exe").parent_path() / "beamsense").string());
  const std::string rt_priority = arg(argc, argv, "--rt-priority", "");
  const std::string cpus = arg(argc, argv, "--cpus", "");
  CpuPlacement driver_placement;  // with --cpus: others is where the senders and the collector run
  if (!cpus.empty()) {  // checked before serve starts
    try {
      driver_placement = plan_cpu_placement(parse_cpu_list(cpus), allowed_cpus());
    } catch (const std::exception& e) {
      fmt::print(stderr, "service_bench: {}\n", e.what());
      return 2;
    }
    if (driver_placement.others.empty()) {
      fmt::print(stderr, "service_bench: --cpus {}: no other CPU is left for the senders and the collector\n", cpus);
      return 2;
    }
  }
  const auto flag = [&](const std::string& name) {
    for (int i = 1; i < argc; ++i)
      if (argv[i] == name) return true;
    return false;
  };
  const bool event_loop = flag("--event-loop"), busy_poll = flag("--busy-poll"), live_view = !flag("--no-live-view");
  const bool rotor = flag("--rotor");
  if (transport != "tcp" && transport != "udp") {
    fmt::print(stderr, "service_bench: --transport must be tcp or udp\n");
    return 2;
  }
  ::signal(SIGPIPE, SIG_IGN);

  // Frames: the large load case 2 of the thesis as a 1 Hz sine, one period cycled.
  const Config config = load_config(config_path);
  const AnalyticalCantilever beam(config.beam, *config.section, *config.material, TipLoad{150e3, 150e3, -10e3});
  Eigen::VectorXd amplitude(static_cast<Eigen::Index>(config.layout.channel_names().size()));
  beam.strains(config.layout, StrainModel::linear, amplitude);
  const auto n = static_cast<std::size_t>(amplitude.size());
  const int period = static_cast<int>(rate);  // frames per 1 s period
  std::vector<double> frames(static_cast<std::size_t>(period) * n);
  for (int k = 0; k < period; ++k)
    for (std::size_t c = 0; c < n; ++c)
      frames[static_cast<std::size_t>(k) * n + c] =
          amplitude[static_cast<Eigen::Index>(c)] * std::sin(2 * std::numbers::pi * k / period);

  char dir_name[] = "/tmp/beamsense-bench-XXXXXX";
  const fs::path dir = ::mkdtemp(dir_name);
  std::vector<int> in_ports, out_ports;
  std::vector<std::string> args{cli, "serve", "--stats-json", (dir / "stats.json").string(), "--connect-timeout",
                                "30", "--log-max-mb", "16", "--log-keep", "1"};
  if (!rt_priority.empty()) {
    args.push_back("--rt-priority");
    args.push_back(rt_priority);
  }
  if (event_loop) args.push_back("--event-loop");
  if (busy_poll) args.push_back("--busy-poll");
  if (!cpus.empty()) {
    args.push_back("--cpus");
    args.push_back(cpus);
  }
  if (live_view) {
    args.push_back("--http");
    args.push_back("127.0.0.1:0");
  }
  int rotor_port = -1;
  if (rotor) {
    rotor_port = free_port(SOCK_DGRAM);
    for (const std::string& a : {std::string("--rotor"), std::string("--rotor-output"),
                                 fmt::format("udp://127.0.0.1:{}", rotor_port), std::string("--rotor-log"),
                                 (dir / "mbc.csv").string(), std::string("--rotor-tpp"), (dir / "tpp.csv").string()})
      args.push_back(a);
  }
  for (int b = 0; b < blades; ++b) {
    in_ports.push_back(free_port(transport == "tcp" ? SOCK_STREAM : SOCK_DGRAM));
    out_ports.push_back(free_port(SOCK_DGRAM));
    args.push_back("--blade");
    args.push_back(fmt::format("config={},input={},output=udp://127.0.0.1:{},log={},name=blade{}", config_path,
                               transport == "tcp" ? fmt::format("mbdyn://127.0.0.1:{}?listen&time", in_ports[b])
                                                  : fmt::format("udp://127.0.0.1:{}", in_ports[b]),
                               out_ports[b], (dir / fmt::format("log{}.csv", b)).string(), b + 1));
  }
  // Collectors of the output datagrams (bound before serve starts sending); the rotor's last.
  std::vector<int> out_fds;
  if (rotor) out_ports.push_back(rotor_port);
  for (const int port : out_ports) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    const int big = 8 << 20;
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
    const sockaddr_in a = loopback(port);
    ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    out_fds.push_back(fd);
  }
  const int points = static_cast<int>(config.layout.stations.size()) + 1;  // the stations and the tip (last)
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, (dir / "serve.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, cli.c_str(), &fa, nullptr, cargv.data(), environ) != 0) {
    fmt::print(stderr, "service_bench: cannot run {}\n", cli);
    return 2;
  }
  if (!cpus.empty()) {
    // After the spawn (serve needs the whole set to place itself): the collector and the
    // senders started below inherit this thread's CPUs.
    if (const std::string why = pin_this_thread(driver_placement.others); !why.empty()) {
      fmt::print(stderr, "service_bench: --cpus {}: cannot move the senders to CPU {}: {}\n", cpus,
                 format_cpu_list(driver_placement.others), why);
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
      return 2;
    }
  }
  if (transport == "udp") std::this_thread::sleep_for(std::chrono::milliseconds(500));

  const auto total = static_cast<std::int64_t>(std::llround(seconds * rate));
  const Clock::time_point start = Clock::now() + std::chrono::milliseconds(300);
  // End to end: when each frame was handed to send() and when its output datagram reached
  // the collector (ns since start), to tell serve's own latency from the whole path's.
  std::vector<std::unique_ptr<std::atomic<std::int64_t>[]>> sent_at;
  std::vector<std::vector<double>> end_to_end_us(static_cast<std::size_t>(blades));
  for (int b = 0; b < blades; ++b) {
    sent_at.push_back(std::make_unique<std::atomic<std::int64_t>[]>(static_cast<std::size_t>(total)));
    end_to_end_us[static_cast<std::size_t>(b)].reserve(static_cast<std::size_t>(total));
  }
  // --rotor: each blade's output tip w per frame, and the rotor output's tip coordinates and
  // end-to-end latency (from the last blade's send of that frame).
  std::vector<double> tip_w, rotor_tip;
  std::vector<double> rotor_e2e_us;
  std::atomic<std::uint64_t> rotor_received{0};
  if (rotor) {
    tip_w.assign(static_cast<std::size_t>(total * blades), NAN);
    rotor_tip.assign(static_cast<std::size_t>(total * blades), NAN);
    rotor_e2e_us.reserve(static_cast<std::size_t>(total));
  }
  const auto since_start = [&] { return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count(); };
  std::atomic<bool> done{false};
  std::vector<std::atomic<std::uint64_t>> received(static_cast<std::size_t>(blades));
  std::thread collector([&] {
    driver_priority(rt_priority);
    std::vector<pollfd> p;
    for (const int fd : out_fds) p.push_back({fd, POLLIN, 0});
    std::vector<unsigned char> buf(65536);
    while (!done.load()) {
      if (::poll(p.data(), p.size(), 50) <= 0) continue;
      for (std::size_t b = 0; b < p.size(); ++b)
        while (::recv(out_fds[b], buf.data(), buf.size(), MSG_DONTWAIT) > 0) {
          const std::int64_t now = since_start();
          stream::UdpHeader h;
          if (stream::decode_header(buf.data(), buf.size(), h) && !(h.flags & stream::udp_flag_end)) {
            const std::int64_t k = std::llround(h.time * rate);  // the record's time is k / rate
            if (rotor && b == static_cast<std::size_t>(blades)) {
              // psi, beta_0, beta_1c, beta_1s, then v_0[P] .. v_d[P], w_0[P] .. (docs/realtime.md)
              rotor_received.fetch_add(1);
              if (k < 0 || k >= total) continue;
              for (int c = 0; c < blades; ++c)
                rotor_tip[static_cast<std::size_t>(k * blades + c)] =
                    stream::datagram_value(buf.data(), static_cast<std::size_t>(4 + (blades + c) * points + points - 1));
              std::int64_t last = 0;
              for (int q = 0; q < blades; ++q)
                last = std::max(last, sent_at[static_cast<std::size_t>(q)][static_cast<std::size_t>(k)].load(std::memory_order_relaxed));
              if (rotor_e2e_us.size() < rotor_e2e_us.capacity()) rotor_e2e_us.push_back(1e-3 * static_cast<double>(now - last));
              continue;
            }
            received[b].fetch_add(1);
            if (rotor && k >= 0 && k < total)  // values v[P], w[P], phi[P]: the tip w is w[P - 1]
              tip_w[static_cast<std::size_t>(k * blades) + b] = stream::datagram_value(buf.data(), static_cast<std::size_t>(2 * points - 1));
            auto& e2e = end_to_end_us[b];
            if (k >= 0 && k < total && e2e.size() < e2e.capacity())
              e2e.push_back(1e-3 * static_cast<double>(now - sent_at[b][static_cast<std::size_t>(k)].load(std::memory_order_relaxed)));
          }
        }
    }
  });

  std::vector<std::int64_t> sent(static_cast<std::size_t>(blades), 0);
  std::vector<double> worst_late_us(static_cast<std::size_t>(blades), 0);
  std::vector<std::thread> senders;
  for (int b = 0; b < blades; ++b)
    senders.emplace_back([&, b] {
      driver_priority(rt_priority);
      int fd = -1;
      if (transport == "tcp") {
        const sockaddr_in a = loopback(in_ports[b]);
        for (int tries = 0; tries < 3000 && fd < 0; ++tries) {
          fd = ::socket(AF_INET, SOCK_STREAM, 0);
          if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
            ::close(fd);
            fd = -1;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
          }
        }
        const int one = 1;
        if (fd >= 0) ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      } else {
        fd = ::socket(AF_INET, SOCK_DGRAM, 0);
        const sockaddr_in a = loopback(in_ports[b]);
        ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
      }
      if (fd < 0) return;
      const std::size_t values = n + (rotor ? 1 : 0);  // + the azimuth
      std::vector<double> record(values + 1), own(values);
      std::vector<unsigned char> dg(stream::udp_header_size + 8 * values);
      const int shift = rotor ? b * period / blades : 0;  // blade b sits b/N of a revolution ahead
      for (std::int64_t k = 0; k < total; ++k) {
        const auto due = start + std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 * k / rate));
        std::this_thread::sleep_until(due);
        const double late = std::chrono::duration<double, std::micro>(Clock::now() - due).count();
        if (late > worst_late_us[b]) worst_late_us[b] = late;
        const double* load = frames.data() + static_cast<std::size_t>((k + shift) % period) * n;
        std::copy(load, load + n, own.begin());
        if (rotor) own[n] = 2 * std::numbers::pi * static_cast<double>(k % period) / period;  // psi_1, 1 rev/s
        const double* f = own.data();
        sent_at[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)].store(since_start(), std::memory_order_relaxed);
        bool ok = false;
        if (transport == "tcp") {
          record[0] = static_cast<double>(k) / rate;
          std::copy(f, f + values, record.begin() + 1);
          ok = ::send(fd, record.data(), record.size() * 8, MSG_NOSIGNAL) == static_cast<ssize_t>(record.size() * 8);
        } else {
          stream::UdpHeader h;
          h.sequence = static_cast<std::uint64_t>(k);
          h.time = static_cast<double>(k) / rate;
          h.count = static_cast<std::uint32_t>(values);
          const std::size_t size = stream::encode_datagram(dg.data(), dg.size(), h, f);
          ok = ::send(fd, dg.data(), size, 0) == static_cast<ssize_t>(size);
        }
        if (!ok) break;
        ++sent[b];
      }
      if (transport == "udp") {
        stream::UdpHeader h;
        h.flags = stream::udp_flag_end;
        h.sequence = static_cast<std::uint64_t>(total);
        const std::size_t size = stream::encode_datagram(dg.data(), dg.size(), h, nullptr);
        for (int i = 0; i < 3; ++i) ::send(fd, dg.data(), size, 0);
      }
      ::close(fd);
    });
  for (auto& t : senders) t.join();
  int status = 0;
  ::waitpid(pid, &status, 0);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  done = true;
  collector.join();
  rusage ru{};
  ::getrusage(RUSAGE_CHILDREN, &ru);
  const double cpu = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);

  std::ifstream in(dir / "stats.json");
  if (!in || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream err(dir / "serve.err");
    fmt::print(stderr, "service_bench: serve failed (status {}):\n{}\n", status,
               std::string(std::istreambuf_iterator<char>(err), {}));
    return 1;
  }
  const nlohmann::json stats = nlohmann::json::parse(in);
  double load[3] = {0, 0, 0};
  ::getloadavg(load, 3);
  fmt::print("service_bench: {} blades x {:.0f} Hz for {:.0f} s over {} loopback{}{}{}{}, log{}, {} cores, load average {:.1f}\n",
             blades, rate, seconds, transport, rt_priority.empty() ? "" : ", serve SCHED_FIFO " + rt_priority,
             event_loop ? ", --event-loop" : ", a thread per blade", busy_poll ? " --busy-poll" : "",
             cpus.empty() ? "" : fmt::format(", --cpus {} (senders and collector on CPU {})", cpus, format_cpu_list(driver_placement.others)),
             live_view ? " and live view" : "", std::thread::hardware_concurrency(), load[0]);
  fmt::print("{:<8} {:>9} {:>9} {:>9} {:>6} {:>5} {:>5} {:>9} {:>9} {:>9} {:>12}\n", "blade", "sent", "solved",
             "output", "drops", "bad", "late", "p50 [us]", "p99 [us]", "max [us]", "sender lag");
  std::uint64_t all_drops = 0;
  for (int b = 0; b < blades; ++b) {
    const auto& s = stats["blades"][static_cast<std::size_t>(b)];
    const std::uint64_t lost = static_cast<std::uint64_t>(sent[b]) - s["frames"].get<std::uint64_t>();
    all_drops += lost + s["drops"].get<std::uint64_t>();
    fmt::print("{:<8} {:>9} {:>9} {:>9} {:>6} {:>5} {:>5} {:>9.0f} {:>9.0f} {:>9.0f} {:>9.0f} us\n",
               s["name"].get<std::string>(), sent[b], s["frames"].get<std::uint64_t>(), received[b].load(),
               s["drops"].get<std::uint64_t>() + lost, s["bad_frames"].get<std::uint64_t>(),
               s["out_of_order"].get<std::uint64_t>(), s["latency_us"]["p50"].get<double>(),
               s["latency_us"]["p99"].get<double>(), s["latency_us"]["max"].get<double>(), worst_late_us[b]);
  }
  fmt::print("{:<8} {:>9} {:>9} {:>9} {:>6} {:>5} {:>5} {:>9.0f} {:>9.0f} {:>9.0f}\n", "all", "", "",
             "", all_drops, stats["bad_frames"].get<std::uint64_t>(), stats["out_of_order"].get<std::uint64_t>(),
             stats["latency_us"]["p50"].get<double>(), stats["latency_us"]["p99"].get<double>(),
             stats["latency_us"]["max"].get<double>());
  std::vector<double> e2e;
  for (const auto& v : end_to_end_us) e2e.insert(e2e.end(), v.begin(), v.end());
  if (!e2e.empty()) {
    std::sort(e2e.begin(), e2e.end());
    const auto at = [&](double q) { return e2e[static_cast<std::size_t>(q * static_cast<double>(e2e.size() - 1))]; };
    fmt::print("end to end (the sender's send() to the collector's recv(), the benchmark's threads included): "
               "p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us over {} frames\n",
               at(0.5), at(0.99), e2e.back(), e2e.size());
  }
  std::uint64_t rotor_lost = 0;
  if (rotor) {
    const auto& r = stats["rotor"];
    // The Coleman sums of the blades' own tip w at the same frame, against the rotor output.
    double worst = 0, scale = 0;
    std::int64_t checked = 0;
    for (std::int64_t k = 0; k < total; ++k) {
      const double psi1 = 2 * std::numbers::pi * static_cast<double>(k % period) / period;
      bool complete = !std::isnan(rotor_tip[static_cast<std::size_t>(k * blades)]);
      for (int b = 0; b < blades && complete; ++b) complete = !std::isnan(tip_w[static_cast<std::size_t>(k * blades + b)]);
      if (!complete) continue;
      ++checked;
      std::vector<double> expect(static_cast<std::size_t>(blades), 0.0);
      for (int b = 0; b < blades; ++b) {
        const double x = tip_w[static_cast<std::size_t>(k * blades + b)], psi = psi1 + 2 * std::numbers::pi * b / blades;
        scale = std::max(scale, std::abs(x));
        expect[0] += x / blades;
        for (int h = 1; 2 * h < blades; ++h) {
          expect[static_cast<std::size_t>(2 * h - 1)] += 2.0 / blades * x * std::cos(h * psi);
          expect[static_cast<std::size_t>(2 * h)] += 2.0 / blades * x * std::sin(h * psi);
        }
        if (blades % 2 == 0) expect[static_cast<std::size_t>(blades - 1)] += (b % 2 ? -x : x) / blades;
      }
      for (int c = 0; c < blades; ++c)
        worst = std::max(worst, std::abs(expect[static_cast<std::size_t>(c)] - rotor_tip[static_cast<std::size_t>(k * blades + c)]));
    }
    rotor_lost = static_cast<std::uint64_t>(total) - r["frames"].get<std::uint64_t>();
    fmt::print("rotor: {} frames of {} ({} given up, {} late), {} output datagrams; serve's latency (last blade's "
               "receipt to rotor output) p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us\n",
               r["frames"].get<std::uint64_t>(), total, r["incomplete"].get<std::uint64_t>(), r["late"].get<std::uint64_t>(),
               rotor_received.load(), r["latency_us"]["p50"].get<double>(), r["latency_us"]["p99"].get<double>(),
               r["latency_us"]["max"].get<double>());
    if (!rotor_e2e_us.empty()) {
      std::sort(rotor_e2e_us.begin(), rotor_e2e_us.end());
      const auto at = [&](double q) { return rotor_e2e_us[static_cast<std::size_t>(q * static_cast<double>(rotor_e2e_us.size() - 1))]; };
      fmt::print("rotor end to end (the last blade's send() to the rotor datagram's recv()): p50 {:.0f} us, p99 {:.0f} us, "
                 "max {:.0f} us\n", at(0.5), at(0.99), rotor_e2e_us.back());
    }
    fmt::print("rotor output against the Coleman sums of the blades' output tip w, {} frames: max |difference| {:.3g} m "
               "(tip w up to {:.3g} m)\n", checked, worst, scale);
    // A wrong rotor output, or none to check, fails the run.
    if (checked == 0 || !(worst <= 1e-12 * std::max(scale, 1e-300))) rotor_lost += 1;
  }
  fmt::print("serve CPU: {:.2f} s user+system in {:.1f} s wall = {:.1f} % of one core ({:.2f} us per frame)\n", cpu,
             wall, 100.0 * cpu / wall, 1e6 * cpu / (blades * seconds * rate));
  std::error_code ec;
  fs::remove_all(dir, ec);
  return all_drops == 0 && rotor_lost == 0 ? 0 : 3;
}
