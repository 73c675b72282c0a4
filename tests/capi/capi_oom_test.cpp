// std::bad_alloc never crosses the C boundary: a global operator new that fails at the k-th
// allocation, for each k of the allocations one creation makes, makes
// beamsense_model_create_from_string and beamsense_workspace_create fail at every one of
// them, in the library, its YAML tree and the standard library alike (the shared library's
// operator new is this one). Each attempt must return BEAMSENSE_E_OUT_OF_MEMORY with its
// message, never throw or abort.
//
// From a file too: load_config read the file through `ostringstream << rdbuf()`, whose
// inserter catches a bad_alloc and stops copying, so a failed allocation there gave a
// truncated text ("the file is empty", a missing key, or a model without the config's
// output points and status BEAMSENSE_OK); read_text now reads with exceptions on.
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "beamsense/beamsense.h"

namespace {
std::atomic<long> g_countdown{-1};  // < 0: never fail; otherwise fail when it reaches 0
std::atomic<long> g_allocations{0};
void* allocate(std::size_t n) {
  g_allocations.fetch_add(1);
  if (g_countdown.load() >= 0 && g_countdown.fetch_sub(1) == 0) throw std::bad_alloc();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* allocate_nothrow(std::size_t n) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}
const char* const kConfig = BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml";
}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocate_nothrow(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocate_nothrow(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

/// The config as text, for creation from a string; `closed_form`: with the section's closed-form
/// coefficients, so that the cross-section analysis (thousands of allocations, each failing in
/// turn would make this test quadratic in them) is left to the sampled test below.
std::string config_text(bool closed_form = true) {
  std::FILE* f = std::fopen(kConfig, "rb");
  std::string text;
  if (f == nullptr) return text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, n);
  std::fclose(f);
  const std::string key = "  diameter: 0.0725";
  if (closed_form && text.find(key) != std::string::npos)
    text.insert(text.find(key), "  coefficients: closed_form\n");
  return text;
}

/// The closed-form config written to a file, for creation from a file.
std::string closed_form_config_file() {
  const std::string path = ::testing::TempDir() + "capi_oom_closed_form.yaml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return {};
  const std::string text = config_text();
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  return path;
}

/// Counts the allocations of one model creation (after a first one, which also makes the
/// process's one-time allocations), then fails every `stride`-th of them in turn: each must
/// give BEAMSENSE_E_OUT_OF_MEMORY, no model and the message "out of memory". Returns the count.
template <class Create>
long fail_allocations_in_turn(const Create& create, long stride_divisor, const char* what) {
  char error[1024];
  beamsense_model* model = nullptr;
  for (int run = 0; run < 2; ++run) {
    g_allocations = 0;
    EXPECT_EQ(create(&model, error), BEAMSENSE_OK) << error;
    beamsense_model_destroy(model);
  }
  const long total = g_allocations.load();
  const long stride = std::max(1L, stride_divisor > 0 ? total / stride_divisor : 1L);
  long out_of_memory = 0;
  for (long k = 0; k < total; k += stride) {
    model = nullptr;
    g_countdown = k;
    const int rc = create(&model, error);
    const bool failed_here = g_countdown.load() < 0;  // the k-th allocation was reached and failed
    g_countdown = -1;
    if (std::getenv("CAPI_OOM_VERBOSE")) std::printf("k=%ld rc=%d %s\n", k, rc, error);
    EXPECT_TRUE(failed_here) << "k = " << k;
    if (!failed_here) break;
    EXPECT_EQ(rc, BEAMSENSE_E_OUT_OF_MEMORY) << "k = " << k << ": " << error;
    EXPECT_EQ(model, nullptr) << "k = " << k;
    EXPECT_STREQ(error, "out of memory") << "k = " << k;
    out_of_memory += rc == BEAMSENSE_E_OUT_OF_MEMORY;
    beamsense_model_destroy(model);
  }
  std::printf("%s: %ld allocations, every %ld-th failed in turn: BEAMSENSE_E_OUT_OF_MEMORY %ld times\n", what, total,
              stride, out_of_memory);
  return total;
}

TEST(CApiOutOfMemory, ModelCreationFailsCleanlyAtEveryAllocation) {
  const std::string yaml = config_text();
  ASSERT_FALSE(yaml.empty());
  const long total = fail_allocations_in_turn(
      [&](beamsense_model** model, char* error) {
        return beamsense_model_create_from_string(yaml.c_str(), model, error, 1024);
      },
      0, "model creation from the default config's text (closed-form section)");
  EXPECT_GT(total, 100);
}

TEST(CApiOutOfMemory, ModelCreationWithTheSectionAnalysisFailsCleanlyAtSampledAllocations) {
  // The default config analyses its section: about 200 allocations spread over all of them
  // (failing each of its ~7000 in turn is quadratic: minutes under ASan).
  const std::string yaml = config_text(false);
  ASSERT_NE(yaml.find("diameter"), std::string::npos);
  fail_allocations_in_turn(
      [&](beamsense_model** model, char* error) {
        return beamsense_model_create_from_string(yaml.c_str(), model, error, 1024);
      },
      200, "model creation with the section analysis");
}

TEST(CApiOutOfMemory, ModelCreationFromAFileFailsCleanlyAtEveryAllocation) {
  const std::string file = closed_form_config_file();
  ASSERT_FALSE(file.empty());
  fail_allocations_in_turn(
      [&](beamsense_model** model, char* error) {
        return beamsense_model_create_from_file(file.c_str(), model, error, 1024);
      },
      0, "model creation from the default config's file (closed-form section)");
}

TEST(CApiOutOfMemory, WorkspaceCreationFailsCleanlyAtEveryAllocation) {
  beamsense_model* model = nullptr;
  char error[1024];
  ASSERT_EQ(beamsense_model_create_from_file(kConfig, &model, error, sizeof error), BEAMSENSE_OK) << error;
  long k = 0;
  for (;; ++k) {
    beamsense_workspace* ws = nullptr;
    g_countdown = k;
    const int rc = beamsense_workspace_create(model, &ws);
    g_countdown = -1;
    if (rc == BEAMSENSE_OK) {
      beamsense_workspace_destroy(ws);
      break;
    }
    EXPECT_EQ(rc, BEAMSENSE_E_OUT_OF_MEMORY);
    EXPECT_EQ(ws, nullptr);
    beamsense_model_error(model, error, sizeof error);
    EXPECT_STREQ(error, "beamsense_workspace_create: out of memory");
    ASSERT_LT(k, 100000);
  }
  EXPECT_GT(k, 0);
  beamsense_model_destroy(model);
}
