"""A foreign DDS peer in the lock-step loop: a Cyclone DDS controller (cyclone_controller.py,
its own process, types built from the installed .msg files, loopback only) receives
``world_state`` from the lock-step simulator and answers frames with MOVE commands that the
simulator applies: the next world state reports them (applied_status ANSWERED, applied_cmd
MOVE, applied_velocity). The simulator uses the interop profile — through the switch
PUSHLEARN_DDS_INTEROP=1, or through a user's FASTRTPS_DEFAULT_PROFILES_FILE holding only a
loopback transport, which it merges with its lock-step settings and says so."""

import json
import os
import sys
import time
from pathlib import Path

import pytest
import rclpy
from conftest import installed_executable
from pushlearn_common.applied_status import APPLIED_ANSWERED, APPLIED_NONE
from rclpy.context import Context
from std_srvs.srv import Trigger

from pushlearn_msgs.msg import ActuatorCommand

CONTROLLER = Path(__file__).with_name("cyclone_controller.py")
VELOCITY = (0.1, -0.05)  # m/s, below the simulator's max_speed: applied as asked
FRAMES = 50  # answered by the Cyclone controller
TIMEOUT = 120.0  # s: discovery across two DDS implementations on a loaded 2-core machine
USER_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <transport_descriptors><transport_descriptor>
    <transport_id>user_udp</transport_id><type>UDPv4</type>
    <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
  </transport_descriptor></transport_descriptors>
  <participant profile_name="user_participant" is_default_profile="true"><rtps>
    <userTransports><transport_id>user_udp</transport_id></userTransports>
    <useBuiltinTransports>false</useBuiltinTransports>
  </rtps></participant>
</profiles></dds>
"""


def call_reset(domain: int):
    """The simulator's ``reset`` over Fast DDS: frame 0 of a new run, published after the
    Cyclone reader is matched (a volatile reader gets only what is written after it has
    matched the writer)."""
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        node = rclpy.create_node("interop_reset", context=context)
        client = node.create_client(Trigger, "reset")
        assert client.wait_for_service(timeout_sec=TIMEOUT), "no reset service"
        future = client.call_async(Trigger.Request())
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        executor.spin_until_future_complete(future, timeout_sec=TIMEOUT)
        assert future.done() and future.result().success, future.result()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def read_events(controller, until, timeout=TIMEOUT):
    """The controller's JSON lines up to the first one for which ``until`` holds."""
    deadline = time.monotonic() + timeout
    while True:
        events = [json.loads(line) for line in controller.output().splitlines()
                  if line.startswith("{")]
        if (any(until(event) for event in events) or controller.proc.poll() is not None
                or time.monotonic() > deadline):
            return events
        time.sleep(0.05)


@pytest.mark.parametrize("setup", ["switch", "user_profile"])
def test_a_cyclone_controller_drives_the_lockstep_simulator(start_process, ros_domain,
                                                            tmp_path, setup):
    env = {k: v for k, v in os.environ.items()
           if k not in ("PUSHLEARN_DDS_INTEROP", "FASTRTPS_DEFAULT_PROFILES_FILE")}
    if setup == "switch":
        env["PUSHLEARN_DDS_INTEROP"] = "1"
    else:
        (tmp_path / "user.xml").write_text(USER_PROFILE)
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(tmp_path / "user.xml")
    sim = start_process([installed_executable("pushlearn_sim", "sim_node")], name="sim",
                        env=env)
    assert sim.wait_for_output("scenario", 60), sim.output()
    if setup == "user_profile":
        assert "merged with pushlearn's lock-step settings" in sim.output(), sim.output()
    controller = start_process(
        [sys.executable, str(CONTROLLER), str(ros_domain), "--vx", str(VELOCITY[0]),
         "--vy", str(VELOCITY[1]), "--frames", str(FRAMES)], name="cyclone")
    events = read_events(controller, lambda e: "matched" in e or "error" in e)
    assert {"matched": True} in events, controller.output() + sim.output()

    call_reset(ros_domain)
    assert controller.proc.wait(timeout=TIMEOUT) == 0, controller.output() + sim.output()
    states = [e for e in read_events(controller, lambda e: False, timeout=0)
              if "frame" in e and e["run"] >= 1]
    run = states[0]["run"]
    frames = [s["frame"] for s in states]
    assert frames == list(range(len(frames))) and len(frames) >= FRAMES, frames
    assert all(s["run"] == run and s["frame_id"] == "world"
               and s["names"] == ["actuator", "blue"] for s in states)
    assert states[0]["applied"] == [APPLIED_NONE, ActuatorCommand.NOTHING, 0.0, 0.0, 0.0]
    for state in states[1:]:  # each reached with the controller's answer to the one before
        status, cmd, vx, vy, vz = state["applied"]
        assert (status, cmd) == (APPLIED_ANSWERED, ActuatorCommand.MOVE), state
        assert (vx, vy, vz) == pytest.approx((*VELOCITY, 0.0), abs=1e-12), state
