<?xml version="1.0" encoding="UTF-8"?>
<!-- UDP only, discovery by unicast to a fixed list of peers: for networks that carry no
     multicast (many Wi-Fi set-ups, cloud VPCs). List every host of the run (here the
     example inventory, deploy/inventory.example); each participant announces itself to
     the ports of domain D on every address (7400 + 250 D + 10 + 2 i, i = 0..maxInitialPeersRange-1).
     Data-sharing is off in corral's own QoS. Use on every host:
       corral vehicle --id 3 --domain 7 --profile deploy/dds/initial-peers.xml -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>corral_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>8</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="corral_initial_peers" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>corral_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <!-- No multicast at all: metatraffic on unicast only. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>192.168.10.1</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.2</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.11</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.12</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.13</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.14</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
