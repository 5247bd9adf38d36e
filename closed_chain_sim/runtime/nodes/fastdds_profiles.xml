<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profiles of closed_chain_sim's processes (docs/decisions/reliability-dds-history-memory.md).

  Loaded through FASTRTPS_DEFAULT_PROFILES_FILE with RMW_FASTRTPS_USE_QOS_FROM_XML=1, both set by
  closed_chain_sim.runtime.nodes.env.ensure_local_dds unless the user set either. rmw_fastrtps then
  leaves to this file what it otherwise sets itself; everything here is rmw_fastrtps's own choice
  except one: on the topics whose samples vary in size (the robots' marker arrays, profiles named
  after the topic) the history memory policy of writers and readers is DYNAMIC (a sample's payload
  allocated at its size and freed when the sample leaves the history) instead of
  PREALLOCATED_WITH_REALLOC (every slot of the history's pool grows to the largest sample it ever
  held: with the graph's transient-local depth of 1000 and a marker array that is larger once a
  second, resident memory rose by ~20 MB over the first ~1,000 s of a run). The other topics keep
  PREALLOCATED_WITH_REALLOC: DYNAMIC costs a malloc and a free per sample (the octopod plant run
  measured ~5-10 % slower with DYNAMIC on every topic).
  The ROS QoS of the code (history, depth, reliability, durability) apply on top, as always.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="closed_chain_sim_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <!-- as rmw_fastrtps: discovery messages larger than the preallocated 5000 bytes -->
          <readerHistoryMemoryPolicy>PREALLOCATED_WITH_REALLOC</readerHistoryMemoryPolicy>
          <writerHistoryMemoryPolicy>PREALLOCATED_WITH_REALLOC</writerHistoryMemoryPolicy>
        </builtin>
      </rtps>
    </participant>
    <!-- every other topic: as rmw_fastrtps (Jazzy): synchronous publication, no data sharing,
         PREALLOCATED_WITH_REALLOC -->
    <data_writer profile_name="closed_chain_sim_data_writer" is_default_profile="true">
      <qos>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="closed_chain_sim_data_reader" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- the marker arrays (diamond_ros.topics.MARKERS, octopod_ros.topics.MARKERS): DYNAMIC -->
    <data_writer profile_name="/diamond/markers">
      <qos>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="/diamond/markers">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="/octopod/markers">
      <qos>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="/octopod/markers">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
