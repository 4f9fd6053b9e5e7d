<?xml version="1.0" encoding="UTF-8"?>
<!--
  busride shipped Cyclone DDS 0.10 configuration: LOOPBACK ONLY (docs/dds.md#the-network-rule).
  The busride Cyclone backend always creates its domain from this file (or an explicit user
  configuration), never from CYCLONEDDS_URI or the vendor default (multicast on the "best"
  interface).
  - The only interface is 127.0.0.1 (lo); multicast is off, so discovery is unicast to the peer
    127.0.0.1 only.
  - ParticipantIndex auto: each participant takes a free index and its own unicast ports.
    Peers are probed at indices 0..MaxAutoParticipantIndex; 0.10.2 has an off-by-one, so this must
    be at least (participants on the host + 1): 31 here, matching Fast DDS maxInitialPeersRange 32
    in fastdds-loopback.xml so both vendors reach each other's ports.
  - SPDP every 125 ms (eight per lease: lost announcements on a lossy link do not end it); the
    participant lease (1 s) is set by the backend through the
    participant's liveliness QoS, so a dead peer is noticed in about a second.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" multicast="false" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <EnableMulticastLoopback>false</EnableMulticastLoopback>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1" />
      </Peers>
      <SPDPInterval>125ms</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
