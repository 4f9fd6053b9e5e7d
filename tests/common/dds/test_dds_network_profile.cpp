// The generated vendor files of a network profile (network.hpp): they confine DDS to the host's
// address and its peers, and whatever a profile file names (host, path, address) comes out
// escaped, so the file always parses back to the same values.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <string>
#include <vector>

#include "busride/dds/network.hpp"

namespace dds = busride::dds;
namespace xml = tinyxml2;

namespace {

dds::network_profile two_hosts(const std::string& a, const std::string& b) {
  dds::network_profile p;
  p.name = "lab";
  p.source = "/profiles/lab & co <\"test\">.textproto";
  p.hosts = {{"alpha", a, ""}, {"beta", b, ""}};
  p.participants_per_host = 8;
  return p;
}

const xml::XMLElement* path(const xml::XMLNode* from, const std::vector<const char*>& names) {
  const xml::XMLElement* e = from->ToElement() ? from->ToElement() : from->FirstChildElement();
  if (!e) return nullptr;
  for (const char* n : names) {
    e = e->FirstChildElement(n);
    if (!e) return nullptr;
  }
  return e;
}

std::string text(const xml::XMLElement* e) {
  return e && e->GetText() ? e->GetText() : "";
}

}  // namespace

TEST(dds_network_profile, fast_profile_confines_to_the_host_and_unicast_peers) {
  const auto p = two_hosts("10.1.0.1", "10.1.0.2");
  xml::XMLDocument doc;
  ASSERT_EQ(doc.Parse(dds::fast_profile_xml(p, p.hosts[0], 7).c_str()), xml::XML_SUCCESS);
  const auto* profiles = path(&doc, {"profiles"});
  ASSERT_TRUE(profiles);
  const auto* t = path(profiles, {"transport_descriptors", "transport_descriptor"});
  EXPECT_EQ(text(path(t, {"type"})), "UDPv4");
  EXPECT_EQ(text(path(t, {"interfaceWhiteList", "address"})), "10.1.0.1");
  EXPECT_EQ(text(path(t, {"maxInitialPeersRange"})), "8");
  const auto* rtps = path(profiles, {"participant", "rtps"});
  EXPECT_STREQ(profiles->FirstChildElement("participant")->Attribute("profile_name"),
               "busride_network_participant");
  EXPECT_EQ(text(path(rtps, {"useBuiltinTransports"})), "false");
  EXPECT_EQ(text(path(rtps, {"defaultUnicastLocatorList", "locator", "udpv4", "address"})),
            "10.1.0.1");
  std::vector<std::string> peers;
  for (const auto* l = path(rtps, {"builtin", "initialPeersList"})->FirstChildElement("locator"); l;
       l = l->NextSiblingElement("locator"))
    peers.push_back(text(path(l, {"udpv4", "address"})));
  EXPECT_EQ(peers, (std::vector<std::string>{"10.1.0.1", "10.1.0.2"}));
}

TEST(dds_network_profile, cyclone_config_confines_to_the_host_without_multicast) {
  const auto p = two_hosts("10.1.0.1", "10.1.0.2");
  xml::XMLDocument doc;
  ASSERT_EQ(doc.Parse(dds::cyclone_config_xml(p, p.hosts[1]).c_str()), xml::XML_SUCCESS);
  const auto* general = path(&doc, {"Domain", "General"});
  ASSERT_TRUE(general);
  const auto* nic = path(general, {"Interfaces", "NetworkInterface"});
  ASSERT_TRUE(nic);
  EXPECT_STREQ(nic->Attribute("address"), "10.1.0.2");
  EXPECT_STREQ(nic->Attribute("multicast"), "false");
  EXPECT_EQ(text(path(general, {"AllowMulticast"})), "false");
  const auto* discovery = path(&doc, {"Domain", "Discovery"});
  EXPECT_EQ(text(path(discovery, {"MaxAutoParticipantIndex"})), "7");
  std::vector<std::string> peers;
  for (const auto* e = path(discovery, {"Peers"})->FirstChildElement("Peer"); e;
       e = e->NextSiblingElement("Peer"))
    peers.push_back(e->Attribute("Address"));
  EXPECT_EQ(peers, (std::vector<std::string>{"10.1.0.1", "10.1.0.2"}));
}

// Never a valid address, but a profile's text must not be able to break (or inject into) the
// generated XML: '&', '<', '"' come out escaped ("--" is defused in the comment), and every
// value parses back unchanged.
TEST(dds_network_profile, special_characters_are_escaped_and_parse_back) {
  const std::string odd = "10.0.0.1\" multicast=\"true\" <x>&amp;--";
  auto p = two_hosts(odd, "10.1.0.2");
  p.hosts[0].name = "a&b <c> \"d\" -- e-";
  for (const auto& text_of :
       {dds::fast_profile_xml(p, p.hosts[0], 3), dds::cyclone_config_xml(p, p.hosts[0])}) {
    xml::XMLDocument doc;
    ASSERT_EQ(doc.Parse(text_of.c_str()), xml::XML_SUCCESS) << text_of;
    if (doc.FirstChildElement("dds")) {
      const auto* t = path(&doc, {"profiles", "transport_descriptors", "transport_descriptor"});
      EXPECT_EQ(text(path(t, {"interfaceWhiteList", "address"})), odd);
    } else {
      const auto* nic = path(&doc, {"Domain", "General", "Interfaces", "NetworkInterface"});
      ASSERT_TRUE(nic);
      EXPECT_STREQ(nic->Attribute("address"), odd.c_str());
      EXPECT_STREQ(nic->Attribute("multicast"), "false");
      EXPECT_STREQ(path(&doc, {"Domain", "Discovery", "Peers"})
                       ->FirstChildElement("Peer")
                       ->Attribute("Address"),
                   odd.c_str());
    }
  }
}
