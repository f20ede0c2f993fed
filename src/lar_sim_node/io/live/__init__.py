"""Live view in Foxglove (foxglove-sdk WebSocket server): the server and its channels
(:mod:`.server`), the graph's messages as CDR without rclpy (:mod:`.ros2msg`), the
foxglove scene messages (:mod:`.foxglove_msgs`), the in-process feed (:mod:`.feed`) and
its parameter target (:mod:`.params`). See docs/foxglove.md."""
