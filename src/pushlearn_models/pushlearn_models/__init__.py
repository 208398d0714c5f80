"""Memory-based online learners (AITM, AIM, gating and interaction-state models),
their ROS 2 nodes, experiment runners and offline evaluation."""
