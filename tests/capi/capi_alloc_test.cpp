// The C entry point beamsense_solve allocates nothing: the counting global operator new of
// tests/alloc_counter.hpp replaces the one libbeamsense_c.so calls (the executable's
// definition interposes on the shared library's reference), and in the no-malloc test build
// (BEAMSENSE_RUNTIME_NO_MALLOC) any Eigen heap allocation inside the solve aborts as well.
// Only the C header is used: the test exercises the library as a C caller does.
#include <cmath>
#include <limits>
#include <string_view>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "beamsense/beamsense.h"

namespace {

const char* const kConfig = BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml";

struct Handles {
  beamsense_model* model = nullptr;
  beamsense_workspace* ws = nullptr;
  std::size_t channels = 0, points = 0;
  Handles() {
    char error[512];
    if (beamsense_model_create_from_file(kConfig, &model, error, sizeof error) != BEAMSENSE_OK) {
      ADD_FAILURE() << error;
      return;
    }
    EXPECT_EQ(beamsense_workspace_create(model, &ws), BEAMSENSE_OK);
    EXPECT_EQ(beamsense_model_channel_count(model, &channels), BEAMSENSE_OK);
    EXPECT_EQ(beamsense_model_point_count(model, &points), BEAMSENSE_OK);
  }
  ~Handles() {
    beamsense_workspace_destroy(ws);
    beamsense_model_destroy(model);
  }
};

}  // namespace

TEST(CApiAlloc, TheCounterSeesTheLibrarysAllocations) {
  // Without this, a zero below could mean the counter is not the one the library calls.
  const long before = beamsense::test::allocations();
  beamsense_model* model = nullptr;
  char error[256];
  ASSERT_EQ(beamsense_model_create_from_file(kConfig, &model, error, sizeof error), BEAMSENSE_OK) << error;
  EXPECT_GT(beamsense::test::allocations() - before, 10);
  beamsense_model_destroy(model);
}

TEST(CApiAlloc, SolveAllocatesNothingPerFrame) {
  Handles h;
  ASSERT_NE(h.ws, nullptr);
  std::vector<double> frame(h.channels), v(h.points), w(h.points), phi(h.points);
  for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = 1e-4 * std::sin(0.7 * static_cast<double>(i + 1));
  beamsense_summary s{};
  // warm-up, then 100 good frames, flagged frames and every error path of the solve
  ASSERT_EQ(beamsense_solve(h.model, h.ws, frame.data(), h.channels, 0.0, v.data(), w.data(), phi.data(), h.points, &s),
            BEAMSENSE_OK);
  const long before = beamsense::test::allocations();
  int good = 0, flagged = 0, left_out = 0, errors = 0;
  for (int k = 0; k < 100; ++k) {
    frame[0] = 1e-4 * (1.0 + 1e-3 * k);
    good += beamsense_solve(h.model, h.ws, frame.data(), h.channels, k, v.data(), w.data(), phi.data(), h.points,
                            &s) == BEAMSENSE_OK;
    frame[3] = std::numeric_limits<double>::quiet_NaN();  // left out through its precomputed plan
    left_out += beamsense_solve(h.model, h.ws, frame.data(), h.channels, k, v.data(), w.data(), phi.data(), h.points,
                                &s) == BEAMSENSE_CHANNEL_LEFT_OUT;
    frame[h.channels - 1] = std::numeric_limits<double>::infinity();  // another station: no plan
    flagged += beamsense_solve(h.model, h.ws, frame.data(), h.channels, k, v.data(), w.data(), phi.data(), h.points,
                               &s) == BEAMSENSE_NON_FINITE_INPUT;
    frame[3] = 1e-5;
    frame[h.channels - 1] = 1e-5;
    flagged += beamsense_solve(h.model, h.ws, frame.data(), h.channels - 1, k, v.data(), w.data(), phi.data(),
                               h.points, &s) == BEAMSENSE_WRONG_SIZE;
    errors += beamsense_solve(h.model, h.ws, frame.data(), h.channels, k, v.data(), w.data(), phi.data(),
                              h.points - 1, &s) == BEAMSENSE_E_BUFFER_TOO_SMALL;
    errors += beamsense_solve(nullptr, h.ws, frame.data(), h.channels, k, v.data(), w.data(), phi.data(), h.points,
                              &s) == BEAMSENSE_E_NULL_ARGUMENT;
    errors += beamsense_solve(h.model, nullptr, frame.data(), h.channels, k, v.data(), w.data(), phi.data(),
                              h.points, &s) == BEAMSENSE_E_NULL_ARGUMENT;
  }
  const long allocations = beamsense::test::allocations() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(good, 100);
  EXPECT_EQ(left_out, 100);
  EXPECT_EQ(flagged, 200);
  EXPECT_EQ(errors, 300);
}

TEST(CApiThreads, ConcurrentSolvesAndFailingQueriesOnASharedModel) {
  // One model, one workspace per thread (the real-time pattern of docs/c-api.md); the
  // model's message is written by failing queries from both threads at once (its mutex).
  Handles h;
  ASSERT_NE(h.model, nullptr);
  constexpr int kThreads = 2, kFrames = 2000;
  std::vector<beamsense_workspace*> ws(kThreads, nullptr);
  for (auto& one : ws) ASSERT_EQ(beamsense_workspace_create(h.model, &one), BEAMSENSE_OK);
  std::vector<int> ok(kThreads, 0), messages(kThreads, 0);
  std::vector<double> tip(kThreads, 0.0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      double frame[64] = {}, v[16], w[16], phi[16], xi[1];
      char message[256];
      for (std::size_t i = 0; i < h.channels; ++i) frame[i] = 1e-4 * std::sin(0.7 * static_cast<double>(i + 1));
      for (int k = 0; k < kFrames; ++k) {
        ok[t] += beamsense_solve(h.model, ws[t], frame, h.channels, k, v, w, phi, 16, nullptr) == BEAMSENSE_OK;
        if (beamsense_model_points(h.model, xi, 1) == BEAMSENSE_E_BUFFER_TOO_SMALL &&
            beamsense_model_error(h.model, message, sizeof message) > 0 &&
            std::string_view(message).find("the buffer holds 1 values") != std::string_view::npos)
          ++messages[t];
      }
      tip[t] = w[h.points - 1];
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(ok[t], kFrames);
    EXPECT_EQ(messages[t], kFrames);
    EXPECT_EQ(tip[t], tip[0]);
  }
  for (auto* one : ws) beamsense_workspace_destroy(one);
}
