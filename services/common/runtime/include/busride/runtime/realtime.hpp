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

// A request to the kernel's PM QoS for CPU wake-up latency (/dev/cpu_dma_latency), held as long as
// the object lives, as cyclictest holds one. On a machine whose idle CPUs halt (a virtual machine's
// vCPUs above all), waking one takes the hypervisor: at 0 µs the idle CPUs poll instead, and a
// thread woken there (a grant, a sample, a receive thread) runs at once. `busride run --realtime`
// holds it at 0 in every process of the run (--cpu-latency-us; docs/realtime-stalls.md §8).
class cpu_latency_request {
 public:
  cpu_latency_request() = default;
  // us < 0: asks nothing. A refusal (no such device, no permission) is not an error: the run
  // goes on with the machine's idle states, held() is false and refusal() says why.
  explicit cpu_latency_request(int us);
  ~cpu_latency_request();
  cpu_latency_request(cpu_latency_request&& o) noexcept;
  cpu_latency_request& operator=(cpu_latency_request&& o) noexcept;
  cpu_latency_request(const cpu_latency_request&) = delete;
  cpu_latency_request& operator=(const cpu_latency_request&) = delete;

  bool held() const { return fd_ >= 0; }
  const std::string& refusal() const { return refusal_; }

 private:
  int fd_ = -1;
  std::string refusal_;
};

// The device the request is written to.
inline constexpr const char* cpu_latency_device = "/dev/cpu_dma_latency";

// Touches `bytes` of this thread's stack, so that its pages are resident (and, after mlockall,
// locked) before the first step.
void prefault_stack(std::size_t bytes = 256 * 1024);

}  // namespace busride::runtime
