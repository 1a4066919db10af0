<?xml version="1.0" encoding="UTF-8" ?>
<!--
  privflock unicast-peers profile: discovery without multicast and without a
  Discovery Server. Use it for a secure cluster (flock-* security option,
  deploy/README.md "A secure cluster") where multicast does not pass: Fast DDS
  2.9.1 aborts when DDS Security is combined with a Discovery Server, so
  discovery-client.xml cannot be used there.

  Every participant sends its discovery announcements to each address in
  initialPeersList below (an address without a port reaches participant ids
  0..maxInitialPeersRange-1 of that host on the domain, unicast discovery port
  7400 + 250 * domain + 10 + 2 * participant id). EDIT THE LIST: one locator per
  host of the cluster (the coordinator host, every worker host, the monitor's
  host); the same file then serves every host. A host missing from the list is
  still found when it lists the others (announcements go both ways), but list
  them all. The addresses below (192.0.2.x, a documentation range) are
  placeholders: nothing is discovered until they are replaced.

  Multicast is off: the metatraffic unicast locator (0.0.0.0 = every interface,
  the domain's well-known port) replaces the default multicast locator.
  Transports: UDPv4 on every interface, shared memory between processes of one
  host. Firewall: deploy/README.md.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>privflock_udp_peers</transport_id>
      <type>UDPv4</type>
      <sendBufferSize>4194304</sendBufferSize>
      <receiveBufferSize>4194304</receiveBufferSize>
      <!-- Participant ids reached per peer address: a coordinator, a monitor and
           several workers may share one host. -->
      <maxInitialPeersRange>32</maxInitialPeersRange>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>privflock_shm</transport_id>
      <type>SHM</type>
      <segment_size>16777216</segment_size>
    </transport_descriptor>
  </transport_descriptors>

  <participant profile_name="privflock_unicast_peers" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>privflock_shm</transport_id>
        <transport_id>privflock_udp_peers</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <discovery_config>
          <discoveryProtocol>SIMPLE</discoveryProtocol>
        </discovery_config>
        <metatrafficUnicastLocatorList>
          <locator>
            <udpv4>
              <address>0.0.0.0</address>
            </udpv4>
          </locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <!-- One locator per host (placeholders: replace them). -->
          <locator><udpv4><address>192.0.2.10</address></udpv4></locator>
          <locator><udpv4><address>192.0.2.11</address></udpv4></locator>
          <locator><udpv4><address>192.0.2.12</address></udpv4></locator>
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
</profiles>
