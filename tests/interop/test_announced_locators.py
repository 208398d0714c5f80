"""What the lock-step simulator announces to other DDS participants: the locators in its
SPDP participant announcements, captured on ``lo`` (AF_PACKET socket: needs root or
CAP_NET_RAW, skipped otherwise) and parsed from the RTPS bytes (OMG DDSI-RTPS 2.3 §9.4,
§9.6.2). With PUSHLEARN_DDS_INTEROP=1 every UDPv4 locator is 127.0.0.1; with the plain
lock-step profile (built-in transports) Fast DDS announces the host's other addresses as
well — those a peer limited to loopback cannot use."""

import os
import socket
import struct
import threading
import time

import pytest
from conftest import installed_executable

ETH_P_ALL = 0x0003
DATA = 0x15  # RTPS submessage id
SPDP_WRITER = bytes.fromhex("000100c2")  # entity id of the SPDP builtin participant writer
LOCATOR_PIDS = {0x0031: "default unicast", 0x0032: "metatraffic unicast",
                0x0033: "metatraffic multicast", 0x0048: "default multicast"}
LOCATOR_KIND_UDPV4 = 1
PID_SENTINEL = 0x0001
CAPTURE_TIMEOUT = 60.0  # s: node start-up and its first announcements on a loaded machine


def udp_payloads(frame: bytes):
    """The UDP payload of an Ethernet/IPv4/UDP frame captured on lo, else None."""
    if len(frame) < 42 or frame[12:14] != b"\x08\x00" or frame[23] != socket.IPPROTO_UDP:
        return None
    header = 14 + 4 * (frame[14] & 0x0F)
    return frame[header + 8:]


def spdp_locators(payload: bytes):
    """(kind, port, IPv4 address) of every locator in the SPDP DATA submessages of an RTPS
    message (little- or big-endian submessages; the payload's parameter list is PL_CDR)."""
    if payload[:4] != b"RTPS":
        return
    offset = 20
    while offset + 4 <= len(payload):
        sub_id, flags = payload[offset], payload[offset + 1]
        order = "<" if flags & 1 else ">"
        (length,) = struct.unpack_from(f"{order}H", payload, offset + 2)
        body = payload[offset + 4:offset + 4 + length]
        offset += 4 + length
        if sub_id != DATA or body[8:12] != SPDP_WRITER or flags & 0x02:  # no inline QoS
            continue
        to_inline = struct.unpack_from(f"{order}H", body, 2)[0]
        data = body[4 + to_inline:]
        param_order = "<" if data[1] in (0x01, 0x03) else ">"  # CDR_LE / PL_CDR_LE
        at = 4
        while at + 4 <= len(data):
            pid, size = struct.unpack_from(f"{param_order}HH", data, at)
            if pid == PID_SENTINEL:
                break
            if pid in LOCATOR_PIDS and size == 24:
                kind, port = struct.unpack_from(f"{param_order}iI", data, at + 4)
                yield kind, port, socket.inet_ntoa(data[at + 20:at + 28][4:8])
            at += 4 + size


class SpdpCapture:
    """Collects the locators with a port in ``ports`` (those of one domain) announced in
    SPDP messages seen on lo."""

    def __init__(self, ports: range):
        self.sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(ETH_P_ALL))
        self.sock.bind(("lo", 0))
        self.sock.settimeout(0.1)
        self.ports, self.locators = ports, set()
        self.stopped = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        while not self.stopped.is_set():
            try:
                payload = udp_payloads(self.sock.recv(65535))
            except TimeoutError:
                continue
            if payload is not None:  # participants of other domains announce other ports
                self.locators.update(locator for locator in spdp_locators(payload)
                                     if locator[1] in self.ports)

    def stop(self):
        self.stopped.set()
        self.thread.join()
        self.sock.close()


def non_loopback_addresses():
    """The host's IPv4 addresses outside 127.0.0.0/8."""
    from pushlearn_common.dds_profiles import ProfileError, interface_address
    addresses = set()
    for _, name in socket.if_nameindex():
        try:
            address = interface_address(name)
        except ProfileError:
            continue
        if not address.startswith("127."):
            addresses.add(address)
    return addresses


@pytest.mark.parametrize("interop", ["1", "0"])
def test_the_interop_profile_announces_loopback_only(start_process, ros_domain, interop):
    if os.geteuid() != 0:
        pytest.skip("capturing on lo needs root (AF_PACKET)")
    others = non_loopback_addresses()
    if interop == "0" and not others:
        pytest.skip("this host has no address outside loopback to be announced")
    env = {**os.environ, "PUSHLEARN_DDS_INTEROP": interop}
    env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    capture = SpdpCapture(range(7400 + 250 * ros_domain, 7650 + 250 * ros_domain))
    try:
        start_process([installed_executable("pushlearn_sim", "sim_node")], name="sim", env=env)
        deadline = time.monotonic() + CAPTURE_TIMEOUT
        while time.monotonic() < deadline and not any(
                kind == LOCATOR_KIND_UDPV4 for kind, _, _ in capture.locators):
            time.sleep(0.1)
        time.sleep(1.0)  # a few announcements more
    finally:
        capture.stop()
    udp = {address for kind, _, address in capture.locators if kind == LOCATOR_KIND_UDPV4
           and not address.startswith("239.")}  # multicast groups are no host address
    assert udp, capture.locators
    if interop == "1":
        assert udp == {"127.0.0.1"}, capture.locators
    else:
        assert others & udp, (others, capture.locators)
