"""pushlearn_common.dds_profiles: which Fast DDS profile a lock-step node loads, and how a
user's own FASTRTPS_DEFAULT_PROFILES_FILE is merged with it (never dropped, never rewritten)."""

import re
import socket
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from pushlearn_common.dds_profiles import ProfileError, profile_file

from pushlearn_common import dds_profiles

NS = {"dds": dds_profiles.FASTDDS_NAMESPACE}
SHIPPED = [dds_profiles.LOCKSTEP_PROFILE, dds_profiles.INTEROP_LOOPBACK_PROFILE,
           dds_profiles.INTEROP_LAN_PROFILE]


def lockstep_settings(root):
    """(participant properties, writer nackSupressionDuration, writer heartbeatPeriod) of the
    default profiles."""
    profiles = root.find("dds:profiles", NS)
    participant = next(p for p in profiles.iterfind("dds:participant", NS)
                       if p.get("is_default_profile") == "true")
    properties = {p.findtext("dds:name", namespaces=NS): p.findtext("dds:value", namespaces=NS)
                  for p in participant.iterfind(".//dds:property", NS)}
    writer = next(w for w in profiles.iterfind("dds:data_writer", NS)
                  if w.get("is_default_profile") == "true")
    return properties, *(_duration(writer.find(f"dds:times/dds:{name}", NS))
                         for name in ("nackSupressionDuration", "heartbeatPeriod"))


def _duration(element) -> tuple[str, str]:
    return element.findtext("dds:sec", namespaces=NS), element.findtext("dds:nanosec",
                                                                        namespaces=NS)


def whitelist(root):
    return [a.text for a in root.iterfind(".//dds:transport_descriptor/dds:interfaceWhiteList/"
                                          "dds:address", NS)]


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_profile_keeps_the_lockstep_settings(path):
    expected = lockstep_settings(ET.parse(dds_profiles.LOCKSTEP_PROFILE).getroot())
    assert expected == ({"fastdds.ignore_local_endpoints": "true"}, ("0", "3000000"),
                        ("0", "100000000"))
    assert lockstep_settings(ET.parse(path).getroot()) == expected


def test_the_loopback_profile_uses_udp_on_127_0_0_1_and_shared_memory_only():
    root = ET.parse(dds_profiles.INTEROP_LOOPBACK_PROFILE).getroot()
    assert whitelist(root) == ["127.0.0.1"]
    rtps = root.find("dds:profiles/dds:participant/dds:rtps", NS)
    assert rtps.findtext("dds:useBuiltinTransports", namespaces=NS) == "false"
    used = [t.text for t in rtps.iterfind("dds:userTransports/dds:transport_id", NS)]
    kinds = {d.findtext("dds:transport_id", namespaces=NS): d.findtext("dds:type", namespaces=NS)
             for d in root.iterfind(".//dds:transport_descriptor", NS)}
    assert sorted(kinds[t] for t in used) == ["SHM", "UDPv4"]


@pytest.fixture
def environ(monkeypatch, tmp_path):
    """An environment without pushlearn's variables; generated files go under tmp_path."""
    monkeypatch.setattr(dds_profiles.tempfile, "gettempdir", lambda: str(tmp_path))
    return {}


@pytest.mark.parametrize("value, expected", [
    ("", dds_profiles.LOCKSTEP_PROFILE), ("0", dds_profiles.LOCKSTEP_PROFILE),
    ("1", dds_profiles.INTEROP_LOOPBACK_PROFILE),
    ("loopback", dds_profiles.INTEROP_LOOPBACK_PROFILE)])
def test_the_switch_chooses_a_shipped_profile(environ, value, expected):
    environ[dds_profiles.INTEROP_VARIABLE] = value
    assert profile_file(environ) == (str(expected), None)


def test_a_lan_address_is_put_into_the_lan_template(environ, tmp_path):
    environ[dds_profiles.INTEROP_VARIABLE] = "192.0.2.7"
    path, note = profile_file(environ)
    assert note is None and Path(path).parent.parent == tmp_path
    root = ET.parse(path).getroot()
    assert whitelist(root) == ["127.0.0.1", "192.0.2.7"]
    assert lockstep_settings(root) == lockstep_settings(
        ET.parse(dds_profiles.LOCKSTEP_PROFILE).getroot())
    assert profile_file(environ)[0] == path  # named by content: the same file again


def test_an_interface_name_gives_its_ipv4_address():
    assert dds_profiles.interface_address("lo") == "127.0.0.1"
    assert dds_profiles.lan_address("lo") == "127.0.0.1"


def test_an_unknown_interface_is_refused_with_one_line(environ):
    environ[dds_profiles.INTEROP_VARIABLE] = "no-such-if0"
    with pytest.raises(ProfileError) as err:
        profile_file(environ)
    message = str(err.value)
    assert "\n" not in message and "no-such-if0" in message
    assert all(name in message for _, name in socket.if_nameindex())


USER_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>mine</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="my_participant" is_default_profile="true">
      <rtps>
        <name>my participant</name>
        <userTransports><transport_id>mine</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <propertiesPolicy><properties>
          <property><name>my.property</name><value>42</value></property>
        </properties></propertiesPolicy>
      </rtps>
    </participant>
    <data_writer profile_name="my_writer" is_default_profile="true">
      <times><initialHeartbeatDelay><sec>1</sec></initialHeartbeatDelay></times>
    </data_writer>
  </profiles>
</dds>
"""


def merged_root(environ, tmp_path, text, interop=""):
    user = tmp_path / "user.xml"
    user.write_text(text)
    environ[dds_profiles.PROFILES_VARIABLE] = str(user)
    environ[dds_profiles.INTEROP_VARIABLE] = interop
    path, note = profile_file(environ)
    assert user.read_text() == text  # never rewritten
    assert Path(path) != user and str(user) in note and str(path) in note
    return ET.parse(path).getroot(), note


def test_a_user_profile_gets_the_lockstep_settings_and_keeps_its_own(environ, tmp_path):
    root, note = merged_root(environ, tmp_path, USER_PROFILE)
    properties, nack, heartbeat = lockstep_settings(root)
    assert properties == {"my.property": "42", "fastdds.ignore_local_endpoints": "true"}
    assert nack == ("0", "3000000") and heartbeat == ("0", "100000000")
    profiles = root.find("dds:profiles", NS)
    assert len(profiles.findall("dds:participant", NS)) == 1  # merged, not added beside
    writer = profiles.find("dds:data_writer", NS)
    assert writer.findtext("dds:times/dds:initialHeartbeatDelay/dds:sec", namespaces=NS) == "1"
    assert profiles.findtext("dds:participant/dds:rtps/dds:name", namespaces=NS) == \
        "my participant"
    assert "kept" not in note


def test_where_both_set_a_value_the_users_is_kept_and_named(environ, tmp_path):
    text = USER_PROFILE.replace("<name>my.property</name><value>42</value>",
                                "<name>fastdds.ignore_local_endpoints</name><value>false</value>")
    root, note = merged_root(environ, tmp_path, text, interop="1")
    assert lockstep_settings(root)[0] == {"fastdds.ignore_local_endpoints": "false"}
    rtps = root.find("dds:profiles/dds:participant/dds:rtps", NS)
    # the user's transports stay as they were; pushlearn's descriptors are only added
    assert [t.text for t in rtps.iterfind("dds:userTransports/dds:transport_id", NS)] == ["mine"]
    assert "participant my_participant/rtps/propertiesPolicy/properties/property/value" in note
    assert "participant my_participant/rtps/userTransports" in note


def test_a_profile_without_defaults_gets_pushlearns_default_profiles(environ, tmp_path):
    text = ('<profiles><participant profile_name="other"><rtps><name>x</name></rtps>'
            '</participant></profiles>')  # the older root, no namespace
    root, _ = merged_root(environ, tmp_path, text, interop="1")
    assert root.tag == f"{{{dds_profiles.FASTDDS_NAMESPACE}}}dds"
    participants = root.findall("dds:profiles/dds:participant", NS)
    assert [p.get("profile_name") for p in participants] == [
        "other", "pushlearn_lockstep_participant"]
    assert whitelist(root) == ["127.0.0.1"]


def test_merging_a_merged_profile_changes_nothing(environ, tmp_path):
    root, first_note = merged_root(environ, tmp_path, USER_PROFILE, interop="1")
    again, note = profile_file({**environ, dds_profiles.PROFILES_VARIABLE:
                                profile_file(environ)[0]})
    assert ET.tostring(ET.parse(again).getroot()) == ET.tostring(root)
    # the same settings kept as the first time (the user's transports), nothing else
    assert note.split("; ", 1)[1] == first_note.split("; ", 1)[1]


@pytest.mark.parametrize("text, expected", [
    ("<dds><profiles>", "not well-formed XML"),
    ("<CycloneDDS/>", "not a Fast DDS profile file (root element <CycloneDDS>"),
])
def test_a_file_that_is_no_fastdds_profile_is_refused(environ, tmp_path, text, expected):
    user = tmp_path / "user.xml"
    user.write_text(text)
    environ[dds_profiles.PROFILES_VARIABLE] = str(user)
    with pytest.raises(ProfileError, match=re.escape(expected)) as err:
        profile_file(environ)
    assert "\n" not in str(err.value) and str(user) in str(err.value)


def test_a_missing_user_profile_is_refused(environ, tmp_path):
    environ[dds_profiles.PROFILES_VARIABLE] = str(tmp_path / "absent.xml")
    with pytest.raises(ProfileError, match="cannot read it"):
        profile_file(environ)


@pytest.mark.parametrize("discovery, expected", [
    ("", "SYSTEM_DEFAULT"), ("LOCALHOST", "SYSTEM_DEFAULT"), ("SUBNET", "SUBNET"),
    ("OFF", "OFF")])
def test_the_loopback_switch_leaves_discovery_to_the_profile(environ, discovery, expected):
    environ.update({dds_profiles.INTEROP_VARIABLE: "1",
                    dds_profiles.RANGE_VARIABLE: discovery})
    note = dds_profiles.configure(environ)
    assert environ[dds_profiles.PROFILES_VARIABLE] == str(dds_profiles.INTEROP_LOOPBACK_PROFILE)
    assert environ[dds_profiles.RANGE_VARIABLE] == expected
    assert (note is not None) == (expected != discovery)


def test_without_the_switch_discovery_is_untouched(environ):
    environ[dds_profiles.RANGE_VARIABLE] = "LOCALHOST"
    assert dds_profiles.configure(environ) is None
    assert environ == {dds_profiles.RANGE_VARIABLE: "LOCALHOST",
                       dds_profiles.PROFILES_VARIABLE: str(dds_profiles.LOCKSTEP_PROFILE)}


def test_a_lan_address_needs_subnet_discovery(environ):
    environ.update({dds_profiles.INTEROP_VARIABLE: "192.0.2.7",
                    dds_profiles.RANGE_VARIABLE: "LOCALHOST"})
    with pytest.raises(ProfileError, match="needs ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET, "
                                           "not LOCALHOST"):
        dds_profiles.configure(environ)
    assert dds_profiles.PROFILES_VARIABLE not in environ
    environ[dds_profiles.RANGE_VARIABLE] = "SUBNET"
    assert dds_profiles.configure(environ) is None
    assert whitelist(ET.parse(environ[dds_profiles.PROFILES_VARIABLE]).getroot()) == [
        "127.0.0.1", "192.0.2.7"]
