"""Test traffic: publishes numbered WorldState messages on /world_state and std_msgs/String on
/chatter from its own process, once the recorder has subscribed to both.

    python bag_traffic.py COUNT RATE_HZ [PAUSE_AFTER PAUSE_S]

Message i: WorldState(frame=i, run=7, header.stamp = 1000 s + i ms, one model "box_i" at
x = i / 100) and String(data="message i"). With PAUSE_AFTER, publishing stops for PAUSE_S
after that many messages and prints "paused"; prints "published N" at the end.
"""

import sys
import time

import rclpy
from geometry_msgs.msg import Vector3
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from pushlearn_msgs.msg import ModelState, WorldState

STAMP_BASE_S = 1000


def world_state(i):
    msg = WorldState(frame=i, run=7)
    msg.header.frame_id = "world"
    msg.header.stamp.sec = STAMP_BASE_S + i // 1000
    msg.header.stamp.nanosec = (i % 1000) * 1_000_000
    model = ModelState(name=f"box_{i}", id=i, shape=ModelState.SHAPE_BOX,
                       scale=Vector3(x=0.1, y=0.2, z=0.3))
    model.pose.position.x = i / 100.0
    model.pose.orientation.w = 1.0
    msg.models = [model]
    return msg


def chatter(i):
    return String(data=f"message {i}")


def main():
    count, rate = int(sys.argv[1]), float(sys.argv[2])
    pause_after = int(sys.argv[3]) if len(sys.argv) > 3 else -1
    pause_s = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0
    rclpy.init()
    node = rclpy.create_node("bag_test_traffic")
    try:
        return publish(node, count, rate, pause_after, pause_s)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def publish(node, count, rate, pause_after, pause_s):
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    pub_state = node.create_publisher(WorldState, "/world_state", qos)
    pub_chatter = node.create_publisher(String, "/chatter", qos)
    deadline = time.monotonic() + 30
    while pub_state.get_subscription_count() == 0 or pub_chatter.get_subscription_count() == 0:
        if time.monotonic() > deadline:
            print("no subscriber", flush=True)
            return 1
        time.sleep(0.05)
    time.sleep(0.3)
    print("publishing", flush=True)
    for i in range(count):
        if i == pause_after:
            print("paused", flush=True)
            time.sleep(pause_s)
        pub_state.publish(world_state(i))
        pub_chatter.publish(chatter(i))
        time.sleep(1.0 / rate)
    print(f"published {count}", flush=True)
    time.sleep(1.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
