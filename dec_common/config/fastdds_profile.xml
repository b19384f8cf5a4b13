<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant profile for camera-rate images between processes on one machine.
  The default shared-memory segment (0.5 MB) is smaller than one 640x480 colour image, so
  best-effort images fall back to fragmented UDP and most are lost (measured: 62 of 120 at
  30 Hz). A 64 MiB segment carries them whole. scripts/env.sh points
  FASTDDS_DEFAULT_PROFILES_FILE here unless it is already set.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>large_shm</transport_id>
        <type>SHM</type>
        <segment_size>67108864</segment_size>
        <maxMessageSize>33554432</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="dec_large_messages" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>large_shm</transport_id>
          <transport_id>udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
