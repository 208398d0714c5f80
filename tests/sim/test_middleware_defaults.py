"""The Fast DDS defaults of the lock-step nodes (pushlearn_common.executor_loop): the profile's
settings, the environment they come through, and — over DDS — that a process using them no
longer receives its own messages while other processes' endpoints still match."""

import json
import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

from pushlearn_common import dds_profiles, executor_loop
from pushlearn_msgs.msg import ActuatorCommand

NS = {"dds": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
READER_HEARTBEAT_RESPONSE_DELAY = 0.005  # s, Fast DDS default (ReaderTimes)
PROBE_MESSAGES = 20
# A process with a publisher and a subscription on one topic: it waits until the test's
# listener is matched, publishes, and reports how many of its own messages came back.
PROBE = """
import json, sys, time
from pushlearn_common.executor_loop import use_middleware_defaults
if sys.argv[1] == "defaults":
    use_middleware_defaults()
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from pushlearn_msgs.msg import ActuatorCommand
from pushlearn_common.cdr import encode_actuator_command
rclpy.init()
node = rclpy.create_node("probe")
qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
own = []
pub = node.create_publisher(ActuatorCommand, "probe_commands", qos)
node.create_subscription(ActuatorCommand, "probe_commands", own.append, qos, raw=True)
executor = SingleThreadedExecutor()
executor.add_node(node)
deadline = time.monotonic() + 30
while not any(info.node_name == "probe_listener"
              for info in node.get_subscriptions_info_by_topic("probe_commands")):
    assert time.monotonic() < deadline, "the listener was not discovered"
    executor.spin_once(timeout_sec=0.05)
time.sleep(0.5)  # the listener's reader is matched in DDS too
for frame in range(int(sys.argv[2])):
    pub.publish(encode_actuator_command(1, 0.0, 0.5, frame, 0.01 * frame))
    executor.spin_once(timeout_sec=0.01)
end = time.monotonic() + 1.0
while time.monotonic() < end:
    executor.spin_once(timeout_sec=0.05)
print(json.dumps({"own": len(own), "matched": pub.get_subscription_count()}), flush=True)
node.destroy_node()
rclpy.shutdown()
"""


def _profile():
    return ET.parse(dds_profiles.LOCKSTEP_PROFILE).getroot().find("dds:profiles", NS)


def test_the_profile_ignores_local_endpoints_in_every_participant():
    participant = _profile().find("dds:participant", NS)
    assert participant.get("is_default_profile") == "true"
    properties = {p.findtext("dds:name", namespaces=NS): p.findtext("dds:value", namespaces=NS)
                  for p in participant.iterfind(".//dds:property", NS)}
    assert properties == {"fastdds.ignore_local_endpoints": "true"}


def test_nack_supression_ends_before_any_reader_can_answer_a_heartbeat():
    writer = _profile().find("dds:data_writer", NS)
    assert writer.get("is_default_profile") == "true"
    duration = writer.find("dds:times/dds:nackSupressionDuration", NS)
    seconds = (int(duration.findtext("dds:sec", namespaces=NS))
               + 1e-9 * int(duration.findtext("dds:nanosec", namespaces=NS)))
    assert seconds == pytest.approx(0.003)
    assert seconds < READER_HEARTBEAT_RESPONSE_DELAY
    # only timing: no ROS QoS policy is set by the profile
    assert [child.tag.split("}")[1] for child in writer] == ["times"]


def test_defaults_are_set_and_a_user_profile_is_merged(monkeypatch, tmp_path):
    assert dds_profiles.LOCKSTEP_PROFILE.is_file()  # installed with the package
    # set first, so that the teardown restores the variables the test environment had
    monkeypatch.setenv("RMW_FASTRTPS_PUBLICATION_MODE", "ASYNCHRONOUS")
    monkeypatch.delenv("RMW_FASTRTPS_PUBLICATION_MODE")
    monkeypatch.delenv("PUSHLEARN_DDS_INTEROP", raising=False)
    mine = tmp_path / "mine.xml"
    mine.write_text("<dds><profiles><data_reader profile_name='r' is_default_profile='true'/>"
                    "</profiles></dds>")
    monkeypatch.setenv("FASTRTPS_DEFAULT_PROFILES_FILE", str(mine))
    note = executor_loop.use_middleware_defaults()
    assert os.environ["RMW_FASTRTPS_PUBLICATION_MODE"] == "SYNCHRONOUS"
    merged = Path(os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"])
    assert merged != mine and str(mine) in note and str(merged) in note
    assert "fastdds.ignore_local_endpoints" in merged.read_text()
    assert "data_reader" in merged.read_text()
    monkeypatch.delenv("FASTRTPS_DEFAULT_PROFILES_FILE")
    assert executor_loop.use_middleware_defaults() is None
    assert os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(dds_profiles.LOCKSTEP_PROFILE)


@pytest.mark.parametrize("setup, own_expected", [("defaults", 0), ("plain", PROBE_MESSAGES)])
def test_own_messages_stay_away_and_other_processes_still_match(ros_domain, monkeypatch,
                                                                 setup, own_expected):
    monkeypatch.delenv("FASTRTPS_DEFAULT_PROFILES_FILE", raising=False)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        node = rclpy.create_node("probe_listener", context=context)
        received = []
        node.create_subscription(ActuatorCommand, "probe_commands", received.append,
                                 QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE),
                                 raw=True)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        probe = subprocess.Popen([sys.executable, "-c", PROBE, setup, str(PROBE_MESSAGES)],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + 60
        while probe.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if probe.poll() is None:
            probe.kill()
        output = probe.communicate()[0]
        assert probe.returncode == 0, output
        report = json.loads(output.strip().splitlines()[-1])
        assert len(received) == PROBE_MESSAGES, output
        assert report["own"] == own_expected, output
        assert report["matched"] == 1 + (own_expected > 0), output
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
