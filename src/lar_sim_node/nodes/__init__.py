"""Thin rclpy nodes of the rig (plant, GPS, winch drives, recorder, player): parameters, subscribe,
call the core, publish. One ``main()`` console script per node."""
