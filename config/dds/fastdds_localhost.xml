<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile for ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST: DDS on the loopback only.

  Set through FASTDDS_DEFAULT_PROFILES_FILE (and FASTRTPS_DEFAULT_PROFILES_FILE, the name Fast
  DDS 2.x reads) by ship_bringup.processes.local_dds_env and scripts/with_env.sh, only when
  discovery is LOCALHOST. Written for Fast DDS 2.14 (the ros-fastrtps wheel): the UDPv4
  whitelist is <interfaceWhiteList> (Fast DDS 3 renamed it <interfaces><allowlist>).

  The rmw (rmw_fastrtps 8.4, LOCALHOST range) adds its own UDPv4 and shared-memory transports
  after this one; the shared memory carries the data between processes, and this transport
  binds every listening socket (discovery and user unicast) to 127.0.0.1 first, so the rmw's
  any-address UDPv4 transport cannot bind a listening socket of its own (README, "DDS on the
  loopback").
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>vf_udpv4_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="vf_localhost_participant" is_default_profile="true">
    <rtps>
      <!-- Announce a new participant 30 times, 0.1 s apart (Fast DDS: 5 times), so that the
           nodes of a bring-up, started within a second or two of each other, meet at once
           instead of at the next periodic announcement (3 s): measured, run_mission's
           start-up and shutdown 5.3-6.1 s -> 2.9-3.6 s. -->
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>30</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
      <useBuiltinTransports>false</useBuiltinTransports>
      <userTransports>
        <transport_id>vf_udpv4_loopback</transport_id>
      </userTransports>
    </rtps>
  </participant>
</profiles>
