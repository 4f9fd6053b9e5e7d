// busride component KIND: one process of a distributed run (spawned by `busride run`, or started
// by hand / on another host to join a run started with `busride run --connect`). Each kind's
// declaration (or, for a sensor or sink, its body) lives beside its service
// (services/<name>/component); the stages run in one host (busride/component/stage_host.hpp).
#include "busride/common/error.hpp"
#include "busride/component/component_host.hpp"
#include "busride/dds/network.hpp"
#include "busride/dds/security.hpp"
#include "cli/command.hpp"
#include "cli/component_bodies.hpp"

namespace busride::cli {
namespace {

struct component_cli {
  component::component_options o;
  std::string vendor = "fast";
  std::string network = "loopback";
  std::string secure_dir;
};

runner setup(CLI::App& app) {
  auto c = std::make_shared<component_cli>();
  app.add_option("kind", c->o.kind,
                 "road | vehicle | occupant | evaluator | sensor | sink, or stages co-located "
                 "in one process joined by '+' (road+vehicle+occupant+evaluator)")
      ->required();
  app.add_option("--run", c->o.run,
                 "run id (as given to or printed by `busride run`); required without --pool");
  app.add_option("--pool", c->o.pool,
                 "serve run after run of this pool on one DDS participant (what a sweep's warm "
                 "pool starts): every assignment whose run id is POOL.<n>, until the pool's "
                 "orchestrator is gone");
  app.add_option("--domain", c->o.domain, "DDS domain id of the run")->required();
  app.add_option("--dds", c->vendor, "fast | cyclone")->capture_default_str();
  app.add_option("--network", c->network,
                 "DDS network profile: loopback (default), NAME (configs/networks/NAME.textproto) "
                 "or FILE")
      ->capture_default_str();
  app.add_option("--secure-dir", c->secure_dir,
                 "DDS Security: the folder of the run's credentials (made by `busride run "
                 "--secure`); the component presents DIR/<id>.cert.pem");
  app.add_option("--id", c->o.id, "component id (default: the kind; sensor: sensor-<seat>)");
  app.add_option("--cpu", c->o.cpu,
                 "run on this CPU only (what `busride run --pin-cpus` gives each component)");
  app.add_option("--csv", c->o.csv, "sensor: recorded floor acceleration CSV");
  app.add_option("--seat", c->o.seat, "sensor: the seat whose floor it replaces");
  app.add_option("--column", c->o.column,
                 "sensor: CSV column (default <seat>.floor.acc_z or the only vertical channel)");
  return [c] {
    if (c->o.run.empty() == c->o.pool.empty())
      throw common::input_error("--run/--pool", "give one of them (a run id, or a pool name)");
    auto& k = c->o.kind;
    if (k.find('+') != std::string::npos)
      k = common::colocation_group(k, "component kind");  // in chain order, as the run names it
    c->o.vendor = dds::parse_vendor(c->vendor);
    dds::validate_domain_id(c->o.domain, "--domain");
    const auto body = component_body_of(c->o);  // names a bad kind before anything starts
    dds::use_network(dds::load_network(c->network), c->o.domain);
    if (!c->secure_dir.empty())
      dds::use_security(dds::credentials_of(c->secure_dir, component::component_id(c->o)));
    component::host_component(c->o, body);
    return exit_ok;
  };
}

const registration reg{
    "component", "run one component process of a distributed run", setup,
    "for k in road vehicle occupant evaluator; do busride component $k --run demo --domain 7 & "
    "done; busride run --connect --run-id demo --domain 7 --seats row3 --duration-s 1 --out demo"};

}  // namespace
}  // namespace busride::cli
