"""The in-process multi-rate loop (plant 1 kHz, drives 500 Hz, GPS 10 Hz, controller) and the run
summary shared with the graph. No rclpy."""
