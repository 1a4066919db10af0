<?xml version="1.0" encoding="UTF-8" ?>
<!--
  privflock loopback-only profile: every participant talks over shared memory
  and UDP on 127.0.0.1 only, with no multicast. Use it for single-machine runs
  (flock-coordinator spawning local workers, tests, demos): nothing leaves the
  machine. Discovery uses unicast to 127.0.0.1 (participant ids 0..N on the
  domain's unicast discovery ports).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>privflock_udp_loopback</transport_id>
      <type>UDPv4</type>
      <!-- unicast discovery reaches participant ids 0..63 on this host -->
      <maxInitialPeersRange>64</maxInitialPeersRange>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>privflock_shm</transport_id>
      <type>SHM</type>
      <!-- 16 MiB instead of 512 KiB: the default holds only ~19 results of 26 KB,
           and a burst from a many-slot worker stalled delivery (bench_dds ingest). -->
      <segment_size>16777216</segment_size>
    </transport_descriptor>
  </transport_descriptors>

  <participant profile_name="privflock_loopback" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>privflock_shm</transport_id>
        <transport_id>privflock_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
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
