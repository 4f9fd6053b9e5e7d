#pragma once
// Where the processes of a distributed run execute (issue 9). A strict lockstep step is a chain
// of hand-overs — grant → vehicle → occupant → report — each a DDS sample that wakes a receive
// thread and then the component's own thread. On a virtual machine a wake-up on another, idle
// CPU costs an inter-processor interrupt and a halt exit, and on 2 CPUs five processes land
// wherever the scheduler puts them. Pinning the compute chain (vehicle, occupant, a sensor in
// their place) to one CPU and the orchestrator with the processes off the critical path (road,
// evaluator, sinks) to another makes the vehicle → occupant hand-over local and keeps the
// others from waking on the chain's CPU. Measured on 2 vCPUs (bench_chain, two runs): a strict
// Cyclone step 14–33 % faster (145 -> 125 µs one-way, 139 -> 116 two-way in the quieter run);
// Fast DDS and the mixed pairings from 15–33 % faster to 15 % slower, from run to run (Fast DDS
// has more threads of its own to share the two CPUs). Those figures were taken with each step on
// the component's own thread (now BUSRIDE_STEP_THREAD=own). With steps on the receive thread (the
// default since, runtime/listener_stepper.hpp) pinning went either way, from 24 % faster to 85 %
// slower from case to case and run to run in three bench_chain runs (the chain's two receive
// threads then share one CPU). Opt-in: a sweep's parallel runs or a busy host would crowd one CPU.
#include <optional>
#include <string>
#include <vector>

namespace busride::common {

// The CPUs this process may run on, ascending (sched_getaffinity).
std::vector<int> allowed_cpus();

// Binds the calling thread — and every thread it creates afterwards, so call it before the DDS
// participant exists — to `cpu`. Throws common::input_error naming `who` and the CPU when the
// kernel refuses (no such CPU, or not in the allowed set).
void pin_to_cpu(int cpu, const std::string& who);

struct cpu_placement {
  int control = 0;  // the orchestrator, road, evaluator, sinks
  int chain = 1;    // vehicle, occupant, sensors
  // The CPU of a component of this kind.
  int of(const std::string& kind) const;
};

// The first two of `allowed`; nullopt with fewer than two.
std::optional<cpu_placement> place_on(const std::vector<int>& allowed);

}  // namespace busride::common
