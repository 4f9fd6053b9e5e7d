// Network profiles: reading configs/networks/*.textproto, finding this machine's host in one, and
// generating both vendors' configuration from it (network.hpp says what and why).
#include "busride/dds/network.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <tinyxml2.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <type_traits>

#include "backend.hpp"
#include "busride/common/config_dir.hpp"
#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "network.pb.h"

namespace busride::dds {
namespace {

namespace fs = std::filesystem;

bool has_suffix(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

fs::path networks_dir() {
  return common::config_dir() / "networks";
}

std::string available_names() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(networks_dir(), ec))
    if (e.path().extension() == ".textproto") names.insert(e.path().stem().string());
  std::string out = "loopback";
  for (const auto& n : names) out += ", " + n;
  return out;
}

// Where a field of the file is, for messages: "file:line:column" of its n-th occurrence.
std::string at(const std::string& file, const std::string& text, const std::string& field, int n) {
  const auto [line, column] = common::find_field_location(text, field, n);
  return common::location(file, line, column);
}

bool parse_ipv4(const std::string& text, in_addr& out) {
  return ::inet_pton(AF_INET, text.c_str(), &out) == 1;
}

struct local_address {
  std::string interface;
  bool up = false;
};
// Every IPv4 address configured on this machine (this network namespace), by address.
std::map<std::string, local_address> local_addresses() {
  std::map<std::string, local_address> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  for (ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr, text,
                sizeof text);
    out[text] = {i->ifa_name, (i->ifa_flags & IFF_UP) != 0};
  }
  ::freeifaddrs(list);
  return out;
}

// Fast DDS's Discovery Server GUID prefix for a domain: "DS" <domain> "_BUSRIDE\0" — fixed, so
// every client of the run can name it without asking.
std::string server_prefix(int domain_id) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "44.53.%02x.5f.42.55.53.52.49.44.45.00", domain_id & 0xff);
  return buf;
}

// Builds the generated files with tinyxml2, which escapes every text and attribute (a host name,
// a path or an address from a profile file may hold '&', '<' or '"').
namespace xml = tinyxml2;

xml::XMLElement* add(xml::XMLNode* parent, const char* name) {
  return parent->InsertEndChild(parent->GetDocument()->NewElement(name))->ToElement();
}
template <typename T>
xml::XMLElement* add(xml::XMLNode* parent, const char* name, const T& text) {
  auto* e = add(parent, name);
  if constexpr (std::is_arithmetic_v<T>)
    e->SetText(text);
  else
    e->SetText(std::string(text).c_str());
  return e;
}

void add_locator(xml::XMLNode* list, const std::string& address, int port) {
  auto* udp = add(add(list, "locator"), "udpv4");
  add(udp, "address", address);
  if (port > 0) add(udp, "port", port);
}

// A comment may not hold "--" (XML 1.0 §2.5), nor end in '-'.
void add_comment(xml::XMLDocument& doc, std::string text) {
  for (std::size_t at; (at = text.find("--")) != std::string::npos;) text.replace(at, 2, "- -");
  if (!text.empty() && text.back() == '-') text += ' ';
  doc.InsertEndChild(doc.NewComment((" " + text + " ").c_str()));
}

std::string printed(const xml::XMLDocument& doc) {
  xml::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

struct active_state {
  std::mutex m;
  network_profile profile = [] {
    network_profile p;
    p.name = "loopback";
    return p;
  }();
  fs::path dir;  // generated files, removed at exit
  std::string fast_path, cyclone_path;
  ~active_state() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};
active_state& state() {
  static active_state s;
  return s;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();  // a final write that fails shows only here
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

network_profile load_network(const std::string& name_or_file) {
  network_profile p;
  if (name_or_file.empty() || name_or_file == "loopback") {
    p.name = "loopback";
    return p;
  }
  p.name = name_or_file;
  const bool is_path = name_or_file.find('/') != std::string::npos ||
                       has_suffix(name_or_file, ".textproto") ||
                       has_suffix(name_or_file, ".txtpb") || has_suffix(name_or_file, ".pbtxt") ||
                       has_suffix(name_or_file, ".json");
  fs::path file = is_path ? fs::path(name_or_file) : networks_dir() / (name_or_file + ".textproto");
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    if (is_path) throw common::input_error(file.string(), "network profile file does not exist");
    throw common::input_error("--network " + name_or_file,
                              "unknown network profile (no " + file.string() +
                                  "); known: " + available_names() + ", or give a FILE");
  }
  p.source = file.string();
  config::NetworkProfile msg;
  common::load_config(file, msg);  // syntax errors name file:line:column
  const std::string text = common::read_text_file(file);
  if (msg.hosts().empty())
    throw common::input_error(p.source, "hosts: a network profile needs at least one host");
  std::set<std::string> names, addresses;
  for (int i = 0; i < msg.hosts_size(); ++i) {
    const auto& h = msg.hosts(i);
    const std::string where = at(p.source, text, "address", i);
    const std::string field = "hosts[" + std::to_string(i) + "]";
    in_addr a{};
    if (h.address().empty())
      throw common::input_error(at(p.source, text, "hosts", i), field + ".address is missing");
    if (!parse_ipv4(h.address(), a))
      throw common::input_error(
          where, field + ".address '" + h.address() + "' is not an IPv4 address (dotted quad)");
    const std::uint32_t v = ntohl(a.s_addr);
    if (v == 0 || v == 0xffffffffu || (v >> 28) == 0xe)
      throw common::input_error(where, field + ".address " + h.address() +
                                           " must be a unicast host address (not the wildcard, "
                                           "broadcast or multicast)");
    if (!addresses.insert(h.address()).second)
      throw common::input_error(where, field + ".address " + h.address() + " appears twice");
    network_host host{h.name().empty() ? h.address() : h.name(), h.address(), h.interface()};
    if (!names.insert(host.name).second)
      throw common::input_error(at(p.source, text, "name", i),
                                field + ".name '" + host.name + "' appears twice");
    p.hosts.push_back(std::move(host));
  }
  if (msg.participants_per_host() > 0) {
    if (msg.participants_per_host() > 120)
      throw common::input_error(at(p.source, text, "participants_per_host", 0),
                                "participants_per_host must be at most 120 (RTPS unicast ports of "
                                "a domain)");
    p.participants_per_host = static_cast<int>(msg.participants_per_host());
  }
  if (msg.has_fast_discovery_server()) {
    const auto& ds = msg.fast_discovery_server();
    if (names.count(ds.host()) == 0)
      throw common::input_error(at(p.source, text, "host", 0),
                                "fast_discovery_server.host '" + ds.host() +
                                    "' is not the name of one of the profile's hosts");
    if (ds.port_base() > 0) {
      if (ds.port_base() < 1024 || ds.port_base() + 232 > 32767)
        throw common::input_error(at(p.source, text, "port_base", 0),
                                  "fast_discovery_server.port_base must keep port_base + domain "
                                  "within 1024..32767 (below the Linux ephemeral range)");
      p.server_port_base = static_cast<int>(ds.port_base());
    }
    p.discovery_server = true;
    p.server_host = ds.host();
  }
  return p;
}

const network_host& this_host(const network_profile& p) {
  if (p.is_loopback()) throw std::logic_error("this_host: the loopback profile has no hosts");
  const auto local = local_addresses();
  const network_host* self = nullptr;
  for (const auto& h : p.hosts) {
    const auto it = local.find(h.address);
    if (it == local.end() || !it->second.up) continue;
    if (self)
      throw common::input_error(p.source, "hosts '" + self->name + "' (" + self->address +
                                              ") and '" + h.name + "' (" + h.address +
                                              ") are both addresses of this machine: which one "
                                              "this process is would be a guess");
    self = &h;
  }
  if (!self) {
    std::string mine;
    for (const auto& [address, l] : local)
      mine += (mine.empty() ? "" : ", ") + l.interface + " " + address + (l.up ? "" : " (down)");
    throw common::input_error(p.source,
                              "none of the profile's host addresses is configured on an "
                              "interface of this machine that is up (this machine: " +
                                  mine + ")");
  }
  if (!self->interface.empty()) {
    if (::if_nametoindex(self->interface.c_str()) == 0)
      throw common::input_error(p.source, "host '" + self->name + "': interface '" +
                                              self->interface + "' does not exist on this machine");
    const auto& l = local.at(self->address);
    if (l.interface != self->interface)
      throw common::input_error(p.source, "host '" + self->name + "': address " + self->address +
                                              " is on interface '" + l.interface + "', not on '" +
                                              self->interface + "'");
  }
  return *self;
}

int discovery_server_port(const network_profile& p, int domain_id) {
  return p.server_port_base + domain_id;
}

std::string fast_profile_xml(const network_profile& p, const network_host& self, int domain_id) {
  const network_host* server = nullptr;
  for (const auto& h : p.hosts)
    if (p.discovery_server && h.name == p.server_host) server = &h;
  xml::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration());
  add_comment(
      doc, "Generated by busride from network profile " + p.source + " for host '" + self.name +
               "' (domain " + std::to_string(domain_id) + "): UDPv4 on " + self.address +
               " only, no multicast, " +
               (server ? "discovery through the run's Discovery Server" : "unicast initial peers") +
               ".");
  auto* dds = add(&doc, "dds");
  dds->SetAttribute("xmlns", "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles");
  auto* profiles = add(dds, "profiles");
  auto* transport = add(add(profiles, "transport_descriptors"), "transport_descriptor");
  add(transport, "transport_id", "busride_udp_network");
  add(transport, "type", "UDPv4");
  add(add(transport, "interfaceWhiteList"), "address", self.address);
  add(transport, "maxInitialPeersRange", p.participants_per_host);
  // Both participant profiles share transport and lease; they differ in discovery.
  auto participant = [&](const char* profile, bool is_server) {
    auto* part = add(profiles, "participant");
    part->SetAttribute("profile_name", profile);
    auto* rtps = add(part, "rtps");
    if (is_server) add(rtps, "prefix", server_prefix(domain_id));
    add(rtps, "useBuiltinTransports", "false");
    add(add(rtps, "userTransports"), "transport_id", "busride_udp_network");
    add_locator(add(rtps, "defaultUnicastLocatorList"), self.address, 0);
    auto* builtin = add(rtps, "builtin");
    auto* discovery = add(builtin, "discovery_config");
    if (is_server) {
      add(discovery, "discoveryProtocol", "SERVER");
    } else if (server) {
      add(discovery, "discoveryProtocol", "CLIENT");
      auto* remote = add(add(discovery, "discoveryServersList"), "RemoteServer");
      remote->SetAttribute("prefix", server_prefix(domain_id).c_str());
      add_locator(add(remote, "metatrafficUnicastLocatorList"), server->address,
                  discovery_server_port(p, domain_id));
      auto* period = add(discovery, "clientAnnouncementPeriod");
      add(period, "sec", 0);
      add(period, "nanosec", 250000000);
    }
    add(add(discovery, "leaseDuration"), "sec", 1);
    auto* announcement = add(discovery, "leaseAnnouncement");
    add(announcement, "sec", 0);
    add(announcement, "nanosec", 125000000);
    add_locator(add(builtin, "metatrafficUnicastLocatorList"), self.address,
                is_server ? discovery_server_port(p, domain_id) : 0);
    if (!is_server && !server) {
      auto* peers = add(builtin, "initialPeersList");
      for (const auto& h : p.hosts) add_locator(peers, h.address, 0);
    }
  };
  participant("busride_network_participant", false);
  if (server) participant("busride_discovery_server", true);
  return printed(doc);
}

std::string cyclone_config_xml(const network_profile& p, const network_host& self) {
  xml::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration());
  add_comment(doc, "Generated by busride from network profile " + p.source + " for host '" +
                       self.name + "': " + self.address + " only, no multicast, unicast peers.");
  auto* root = add(&doc, "CycloneDDS");
  root->SetAttribute("xmlns", "https://cdds.io/config");
  auto* domain = add(root, "Domain");
  domain->SetAttribute("Id", "any");
  auto* general = add(domain, "General");
  auto* nic = add(add(general, "Interfaces"), "NetworkInterface");
  nic->SetAttribute("address", self.address.c_str());
  nic->SetAttribute("multicast", "false");
  add(general, "AllowMulticast", "false");
  add(general, "EnableMulticastLoopback", "false");
  auto* discovery = add(domain, "Discovery");
  add(discovery, "ParticipantIndex", "auto");
  // 0.10.2's off-by-one (docs/dds.md#loopback-profiles): indices 0..N-1 are probed when
  // Max is N - 1.
  add(discovery, "MaxAutoParticipantIndex", p.participants_per_host - 1);
  auto* peers = add(discovery, "Peers");
  for (const auto& h : p.hosts) add(peers, "Peer")->SetAttribute("Address", h.address.c_str());
  add(discovery, "SPDPInterval", "125ms");
  return printed(doc);
}

void use_network(const network_profile& p, int domain_id) {
  auto& s = state();
  std::lock_guard lock(s.m);
  if (p.is_loopback()) {
    s.profile = p;
    s.fast_path.clear();
    s.cyclone_path.clear();
    detail::set_wildcard_bind_ipv4(htonl(INADDR_LOOPBACK));
    return;
  }
  validate_domain_id(domain_id, "domain id of network profile " + p.source);
  const network_host& self = this_host(p);
  in_addr a{};
  parse_ipv4(self.address, a);
  if (s.dir.empty()) {
    std::string tmpl = (fs::temp_directory_path() / "busride-network-XXXXXX").string();
    if (!::mkdtemp(tmpl.data()))
      throw std::runtime_error("cannot create a folder for the generated DDS profiles");
    s.dir = tmpl;
  }
  // A new name per call: Fast DDS loads a profiles file once per path and process.
  static int generation = 0;
  const std::string tag = std::to_string(++generation) + "-" + std::to_string(domain_id);
  s.fast_path = (s.dir / ("fastdds-" + tag + ".xml")).string();
  s.cyclone_path = (s.dir / ("cyclonedds-" + tag + ".xml")).string();
  write_file(s.fast_path, fast_profile_xml(p, self, domain_id));
  write_file(s.cyclone_path, cyclone_config_xml(p, self));
  s.profile = p;
  detail::set_wildcard_bind_ipv4(a.s_addr);
}

const network_profile& active_network() {
  return state().profile;
}

namespace detail {
std::string network_profile_path(vendor v) {
  auto& s = state();
  std::lock_guard lock(s.m);
  return v == vendor::fast ? s.fast_path : s.cyclone_path;
}
}  // namespace detail

std::unique_ptr<discovery_server> start_discovery_server(const network_profile& p, int domain_id) {
  if (!p.discovery_server)
    throw common::input_error(p.source.empty() ? "loopback" : p.source,
                              "the network profile names no fast_discovery_server");
  const network_host& self = this_host(p);
  if (self.name != p.server_host)
    throw common::input_error(p.source, "the Discovery Server runs on host '" + p.server_host +
                                            "', and this machine is host '" + self.name + "'");
  validate_domain_id(domain_id, "domain id of the Discovery Server");
  auto& s = state();
  std::string path;
  {
    std::lock_guard lock(s.m);
    path = s.fast_path;
  }
  if (path.empty() || active_network().source != p.source) {
    use_network(p, domain_id);
    std::lock_guard lock(s.m);
    path = s.fast_path;
  }
  return detail::make_fast_discovery_server(
      domain_id, path, self.address + ":" + std::to_string(discovery_server_port(p, domain_id)));
}

}  // namespace busride::dds
