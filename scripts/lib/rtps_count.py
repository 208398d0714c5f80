"""Count RTPS packets on every interface of this network namespace until SIGTERM/SIGINT.

    python rtps_count.py --domain D --out FILE [--parent PID]

One AF_PACKET socket (root or CAP_NET_RAW; no capture tool needed) sees every frame of every
interface of the namespace it runs in, both directions. A UDP/IPv4 datagram whose payload
starts with the RTPS magic counts for domain D when one of its ports is in D's port range
(7400 + 250 D ... + 249, the RTPS well-known ports), else as another domain's; every RTPS
packet is also counted by the GUID prefix of the participant that sent it (RTPS header), so
that packets can be told apart by sender. FILE gets {"domain": D, "interfaces": {name:
{"domain": n, "other_domains": n}}, "senders": {guid_prefix_hex: {name: n}}, "frames_seen": n}.
Prints "capturing on all interfaces" once the socket is open. With --parent it also stops
when process PID is gone (a script killed with SIGKILL cannot stop it).

The control: once capturing, it sends one RTPS-headed datagram with its own GUID prefix
(CONTROL_SENDER) to a port of domain D on this namespace's loopback, where nothing listens;
FILE's "control" counts the times the capture saw it (loopback shows a packet going out and
coming in), so a capture that sees nothing says so instead of reporting 0 packets. It is
counted nowhere else.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import struct
import sys
from collections import defaultdict

ETH_P_ALL = 0x0003
ETH_P_IP = 0x0800
PORT_BASE, DOMAIN_GAIN = 7400, 250  # RTPS v2.2 §9.6.1.1 well-known ports
CONTROL_SENDER = b"pushlearnctl"  # 12 bytes: a GUID prefix no DDS participant has


def rtps_packet(datagram: bytes) -> tuple[tuple[int, int], str] | None:
    """((source, destination) UDP ports, sender's GUID prefix in hex) of an IPv4 datagram
    carrying RTPS, else None. Only a datagram's first fragment has the UDP header; later
    fragments are not counted."""
    if len(datagram) < 20 or datagram[0] >> 4 != 4 or datagram[9] != socket.IPPROTO_UDP:
        return None
    header = (datagram[0] & 0x0F) * 4
    if struct.unpack_from("!H", datagram, 6)[0] & 0x1FFF:  # a later fragment
        return None
    rtps = datagram[header + 8:header + 28]  # magic, version, vendor, GUID prefix
    if len(rtps) < 20 or rtps[:4] != b"RTPS":
        return None
    return struct.unpack_from("!HH", datagram, header), rtps[8:20].hex()


def in_domain(ports: tuple[int, int], domain: int) -> bool:
    low = PORT_BASE + DOMAIN_GAIN * domain
    return any(low <= port < low + DOMAIN_GAIN for port in ports)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--parent", type=int)
    args = parser.parse_args(argv)
    try:
        sock = socket.socket(socket.AF_PACKET, socket.SOCK_DGRAM, socket.ntohs(ETH_P_ALL))
    except PermissionError:
        print("rtps_count: capturing packets needs root or CAP_NET_RAW", file=sys.stderr)
        return 1
    sock.settimeout(0.2)
    stop = []
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, lambda *_: stop.append(True))
    counts = defaultdict(lambda: {"domain": 0, "other_domains": 0})
    senders = defaultdict(lambda: defaultdict(int))
    frames_seen = control = 0
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sender:
        sender.sendto(b"RTPS\x02\x03\x00\x00" + CONTROL_SENDER,
                      ("127.0.0.1", PORT_BASE + DOMAIN_GAIN * args.domain + DOMAIN_GAIN - 1))
    print("capturing on all interfaces", flush=True)
    while not stop and (args.parent is None or os.path.exists(f"/proc/{args.parent}")):
        try:
            datagram, address = sock.recvfrom(65535)
        except (TimeoutError, InterruptedError):
            continue
        frames_seen += 1
        packet = rtps_packet(datagram) if address[1] == ETH_P_IP else None
        if packet is not None:
            ports, sender = packet
            if sender == CONTROL_SENDER.hex():
                control += 1
                continue
            counts[address[0]]["domain" if in_domain(ports, args.domain)
                               else "other_domains"] += 1
            senders[sender][address[0]] += 1
    sock.close()
    with open(args.out, "w") as out:
        json.dump({"domain": args.domain, "interfaces": dict(counts), "senders": senders,
                   "frames_seen": frames_seen, "control": control}, out, indent=1, sort_keys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
