// beamsense replay: plays a strain CSV exactly as MBDyn's `stream output` element would send
// it (N native doubles per record, no header; as the socket's creator with ?listen, or
// connecting to it), or as UDP datagrams with the beamsense header. Co-simulation without MBDyn.
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <csignal>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <fmt/core.h>

#include "beamsense/io/config.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/stream/stream.hpp"
#include "beamsense/stream/transport.hpp"
#include "common.hpp"
#include "rotor_common.hpp"

namespace beamsense::cli {
namespace {

using stream::Clock;
using stream::Endpoint;

struct ReplayOptions {
  std::string strains, as, config, truth, azimuth;
  double rate = 0.0;
  double connect_timeout = 60.0;
};

void setup(CLI::App& sub, ReplayOptions& o) {
  sub.add_option("--strains", o.strains,
                 "strain CSV to play: a time [s] column and one column per channel (or per raw channel, with a "
                 "--config whose sensors are raw channels)")
      ->required();
  sub.add_option("--as", o.as,
                 "where to send it: mbdyn://HOST:PORT[?listen][&time], mbdyn+unix://PATH[?listen][&time] "
                 "(records of native doubles, no header, as MBDyn's stream output) or udp://HOST:PORT")
      ->required();
  sub.add_option("--rate", o.rate, "frames per second (default: as fast as the peer takes them)")
      ->check(CLI::PositiveNumber);
  add_config_option(sub, o.config, false);
  sub.add_option("--truth", o.truth,
                 "shape CSV of the truth (e.g. from simulate --truth): each record gets v[P], w[P], phi[P] of "
                 "its frame appended, for serve --truth");
  sub.add_option("--azimuth", o.azimuth,
                 "CSV 'time,azimuth' (e.g. from fe rotor): each record gets blade 1's azimuth [rad] of its frame "
                 "after the channels (before any truth), for serve --rotor; its times must be the strain CSV's");
  sub.add_option("--connect-timeout", o.connect_timeout, "seconds to reach the peer (default 60)")
      ->check(CLI::PositiveNumber);
}

int run(const ReplayOptions& o) {
  const Endpoint e = stream::parse_endpoint(o.as);
  if (e.kind == Endpoint::Kind::replay) throw InputError(fmt::format("--as '{}': replay: is an input", quoted_excerpt(o.as)));
  std::vector<std::string> names;
  if (!o.config.empty()) {
    const Config config = load_config(o.config);
    // Raw channels (docs/frontend.md) are played in the front end's order, under the acquisition's names.
    names = config.front_end.raw() ? SensorFrontEnd(config.layout, config.front_end).input_names()
            : config.channels.empty() ? config.layout.channel_names()
                                      : config.channels;
  } else {
    for (std::string& name : read_csv_header(o.strains))  // every column but time, in file order
      if (name != "time") names.push_back(std::move(name));
  }
  const StrainCsv csv = read_strain_csv(o.strains, names);
  for (const std::string& w : csv.warnings) warn(w);
  const auto frames = static_cast<Eigen::Index>(csv.time.size());
  const auto n = static_cast<Eigen::Index>(names.size());

  Eigen::MatrixXd truth;  // frames x 3P
  if (!o.truth.empty()) {
    const ShapeCsv shapes = read_shape_csv(o.truth);
    if (frames == 0 || shapes.rows.size() % static_cast<std::size_t>(frames) != 0)
      throw InputError(fmt::format("--truth '{}': {} rows are not a whole number of rows per frame for the {} "
                                   "frames of '{}'",
                                   o.truth, shapes.rows.size(), frames, o.strains));
    const auto P = static_cast<Eigen::Index>(shapes.rows.size() / static_cast<std::size_t>(frames));
    truth.resize(frames, 3 * P);
    for (Eigen::Index f = 0; f < frames; ++f)
      for (Eigen::Index p = 0; p < P; ++p) {
        const ShapeRow& r = shapes.rows[static_cast<std::size_t>(f * P + p)];
        truth(f, p) = r.v;
        truth(f, P + p) = r.w;
        truth(f, 2 * P + p) = r.phi;
      }
  }
  // Written as in the file (serve takes the azimuth wrapped or not).
  const Eigen::VectorXd azimuth =
      o.azimuth.empty() ? Eigen::VectorXd() : read_azimuth(o.azimuth, csv.time, o.strains, false);
  const Eigen::Index values = n + (o.azimuth.empty() ? 0 : 1) + truth.cols();

  std::signal(SIGPIPE, SIG_IGN);
  const bool udp = e.kind == Endpoint::Kind::udp;
  std::optional<stream::UdpSender> datagrams;
  std::optional<stream::StreamPeer> peer;
  if (udp) {
    datagrams.emplace(e, static_cast<std::size_t>(values));
  } else {
    peer.emplace(e, stream::Backoff(0.02, 0.5));
    if (peer->listening()) fmt::print(stderr, "beamsense: replay: {}\n", peer->describe());
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(o.connect_timeout));
    while (!peer->establish(peer->listening() ? static_cast<int>(o.connect_timeout * 1000) : 100, 1000))
      if (peer->listening() || Clock::now() > deadline)
        throw InputError(peer->listening()
                             ? fmt::format("--as '{}': no peer connected within {} s", o.as, o.connect_timeout)
                             : fmt::format("--as '{}': cannot connect within {} s: {}", o.as, o.connect_timeout,
                                           peer->last_error()));
  }

  std::vector<double> record(static_cast<std::size_t>(values + (e.with_time ? 1 : 0)));
  const Clock::time_point start = Clock::now();
  std::int64_t sent = 0;
  for (Eigen::Index f = 0; f < frames; ++f) {
    if (o.rate > 0)
      std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(static_cast<double>(f) / o.rate)));
    std::size_t k = 0;
    if (e.with_time && !udp) record[k++] = csv.time[static_cast<std::size_t>(f)];
    for (Eigen::Index c = 0; c < n; ++c) record[k++] = csv.values(f, c);
    if (azimuth.size() > 0) record[k++] = azimuth[f];
    for (Eigen::Index c = 0; c < truth.cols(); ++c) record[k++] = truth(f, c);
    const bool ok = udp ? datagrams->send(csv.time[static_cast<std::size_t>(f)], record.data(), false) ||
                              errno == ECONNREFUSED  // nobody listening (yet): UDP just loses it
                        : stream::send_all(peer->fd(), record.data(), record.size() * sizeof(double));
    if (!ok)
      throw InputError(fmt::format("--as '{}': the peer went away after {} of {} frames: {}", o.as, sent, frames,
                                   std::strerror(errno)));
    ++sent;
  }
  if (udp) {
    datagrams->finish(3, 5);  // the end marker may be lost like any datagram: send it thrice
  } else {
    ::shutdown(peer->fd(), SHUT_WR);  // the peer reads the end of the stream after the last record
    char byte;
    pollfd p{peer->fd(), POLLIN, 0};
    if (::poll(&p, 1, 5000) == 1) (void)::recv(peer->fd(), &byte, 1, 0);  // wait until the peer has closed too
    peer->close();
  }
  fmt::print(stderr, "beamsense: replay: sent {} frame{} ({} values each) to {}\n", sent, sent == 1 ? "" : "s",
             values, o.as);
  return exit_ok;
}

}  // namespace

void add_replay(CLI::App& app, Runner& runner) {
  add_command<ReplayOptions>(app, runner, "replay",
                             "Play a strain CSV as MBDyn's stream output would (N native doubles per record, no "
                             "header) or as UDP datagrams, to test co-simulation without MBDyn",
                             setup, run);
}

}  // namespace beamsense::cli
