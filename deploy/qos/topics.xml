<?xml version="1.0" encoding="UTF-8"?>
<!--
  QoS of every mrtmp topic: a data_writer and a data_reader profile named after the topic
  (topic names: idl/topics.idl). Loaded by every process with the option topic-qos (default: this
  file), together with a participant profile file (option qos: mrtmp.xml or multihost.xml).

  - State topics (scene, objects, world status, robot state, agent status, assignments,
    task progress, reservations, grants, run status) are TRANSIENT_LOCAL and KEEP_LAST per
    instance, so a late joiner gets the current state at once.
  - Commands and bids are VOLATILE and KEEP_ALL: none is dropped; writers wait for their
    readers before sending.
  - Every topic is RELIABLE. Topics whose writer must be known alive (world status, robot
    state, agent status, reservations, grants, run status) carry AUTOMATIC liveliness with a 1 s
    lease, asserted every 0.25 s: a killed or cut-off writer is noticed about 1 s after
    (the participant itself is dropped after its 2 s lease, mrtmp.xml).
  - Heartbeat topics carry a deadline a few periods long: the world status (written
    every 0.5 s) 2 s, the agent and run status (written every 1 s) 3 s.
  - Writers send a heartbeat every 0.1 s while a sample is unacknowledged (Fast DDS's
    default is 3 s), so a sample lost on the way is repaired within a few hundred ms: an
    agent that plans on a stale object pose would plan through it.
  - Instances and samples are bounded (resourceLimitsQos); memory grows on demand
    (DYNAMIC_REUSABLE) because message sizes vary widely.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="mrtmp/world/scene">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1</max_samples><max_instances>1</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/world/scene">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1</max_samples><max_instances>1</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/world/object">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>8192</max_samples><max_instances>8192</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/world/object">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>8192</max_samples><max_instances>8192</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/world/status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1</max_samples><max_instances>1</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
        <deadline><period><sec>2</sec><nanosec>0</nanosec></period></deadline>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/world/status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1</max_samples><max_instances>1</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
        <deadline><period><sec>2</sec><nanosec>0</nanosec></period></deadline>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/robot/state">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/robot/state">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/exec/command">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>1000</max_samples><max_instances>1</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/exec/command">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>1000</max_samples><max_instances>1</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/exec/result">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/exec/result">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/world/contact">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
        <resourceLimitsQos><max_samples>1000</max_samples><max_instances>1</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/world/contact">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
        <resourceLimitsQos><max_samples>1000</max_samples><max_instances>1</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/agent/status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
        <deadline><period><sec>3</sec><nanosec>0</nanosec></period></deadline>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/agent/status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
        <deadline><period><sec>3</sec><nanosec>0</nanosec></period></deadline>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- One announcement per work cell is in force at once (each cell runs its own
         rounds): keyed by cell, the newest of each; a late joiner hears no older round.
         A cell has a robot, and a round invites at most 256. -->
    <data_writer profile_name="mrtmp/alloc/announce">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/alloc/announce">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/alloc/bid">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>20000</max_samples><max_instances>1</max_instances><max_samples_per_instance>20000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/alloc/bid">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>20000</max_samples><max_instances>1</max_instances><max_samples_per_instance>20000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/alloc/assignment">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1</max_samples><max_instances>1</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/alloc/assignment">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1</max_samples><max_instances>1</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/alloc/ack">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>1</max_instances><max_samples_per_instance>256</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/alloc/ack">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>1</max_instances><max_samples_per_instance>256</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- Targets added at run time: durable, so that an allocator that starts later (or
         restarts) still sees them; requests are few. -->
    <data_writer profile_name="mrtmp/alloc/target_request">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/alloc/target_request">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/alloc/target_reply">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/alloc/target_reply">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/task/progress">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1024</max_samples><max_instances>1024</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/task/progress">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1024</max_samples><max_instances>1024</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/motion/reservation">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/motion/reservation">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/motion/grant">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/motion/grant">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="mrtmp/run/status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1</max_samples><max_instances>1</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
        <deadline><period><sec>3</sec><nanosec>0</nanosec></period></deadline>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="mrtmp/run/status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1</max_samples><max_instances>1</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
        <deadline><period><sec>3</sec><nanosec>0</nanosec></period></deadline>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
