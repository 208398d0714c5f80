"""The Fast DDS profile file a lock-step node loads (pure Python: xml, socket; no rclpy).

Three profiles ship beside this module, each with the lock-step settings
(``lockstep_fastdds.xml`` says what they save and why they change no message):

- ``lockstep_fastdds.xml``: the built-in transports (the default);
- ``interop_loopback_fastdds.xml`` (``PUSHLEARN_DDS_INTEROP=1``): UDPv4 on 127.0.0.1 only,
  plus shared memory, for DDS implementations other than Fast DDS on this host. In
  ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` rmw_fastrtps (Jazzy) adds its own
  shared-memory and UDPv4 transports (every interface) to a profile's, so the node then runs
  with ``SYSTEM_DEFAULT`` and the profile discovers as LOCALHOST does (initial peer
  127.0.0.1, no multicast);
- ``interop_lan_fastdds.xml`` (``PUSHLEARN_DDS_INTEROP=<interface or IPv4 address>``, with
  ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``, which leaves the transports to the profile): UDPv4
  on 127.0.0.1 and that one LAN address, plus shared memory (a template: the address is put
  in, the result written to a private directory).

A user's own profile file given through ``FASTRTPS_DEFAULT_PROFILES_FILE`` is **merged**,
never dropped and never rewritten: the node loads a new file holding the user's profiles with
every pushlearn setting the user's file does not set added (its default participant and data
writer profiles get the lock-step settings, its transport descriptors stay; the user's value
wins where both set one, and the note says which). A file that is no Fast DDS profile XML is
refused with a one-line ``ProfileError``.
"""

from __future__ import annotations

import copy
import fcntl
import hashlib
import ipaddress
import os
import socket
import struct
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from .files import write_atomically

PROFILES_VARIABLE = "FASTRTPS_DEFAULT_PROFILES_FILE"
INTEROP_VARIABLE = "PUSHLEARN_DDS_INTEROP"
RANGE_VARIABLE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
HERE = Path(__file__).resolve().parent
LOCKSTEP_PROFILE = HERE / "lockstep_fastdds.xml"
INTEROP_LOOPBACK_PROFILE = HERE / "interop_loopback_fastdds.xml"
INTEROP_LAN_PROFILE = HERE / "interop_lan_fastdds.xml"
LAN_PLACEHOLDER = "PUSHLEARN_LAN_ADDRESS"
INTEROP_OFF = frozenset({"", "0", "false", "no", "off"})
INTEROP_LOOPBACK = frozenset({"1", "true", "yes", "on", "loopback", "lo"})
FASTDDS_NAMESPACE = "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"
# Elements of which several may stand side by side, and the child that names each.
NAMED_BY = {"property": "name", "transport_descriptor": "transport_id"}
SIOCGIFADDR = 0x8915  # Linux ioctl: the IPv4 address of an interface


class ProfileError(ValueError):
    """A profile setting that cannot be used; the message is one line."""


def interface_address(name: str) -> str:
    """The IPv4 address of network interface ``name``; ProfileError when it has none."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        try:
            packed = fcntl.ioctl(sock.fileno(), SIOCGIFADDR,
                                 struct.pack("256s", name.encode()[:15]))
        except OSError as err:
            raise ProfileError(f"{INTEROP_VARIABLE}={name}: interface {name} has no IPv4 "
                               f"address ({err.strerror})") from None
    return socket.inet_ntoa(packed[20:24])


def lan_address(value: str) -> str:
    """The IPv4 address ``PUSHLEARN_DDS_INTEROP=value`` names: an address, or an interface."""
    try:
        return str(ipaddress.IPv4Address(value))
    except ValueError:
        pass
    interfaces = sorted(name for _, name in socket.if_nameindex())
    if value not in interfaces:
        raise ProfileError(f"{INTEROP_VARIABLE}={value}: neither 1/0 nor an IPv4 address nor "
                           f"an interface of this host ({', '.join(interfaces)})")
    return interface_address(value)


def own_profile(interop: str) -> tuple[str, Path | None]:
    """pushlearn's profile text for ``PUSHLEARN_DDS_INTEROP=interop`` and the shipped file
    holding exactly that text (None for the LAN template, whose address is filled in)."""
    choice = interop.strip()
    if choice.lower() in INTEROP_OFF:
        return LOCKSTEP_PROFILE.read_text(), LOCKSTEP_PROFILE
    if choice.lower() in INTEROP_LOOPBACK:
        return INTEROP_LOOPBACK_PROFILE.read_text(), INTEROP_LOOPBACK_PROFILE
    return INTEROP_LAN_PROFILE.read_text().replace(LAN_PLACEHOLDER, lan_address(choice)), None


def _strip_namespaces(root: ET.Element) -> str | None:
    """Drop the namespace from every tag (Fast DDS matches plain tag names); the root's
    namespace, if it had one."""
    namespace = root.tag[1:].split("}", 1)[0] if root.tag.startswith("{") else None
    for element in root.iter():
        if isinstance(element.tag, str) and element.tag.startswith("{"):
            element.tag = element.tag.split("}", 1)[1]
    return namespace


def _parse(text: str, source: str) -> ET.Element:
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise ProfileError(f"{source} is not well-formed XML ({err})") from None
    _strip_namespaces(root)
    if root.tag not in ("dds", "profiles"):
        raise ProfileError(f"{source} is not a Fast DDS profile file (root element "
                           f"<{root.tag}>, expected <dds> or <profiles>)")
    return root


def _profiles_of(root: ET.Element) -> ET.Element:
    if root.tag == "profiles":
        return root
    profiles = root.find("profiles")
    return profiles if profiles is not None else ET.SubElement(root, "profiles")


def _is_leaf(element: ET.Element) -> bool:
    return len(element) == 0


def _key(element: ET.Element):
    """What identifies an element among its siblings: the default profile of its kind, a
    profile's name, a property's name, a transport descriptor's id, else its tag."""
    if "profile_name" in element.attrib:
        default = element.get("is_default_profile", "false").strip().lower() == "true"
        return element.tag, "default" if default else element.get("profile_name")
    if element.tag in NAMED_BY:
        return element.tag, (element.findtext(NAMED_BY[element.tag]) or "").strip()
    return element.tag, None


def _is_list(element: ET.Element) -> bool:
    """A list of values (userTransports, interfaceWhiteList, locator lists): kept whole."""
    return (len(element) > 0 and all(_is_leaf(child) for child in element)
            and len({child.tag for child in element}) == 1)


def _text(element: ET.Element) -> str:
    return ET.tostring(element, encoding="unicode").strip() if len(element) else \
        (element.text or "").strip()


def merge_into(theirs: ET.Element, ours: ET.Element, path: str, kept: list[str]):
    """Add to ``theirs`` every setting of ``ours`` it lacks; where both set one, theirs stays
    and its path is appended to ``kept`` (when the values differ)."""
    for own in ours:
        if not isinstance(own.tag, str):
            continue  # a comment
        key = _key(own)
        match = next((child for child in theirs if isinstance(child.tag, str)
                      and _key(child) == key), None)
        where = f"{path}/{own.tag}" if path else own.tag
        if match is None:
            theirs.append(copy.deepcopy(own))
        elif _is_leaf(own) or _is_list(own):
            if _text(match) != _text(own):
                kept.append(where)
        else:
            if "profile_name" in own.attrib:
                where = f"{own.tag} {match.get('profile_name')}"
            merge_into(match, own, where, kept)


def merged_profile(user_text: str, own_text: str, source: str) -> tuple[str, list[str]]:
    """The user's profile XML with pushlearn's settings added, and the paths of the
    settings where the user's value was kept."""
    user_root = _parse(user_text, source)
    own_root = _parse(own_text, "pushlearn's profile")
    kept: list[str] = []
    merge_into(_profiles_of(user_root), _profiles_of(own_root), "", kept)
    if user_root.tag == "profiles":  # the older root: wrap, as today's files are
        wrapped = ET.Element("dds")
        wrapped.append(user_root)
        user_root = wrapped
    user_root.set("xmlns", FASTDDS_NAMESPACE)
    text = '<?xml version="1.0" encoding="UTF-8" ?>\n' + ET.tostring(user_root,
                                                                     encoding="unicode")
    return text + "\n", kept


def generated_directory() -> Path:
    """Where generated profiles go: private to this user, shared by their processes."""
    directory = Path(tempfile.gettempdir()) / f"pushlearn-fastdds-{os.getuid()}"
    directory.mkdir(mode=0o700, exist_ok=True)
    return directory


def write_generated(text: str) -> Path:
    """A generated profile, named by its content (processes writing the same one agree)."""
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = generated_directory() / f"fastdds-{digest}.xml"
    if not path.is_file() or path.read_text() != text:
        write_atomically(path, text.encode())
    return path


def profile_file(environ) -> tuple[str, str | None]:
    """The profile file to load given ``environ`` (PUSHLEARN_DDS_INTEROP,
    FASTRTPS_DEFAULT_PROFILES_FILE) and a note for the log (None when there is nothing to
    say). ProfileError when a setting cannot be used."""
    own_text, shipped = own_profile(environ.get(INTEROP_VARIABLE, ""))
    user = environ.get(PROFILES_VARIABLE, "").strip()
    shipped_files = {str(p) for p in (LOCKSTEP_PROFILE, INTEROP_LOOPBACK_PROFILE)}
    if not user or user in shipped_files:
        path = shipped if shipped is not None else write_generated(own_text)
        return str(path), None
    try:
        user_text = Path(user).read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise ProfileError(f"{PROFILES_VARIABLE}={user}: cannot read it "
                           f"({getattr(err, 'strerror', None) or err})") from None
    text, kept = merged_profile(user_text, own_text, f"{PROFILES_VARIABLE}={user}")
    path = write_generated(text)
    note = f"Fast DDS profile {user} merged with pushlearn's lock-step settings into {path}"
    if kept:
        note += f"; the user's value kept for {', '.join(kept)}"
    return str(path), note


def configure(environ) -> str | None:
    """Set in ``environ`` (os.environ before rclpy.init) the profile file ``profile_file``
    chooses and, for PUSHLEARN_DDS_INTEROP=1 in LOCALHOST mode, the discovery range
    SYSTEM_DEFAULT. Returns the note for the log, or None. ProfileError for a LAN address
    outside SUBNET mode (discovery would not leave this host)."""
    path, note = profile_file(environ)
    notes = [note] if note else []
    interop = environ.get(INTEROP_VARIABLE, "").strip().lower()
    discovery = environ.get(RANGE_VARIABLE, "").strip().upper()
    if interop in INTEROP_LOOPBACK and discovery in ("", "LOCALHOST"):
        environ[RANGE_VARIABLE] = "SYSTEM_DEFAULT"
        notes.append(f"{INTEROP_VARIABLE}={interop}: UDPv4 on 127.0.0.1 only, discovery as "
                     f"LOCALHOST by the profile ({RANGE_VARIABLE}=SYSTEM_DEFAULT)")
    elif interop not in INTEROP_OFF | INTEROP_LOOPBACK and discovery != "SUBNET":
        raise ProfileError(f"{INTEROP_VARIABLE}={environ[INTEROP_VARIABLE].strip()} needs "
                           f"{RANGE_VARIABLE}=SUBNET, not {discovery or 'unset'}")
    environ[PROFILES_VARIABLE] = path
    return "; ".join(notes) or None
