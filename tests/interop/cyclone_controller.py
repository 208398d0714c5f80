"""A lock-step controller on Cyclone DDS (no ROS, no Fast DDS): reads ``world_state`` and
answers each frame of a run >= ``--from-run`` with a MOVE at (vx, vy), like a foreign DDS
application on this host. Cyclone is configured for loopback only (interface ``lo``, no
multicast, unicast discovery on 127.0.0.1).

Prints one JSON line per event: {"matched": ...} once both endpoints are matched, then one
line per world state received ({"frame", "run", "frame_id", "names", "applied"}), and exits
0 after answering ``--frames`` frames, 1 on its deadline.

Usage: python cyclone_controller.py DOMAIN --vx VX --vy VY --frames N [--from-run R]
"""

import argparse
import json
import sys
import time
from pathlib import Path

from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

sys.path.insert(0, str(Path(__file__).resolve().parent))
from msg_types import idl_struct  # noqa: E402

LOOPBACK_ONLY = """<CycloneDDS><Domain id="any">
  <General><Interfaces><NetworkInterface name="lo"/></Interfaces>
    <AllowMulticast>false</AllowMulticast></General>
  <Discovery><Peers><Peer address="127.0.0.1"/></Peers>
    <ParticipantIndex>auto</ParticipantIndex>
    <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex></Discovery>
</Domain></CycloneDDS>"""
MOVE = 1
DEADLINE = 120.0  # s: discovery and the answered frames on a loaded 2-core machine


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("domain", type=int)
    parser.add_argument("--vx", type=float, required=True)
    parser.add_argument("--vy", type=float, required=True)
    parser.add_argument("--frames", type=int, required=True)
    parser.add_argument("--from-run", type=int, default=1)
    args = parser.parse_args()

    domain = Domain(args.domain, LOOPBACK_ONLY)  # noqa: F841 (holds the configuration)
    participant = DomainParticipant(args.domain)
    world_state = idl_struct("pushlearn_msgs/msg/WorldState")
    command = idl_struct("pushlearn_msgs/msg/ActuatorCommand")
    header, time_type = idl_struct("std_msgs/msg/Header"), idl_struct("builtin_interfaces/msg/Time")
    vector3 = idl_struct("geometry_msgs/msg/Vector3")
    # the simulator's QoS: reliable, keep last 1000, volatile
    qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(1000))
    reader = DataReader(participant, Topic(participant, "rt/world_state", world_state), qos=qos)
    writer = DataWriter(participant, Topic(participant, "rt/actuator_command", command), qos=qos)

    deadline = time.monotonic() + DEADLINE
    while not (reader.get_matched_publications() and writer.get_matched_subscriptions()):
        if time.monotonic() > deadline:
            print(json.dumps({"error": "not matched"}), flush=True)
            return 1
        time.sleep(0.05)
    print(json.dumps({"matched": True}), flush=True)

    answered = 0
    while answered < args.frames:
        if time.monotonic() > deadline:
            print(json.dumps({"error": f"deadline after {answered} answered frames"}),
                  flush=True)
            return 1
        samples = reader.take(N=100)
        if not samples:
            time.sleep(0.001)
            continue
        for state in samples:
            v = state.applied_velocity
            print(json.dumps({"frame": state.frame, "run": state.run,
                              "frame_id": state.header.frame_id,
                              "names": [m.name for m in state.models],
                              "applied": [state.applied_status, state.applied_cmd,
                                          v.x, v.y, v.z]}), flush=True)
            if state.run < args.from_run:
                continue
            writer.write(command(header=header(stamp=time_type(sec=0, nanosec=0),
                                               frame_id="world"),
                                 cmd=MOVE, direction=vector3(x=args.vx, y=args.vy, z=0.0),
                                 frame=state.frame))
            answered += 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
