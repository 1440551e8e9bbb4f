<?xml version="1.0" encoding="UTF-8"?>
<!--
  mrtmp's default Fast DDS profiles: everything stays on this host.

  Every mrtmp process creates its participant from the profile "mrtmp.participant" of
  this file (option qos) and each data writer and reader from the profile named after its
  topic in topics.xml (option topic-qos). Nothing sets QoS in code and nothing falls back to
  Fast DDS's built-in defaults (those multicast discovery out of every network interface).

  Transports: shared memory, and UDPv4 bound to 127.0.0.1 only. Discovery is unicast
  to 127.0.0.1 (no multicast at all): each participant announces itself to the first
  maxInitialPeersRange participant ports of the domain. Fast DDS's port scheme (domain
  gain 250, participant gain 2) holds at most 119 participants per domain and host, so
  the range covers all of them. mrtmp gives each participant an id of its own in that range
  (ParticipantIdLock, common/domain_lock.h): left to Fast DDS, a process restarted after a
  crash would take its dead predecessor's shared-memory port, which its peers still write
  into, and hear nothing.

  Leases: a participant that dies without saying goodbye (SIGKILL, a partition) is dropped
  1 s after its last announcement (every 0.25 s), and with it its writers: measured, a
  killed agent is noticed 0.8 to 1.0 s after the kill (tests/fault). Writers' own AUTOMATIC
  liveliness (topics.xml, 1 s) did not fire before the participant lease in that test.

  Intraprocess delivery is for user data only: with several participants in one process
  (tests), Fast DDS 2.9's writer-liveliness messages delivered inside the process deadlock
  against its discovery receive thread (WLP::send_liveliness_message -> WLPListener,
  against PDP::assert_remote_participant_liveliness; seen in about one run in three of
  DdsTest.AReaderOfSomeSendersMatchesOnlyTheirWriters). Discovery and liveliness go over
  shared memory instead.

  multihost.xml is the participant profile for several machines.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <library_settings>
    <intraprocess_delivery>USER_DATA_ONLY</intraprocess_delivery>
  </library_settings>
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>mrtmp_shm</transport_id>
        <type>SHM</type>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>mrtmp_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>119</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="mrtmp.participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>mrtmp_shm</transport_id>
          <transport_id>mrtmp_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>1</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

  </profiles>
</dds>
