<?xml version="1.0" encoding="UTF-8"?>
<!--
  busride shipped Fast DDS 2.9 profile: LOOPBACK ONLY (docs/dds.md#the-network-rule).
  The busride Fast DDS backend always creates its participants from the profile
  "busride_participant" of this file (or of an explicit user profile that defines it), so a
  process can never fall back to the vendor default (multicast 239.255.0.1 on every interface).
  - UDPv4 only, whitelisted to 127.0.0.1; the builtin transports (UDP on all interfaces + SHM)
    are off. Cross-vendor traffic must be UDP anyway (Fast DDS and Cyclone SHM differ).
  - No multicast locators at all: discovery is unicast to the initial peer 127.0.0.1, which Fast
    DDS expands to maxInitialPeersRange participant ports per domain (default 4, far too few for a
    farm: 32 here, matching Cyclone's MaxAutoParticipantIndex 31 in cyclonedds-loopback.xml).
  - Metatraffic and user-data unicast locators are 127.0.0.1, so every socket binds 127.0.0.1.
  - Participant lease 1 s, announced every 125 ms (eight per lease, so lost announcements on a
    lossy link do not end it), so a dead peer is noticed in about a second
    (the backend sets the lease again from participant_options::lease).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>busride_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="busride_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>busride_udp_loopback</transport_id>
        </userTransports>
        <defaultUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </defaultUnicastLocatorList>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>1</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>125000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
