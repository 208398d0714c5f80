"""DDS stays on loopback: while two processes exchange messages, no RTPS packet appears on
any non-loopback interface. Packets are captured with an AF_PACKET socket (needs root or
CAP_NET_RAW; skipped otherwise), so no capture tool has to be installed."""

import os
import socket
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

ETH_P_ALL = 0x0003


def _non_loopback_interfaces():
    return [name for name in os.listdir("/sys/class/net")
            if name != "lo" and (Path("/sys/class/net") / name / "operstate").read_text()
            .strip() != "down"]


class RtpsSniffer:
    """Counts frames carrying the RTPS magic on one interface (both directions)."""

    def __init__(self, interface):
        self.sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(ETH_P_ALL))
        self.sock.bind((interface, 0))
        self.sock.settimeout(0.1)
        self.frames_seen = 0
        self.rtps_frames = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.is_set():
            try:
                frame = self.sock.recv(65535)
            except TimeoutError:
                continue
            self.frames_seen += 1
            if b"RTPS" in frame[:80]:
                self.rtps_frames += 1

    def stop(self):
        self._stop.set()
        self._thread.join()
        self.sock.close()


TALKER = textwrap.dedent("""
    import time, rclpy
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node("loopback_talker")
    pub = node.create_publisher(String, "chatter", 10)
    end = time.monotonic() + 4.0
    while time.monotonic() < end:
        pub.publish(String(data="hello"))
        rclpy.spin_once(node, timeout_sec=0.01)
    rclpy.shutdown()
""")

LISTENER = textwrap.dedent("""
    import time, rclpy
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node("loopback_listener")
    got = []
    node.create_subscription(String, "chatter", got.append, 10)
    end = time.monotonic() + 4.0
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(len(got))
    rclpy.shutdown()
""")


def test_no_rtps_packet_leaves_loopback(ros_domain):
    interfaces = _non_loopback_interfaces()
    if not interfaces:
        pytest.skip("no non-loopback interface to watch")
    try:
        control = RtpsSniffer("lo")
        sniffers = [RtpsSniffer(name) for name in interfaces]
    except PermissionError:
        pytest.skip("capturing packets needs root or CAP_NET_RAW")
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    try:
        listener = subprocess.Popen([sys.executable, "-c", LISTENER], stdout=subprocess.PIPE,
                                    text=True)
        talker = subprocess.Popen([sys.executable, "-c", TALKER])
        talker.wait(timeout=30)
        received = int(listener.communicate(timeout=30)[0].strip())
        time.sleep(0.2)
    finally:
        for sniffer in [control, *sniffers]:
            sniffer.stop()
    assert received > 50, "the exchange itself must work, or the check proves nothing"
    assert control.rtps_frames > 0, "the sniffer must see the RTPS traffic on loopback"
    leaked = {name: s.rtps_frames for name, s in zip(interfaces, sniffers, strict=True)}
    assert sum(s.rtps_frames for s in sniffers) == 0, f"RTPS frames off loopback: {leaked}"
