"""Helpers of the `ros2` command tests: running `ros2 ...` as a subprocess, a throw-away
ament prefix holding a package with one executable, and the probe node."""

import subprocess
import sys
import textwrap
import time
from pathlib import Path

PROBE_NODE = Path(__file__).with_name("probe_node.py")

PARAM_NODE = '''\
#!{python}
"""Prints its node name, the resolved name of its topic 'out', parameter 'gain' and its own
(non-ROS) arguments, then exits."""
import sys

import rclpy
from rclpy.utilities import remove_ros_args
from std_msgs.msg import String

rclpy.init(args=sys.argv)
node = rclpy.create_node("param_node")
gain = node.declare_parameter("gain", 1.0).value
publisher = node.create_publisher(String, "out", 1)
print(node.get_fully_qualified_name(), publisher.topic_name, f"gain={{gain}}",
      remove_ros_args(sys.argv)[1:], flush=True)
node.destroy_node()
rclpy.try_shutdown()
'''


def run_ros2(*argv, timeout=30, env=None):
    """`ros2 ARGV...` (this checkout's pushlearn_cli) run to completion."""
    return subprocess.run([sys.executable, "-m", "pushlearn_cli", *argv], capture_output=True,
                          text=True, timeout=timeout, env=env)


def ros2_until(predicate, *argv, attempts=5):
    """Run `ros2 ARGV...` until predicate(result) holds (daemon-less discovery of a node that
    has just started may miss it once on a loaded machine); returns the last result."""
    for _ in range(attempts):
        result = run_ros2(*argv)
        if predicate(result):
            return result
        time.sleep(0.2)
    return result


def make_fake_prefix(root):
    """An install prefix under `root` with package 'cli_probe' and its executable
    'param_node' (and a non-executable file next to it); returns the prefix."""
    prefix = root / "prefix"
    index = prefix / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True)
    (index / "cli_probe").write_text("")
    executable = prefix / "lib" / "cli_probe" / "param_node"
    executable.parent.mkdir(parents=True)
    executable.write_text(textwrap.dedent(PARAM_NODE.format(python=sys.executable)))
    executable.chmod(0o755)
    (executable.parent / "README").write_text("not executable")
    return prefix


def start_probe(start_process):
    """tests/cli/probe_node.py started with the conftest start_process factory, ready."""
    process = start_process([sys.executable, str(PROBE_NODE)], name="probe")
    assert process.wait_for_output("probe ready", timeout=30), process.output()
    return process
