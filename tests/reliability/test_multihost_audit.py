"""Unit tests of what multihost.sh's verdict rests on: the RTPS packet parser and domain test
of scripts/lib/rtps_count.py, the frame and fault figures of scripts/lib/multihost_audit.py."""

import json
import socket
import struct
import sys
from collections import Counter

import pytest
from conftest import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "scripts" / "lib"))
import multihost_audit  # noqa: E402
import rtps_count  # noqa: E402

PREFIX = bytes(range(12))


def _datagram(payload, source=7411, destination=44911, fragment_offset=0, protocol=17):
    udp = struct.pack("!HHHH", source, destination, 8 + len(payload), 0) + payload
    ip = struct.pack("!BBHHHBBH4s4s", 0x45, 0, 20 + len(udp), 0, fragment_offset, 64,
                     protocol, 0, socket.inet_aton("198.18.0.1"), socket.inet_aton("198.18.0.2"))
    return ip + udp


def test_an_rtps_datagram_gives_its_ports_and_sender():
    ports, sender = rtps_count.rtps_packet(_datagram(b"RTPS\x02\x03\x01\x0f" + PREFIX + b"xx"))
    assert ports == (7411, 44911)
    assert sender == PREFIX.hex()


@pytest.mark.parametrize("datagram", [
    _datagram(b"RTPX\x02\x03\x01\x0f" + PREFIX),          # no RTPS magic
    _datagram(b"RTPS\x02\x03"),                            # header cut short
    _datagram(b"RTPS\x02\x03\x01\x0f" + PREFIX, protocol=6),  # TCP
    _datagram(b"RTPS\x02\x03\x01\x0f" + PREFIX, fragment_offset=185),  # a later fragment
    b"\x60" + bytes(60),                                    # IPv6
    b"",
])
def test_anything_else_is_no_rtps_packet(datagram):
    assert rtps_count.rtps_packet(datagram) is None


def test_domain_port_ranges():
    assert rtps_count.in_domain((7400, 1), 0) and rtps_count.in_domain((1, 7649), 0)
    assert not rtps_count.in_domain((7650, 7399), 0)
    assert rtps_count.in_domain((50, 7400 + 250 * 150), 150)
    assert not rtps_count.in_domain((7400 + 250 * 151, 50), 150)


def test_frame_gaps_count_missing_and_repeated_frames_per_run():
    assert multihost_audit.frame_gaps({1: [0, 1, 2], 2: [0, 0, 1]}) == (0, 1)
    assert multihost_audit.frame_gaps({1: [0, 2, 5], 2: [1]}) == (3 + 1, 0)


def test_prediction_figures_count_answered_frames_without_a_prediction():
    answered = {(1, 1), (1, 2), (1, 3), (2, 1)}
    predicted = Counter({(1, 1): 1, (1, 2): 2, (2, 1): 1, (0, 1): 1})
    assert multihost_audit.prediction_figures(answered, predicted) == \
        {"count": 5, "missing": 1, "other": 1, "repeated": 1}


def test_lockstep_figures_rate_and_longest_gap():
    times = [0.0, 5.0, 5.5, 5.6, 7.6, 8.0]  # run 0 at 0.0 s, runs 1.. from 5.0 s
    figures = multihost_audit.lockstep_figures(times, times[1:])
    assert figures["frames_per_s"] == pytest.approx(5 / 8.0, abs=0.05)
    assert figures["longest_pause_in_runs_s"] == pytest.approx(2.0)  # not run 0's 5 s
    assert multihost_audit.lockstep_figures(times, [1.0])["longest_pause_in_runs_s"] is None


def test_fault_figures_time_the_pause_around_the_fault():
    arrivals = [0.0, 0.1, 0.2, 3.5, 3.6, 10.0]  # a pause from 0.2 to 3.5 s
    figures = multihost_audit.fault_figures(arrivals, start=1.0, end=3.0)
    assert figures["world_states_during"] == 0
    assert figures["longest_pause_s"] == pytest.approx(3.3)
    assert figures["resumed_after_end_s"] == pytest.approx(0.5)
    assert multihost_audit.fault_figures(arrivals, 5.0, 6.0)["longest_pause_s"] == \
        pytest.approx(6.4)  # the gap 3.6 -> 10.0 overlaps it
    assert multihost_audit.fault_figures(arrivals, 11.0, 12.0)["resumed_after_end_s"] is None


def test_rtps_figures_count_only_the_graph_senders_in_the_root_namespace(tmp_path):
    graph, other = "aa" * 12, "bb" * 12
    root = {"domain": 7, "frames_seen": 9, "control": 2,
            "interfaces": {"lo": {"domain": 5, "other_domains": 1}},
            "senders": {graph: {"lo": 2}, other: {"lo": 4}}}
    switch = {"domain": 7, "frames_seen": 99, "control": 2,
              "interfaces": {"br0": {"domain": 80, "other_domains": 0}},
              "senders": {graph: {"br0": 80}}}
    (tmp_path / "root.json").write_text(json.dumps(root))
    (tmp_path / "switch.json").write_text(json.dumps(switch))
    figures = multihost_audit.rtps_figures(tmp_path / "root.json", tmp_path / "switch.json")
    assert figures["root_packets"] == 2 and figures["root_by_interface"] == {"lo": 2}
    assert figures["root_same_domain_other_senders"] == 3
    assert figures["switch_packets"] == 80 and figures["graph_participants"] == 1
    assert figures["controls_seen"] == {"root": 2, "switch": 2}
