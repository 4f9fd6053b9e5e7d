#pragma once
// A process of a real-time run on SCHED_FIFO (issue 25, `busride run --rt-priority N`): every
// thread it has — the stepping thread and the DDS vendor's receive, event and lease threads —
// goes to SCHED_FIFO N (sched_setscheduler per thread id: neither vendor's configuration is
// needed, and threads started later inherit it from their creator), memory is locked
// (mlockall(MCL_CURRENT | MCL_FUTURE)) and the stack is pre-faulted, so no step waits for a page
// fault or a normal-priority thread.
#include <cstddef>
#include <string>

namespace busride::runtime {

// Does nothing for priority 0. Throws std::runtime_error naming `who`, the option and the
// privilege missing (CAP_SYS_NICE or RLIMIT_RTPRIO, CAP_IPC_LOCK or RLIMIT_MEMLOCK) when the
// kernel refuses.
void enter_realtime(int priority, const std::string& who);

// Touches `bytes` of this thread's stack, so that its pages are resident (and, after mlockall,
// locked) before the first step.
void prefault_stack(std::size_t bytes = 256 * 1024);

}  // namespace busride::runtime
