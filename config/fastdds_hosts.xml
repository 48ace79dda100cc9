<?xml version="1.0" encoding="UTF-8"?>
<!--
  omni-rbf: a graph spread over several hosts (machines, or the Linux network
  namespaces of the "hosts" test that stand for them), discovering through a
  Fast DDS Discovery Server.

  * UDPv4 only, on every interface of the host (no loopback-only whitelist,
    no initial peers): the other hosts are reached over the network.
  * No shared-memory transport and no data sharing: the hosts do not share
    memory. (Network namespaces on one machine do share /dev/shm, so with
    SHM on, processes of different "hosts" would bypass the network.)
  * Discovery is left at Fast DDS's default (SIMPLE), which is what makes
    Fast DDS 2.9 read ROS_DISCOVERY_SERVER as ROS 2 uses it: with the variable
    set ("10.77.0.1:11811;10.77.0.2:11812", the position of an address in
    the list is its server's id, `fastdds discovery -i ID`), every participant
    is created as a CLIENT of every listed server and no multicast discovery
    is sent. Without the variable this profile discovers by multicast.

  Used via OMNI_FASTDDS_PROFILE=<path>, the profile option of omni launch, or
  ContextOptions::profile_file. See README, "Several hosts".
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
        <transport_id>omni_udp_hosts</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="omni_hosts" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>omni_udp_hosts</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <data_writer profile_name="omni_hosts_writer" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="omni_hosts_reader" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
