"""DDS Security is not available with the ROS 2 wheels' Fast DDS (issue 6, "Security and
isolation"); this test pins the observed behaviour so that a wheel with security is noticed.

A complete SROS2-layout keystore for one enclave (``/pushlearn``) is made with openssl: an
ECDSA P-256 CA used as identity and permissions CA, the enclave's key and certificate, and
governance / permissions documents signed as S/MIME. With ``ROS_SECURITY_ENABLE=true`` and
``ROS_SECURITY_STRATEGY=Enforce`` rcl finds the enclave directory and rmw_fastrtps_cpp then
refuses to create the node: "This Fast DDS version doesn't have the security libraries".
The library's strings agree: the builtin plugins' names (PKI-DH, AES-GCM-GMAC,
Access-Permissions) are absent."""

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ENCLAVE = "/pushlearn"
NO_SECURITY = "This Fast DDS version doesn't have the security libraries"

GOVERNANCE = """<?xml version="1.0" encoding="UTF-8"?>
<dds><domain_access_rules><domain_rule>
  <domains><id_range><min>0</min><max>232</max></id_range></domains>
  <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
  <enable_join_access_control>true</enable_join_access_control>
  <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
  <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
  <rtps_protection_kind>SIGN</rtps_protection_kind>
  <topic_access_rules><topic_rule><topic_expression>*</topic_expression>
    <enable_discovery_protection>true</enable_discovery_protection>
    <enable_liveliness_protection>true</enable_liveliness_protection>
    <enable_read_access_control>true</enable_read_access_control>
    <enable_write_access_control>true</enable_write_access_control>
    <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
    <data_protection_kind>ENCRYPT</data_protection_kind>
  </topic_rule></topic_access_rules>
</domain_rule></domain_access_rules></dds>
"""

PERMISSIONS = """<?xml version="1.0" encoding="UTF-8"?>
<dds><permissions><grant name="/pushlearn">
  <subject_name>CN=/pushlearn</subject_name>
  <validity><not_before>2020-01-01T00:00:00</not_before>
    <not_after>2035-01-01T00:00:00</not_after></validity>
  <allow_rule><domains><id_range><min>0</min><max>232</max></id_range></domains>
    <publish><topics><topic>*</topic></topics></publish>
    <subscribe><topics><topic>*</topic></topics></subscribe>
  </allow_rule>
  <default>DENY</default>
</grant></permissions></dds>
"""

PROBE = textwrap.dedent("""
    import sys, rclpy
    rclpy.init(args=["probe", "--ros-args", "--enclave", sys.argv[1]])
    try:
        rclpy.create_node("security_probe")
    except Exception as err:
        print("NODE FAILED:", err)
        sys.exit(3)
    print("NODE CREATED")
    rclpy.shutdown()
""")


def openssl(*args, cwd):
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True)


def make_keystore(root: Path) -> Path:
    """An SROS2-layout keystore with the enclave ENCLAVE (see the module docstring)."""
    enclave = root / "enclaves" / ENCLAVE.strip("/")
    for directory in ("public", "private", enclave):
        (root / directory).mkdir(parents=True, exist_ok=True)
    openssl("ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out",
            "private/ca.key.pem", cwd=root)
    openssl("req", "-new", "-x509", "-key", "private/ca.key.pem", "-out",
            "public/ca.cert.pem", "-days", "30", "-subj", "/CN=pushlearn_ca", cwd=root)
    (root / "enclaves" / "governance.xml").write_text(GOVERNANCE)
    openssl("smime", "-sign", "-text", "-in", "enclaves/governance.xml", "-out",
            "enclaves/governance.p7s", "-signer", "public/ca.cert.pem", "-inkey",
            "private/ca.key.pem", cwd=root)
    openssl("ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", "key.pem",
            cwd=enclave)
    openssl("req", "-new", "-key", "key.pem", "-out", "request.csr", "-subj",
            "/CN=\\/pushlearn", cwd=enclave)
    openssl("x509", "-req", "-in", "request.csr", "-CA", "../../public/ca.cert.pem", "-CAkey",
            "../../private/ca.key.pem", "-CAcreateserial", "-out", "cert.pem", "-days", "30",
            cwd=enclave)
    (enclave / "permissions.xml").write_text(PERMISSIONS)
    openssl("smime", "-sign", "-text", "-in", "permissions.xml", "-out", "permissions.p7s",
            "-signer", "../../public/ca.cert.pem", "-inkey", "../../private/ca.key.pem",
            cwd=enclave)
    for name in ("identity_ca.cert.pem", "permissions_ca.cert.pem"):
        shutil.copy(root / "public" / "ca.cert.pem", enclave / name)
    shutil.copy(root / "enclaves" / "governance.p7s", enclave / "governance.p7s")
    return root


def run_probe(env):
    return subprocess.run([sys.executable, "-c", PROBE, ENCLAVE], env=env,
                          capture_output=True, text=True, timeout=60)


@pytest.fixture
def keystore(tmp_path):
    if shutil.which("openssl") is None:
        pytest.skip("openssl is needed to make a keystore")
    return make_keystore(tmp_path / "keystore")


def test_enforced_security_is_refused_by_the_wheels_fast_dds(ros_domain, keystore):
    enclave = keystore / "enclaves" / "pushlearn"
    assert {p.name for p in enclave.iterdir()} >= {
        "cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem",
        "governance.p7s", "permissions.p7s"}
    env = dict(os.environ, ROS_SECURITY_KEYSTORE=str(keystore), ROS_SECURITY_ENABLE="true",
               ROS_SECURITY_STRATEGY="Enforce", RMW_IMPLEMENTATION="rmw_fastrtps_cpp")
    probe = run_probe(env)
    output = probe.stdout + probe.stderr
    assert f"Found security directory: {enclave}" in output, output
    assert probe.returncode == 3 and NO_SECURITY in output, output


def test_without_security_the_same_probe_creates_its_node(ros_domain, keystore):
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_SECURITY")}
    probe = run_probe(env)
    assert probe.returncode == 0 and "NODE CREATED" in probe.stdout, probe.stderr


def test_fast_dds_library_has_no_builtin_security_plugins():
    libraries = sorted(Path(sys.prefix, "lib").glob("libfastrtps.so.*"))
    if not libraries:
        pytest.skip("no libfastrtps in this environment")
    data = libraries[-1].read_bytes()
    assert b"Received PID_IDENTITY_TOKEN but security is disabled" in data
    for plugin in (b"PKI-DH", b"AES-GCM-GMAC", b"Access-Permissions"):
        assert plugin not in data, plugin
