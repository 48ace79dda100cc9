<?xml version="1.0" encoding="UTF-8"?>
<!--
  omni-rbf: zero copy between processes on this host, all traffic on this
  machine. Like fastdds_loopback.xml, plus Fast DDS data sharing:

  * Data sharing (an endpoint QoS) AUTOMATIC on every writer and reader:
    when both ends are on this host, share a domain id and the type is
    bounded (every omni wire type is plain and bounded), the writer's
    history lives in a shared-memory pool and the reader in the other
    process reads the sample from there. The middleware writes every sample
    of a plain type through DataWriter::loan_sample(), so the one copy is the
    message into the pool; there is no serialisation and no transport send
    (only a notification). Endpoints that cannot share (another host, a
    ROS 2 node with data sharing off, an unbounded type) fall back to the
    transports below, chosen per remote locator.
  * Transports: SHM first, then UDPv4 on 127.0.0.1 (discovery, and every
    reader the SHM transport cannot reach). No multicast; unicast initial
    peers on loopback (see fastdds_loopback.xml).
  * Fast DDS 2.9.1 caveat (why this is not the default profile): a RELIABLE
    writer's wait_for_acknowledgments() to a data-sharing reader in another
    process can time out for good although the reader received every
    sample. Reproduced on this 2-core machine under load (load average
    10-17): ZeroCopy.EveryControlPathTopicBetweenProcessesUsesLoanedSamples,
    7 writers in a child process, 200 samples each, all received in order by
    the parent, yet a 10 s wait_for_acknowledgments() failed on one of the 7
    topics in 4 of 8 runs; never with fastdds_loopback.xml or
    fastdds_udp_loopback.xml. Consistent with StatefulWriter in 2.9: the
    periodic heartbeat (50 ms here) goes to transport locators only, while
    data-sharing readers are notified through shared memory, so a lost or
    never-sent ACKNACK is not repaired. Everything else (delivery, order,
    loans) works; a graph run with this profile can spend up to the 2 s
    acknowledgment wait of Node::finished() at exit.

  Used via OMNI_FASTDDS_PROFILE=<path> or ContextOptions::profile_file.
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

    <participant profile_name="omni_datasharing" is_default_profile="true">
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

    <data_writer profile_name="omni_datasharing_writer" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>AUTOMATIC</kind>
        </data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="omni_datasharing_reader" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>AUTOMATIC</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
