"""`ros2` against the real pushlearn nodes: the simulator (`ros2 run pushlearn_sim
sim_node`, `topic echo`, `service call /reset`) and the bag tools (`ros2 bag record`, `info`,
`reindex`, `play`)."""

import sys
import time

import yaml
from pushlearn_bag.reader import read_messages
from pushlearn_cli.main import main
from ros2_helpers import run_ros2, start_probe

from pushlearn_msgs.msg import WorldState

ROS2 = [sys.executable, "-m", "pushlearn_cli"]


def _first_document(stdout):
    return yaml.safe_load(stdout.split("---\n")[0])


def test_simulator_world_state_echo_and_reset(ros_domain, start_process):
    sim = start_process(ROS2 + ["run", "pushlearn_sim", "sim_node", "--ros-args",
                                "-p", "mode:=realtime", "-p", "marker_rate:=1.0"], name="sim")
    assert sim.wait_for_output("scenario", timeout=60), sim.output()
    echo = run_ros2("topic", "echo", "--once", "/world_state", "--timeout", "30")
    assert echo.returncode == 0, echo.stderr
    world = _first_document(echo.stdout)
    assert list(world) == list(WorldState.get_fields_and_field_types())
    assert world["header"]["frame_id"] == "world"
    assert {"actuator", "blue"} <= {model["name"] for model in world["models"]}
    assert set(world["models"][0]) == {"name", "id", "is_static", "shape", "scale", "pose",
                                       "lin_vel", "ang_vel"}
    first_run = world["run"]

    reset = run_ros2("service", "call", "/reset", "std_srvs/srv/Trigger", "--timeout", "30")
    assert reset.returncode == 0, reset.stderr
    assert "std_srvs.srv.Trigger_Response(success=True, message='run " in reset.stdout
    run_after = run_ros2("topic", "echo", "--once", "/world_state", "--field", "run",
                         "--timeout", "30")
    assert int(run_after.stdout.split("\n")[0]) == first_run + 1


def test_bag_record_info_reindex_and_play(ros_domain, start_process, tmp_path):
    start_probe(start_process)
    bag_dir = tmp_path / "chatter_bag"
    recorder = start_process(ROS2 + ["bag", "record", "-o", str(bag_dir), "/probe/chatter"],
                             name="record")
    assert recorder.wait_for_output("Subscribed to topic '/probe/chatter'", timeout=60), \
        recorder.output()
    time.sleep(1.0)  # let a few 10 Hz messages arrive
    assert recorder.stop() == 0, recorder.output()
    stored = list(read_messages(bag_dir))
    assert stored and {m.message.data for m in stored} == {"hello: probe"}

    info = run_ros2("bag", "info", str(bag_dir))
    assert info.returncode == 0, info.stderr
    assert (f"Topic: /probe/chatter | Type: std_msgs/msg/String | Count: {len(stored)} | "
            "Serialization Format: cdr") in info.stdout
    assert f"Messages:          {len(stored)}\n" in info.stdout
    assert run_ros2("bag", "reindex", str(bag_dir)).returncode == 0
    assert len(list(read_messages(bag_dir))) == len(stored)

    echo = start_process(ROS2 + ["topic", "echo", "/replayed", "std_msgs/msg/String", "--once",
                                 "--timeout", "60"], name="echo")
    player = start_process(ROS2 + ["bag", "play", str(bag_dir), "--loop", "--remap",
                                   "/probe/chatter:=/replayed"], name="play")
    assert echo.wait_for_output("---", timeout=60), (echo.output(), player.output())
    assert echo.output().endswith("data: 'hello: probe'\n---\n")
    assert player.stop() == 0, player.output()



def test_bag_info_and_reindex_of_a_missing_bag_are_one_line_errors(tmp_path, capsys):
    for verb in ("info", "reindex"):
        assert main(["bag", verb, str(tmp_path / "no_bag")]) == 1
        stderr = capsys.readouterr().err
        assert stderr.startswith(f"ros2: error: cannot {'read' if verb == 'info' else verb} "
                                 "bag"), stderr
        assert stderr.count("\n") == 1
