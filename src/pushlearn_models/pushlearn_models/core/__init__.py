"""Learning core of pushlearn: pure Python + numpy, never rclpy (thesis ch. 3-4)."""
