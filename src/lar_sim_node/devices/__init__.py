"""Emulated devices of the rig: GPS receivers, winch drives (eq. 6.3), load cells and anemometer.
Pure ``step(t, truth) -> measurement`` with explicit random generators; no rclpy."""
