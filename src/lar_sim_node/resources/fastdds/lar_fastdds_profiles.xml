<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profiles of a LAR graph. The launcher sets FASTDDS_DEFAULT_PROFILES_FILE to
  this file unless the user has profiles of their own (docs/graph.md, "Middleware
  profile").

  Only the reliable writers' periodic heartbeat changes (Fast DDS default: 3 s). A reader
  that lost samples (a node process stopped or starved long enough for its shared-memory
  port to overflow) asks for them again only when a heartbeat comes, and reliable
  in-order delivery holds every later sample of that writer back until the repair: with
  3 s a lockstep controller back from a 3 s stall answered 2.5-3 s late. A writer sends
  periodic heartbeats only while a reader has not acknowledged its samples, so the short
  period costs little in a healthy graph. rmw_fastrtps applies each topic's ROS QoS on
  top of this default profile.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="lar_graph_writer" is_default_profile="true">
      <times>
        <heartbeat_period>
          <sec>0</sec>
          <nanosec>20000000</nanosec>
        </heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
