<?xml version="1.0" encoding="UTF-8"?>
<!--
  omni-rbf: the realtime profile. A control-path message hop allocates no heap
  memory in steady state with it, except inside Fast DDS 2.9's StatefulWriter
  (measured and attributed by test/alloc/test_hop_allocation.cpp).
  All traffic on this machine, like fastdds_loopback.xml, but:

  * UDPv4 on 127.0.0.1 only, no shared-memory transport: Fast DDS 2.9's
    SharedMemTransport allocates on every datagram (3 heap allocations per send in
    copy_to_shared_buffer: the buffer descriptor and its shared_ptr; 1 per receive in
    its listener thread), which no SHM setting changes. UDP sends from and receives
    into preallocated buffers.
  * Data sharing OFF: a data-sharing reader acknowledges every sample, and each
    ACKNACK the writer's process handles costs 10 allocations in
    StatefulWriter::process_acknack / check_acked_status (see the README).
  * Endpoint histories PREALLOCATED_MEMORY_MODE: the middleware then reserves the
    whole KEEP_LAST depth (payloads and cache changes) when the endpoint is created,
    so nothing grows while the first `depth` samples fill it.
  * Participant: room for 32 participants with 64 readers and 64 writers each, and
    the send buffers, reserved at creation (they only grow at discovery, never per
    message).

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
    </transport_descriptors>

    <participant profile_name="omni_realtime" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>omni_udp_loopback</transport_id>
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
        <allocation>
          <total_participants>
            <initial>32</initial>
            <maximum>0</maximum>
            <increment>8</increment>
          </total_participants>
          <total_readers>
            <initial>64</initial>
            <maximum>0</maximum>
            <increment>8</increment>
          </total_readers>
          <total_writers>
            <initial>64</initial>
            <maximum>0</maximum>
            <increment>8</increment>
          </total_writers>
          <send_buffers>
            <preallocated_number>8</preallocated_number>
            <dynamic>true</dynamic>
          </send_buffers>
        </allocation>
      </rtps>
    </participant>

    <data_writer profile_name="omni_realtime_writer" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="omni_realtime_reader" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
