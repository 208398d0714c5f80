<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS defaults of the lock-step nodes (sim_node, model_node), loaded through
  FASTRTPS_DEFAULT_PROFILES_FILE (pushlearn_common.executor_loop.use_middleware_defaults;
  interop_*_fastdds.xml hold the same settings, dds_profiles chooses and merges).
  Neither setting touches a ROS QoS policy (history, depth, reliability, durability, ...):
  the same endpoints match, with the same offered QoS, and exchange the same messages.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!--
      The process's writers and readers do not match each other: model_node's own
      actuator commands no longer come back to its actuator_command subscription (where they
      were dropped unread, after an intra-process delivery, an executor event and a take
      per frame). Other processes' endpoints match as before.
    -->
    <participant profile_name="pushlearn_lockstep_participant" is_default_profile="true">
      <rtps>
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
