#include "busride/common/cpu_affinity.hpp"

#include <sched.h>

#include <cerrno>
#include <cstring>

#include "busride/common/error.hpp"

namespace busride::common {

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (::sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

void pin_to_cpu(int cpu, const std::string& who) {
  if (cpu < 0 || cpu >= CPU_SETSIZE)
    throw input_error(who, "CPU " + std::to_string(cpu) + " is not a CPU number");
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (::sched_setaffinity(0, sizeof set, &set) != 0)
    throw input_error(who,
                      "cannot run on CPU " + std::to_string(cpu) + ": " + std::strerror(errno));
}

int cpu_placement::of(const std::string& kind) const {
  return kind == "vehicle" || kind == "occupant" || kind == "sensor" ? chain : control;
}

std::optional<cpu_placement> place_on(const std::vector<int>& allowed) {
  if (allowed.size() < 2) return std::nullopt;
  return cpu_placement{allowed[0], allowed[1]};
}

}  // namespace busride::common
