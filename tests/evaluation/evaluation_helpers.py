"""Hand-made world states for the evaluation tests."""

from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, ObjectState, WorldState


def actuator(x, y):
    return ObjectState("actuator", 0, SHAPE_SPHERE, (0.025,) * 3, x, y)


def block(x, y, yaw=0.0, name="blue", oid=1, size=(0.5, 0.1, 0.1)):
    return ObjectState(name, oid, SHAPE_BOX, size, x, y, yaw)


def world(frame, *objects, run=0):
    return WorldState(frame=frame, objects=tuple(objects), run=run, time=0.01 * frame)


def write_bag(bag_dir, runs, run_info=True, predictions=None, run_ids=False):
    """Record runs the way the graph does: world_state per frame, the actuator_command that
    answers it, optional run_info (JSON RunSpec) and prediction messages."""
    from pushlearn_bag.writer import BagWriter
    from pushlearn_models.conversions import action_to_msg, world_to_msg
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    t = [1_000_000_000]

    def put(writer, topic, msg):
        t[0] += 1000
        writer.write(topic, serialize_message(msg), t[0])

    with BagWriter(bag_dir) as writer:
        writer.add_topic("/world_state", "pushlearn_msgs/msg/WorldState")
        writer.add_topic("/actuator_command", "pushlearn_msgs/msg/ActuatorCommand")
        writer.add_topic("/prediction", "pushlearn_msgs/msg/WorldState")
        writer.add_topic("/run_info", "std_msgs/msg/String")
        for run in runs:
            if run_info:
                run_id = run.worlds[0].run if run_ids else None
                put(writer, "/run_info", String(data=run.spec.to_json(run=run_id)))
            for k, state in enumerate(run.worlds):
                put(writer, "/world_state", world_to_msg(state))
                if predictions and (run.spec.index, state.frame) in predictions:
                    put(writer, "/prediction",
                        world_to_msg(predictions[(run.spec.index, state.frame)]))
                if k < len(run.actions):
                    put(writer, "/actuator_command", action_to_msg(run.actions[k], state.frame))
