<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Sky-GVINS DDS QoS profiles (Fast DDS 2.x XML profile format).
  * High-rate sensor streams (IMU, images, feature frames, sky images, GNSS epochs): BEST_EFFORT,
    VOLATILE, KEEP_LAST. A late sample is worth less than the next one; loss is counted by the
    server from the header sequence numbers.
  * Broadcast ephemerides: RELIABLE + TRANSIENT_LOCAL, so a server that starts after the robot
    still receives the last set of every satellite (KEEP_LAST depth covers a full constellation set).
  * Images (forward camera 20 Hz, sky camera 5 Hz, up to 1280x1024x3) are larger than one UDP
    datagram and travel in ~20 fragments: under best effort one lost fragment loses the whole image,
    so these two low-rate streams are RELIABLE with a short KEEP_LAST history (4: a slow reader gets
    the newest images, never an unbounded backlog). Their writers use ASYNCHRONOUS publish mode (Fast
    DDS requires it for fragmented data) and dynamic-reusable history memory so the 3.9 MB bound is
    not preallocated per history slot.
  Data sharing is disabled: samples travel through the configured transport (shared memory and/or
  loopback UDP), which the server restricts to this host by default (see server config `dds`).
  The participant profile below is the default loopback/SHM participant for publishers that load
  this file directly; skygvins-server and `skygvins replay` build the same transports in code from
  their configuration.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>skygvins_shm</transport_id>
        <type>SHM</type>
        <segment_size>33554432</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>skygvins_udp_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="skygvins_participant">
      <rtps>
        <userTransports>
          <transport_id>skygvins_shm</transport_id>
          <transport_id>skygvins_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- IMU (200 Hz), GNSS epochs (10 Hz), feature frames (20 Hz) -->
    <data_writer profile_name="skygvins_stream_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="skygvins_stream_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Forward camera images (20 Hz) and sky images (5 Hz, 1280x1024) -->
    <!-- Writer depth 4: the asynchronous writer thread sends after write() returns; on a loaded
         host it fell behind by two images now and then and KEEP_LAST 2 overwrote an unsent one
         (counted lost at the server, 2-12 of 150 per robot with 4 robots). -->
    <data_writer profile_name="skygvins_image_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>50000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- A lost fragment is repaired after the reader's NACK, which answers a heartbeat: with the
           Fast DDS default heartbeat period (3 s, rtps WriterTimes) one lost fragment makes an
           image arrive seconds late, beyond any reorder window (LATE). 100 ms bounds the repair. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="skygvins_image_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Broadcast ephemerides: reliable, late joiners get the last sets -->
    <data_writer profile_name="skygvins_ephemeris_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>512</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="skygvins_ephemeris_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>512</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
