<?xml version="1.0" encoding="UTF-8"?>
<!--
  omni-rbf: keep all DDS traffic on this machine (tests, CI, the main job).

  * Shared memory for user data between processes on this host, UDPv4 bound
    to 127.0.0.1 only (discovery, and anything SHM cannot carry).
  * No multicast: the loopback interface usually has no MULTICAST flag (and
    containers often lack multicast routes), so discovery uses unicast
    initial peers on 127.0.0.1. Each participant announces itself to the
    well-known metatraffic ports of participant ids 0..maxInitialPeersRange-1
    on this domain; 32 covers every participant a test or a launch starts.
  * Data sharing (an endpoint QoS, AUTO by default in Fast DDS) is OFF: with
    Fast DDS 2.9.1, a RELIABLE writer's wait_for_acknowledgments() to a
    data-sharing reader in another process intermittently never completes
    when the processes are slow (reproduced under AddressSanitizer in the
    MultiProcess tests; gone with data sharing off and SHM transport on).
    Same-host traffic still avoids the network stack through the SHM
    transport. Re-checked with loan_sample() zero copy in place: still
    reproducible without ASan under CPU load (see fastdds_datasharing.xml,
    which turns data sharing on for zero copy through shared memory). Every
    DDS write of the middleware uses a loaned sample in both profiles.
  * A user on a real network does not load this file (or sets
    OMNI_FASTDDS_PROFILE to another one) and gets Fast DDS defaults.

  Used via OMNI_FASTDDS_PROFILE=<path> or ContextOptions::profile_file; a
  ROS 2 tool joins the same graph with FASTRTPS_DEFAULT_PROFILES_FILE=<path>.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <!-- Builtin discovery and liveliness traffic between two participants of one process goes
       through the transport, user data stays intraprocess: Fast DDS 2.9.1's FULL setting
       deadlocks such participants (docs/design.md, "Two participants in one process").
       omni::core::Context sets the same itself; this is for other Fast DDS processes. -->
  <library_settings>
    <intraprocess_delivery>USER_DATA_ONLY</intraprocess_delivery>
  </library_settings>
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>omni_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>omni_shm</transport_id>
        <type>SHM</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="omni_loopback" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>omni_shm</transport_id>
          <transport_id>omni_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <!-- SPDP announcements every 1 s after the initial five (Fast DDS: 3 s). A
                 participant that starts after another's initial announcements learns of it
                 from these; Fast DDS 2.9's direct answer to its own first announcement is
                 not always there (seen in half of the runs of four processes started 1 s
                 after the first): matching then took the 3 s period, now at most ~1 s. -->
            <leaseAnnouncement>
              <sec>1</sec>
              <nanosec>0</nanosec>
            </leaseAnnouncement>
            <!-- The first ten announcements 10 ms apart (Fast DDS: five, 100 ms apart). On
                 this host a participant's first announcement often reaches a port nobody
                 listens on yet (its peers are still starting); the next one used to come
                 100 ms later, and so did the graph's first step (four processes: launch to
                 step 0, median of 8, 133 -> 99 ms). 10 x 32 ports x ~100 bytes over 0.1 s. -->
            <initialAnnouncements>
              <count>10</count>
              <period>
                <sec>0</sec>
                <nanosec>10000000</nanosec>
              </period>
            </initialAnnouncements>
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

    <data_writer profile_name="omni_loopback_writer" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="omni_loopback_reader" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
