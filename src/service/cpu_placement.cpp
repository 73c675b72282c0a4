// CPU lists and thread placement for serve (cpu_placement.hpp).
#include "beamsense/service/cpu_placement.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <string_view>

#include <fmt/core.h>

#include "beamsense/core/error.hpp"
#include "beamsense/io/text.hpp"

namespace beamsense {

namespace {

int parse_cpu(std::string_view item, const std::string& text, const std::string& option) {
  int value = -1;
  const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
  if (item.empty() || ec != std::errc{} || end != item.data() + item.size() || value < 0 || value >= CPU_SETSIZE)
    throw InputError(fmt::format("{} '{}': '{}' is not a CPU number; expected a list such as 1 or 0,2 or 2-3 (CPUs 0 "
                                 "to {})",
                                 option, quoted_excerpt(text), quoted_excerpt(item), CPU_SETSIZE - 1));
  return value;
}

}  // namespace

std::vector<int> parse_cpu_list(const std::string& text, const std::string& option) {
  if (text.empty()) throw InputError(fmt::format("{} '': expected a CPU list such as 1 or 0,2 or 2-3", option));
  std::vector<int> cpus;
  std::string_view rest = text;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    const std::size_t dash = item.find('-');
    const int first = parse_cpu(item.substr(0, dash), text, option);
    const int last = dash == std::string_view::npos ? first : parse_cpu(item.substr(dash + 1), text, option);
    if (last < first)
      throw InputError(fmt::format("{} '{}': the range '{}' runs backwards; expected first-last with first <= last",
                                   option, quoted_excerpt(text), quoted_excerpt(item)));
    for (int c = first; c <= last; ++c) {
      if (std::find(cpus.begin(), cpus.end(), c) != cpus.end())
        throw InputError(fmt::format("{} '{}': CPU {} is given twice", option, quoted_excerpt(text), c));
      cpus.push_back(c);
    }
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  std::sort(cpus.begin(), cpus.end());
  return cpus;
}

std::string format_cpu_list(const std::vector<int>& cpus) {
  std::vector<int> sorted = cpus;
  std::sort(sorted.begin(), sorted.end());
  std::string out;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    while (j + 1 < sorted.size() && sorted[j + 1] == sorted[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += j == i ? fmt::format("{}", sorted[i]) : fmt::format("{}-{}", sorted[i], sorted[j]);
    i = j + 1;
  }
  return out;
}

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

std::string pin_this_thread(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int c : cpus)
    if (c >= 0 && c < CPU_SETSIZE) CPU_SET(c, &set);
  if (const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set); rc != 0) return std::strerror(rc);
  return {};
}

CpuPlacement plan_cpu_placement(const std::vector<int>& frames, const std::vector<int>& allowed,
                                const std::string& option) {
  CpuPlacement p;
  for (const int c : frames) {
    if (std::find(allowed.begin(), allowed.end(), c) == allowed.end())
      throw InputError(fmt::format("{} {}: CPU {} is not one this process may run on (allowed: {})", option,
                                   format_cpu_list(frames), c, format_cpu_list(allowed)));
    p.frames.push_back(c);
  }
  for (const int c : allowed)
    if (std::find(frames.begin(), frames.end(), c) == frames.end()) p.others.push_back(c);
  return p;
}

}  // namespace beamsense
