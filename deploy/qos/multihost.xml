<?xml version="1.0" encoding="UTF-8"?>
<!--
  mrtmp's participant profile for several machines: give it to every process with the
  option qos (topic QoS stay in topics.xml).

  Discovery goes through a Fast DDS discovery server (fast-discovery-server, from the
  Debian package fastdds-tools) instead of multicast: start one on a host every machine
  can reach,
      fast-discovery-server -i 0 -l 10.203.1.1 -p 11811
  and put its address below. Data then flows directly between the participants over
  UDPv4 on their interfaces; there is no shared memory (the processes are on different
  machines) and no multicast. The server prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41 is
  the one fast-discovery-server uses for -i 0.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <library_settings>
    <intraprocess_delivery>USER_DATA_ONLY</intraprocess_delivery>
  </library_settings>
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>mrtmp_udp</transport_id>
        <type>UDPv4</type>
        <!-- Datagrams that fit an Ethernet frame: samples go as DATA_FRAGs, never as IP
             fragments, so a lost or shaped-away packet costs one fragment, not the whole
             sample (a 40 kB command in 64 kB datagrams never got through a 1 Mbit/s tbf). -->
        <maxMessageSize>1400</maxMessageSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="mrtmp.participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>mrtmp_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.203.1.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration><sec>1</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
