"""The topic on which a recorder in the loop reports the newest world state it has written
(pushlearn_msgs/RecorderProgress), shared by the recorder that publishes it and the lock-step
simulator that waits for it: both sides must agree on its name and QoS."""

from rclpy.qos import QoSProfile, ReliabilityPolicy

PROGRESS_TOPIC = "recorder_progress"
PROGRESS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
