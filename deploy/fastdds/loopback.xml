<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS 2.x on loopback only, the counterpart of deploy/cyclonedds/loopback.xml (DESIGN.md §7):
     one UDPv4 transport bound to 127.0.0.1, no shared memory, no multicast (only unicast locators
     are given, so none of the default multicast ones is added), discovery through unicast initial
     peers on 127.0.0.1. Cyclone DDS with loopback.xml uses the same RTPS port mapping (7400 + 250 d
     + 10 + 2 i); maxInitialPeersRange covers the participant indices 0..31 that Cyclone's processes
     take on one host. Profile "fivebar_loopback"; the domain id is given in code. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fivebar_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fivebar_loopback">
      <rtps>
        <name>fivebar_fastdds_loopback</name>
        <userTransports>
          <transport_id>fivebar_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <defaultUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </defaultUnicastLocatorList>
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
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
        </builtin>
      </rtps>
    </participant>

    <data_writer profile_name="fivebar_writer" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="fivebar_reader" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
