"""Control laws with ``reset()``/``update()``: none, PID (eqs. 3.23–3.24), LQG, feedforward
(eq. 6.33). Pure: no rclpy, no plant."""
