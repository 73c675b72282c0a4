#pragma once
// Which CPUs serve's threads run on (`serve --cpus`, docs/realtime.md "A core for the frames").
//
// Without real-time priority, what sets a frame's tail latency on a machine with few cores is
// preemption: every other runnable thread (the acquisition's senders, serve's log writers and
// live view, anything else) that wakes on the frame thread's CPU takes it over for tens of
// microseconds. Pinning the frame thread(s) to their own CPUs and every other thread to the
// rest removes that without any privilege (sched_setaffinity needs none for one's own threads).

#include <string>
#include <vector>

namespace beamsense {

/// A CPU list as taskset and cpusets write it: "3", "1,3", "0-2,5". Sorted, no duplicates.
/// @throws InputError naming `option` and the text when it is not such a list (empty, a
///         negative or non-numeric entry, a range that runs backwards, a CPU given twice)
std::vector<int> parse_cpu_list(const std::string& text, const std::string& option = "--cpus");

/// The list back in that form ("0-2,5"); "" for an empty list.
std::string format_cpu_list(const std::vector<int>& cpus);

/// The CPUs the calling thread may run on now (sched_getaffinity), sorted.
std::vector<int> allowed_cpus();

/// Restricts the calling thread to `cpus` (threads it creates afterwards inherit the set).
/// Returns "" on success, else why not (the strerror text).
std::string pin_this_thread(const std::vector<int>& cpus);

/// The split of `allowed` for ServiceOptions::cpus: `frames` as given, `others` what is left.
struct CpuPlacement {
  std::vector<int> frames;  ///< the frame threads' CPUs, in the order given
  std::vector<int> others;  ///< every other thread's: allowed minus frames (empty: they share)
};

/// Checks `frames` against the CPUs this process may use.
/// @throws InputError naming `option`, the CPU and the allowed list when a CPU is not allowed
CpuPlacement plan_cpu_placement(const std::vector<int>& frames, const std::vector<int>& allowed,
                                const std::string& option = "--cpus");

}  // namespace beamsense
