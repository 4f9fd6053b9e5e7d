// `busride discovery-server --network P --domain N`: the Fast DDS Discovery Server of one run,
// on the host the profile's fast_discovery_server names, until SIGINT or SIGTERM. (The
// orchestrator starts it itself when it runs on that host.) It runs in-process through the Fast
// DDS API, so it uses exactly the generated profile the clients use.
#include <signal.h>

#include <cstdio>
#include <memory>

#include "busride/common/error.hpp"
#include "busride/dds/network.hpp"
#include "busride/dds/transport.hpp"
#include "cli/command.hpp"

namespace busride::cli {
namespace {

struct server_options {
  std::string network;
  int domain = -1;
};

int run_discovery_server(const server_options& o) {
  dds::validate_domain_id(o.domain, "--domain");
  const auto net = dds::load_network(o.network);
  if (net.is_loopback())
    throw common::input_error("--network", "the loopback profile has no Discovery Server");
  // Block the signals before the vendor starts its threads, so only sigwait receives them.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  dds::use_network(net, o.domain);
  const auto server = dds::start_discovery_server(net, o.domain);
  std::printf("Fast DDS Discovery Server of domain %d on %s (profile %s)\n", o.domain,
              server->locator().c_str(), net.source.c_str());
  std::fflush(stdout);
  int sig = 0;
  sigwait(&stop, &sig);
  return exit_ok;
}

const registration reg{
    "discovery-server", "the Fast DDS Discovery Server of a run on a network profile",
    [](CLI::App& sub) -> runner {
      auto o = std::make_shared<server_options>();
      sub.add_option("--network", o->network, "network profile NAME (configs/networks/) or FILE")
          ->required();
      sub.add_option("--domain", o->domain, "DDS domain id of the run")->required();
      return [o] { return run_discovery_server(*o); };
    },
    "busride discovery-server --network netns-lab-ds --domain 7  # on the host the profile names"};

}  // namespace
}  // namespace busride::cli
