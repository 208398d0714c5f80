"""Fixtures of the node tests (a pytest plugin: test modules name it in ``pytest_plugins``):
the simulator and a model node as separate processes, and a GraphClient — an rclpy node in
the test process on the test's private ROS domain that records the graph's topics and calls
the model node's services and action."""

import json
import threading
import time

import pytest
import rclpy
from action_client import ThreadSafeActionClient
from conftest import installed_executable
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from std_srvs.srv import Trigger

from pushlearn_msgs.action import MoveToTarget
from pushlearn_msgs.msg import ActuatorCommand, WorldState
from pushlearn_msgs.srv import Snapshot, StartRun

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                 reliability=ReliabilityPolicy.RELIABLE)


class GraphClient:
    """Records world states, commands, predictions and status; calls the model's services."""

    def __init__(self):
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = Node("test_client", context=self.context)
        self.worlds, self.commands, self.predictions, self.status = [], [], [], []
        self.sent = []  # (frame, cmd, vx, vy) of the commands this client published itself
        self.node.create_subscription(WorldState, "world_state", self.worlds.append, QOS)
        self.node.create_subscription(ActuatorCommand, "actuator_command",
                                      self.commands.append, QOS)
        # the action's feedback topic itself: rclpy's ActionClient drops a goal's feedback
        # that it takes after the goal's result, so its callback may miss the last frames
        self.goal_feedback = []
        self.node.create_subscription(MoveToTarget.Impl.FeedbackMessage,
                                      "move_to_target/_action/feedback",
                                      self.goal_feedback.append, QOS)
        self.node.create_subscription(WorldState, "prediction", self.predictions.append, QOS)
        self.node.create_subscription(String, "model_status",
                                      lambda m: self.status.append(json.loads(m.data)), 10)
        self.clients = {
            "start_run": self.node.create_client(StartRun, "start_run"),
            "reset_model": self.node.create_client(Trigger, "reset_model"),
            "reset": self.node.create_client(Trigger, "reset"),
            "pause": self.node.create_client(Trigger, "pause"),
            "resume": self.node.create_client(Trigger, "resume"),
            "save_model": self.node.create_client(Snapshot, "save_model"),
            "load_model": self.node.create_client(Snapshot, "load_model"),
        }
        self.goals = ThreadSafeActionClient(self.node, MoveToTarget, "move_to_target")
        self.command_pub = self.node.create_publisher(ActuatorCommand, "actuator_command", QOS)
        self.world_pub = self.node.create_publisher(WorldState, "world_state", QOS)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def wait(self, predicate, timeout=20.0, what="condition"):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return
            time.sleep(0.02)
        raise AssertionError(f"timed out waiting for {what}")

    def result(self, future, timeout=20.0):
        self.wait(future.done, timeout, "a service or action answer")
        return future.result()

    def call(self, name, request, timeout=20.0):
        client = self.clients[name]
        assert client.wait_for_service(timeout_sec=timeout), f"service {name} missing"
        return self.result(client.call_async(request), timeout)

    def start_run(self, frames, mode=StartRun.Request.MODE_TRAIN, velocity=(0.0, 0.5)):
        """A scripted run from the newest world state the model node reports."""
        return self.call("start_run", run_request(self.fresh_status(), frames, mode, velocity))

    def settled_status(self):
        """A model_status that reports the same run and frame as this client's newest world
        state: in lock-step while nothing drives, the frame the simulator waits at. Under load
        this client takes messages late, status too: one status taken alone once named a
        frame that had passed, and a run from it waited for ever."""
        def agrees(status):
            newest = self.worlds[-1] if self.worlds else None
            return newest is not None and (status["run"], status["frame"]) == (newest.run,
                                                                             newest.frame)
        self.wait(lambda: agrees(self.fresh_status()), 30,
                  "a model_status at this client's newest world state")
        return self.status[-1]

    def wait_model_ready(self):
        """The model node has seen a world state, and so has this client (the simulator
        republishes the frame it waits for when a subscriber matches). This client's DDS
        match with the simulator is its own, apart from its match with the model node: a test
        that read ``world_frame()`` as soon as the model node had the stream could get None."""
        self.wait(lambda: self.status and self.status[-1]["frames"] > 0, 30,
                  "the model's first world state")
        self.wait(lambda: self.worlds, 30, "this client's first world state")

    def drive(self, frames, mode=StartRun.Request.MODE_TRAIN, velocity=(0.0, 0.5)):
        """A lock-step scripted run of ``frames`` frames from the frame the simulator waits
        at; returns the frame its first command answered, once the world state after its last
        command and that command have arrived. (Known from the request, not from the next
        command to arrive: under load this client was ~100 commands behind the node, and the
        next ones were an earlier goal's.)"""
        request = run_request(self.settled_status(), frames, mode, velocity)
        answer = self.call("start_run", request)
        assert answer.success, answer.message
        run, first = request.run, request.frame
        last = first + frames - 1
        self.wait(lambda: self.worlds and (self.worlds[-1].run, self.worlds[-1].frame)
                  >= (run, last + 1), what=f"frame {last + 1} of run {run}")
        self.wait(lambda: self.commands and self.commands[-1].frame == last,
                  what=f"the command for frame {last}")
        return first

    def command(self, frame, velocity=(0.0, 0.5), cmd=ActuatorCommand.MOVE):
        """Answer ``frame`` as another controller would."""
        msg = ActuatorCommand(cmd=cmd, frame=frame)
        msg.direction.x, msg.direction.y = velocity
        self.command_pub.publish(msg)
        self.sent.append((frame, cmd, *velocity))

    def destroy_command_publisher(self):
        """Destroy this client's actuator_command publisher (the model node is then the only
        controller), in the executor's thread: destroyed from the test's thread while the
        executor built its wait set, rclpy 7.1 raised InvalidHandle there (the publisher's
        event handler) and the executor thread died, so no message came any more."""
        task = self.executor.create_task(self.node.destroy_publisher, self.command_pub)
        self.wait(task.done, what="the command publisher destroyed")
        assert task.result()

    def fresh_status(self, timeout=10.0):
        count = len(self.status)
        self.wait(lambda: len(self.status) > count, timeout, "a model_status message")
        return self.status[-1]

    def world_frame(self):
        return self.worlds[-1].frame if self.worlds else None

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def run_request(status, frames, mode, velocity):
    """A StartRun request from the run and frame ``status`` reports."""
    request = StartRun.Request(mode=mode, cmd=ActuatorCommand.MOVE, frames=frames,
                               run=status["run"], frame=status["frame"])
    request.direction.x, request.direction.y = velocity
    return request


@pytest.fixture
def client(ros_domain):
    graph_client = GraphClient()
    yield graph_client
    graph_client.close()


@pytest.fixture
def sim(start_process):
    proc = start_process([installed_executable("pushlearn_sim", "sim_node")], name="sim")
    assert proc.wait_for_output("scenario", 30), proc.output()
    return proc


@pytest.fixture
def start_model(start_process):
    def _start(*params, name="model"):
        args = [installed_executable("pushlearn_models", "model_node"), "--ros-args"]
        for param in params:
            args += ["-p", param]
        proc = start_process(args, name=name)
        assert proc.wait_for_output("frame budget", 30), proc.output()
        return proc

    return _start
