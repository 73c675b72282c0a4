// CPU lists and thread placement (cpu_placement.hpp). The placement is checked against the
// kernel's own account of the thread (/proc/thread-self/status), not against our read-back.
#include "beamsense/service/cpu_placement.hpp"

#include <gtest/gtest.h>
#include <sched.h>

#include <fstream>
#include <string>
#include <thread>

#include "beamsense/core/error.hpp"

using namespace beamsense;

namespace {

/// The calling thread's "Cpus_allowed_list" line of /proc/thread-self/status (e.g. "0-1").
std::string kernel_cpu_list() {
  std::ifstream in("/proc/thread-self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("Cpus_allowed_list:", 0) == 0) {
      const std::size_t at = line.find_first_not_of(" \t", line.find(':') + 1);
      return line.substr(at);
    }
  return "?";
}

std::string message_of(const std::string& text) {
  try {
    parse_cpu_list(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST(CpuList, ParsesTheFormsOfTaskset) {
  EXPECT_EQ(parse_cpu_list("1"), (std::vector<int>{1}));
  EXPECT_EQ(parse_cpu_list("2,0"), (std::vector<int>{0, 2}));
  EXPECT_EQ(parse_cpu_list("4-6,1"), (std::vector<int>{1, 4, 5, 6}));
  EXPECT_EQ(parse_cpu_list("3-3"), (std::vector<int>{3}));
}

TEST(CpuList, RefusesWhatIsNotAListNamingTheOptionAndTheText) {
  EXPECT_NE(message_of("").find("--cpus '': expected a CPU list"), std::string::npos) << message_of("");
  for (const std::string bad : {"a", "1,", ",1", "1-", "-1", "1.5", "0x1", "99999"}) {
    const std::string m = message_of(bad);
    EXPECT_NE(m.find("--cpus '" + bad + "'"), std::string::npos) << m;
    EXPECT_NE(m.find("is not a CPU number"), std::string::npos) << m;
  }
  EXPECT_NE(message_of("3-1").find("the range '3-1' runs backwards"), std::string::npos) << message_of("3-1");
  EXPECT_NE(message_of("0-2,1").find("CPU 1 is given twice"), std::string::npos) << message_of("0-2,1");
  try {
    parse_cpu_list("x", "--rotor-cpus");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--rotor-cpus 'x'"), std::string::npos) << e.what();
  }
}

TEST(CpuList, FormatsRunsAsRanges) {
  EXPECT_EQ(format_cpu_list({}), "");
  EXPECT_EQ(format_cpu_list({3}), "3");
  EXPECT_EQ(format_cpu_list({5, 0, 1, 2}), "0-2,5");
  EXPECT_EQ(format_cpu_list({0, 2, 4, 5}), "0,2,4-5");
  EXPECT_EQ(parse_cpu_list(format_cpu_list({0, 2, 4, 5, 6, 9})), (std::vector<int>{0, 2, 4, 5, 6, 9}));
}

TEST(CpuPlacement, SplitsTheAllowedCpusAndRefusesOneNotAllowed) {
  const CpuPlacement p = plan_cpu_placement({1}, {0, 1, 2, 3});
  EXPECT_EQ(p.frames, (std::vector<int>{1}));
  EXPECT_EQ(p.others, (std::vector<int>{0, 2, 3}));
  EXPECT_TRUE(plan_cpu_placement({0, 1}, {0, 1}).others.empty());
  try {
    plan_cpu_placement({1, 7}, {0, 1});
    FAIL() << "CPU 7 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--cpus 1,7: CPU 7 is not one this process may run on (allowed: 0-1)"),
              std::string::npos)
        << e.what();
  }
}

// A thread pinned to one CPU: the kernel reports that CPU alone for it, and a thread it starts
// inherits it; the thread that did not pin itself keeps its own set.
TEST(CpuPlacement, APinnedThreadRunsOnItsCpuAndItsChildrenInherit) {
  const std::vector<int> allowed = allowed_cpus();
  ASSERT_FALSE(allowed.empty());
  EXPECT_EQ(format_cpu_list(allowed), kernel_cpu_list());
  const int cpu = allowed.back();
  std::string own, child, why;
  std::vector<int> read_back;
  std::thread t([&] {
    why = pin_this_thread({cpu});
    own = kernel_cpu_list();
    read_back = allowed_cpus();
    std::thread c([&] { child = kernel_cpu_list(); });
    c.join();
  });
  t.join();
  EXPECT_EQ(why, "");
  EXPECT_EQ(own, std::to_string(cpu));
  EXPECT_EQ(read_back, (std::vector<int>{cpu}));
  EXPECT_EQ(child, std::to_string(cpu));
  EXPECT_EQ(kernel_cpu_list(), format_cpu_list(allowed)) << "the test's own thread was moved";
}

TEST(CpuPlacement, PinningToNoCpuTheProcessMayUseIsRefusedWithTheReason) {
  std::string why;
  std::thread t([&] { why = pin_this_thread({CPU_SETSIZE - 1}); });  // no machine here has that many
  t.join();
  EXPECT_NE(why, "");
}
