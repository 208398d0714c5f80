<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the lock-step nodes for foreign DDS peers on a LAN
  (PUSHLEARN_DDS_INTEROP=<interface or IPv4 address>, with ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET):
  the settings of lockstep_fastdds.xml, with UDPv4 on loopback and on that one address.
  A template: pushlearn_common.dds_profiles puts the address in place of
  PUSHLEARN_LAN_ADDRESS and loads the result.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!--
      Interoperability with DDS implementations other than Fast DDS (Cyclone DDS, RTI, ...):
      UDPv4 only on 127.0.0.1 and the chosen LAN address, so that the participant announces
      and listens there alone (with the built-in transports it announces every address of
      the host), plus shared memory, which Fast DDS peers on this host keep using.
    -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pushlearn_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>pushlearn_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
          <address>PUSHLEARN_LAN_ADDRESS</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <!--
      The process's writers and readers do not match each other: model_node's own
      actuator commands no longer come back to its actuator_command subscription (where they
      were dropped unread, after an intra-process delivery, an executor event and a take
      per frame). Other processes' endpoints match as before.
    -->
    <participant profile_name="pushlearn_lockstep_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>pushlearn_shm</transport_id>
          <transport_id>pushlearn_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <propertiesPolicy>
          <properties>
            <property>
              <name>fastdds.ignore_local_endpoints</name>
              <value>true</value>
            </property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
    <!--
      With the default of 0 s every sample sent to a reliable reader arms a timer that wakes
      the event thread at once, and the thread then contends for the writer's lock: about
      7 of the 9 context switches per round trip of a lock-step ping-pong. 3 ms lets one
      wake-up serve the samples of 3 ms. It cannot hold back a repair: a reader answers a
      heartbeat (sent after the sample) only after its heartbeatResponseDelay of 5 ms (Fast
      DDS default), so its NACK always arrives after the 3 ms have passed.
      heartbeatPeriod 100 ms (Fast DDS default 3 s): a reader that missed samples (its
      receive buffers full while its process got no CPU) asks for them again only at the
      writer's next heartbeat, and with KEEP_LAST they must still be in the writer's history
      then: at the graph's 500-900 frames/s, 3 s outran the 1,000 samples the simulator and
      the model node keep (a recorder across test hosts lost commands and predictions so).
      Sent only while a reader has not acknowledged every sample.
    -->
    <data_writer profile_name="pushlearn_lockstep_writer" is_default_profile="true">
      <times>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>3000000</nanosec>
        </nackSupressionDuration>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
