"""rosbag2-compatible MCAP recorder, player and offline bag reader."""
