<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Eclipse Cyclone DDS (0.10) configuration for watching, or taking part in, a
  privflock cluster that runs on this machine with Fast DDS's loopback-only
  transports (the default without a profile, or deploy/fastdds/loopback.xml):
  UDP on 127.0.0.1 only, no multicast, unicast discovery.
  - Fast DDS sends its discovery to participant ids 0..63 on 127.0.0.1, so
    Cyclone must listen on those well-known ports: ParticipantIndex auto.
  - Fast DDS listens for discovery only on its unicast ports: list 127.0.0.1 as
    a peer (participant indices 0..MaxAutoParticipantIndex).
  - Fast DDS's shared-memory locators mean nothing to Cyclone; both fall back
    to UDP on their own.
  - GenerateKeyhash: without it Fast DDS 2.9.1 drops Cyclone's disposes.
  Use: CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds/loopback.xml
  For a LAN cluster (deploy/fastdds/lan.xml) Cyclone's defaults work as they
  are: both use the standard multicast discovery (docs/flock-monitor.md).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>63</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- Send the key hash with every sample of a keyed topic. Fast DDS 2.9.1
           identifies the instance of a dispose or unregistration only by the
           key hash; without it, a Cyclone writer's dispose is dropped. -->
      <GenerateKeyhash>true</GenerateKeyhash>
    </Internal>
  </Domain>
</CycloneDDS>
