<?xml version="1.0" encoding="UTF-8" ?>
<!--
  privflock LAN profile: use it when the coordinator and its workers are on
  several machines of one local network (one subnet, multicast allowed between
  them, no NAT).

  - Discovery: the standard RTPS simple discovery, multicast on 239.255.0.1,
    port 7400 + 250 * domain (every participant on the domain, on every host
    of the subnet, finds every other one; nothing to configure per host).
  - Data: UDPv4 unicast on every interface of the host (ports
    7400 + 250 * domain + 11 + 2 * participant id), and shared memory between
    processes on the same host. Large results (> 64 KB) are fragmented and
    repaired by RELIABLE retransmission.
  - The UDP socket buffers are raised to 4 MiB so that a burst of results from
    many workers is not dropped by the receiving socket; the kernel caps them at
    net.core.rmem_max / wmem_max (raise those too on a busy coordinator:
    sysctl -w net.core.rmem_max=4194304 net.core.wmem_max=4194304).

  Select it with the profile option of flock-coordinator, flock-worker and
  flock-monitor (profile deploy/fastdds/lan.xml), or with
  FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/deploy/fastdds/lan.xml.
  Multicast must pass between the hosts (not on most clouds: use
  discovery-client.xml there). Firewall: deploy/README.md.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>privflock_udp_lan</transport_id>
      <type>UDPv4</type>
      <sendBufferSize>4194304</sendBufferSize>
      <receiveBufferSize>4194304</receiveBufferSize>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>privflock_shm</transport_id>
      <type>SHM</type>
      <!-- 16 MiB instead of 512 KiB: the default holds only ~19 results of 26 KB
           (see loopback.xml). Used only between processes of one host. -->
      <segment_size>16777216</segment_size>
    </transport_descriptor>
  </transport_descriptors>

  <participant profile_name="privflock_lan" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>privflock_shm</transport_id>
        <transport_id>privflock_udp_lan</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <!-- No locator lists: simple discovery over multicast plus unicast on all
           interfaces (the Fast DDS defaults). -->
    </rtps>
  </participant>
</profiles>
