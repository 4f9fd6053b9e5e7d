#include "busride/runtime/realtime.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace busride::runtime {
namespace {

std::string limit_text(int resource) {
  rlimit l{};
  if (::getrlimit(resource, &l) != 0) return "?";
  return l.rlim_cur == RLIM_INFINITY ? "unlimited" : std::to_string(l.rlim_cur);
}

// SCHED_FIFO for every thread of this process (ids from /proc/self/task); the error of the
// first refusal, 0 when all took it.
int all_threads_fifo(int priority) {
  DIR* dir = ::opendir("/proc/self/task");
  if (!dir) return errno;
  sched_param p{};
  p.sched_priority = priority;
  int error = 0;
  while (const dirent* e = ::readdir(dir)) {
    if (e->d_name[0] == '.') continue;
    const auto tid = static_cast<pid_t>(std::atoi(e->d_name));
    // A thread that has exited since the listing (ESRCH) does not matter.
    if (::sched_setscheduler(tid, SCHED_FIFO, &p) != 0 && errno != ESRCH && error == 0)
      error = errno;
  }
  ::closedir(dir);
  return error;
}

}  // namespace

void prefault_stack(std::size_t bytes) {
  // One write per page; the barrier after the deeper call keeps the compiler from dropping the
  // buffer or turning the recursion into a loop over one frame.
  constexpr std::size_t chunk = 16 * 1024;
  unsigned char buf[chunk];
  for (std::size_t i = 0; i < chunk; i += 4096) buf[i] = 1;
  if (bytes > chunk) prefault_stack(bytes - chunk);
  asm volatile("" : : "r"(buf) : "memory");
}

cpu_latency_request::cpu_latency_request(int us) {
  if (us < 0) return;
  const int fd = ::open(cpu_latency_device, O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    refusal_ = std::string(cpu_latency_device) + ": " + std::strerror(errno);
    return;
  }
  // The kernel takes a binary 32-bit value; the request lasts until the file is closed.
  const std::int32_t value = us;
  if (::write(fd, &value, sizeof value) != static_cast<ssize_t>(sizeof value)) {
    refusal_ = std::string("writing ") + cpu_latency_device + ": " + std::strerror(errno);
    ::close(fd);
    return;
  }
  fd_ = fd;
}

cpu_latency_request::~cpu_latency_request() {
  if (fd_ >= 0) ::close(fd_);  // ends the request; nothing was written that a close could lose
}

cpu_latency_request::cpu_latency_request(cpu_latency_request&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)), refusal_(std::move(o.refusal_)) {}

cpu_latency_request& cpu_latency_request::operator=(cpu_latency_request&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    refusal_ = std::move(o.refusal_);
  }
  return *this;
}

void enter_realtime(int priority, const std::string& who) {
  if (priority <= 0) return;
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error(who + ": --rt-priority " + std::to_string(priority) + ": " + what);
  };
  const int lo = ::sched_get_priority_min(SCHED_FIFO), hi = ::sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi)
    fail("SCHED_FIFO priorities here are " + std::to_string(lo) + " to " + std::to_string(hi));
  if (const int e = all_threads_fifo(priority); e != 0)
    fail(std::string("the kernel refused SCHED_FIFO (") + std::strerror(e) +
         "): it needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO of at least the priority (`ulimit "
         "-r` is " +
         limit_text(RLIMIT_RTPRIO) + "); or run without --rt-priority");
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    fail(std::string("mlockall(MCL_CURRENT | MCL_FUTURE) failed (") + std::strerror(errno) +
         "): it needs root, CAP_IPC_LOCK or an RLIMIT_MEMLOCK above the process's size (`ulimit "
         "-l` is " +
         limit_text(RLIMIT_MEMLOCK) + " KiB)");
  prefault_stack();
}

}  // namespace busride::runtime
