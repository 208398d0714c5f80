"""The player ends quietly when Ctrl-C shuts the context down while it creates its
publishers (seen as an RCLError traceback 1.2-2 s after `ros2 bag play` started); other rcl
errors still propagate."""

import pytest
import rclpy
from pushlearn_bag.writer import BagWriter
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from pushlearn_bag import player


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / "bag"
    with BagWriter(path) as writer:
        writer.add_topic("/chatter", "std_msgs/msg/String", "")
        writer.write("/chatter", serialize_message(String(data="hi")), 1_700_000_000 * 10**9)
    return path


class ShutDownWhileCreatingPublishers(player.Player):
    """Shuts the context down (as rclpy's SIGINT handler does) right before the publishers
    are created."""

    def create_publisher(self, *args, **kwargs):
        rclpy.shutdown()
        return super().create_publisher(*args, **kwargs)


def test_ctrl_c_while_creating_publishers_is_a_clean_exit(ros_domain, bag, monkeypatch,
                                                          capsys):
    monkeypatch.setattr(player, "Player", ShutDownWhileCreatingPublishers)
    assert player.main(["player", str(bag)]) == 0
    assert "Traceback" not in capsys.readouterr().err


class FailsToCreatePublishers(player.Player):
    def create_publisher(self, *args, **kwargs):
        raise player._rclpy.RCLError("publisher creation failed")


def test_other_rcl_errors_still_propagate(ros_domain, bag, monkeypatch):
    monkeypatch.setattr(player, "Player", FailsToCreatePublishers)
    with pytest.raises(player._rclpy.RCLError, match="publisher creation failed"):
        player.main(["player", str(bag)])
