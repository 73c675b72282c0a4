// The live view in a real browser: a LiveView publishing synthetic frames of two blades
// (one with truth) is loaded in headless Debian Chromium (tests/headless_chromium.py); the
// test checks from the DOM that the page received frames and drew every plot, and from the
// screenshot (decoded by tests/png_colours.py with Python's zlib) that the plot colours
// are on screen. Skipped when chromium is not installed (scripts/debian-packages.txt
// lists it, so CI has it).
//
// Set BEAMSENSE_LIVE_VIEW_SHOT=/path/shot.png to keep the screenshot.
#include "beamsense/service/live_view.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace beamsense {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string find_program(const char* name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir) / name;
    if (!dir.empty() && access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

// Runs a shell command with a time limit (coreutils timeout), returns stdout and the status.
std::pair<std::string, int> run(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {out, -1};
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int status = pclose(pipe);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

// Synthetic frames, like a tip-loaded cantilever oscillating: static deflection shape
// x^2 (3L - x) / (2 L^3) times a sine, twist linear in x. The "truth" lags a little so
// that the dashed lines are visible beside the reconstructed ones.
class Publisher {
 public:
  Publisher(LiveView& view, std::vector<LiveBlade> blades) : view_(view), blades_(std::move(blades)) {
    thread_ = std::thread([this] { loop(); });
  }
  ~Publisher() {
    stop_ = true;
    thread_.join();
  }
  long published() const { return published_.load(); }

 private:
  void loop() {
    std::vector<std::vector<double>> buf(6);
    const auto start = std::chrono::steady_clock::now();
    while (!stop_) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      for (std::size_t b = 0; b < blades_.size(); ++b) {
        const auto& blade = blades_[b];
        const double L = blade.length;
        for (auto& x : buf) x.resize(blade.points.size());
        for (std::size_t i = 0; i < blade.points.size(); ++i) {
          const double x = blade.points[i];
          const double shape = x * x * (3 * L - x) / (2 * L * L * L);
          for (int truth = 0; truth < 2; ++truth) {
            const double tt = t - truth * 0.05;
            buf[3 * truth + 0][i] = 0.004 * shape * std::sin(2 * M_PI * 0.7 * tt + b);
            buf[3 * truth + 1][i] = 0.03 * shape * std::sin(2 * M_PI * 0.4 * tt + b) + 0.01 * shape;
            buf[3 * truth + 2][i] = 0.02 * (x / L) * std::cos(2 * M_PI * 0.5 * tt + b);
          }
        }
        const bool truth = b == 0;
        view_.publish(static_cast<int>(b), t, buf[0].data(), buf[1].data(), buf[2].data(),
                      truth ? buf[3].data() : nullptr, truth ? buf[4].data() : nullptr,
                      truth ? buf[5].data() : nullptr);
      }
      ++published_;
      std::this_thread::sleep_for(500us);  // ~2 kHz per blade
    }
  }
  LiveView& view_;
  std::vector<LiveBlade> blades_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<long> published_{0};
};

int attribute_int(const std::string& html, const std::regex& re) {
  std::smatch m;
  return std::regex_search(html, m, re) ? std::stoi(m[1].str()) : -1;
}

class LiveViewBrowser : public ::testing::Test {
 protected:
  void SetUp() override {
    chromium_ = find_program("chromium");
    if (chromium_.empty()) GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";
    dir_ = fs::temp_directory_path() / ("beamsense_live_view_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string chromium_;
  fs::path dir_;
};

std::vector<LiveBlade> rotor_blades() {
  return {LiveBlade{"blade 1 (truth)", 2.0, {0.4, 0.8, 1.2, 1.6, 2.0}, 4},
          LiveBlade{"blade 2", 2.0, {0.5, 1.0, 1.5, 2.0}, 3}};
}

TEST_F(LiveViewBrowser, PageLoadsReceivesFramesAndDraws) {
  const auto blades = rotor_blades();
  LiveView view(LiveViewOptions{"127.0.0.1", 0}, blades);
  view.set_stats([] {
    return std::string(R"({"frames":123456,"drops":7,"bad_frames":2,"latency_us":{"p50":3.1,"p99":17.5,"max":80},)"
                       R"("blades":[{"name":"b1","faults":{"excluded":["s3_sg1_axial"],"detected":1,"isolated":1,"restored":0}}]})");
  });
  Publisher publisher(view, blades);
  const std::string url = "http://127.0.0.1:" + std::to_string(view.port()) + "/";

  // Chromium, driven over its DevTools pipe (tests/headless_chromium.py says why not
  // --dump-dom/--screenshot): the page for 3 s, then its DOM and a 1280x900 screenshot.
  const std::string python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  const fs::path dom_file = dir_ / "dom.html", shot = dir_ / "shot.png";
  const auto [log, status] = run("timeout 50 " + python + " " + BEAMSENSE_SOURCE_DIR + "/tests/headless_chromium.py " +
                                 chromium_ + " " + url + " 3 " + dom_file.string() + " " + shot.string() + " 2>&1");
  ASSERT_EQ(status, 0) << log;
  if (const char* keep = std::getenv("BEAMSENSE_LIVE_VIEW_SHOT")) fs::copy_file(shot, keep, fs::copy_options::overwrite_existing);
  std::ifstream dom_in(dom_file);
  const std::string dom((std::istreambuf_iterator<char>(dom_in)), std::istreambuf_iterator<char>());

  // 1. The DOM: frames received, every plot drawn, the legend, the /stats numbers.
  const int frames = attribute_int(dom, std::regex(R"re(<body[^>]*data-frames="(\d+)")re"));
  EXPECT_GT(frames, 40) << "the page received too few frames (2 blades x ~30 Hz x 3 s expected ~180)";
  // Every canvas drew its series: blade 1 (truth, 5 points): span plots 2 lines (shape and
  // truth), histories 10 (5 points x 2); blade 2 (no truth, 4 points): 1 and 4.
  const std::regex section_re(R"re(<section class="blade" id="blade-(\d)">([\s\S]*?)</section>)re");
  int sections = 0;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), section_re); it != std::sregex_iterator(); ++it) {
    ++sections;
    const int b = std::stoi((*it)[1].str());
    const std::string body = (*it)[2].str();
    for (const char* kind : {"span", "history"}) {
      for (const char* q : {"v", "w", "phi"}) {
        const int n = std::string(kind) == "span" ? (b == 0 ? 2 : 1) : (b == 0 ? 10 : 4);
        const std::regex canvas_re(std::string("<canvas class=\"plot ") + kind + " " + q +
                                   "\" data-series=\"(\\d+)\" data-draws=\"(\\d+)\"");
        std::smatch c;
        ASSERT_TRUE(std::regex_search(body, c, canvas_re)) << "blade " << b << ": no canvas " << kind << " " << q;
        EXPECT_EQ(std::stoi(c[1].str()), n) << "blade " << b << " " << kind << " " << q << ": lines drawn";
        EXPECT_GT(std::stoi(c[2].str()), 5) << "blade " << b << " " << kind << " " << q << ": redraws";
      }
    }
    EXPECT_NE(body.find(b == 0 ? "station 1 (x = 0.4 m)" : "station 3 (x = 1.5 m)"), std::string::npos);
    EXPECT_NE(body.find("tip (x = 2 m)"), std::string::npos) << "the legend names the tip";
  }
  EXPECT_EQ(sections, 2);
  EXPECT_NE(dom.find("truth (dashed)"), std::string::npos);
  EXPECT_NE(dom.find(R"re(<dd id="drops">7</dd>)re"), std::string::npos);
  EXPECT_NE(dom.find(R"re(<dd id="bad-frames">2</dd>)re"), std::string::npos);
  EXPECT_NE(dom.find(R"re(<dd id="latency-p99">17.5 µs</dd>)re"), std::string::npos);
  EXPECT_NE(dom.find(R"re(class="status connected")re"), std::string::npos);
  // Issue 10: the fault monitor's left-out channel, marked.
  EXPECT_NE(dom.find(R"re(<span class="failed-channel">s3_sg1_axial</span>)re"), std::string::npos);

  // 2. The screenshot (decoded by tests/png_colours.py): the plot colours are on screen.
  // Colours (web/live.js): station 1..4 of the palette, the tip, the shape line, truth, the header.
  const auto [counts, py_status] = run(python + " " + BEAMSENSE_SOURCE_DIR + "/tests/png_colours.py " + shot.string() +
                                       " 1f77b4 d62728 2ca02c 9467bd 000000 1d3557 c2185b 1f2a37");
  ASSERT_EQ(py_status, 0) << counts;
  std::map<std::string, long> pixels;
  std::istringstream lines(counts);
  std::string size_line;
  std::getline(lines, size_line);
  EXPECT_EQ(size_line, "1280 900");
  for (std::string colour; lines >> colour;) lines >> pixels[colour];
  for (const char* c : {"1f77b4", "d62728", "2ca02c", "9467bd", "000000", "1d3557", "c2185b"})
    EXPECT_GT(pixels[c], 150) << "plot colour #" << c << " is (almost) absent from the screenshot";
  EXPECT_GT(pixels["1f2a37"], 1280 * 30) << "the header bar";
  EXPECT_GT(publisher.published(), 1000);
}

// serve --rotor: the rotor panel (web/live.js drawDisc/renderRotor) above the blades: the disc
// with each blade at its azimuth, the tip-path plane's three angles and each blade's tip flap.
TEST_F(LiveViewBrowser, TheRotorPanelDrawsTheDiscThePlaneAndTheTips) {
  std::vector<LiveBlade> blades;
  for (int k = 0; k < 4; ++k) blades.push_back(LiveBlade{"blade " + std::to_string(k + 1), 2.0, {0.5, 1.0, 2.0}, 2});
  LiveView view(LiveViewOptions{"127.0.0.1", 0}, blades, LiveRotor{4, 0.3, 2.0});
  Publisher publisher(view, blades);
  std::atomic<bool> stop{false};
  std::thread rotor([&] {
    const auto start = std::chrono::steady_clock::now();
    while (!stop) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double psi = 2 * M_PI * 2.0 * t;
      double tips[4];
      for (int k = 0; k < 4; ++k) tips[k] = 0.05 + 0.03 * std::sin(psi + M_PI * k / 2);  // 1/rev flap
      view.publish_rotor(t, psi, tips, 0.05 / 2.3, 0.0, 0.03 / 2.3);
      std::this_thread::sleep_for(1ms);
    }
  });
  const std::string url = "http://127.0.0.1:" + std::to_string(view.port()) + "/";
  const std::string python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  const fs::path dom_file = dir_ / "rotor.html", shot = dir_ / "rotor.png";
  const auto [log, status] = run("timeout 50 " + python + " " + BEAMSENSE_SOURCE_DIR + "/tests/headless_chromium.py " +
                                 chromium_ + " " + url + " 3 " + dom_file.string() + " " + shot.string() + " 2>&1");
  stop = true;
  rotor.join();
  ASSERT_EQ(status, 0) << log;
  if (const char* keep = std::getenv("BEAMSENSE_LIVE_VIEW_ROTOR_SHOT")) fs::copy_file(shot, keep, fs::copy_options::overwrite_existing);
  std::ifstream dom_in(dom_file);
  const std::string dom((std::istreambuf_iterator<char>(dom_in)), std::istreambuf_iterator<char>());
  const std::regex panel_re(R"re(<section class="blade rotor" id="rotor">([\s\S]*?)</section>)re");
  std::smatch panel;
  ASSERT_TRUE(std::regex_search(dom, panel, panel_re)) << "no rotor panel";
  const std::string body = panel[1].str();
  for (const auto& [cls, series] : std::vector<std::pair<std::string, int>>{{"disc", 4}, {"tpp", 3}, {"tips", 4}}) {
    std::smatch c;
    ASSERT_TRUE(std::regex_search(body, c, std::regex("<canvas class=\"plot " + cls + "\" data-series=\"(\\d+)\" data-draws=\"(\\d+)\"")))
        << cls;
    EXPECT_EQ(std::stoi(c[1].str()), series) << cls;
    EXPECT_GT(std::stoi(c[2].str()), 5) << cls << ": redraws";
  }
  EXPECT_NE(body.find("rotor (4 blades)"), std::string::npos);
  EXPECT_NE(body.find("tip-path plane: coning 1.246\u00b0"), std::string::npos) << body.substr(0, 400);  // 0.05 / 2.3 rad
  EXPECT_NE(body.find("lateral 0.747\u00b0"), std::string::npos);
  // The screenshot: the blades' colours and the tip dots (red up: every tip flap here is > 0).
  const auto [counts, py_status] =
      run(python + " " + BEAMSENSE_SOURCE_DIR + "/tests/png_colours.py " + shot.string() + " c62828 1f77b4 d62728 2ca02c 9467bd");
  ASSERT_EQ(py_status, 0) << counts;
  std::map<std::string, long> pixels;
  std::istringstream lines(counts);
  std::string size_line;
  std::getline(lines, size_line);
  for (std::string colour; lines >> colour;) lines >> pixels[colour];
  EXPECT_GT(pixels["c62828"], 100) << "the tip dots";
  for (const char* c : {"1f77b4", "d62728", "2ca02c", "9467bd"}) EXPECT_GT(pixels[c], 150) << "blade colour #" << c;
}

}  // namespace
}  // namespace beamsense
