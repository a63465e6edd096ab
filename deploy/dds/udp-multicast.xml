<?xml version="1.0" encoding="UTF-8"?>
<!-- UDP only (no shared memory, which would not cross hosts), discovery by multicast on
     every interface: processes on several machines of one network find each other.
     Data-sharing is off in corral's own QoS. Use on every host:
       corral vehicle --id 3 --domain 7 --profile deploy/dds/udp-multicast.xml -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>corral_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="corral_udp_multicast" is_default_profile="true">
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
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
