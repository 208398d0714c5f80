"""Physics core of the simulator: PyBullet only, never rclpy (thesis §5.1, Appendix A.2)."""
