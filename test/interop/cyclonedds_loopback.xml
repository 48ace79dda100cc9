<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS on loopback only, unicast discovery: the Cyclone counterpart of
  config/fastdds_loopback.xml (which sends SPDP to the well-known unicast
  metatraffic ports of participant ids 0..31 on 127.0.0.1; Cyclone does the
  same for participant indices 0..MaxAutoParticipantIndex at the peer). A ROS 2
  user with rmw_cyclonedds_cpp uses it as CYCLONEDDS_URI=file://<this file>.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
