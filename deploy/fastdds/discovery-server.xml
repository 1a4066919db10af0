<?xml version="1.0" encoding="UTF-8" ?>
<!--
  privflock Discovery Server profile: the server that discovery-client.xml
  participants register with. Use it together with discovery-client.xml (clouds,
  no multicast). Run it on one reachable host (the coordinator's is fine; it
  needs almost no CPU), with the address and port given on the command line,
  which override the ones below:

      fastdds discovery -i 0 -x deploy/fastdds/discovery-server.xml -l 10.0.0.5 -p 11811

  (-i 0 = first entry of the clients' ROS_DISCOVERY_SERVER; -l/-p = the address
  and UDP port the clients reach, here 10.0.0.5:11811.) Without -l/-p it
  listens on every interface, port 11811. systemd: deploy/systemd/flock-discovery.service.
  `fastdds` is a wrapper: stopping it leaves /usr/bin/fast-discovery-server
  running, so stop that process itself (the unit runs it directly).

  The server is not tied to a DDS domain: clients of any domain can use it, but
  give each cluster its own domain anyway (topics are per domain).
  UDP only (no shared memory), no multicast.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>privflock_udp_server</transport_id>
      <type>UDPv4</type>
      <sendBufferSize>4194304</sendBufferSize>
      <receiveBufferSize>4194304</receiveBufferSize>
    </transport_descriptor>
  </transport_descriptors>

  <participant profile_name="privflock_discovery_server" is_default_profile="true">
    <rtps>
      <name>privflock discovery server</name>
      <!-- 44.53.00.5f.45.50.52.4f.53.49.4d.41 is the prefix of server id 0
           (ROS_DISCOVERY_SERVER position 0); -i overrides it. -->
      <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
      <userTransports>
        <transport_id>privflock_udp_server</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <discovery_config>
          <discoveryProtocol>SERVER</discoveryProtocol>
          <!-- A client silent for this long is dropped and its peers told. -->
          <leaseDuration>
            <sec>6</sec>
          </leaseDuration>
          <leaseAnnouncement>
            <sec>2</sec>
          </leaseAnnouncement>
        </discovery_config>
        <metatrafficUnicastLocatorList>
          <locator>
            <udpv4>
              <address>0.0.0.0</address>
              <port>11811</port>
            </udpv4>
          </locator>
        </metatrafficUnicastLocatorList>
      </builtin>
    </rtps>
  </participant>
</profiles>
