<?xml version="1.0" encoding="UTF-8" ?>
<!--
  privflock Discovery Server client profile: use it where multicast does not
  work or is not wanted (clouds, VPNs, several subnets, large pools). Every
  participant (coordinator, workers, monitor) finds the others through a Fast
  DDS Discovery Server (run one with discovery-server.xml); data then flows
  directly between the participants over UDP unicast.

  The server's address comes from the environment, not from this file:

      export ROS_DISCOVERY_SERVER="10.0.0.5:11811"          # server id 0
      export ROS_DISCOVERY_SERVER="10.0.0.5:11811;10.0.0.6:11811"  # ids 0 and 1 (redundant servers)

  (Fast DDS 2.9 turns a participant with simple discovery into a client of
  those servers when ROS_DISCOVERY_SERVER is set; the discovery-server option
  of deploy/launch-workers.sh sets it on every worker host.)

  Multicast is off: the metatraffic unicast locator below (0.0.0.0 = every
  interface, the domain's well-known port) replaces the default multicast
  discovery locator. So without ROS_DISCOVERY_SERVER a participant with this
  profile discovers nobody (the coordinator says it is waiting for workers):
  a missing variable is visible, never a silent fall-back to multicast.

  Transports: UDPv4 on every interface (ports 7400 + 250 * domain + 10/11 +
  2 * participant id), shared memory between processes of one host.
  Firewall: deploy/README.md.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>privflock_udp_ds</transport_id>
      <type>UDPv4</type>
      <sendBufferSize>4194304</sendBufferSize>
      <receiveBufferSize>4194304</receiveBufferSize>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>privflock_shm</transport_id>
      <type>SHM</type>
      <segment_size>16777216</segment_size>
    </transport_descriptor>
  </transport_descriptors>

  <participant profile_name="privflock_discovery_client" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>privflock_shm</transport_id>
        <transport_id>privflock_udp_ds</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <!-- Simple discovery here; ROS_DISCOVERY_SERVER makes it a client. -->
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
      </builtin>
    </rtps>
  </participant>
</profiles>
