"""Records: rosbag2 (MCAP) writing/reading, the flight CSV schema, the recorder and player cores."""
