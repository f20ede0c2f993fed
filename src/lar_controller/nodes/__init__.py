"""The controller node: a thin rclpy shell over the controller manager."""
