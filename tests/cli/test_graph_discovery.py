"""Graph queries are complete without a daemon: against a 4-node graph (simulator, model,
recorder, probe, each in its own process) repeated `node list`, `topic list`,
`service list`, `topic info /world_state` and `action list` give the same full answer every
time, since each waits until discovery has settled."""

import sys

from conftest import installed_executable
from ros2_helpers import run_ros2, start_probe

ROS2 = [sys.executable, "-m", "pushlearn_cli"]
RUNS = 5  # per query; 20 of 20 were measured by hand (src/pushlearn_cli/README.md)
GRAPH_NODES = ["/model", "/probe", "/rosbag2_recorder", "/sim"]


def start_graph(start_process, bag_dir):
    sim = start_process([installed_executable("pushlearn_sim", "sim_node")], name="sim")
    assert sim.wait_for_output("scenario", 60), sim.output()
    model = start_process([installed_executable("pushlearn_models", "model_node")],
                          name="model")
    assert model.wait_for_output("frame budget", 60), model.output()
    recorder = start_process(ROS2 + ["bag", "record", "-a", "-o", str(bag_dir)],
                             name="record")
    assert recorder.wait_for_output("Subscribed to topic", 60), recorder.output()
    start_probe(start_process)


def test_graph_queries_give_the_full_answer_every_time(ros_domain, start_process, tmp_path):
    start_graph(start_process, tmp_path / "bag")
    queries = {"node list": ("node", "list"), "topic list": ("topic", "list", "-t"),
               "service list": ("service", "list", "--no-daemon"),
               "topic info": ("topic", "info", "/world_state", "--spin-time", "20"),
               "action list": ("action", "list", "-t")}
    answers = {name: [] for name in queries}
    for _ in range(RUNS):
        for name, argv in queries.items():
            result = run_ros2(*argv, timeout=60)
            assert result.returncode == 0 and result.stderr == "", (name, result)
            answers[name].append(result.stdout)
    for name, outputs in answers.items():
        assert len(set(outputs)) == 1, (name, outputs)  # never partial: all runs agree
    assert answers["node list"][0].splitlines() == GRAPH_NODES
    topics = answers["topic list"][0]
    for line in ("/world_state [pushlearn_msgs/msg/WorldState]",
                 "/actuator_command [pushlearn_msgs/msg/ActuatorCommand]",
                 "/probe/chatter [std_msgs/msg/String]"):
        assert line in topics.splitlines(), topics
    services = answers["service list"][0].splitlines()
    assert {"/reset", "/start_run", "/probe/trigger", "/model/list_parameters",
            "/sim/get_parameters"} <= set(services), services
    info = answers["topic info"][0].splitlines()
    assert info[:2] == ["Type: pushlearn_msgs/msg/WorldState", "Publisher count: 1"], info
    assert int(info[2].removeprefix("Subscription count: ")) >= 2, info  # model, recorder
    assert answers["action list"][0] == ("/move_to_target [pushlearn_msgs/action/MoveToTarget]\n"
                                         "/probe/move [pushlearn_msgs/action/MoveToTarget]\n")
