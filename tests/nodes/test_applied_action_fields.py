"""The applied action of a world state on the wire (WorldState.applied_*): written by the
simulator's encoder, read by the hand-written decoders (pushlearn_common.cdr, the bag
replay's evaluation.cdr_decode) exactly as rclpy's serializer writes and reads them, and a
message of the format before these fields (its bytes end after the contacts) read as
"not reported"."""

import pytest
from pushlearn_common.cdr import AppliedFields, WorldStateEncoder, decode_world_state
from pushlearn_models.conversions import (
    InvalidMessageError,
    WorldReader,
    WorldSerializer,
    world_from_msg,
    world_from_serialized,
    world_to_msg,
)
from pushlearn_models.core import state
from pushlearn_models.core.state import (
    SHAPE_BOX,
    SHAPE_SPHERE,
    Action,
    AppliedAction,
    ObjectState,
    WorldState,
)
from pushlearn_models.evaluation.cdr_decode import decode_world_state as decode_recorded
from rclpy.serialization import deserialize_message, serialize_message

from pushlearn_common import applied_status
from pushlearn_msgs.msg import Contact
from pushlearn_msgs.msg import WorldState as WorldStateMsg

STATUS_NAMES = ("UNKNOWN", "NONE", "ANSWERED", "CAPPED", "TIMED_OUT", "UNSUPPORTED",
                "NON_FINITE", "RESTORED")


def _world(applied=None):
    return WorldState(frame=12, run=3, time=0.12, applied=applied, objects=(
        ObjectState("actuator", 0, SHAPE_SPHERE, (0.025,) * 3, 0.0, 0.1, 0.0, 0.0, 0.5),
        ObjectState("blue", 1, SHAPE_BOX, (0.1, 0.2, 0.1), 0.02, 0.25, 0.3, 0.01, 0.3, -0.4)))


def _message_with_contacts(status, cmd, vx, vy, contacts=2):
    msg = world_to_msg(_world())
    for i in range(contacts):
        contact = Contact(object_a="actuator", object_b="blue" + "x" * i, normal_force=1.5 + i,
                          distance=-1e-4)
        contact.position.x, contact.normal.y = 0.01 * i, -1.0
        msg.contacts.append(contact)
    msg.applied_status, msg.applied_cmd = status, cmd
    msg.applied_velocity.x, msg.applied_velocity.y = vx, vy
    return msg


def _cut_after_contacts(msg) -> bytes:
    """rclpy's bytes of ``msg`` up to the end of its contacts: what a WorldState of the format
    before the applied fields serialized to (they are appended last). The contacts end 4- or
    8-aligned; status and cmd follow at once, the velocity (24 bytes) at the next multiple
    of 8."""
    data = serialize_message(msg)
    velocity_at = len(data) - 24
    head = bytes((msg.applied_status, msg.applied_cmd))
    end = next(e for e in (velocity_at - 8, velocity_at - 4) if data[e:e + 2] == head)
    return data[:end]


def test_applied_status_constants_are_the_message_constants():
    for name in STATUS_NAMES:
        assert getattr(applied_status, f"APPLIED_{name}") == \
            getattr(WorldStateMsg, f"APPLIED_{name}")
    assert set(applied_status.STATUS_NAMES) == {
        getattr(WorldStateMsg, f"APPLIED_{name}") for name in STATUS_NAMES}
    assert state.APPLIED_STATUSES == tuple(
        getattr(WorldStateMsg, f"APPLIED_{name}") for name in STATUS_NAMES[1:])


@pytest.mark.parametrize("contacts", [0, 1, 3])
def test_decoders_read_the_applied_fields_behind_the_contacts(contacts):
    msg = _message_with_contacts(WorldStateMsg.APPLIED_CAPPED, 1, 0.0, 0.5, contacts)
    data = serialize_message(msg)
    assert decode_world_state(data).applied == AppliedFields(3, 1, 0.0, 0.5)
    expected = AppliedAction(Action(0.0, 0.5, 1), WorldStateMsg.APPLIED_CAPPED)
    assert world_from_serialized(data).applied == expected
    assert world_from_msg(msg).applied == expected
    recorded = decode_recorded(data)
    assert (recorded.applied_status, recorded.applied_cmd) == (3, 1)
    assert world_from_msg(recorded).applied == expected
    reader = WorldReader()
    assert reader.read(data).applied == expected
    other = _message_with_contacts(WorldStateMsg.APPLIED_TIMED_OUT, 0, 0.0, 0.0, contacts)
    assert reader.read(serialize_message(other)).applied == AppliedAction(
        Action(0.0, 0.0, 0), WorldStateMsg.APPLIED_TIMED_OUT)  # the layout's fast path


def test_encoder_writes_the_applied_fields_as_rclpy_does():
    from pushlearn_sim.physics import World, load_scenario

    with World(load_scenario("thesis")) as world:
        for _ in range(40):
            world.step(0.0, 0.5)
        snapshot = world.snapshot()
        data = WorldStateEncoder(world.objects).encode(
            snapshot, AppliedFields(applied_status.APPLIED_UNSUPPORTED, 2, 0.0, 0.0))
    assert snapshot.contacts
    msg = deserialize_message(data, WorldStateMsg)
    assert len(msg.contacts) == len(snapshot.contacts)
    assert (msg.applied_status, msg.applied_cmd) == (WorldStateMsg.APPLIED_UNSUPPORTED, 2)
    assert decode_world_state(data).applied == AppliedFields(5, 2, 0.0, 0.0)


def test_a_prediction_reports_no_applied_action_and_round_trips_one():
    plain = WorldSerializer().serialize(_world())
    assert deserialize_message(plain, WorldStateMsg).applied_status == 0
    assert world_from_serialized(plain).applied is None
    applied = AppliedAction(Action(0.1, -0.2, 1), WorldStateMsg.APPLIED_ANSWERED)
    data = WorldSerializer().serialize(_world(applied))
    assert deserialize_message(data, WorldStateMsg) == world_to_msg(_world(applied))
    assert world_from_serialized(data).applied == applied


@pytest.mark.parametrize("contacts", [0, 2])
def test_a_message_of_the_old_format_decodes_with_the_applied_action_absent(contacts):
    msg = _message_with_contacts(WorldStateMsg.APPLIED_CAPPED, 1, 0.0, 0.5, contacts)
    old = _cut_after_contacts(msg)
    fields = decode_world_state(old)
    assert fields.applied is None
    assert fields.models == decode_world_state(serialize_message(msg)).models
    assert world_from_serialized(old).applied is None
    assert WorldReader().read(old).applied is None
    recorded = decode_recorded(old)
    assert recorded.applied_status == WorldStateMsg.APPLIED_UNKNOWN
    assert world_from_msg(recorded).applied is None
    assert world_from_msg(recorded).objects == world_from_serialized(old).objects


def test_an_unknown_applied_status_or_a_non_finite_velocity_is_refused():
    with pytest.raises(InvalidMessageError, match="unknown applied_status 9"):
        world_from_serialized(serialize_message(_message_with_contacts(9, 1, 0.0, 0.5)))
    with pytest.raises(InvalidMessageError, match="applied_velocity.y"):
        world_from_serialized(serialize_message(
            _message_with_contacts(2, 1, 0.0, float("nan"))))
