<?xml version="1.0" encoding="UTF-8"?>
<!-- UDP only, discovery through a Fast DDS Discovery Server (Debian's fastdds-tools):
     no multicast, and each participant talks discovery with the server only. Start the
     server on one host (here 192.168.10.1, the world's in deploy/inventory.example):
       fastdds discovery -i 0 -l 192.168.10.1 -p 11811
     then every process with this profile, or with any UDP profile and the shortcut
       --discovery-server 192.168.10.1:11811
     The prefix below is the one `fastdds discovery -i 0` takes. The domain id does not
     separate runs under a discovery server: use one server (or port) per run.
     Data-sharing is off in corral's own QoS. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>corral_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="corral_discovery_client" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>corral_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>192.168.10.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
