"""Move-to-target planner (thesis §4.3.2, §4.2.3, Appendix A.1)."""

import dataclasses
import math

import numpy as np
import pytest
from pushlearn_models.core.config import MoveToTargetConfig
from pushlearn_models.core.move_to_target import (
    APPROACH,
    CIRCLE,
    EXPLORE,
    PUSH,
    STRAIGHT,
    YawFollower,
    circling_action,
    plan_action,
    plan_step,
    straight_path_clear,
    target_difference,
    target_reached,
    target_side,
)
from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, Action, ObjectState, Target

SETTINGS = MoveToTargetConfig()


def blue(x=0.0, y=0.25, yaw=0.0):
    return ObjectState("blue", 15, SHAPE_BOX, (0.5, 0.1, 0.1), x, y, yaw)


def actuator(x, y):
    return ObjectState("actuator", 8, SHAPE_SPHERE, (0.025, 0.025, 0.025), x, y)


def speed(action):
    return math.hypot(action.vx, action.vy)


def test_far_from_the_goal_point_and_far_from_the_object_moves_towards_it():
    # Actuator 0.225 m below the block's lower face, goal point on the far side (above).
    a = plan_action(blue(), actuator(0.0, 0.0), ((0.0, 0.08), (0.0, -1.0)), SETTINGS)
    assert speed(a) == pytest.approx(0.4)
    assert a.vx == pytest.approx(0.0) and a.vy == pytest.approx(0.4)


def test_too_close_to_the_object_backs_off_radially():
    a = circling_action(blue(), actuator(0.0, 0.25 - 0.05 - 0.025 - 0.02), (0.0, 0.08), SETTINGS)
    assert a.vx == pytest.approx(0.0) and a.vy == pytest.approx(-0.4)


def test_inside_the_band_circles_the_short_way_round():
    # Actuator below the block centre (local angle -90°) at 0.05 m from its face.
    act = actuator(0.0, 0.25 - 0.05 - 0.025 - 0.05)
    # Goal point to the right (local angle 0°): counter-clockwise = +x on the lower side.
    right = circling_action(blue(), act, (0.35, 0.0), SETTINGS)
    assert right.vx == pytest.approx(0.4) and right.vy == pytest.approx(0.0)
    # Goal point to the left (local angle 180°): clockwise = -x.
    left = circling_action(blue(), act, (-0.35, 0.0), SETTINGS)
    assert left.vx == pytest.approx(-0.4) and left.vy == pytest.approx(0.0)


def test_circling_direction_follows_the_object_frame():
    # Same situation, block rotated by 180°: the local goal (0.35, 0) now lies on the global
    # left, and the short way there is clockwise in global terms too.
    act = actuator(0.0, 0.25 - 0.05 - 0.025 - 0.05)
    a = circling_action(blue(yaw=math.pi), act, (0.35, 0.0), SETTINGS)
    assert a.vx == pytest.approx(-0.4) and a.vy == pytest.approx(0.0, abs=1e-9)


def test_close_to_the_goal_point_moves_straight_there_unless_contact_is_predicted():
    goal = (0.05, -0.1)                        # 0.05 m to the right of the actuator
    act = actuator(0.0, 0.15)
    direct = plan_action(blue(), act, (goal, (0.0, 1.0)), SETTINGS)
    assert direct.vx == pytest.approx(0.3) and direct.vy == pytest.approx(0.0)
    seen = []

    def touching(action):
        seen.append(action)
        return True

    circled = plan_action(blue(), act, (goal, (0.0, 1.0)), SETTINGS, contact_predicted=touching)
    assert seen == [direct]
    assert circled == circling_action(blue(), act, goal, SETTINGS)
    assert speed(circled) == pytest.approx(0.4)


def test_at_the_goal_point_pushes_along_the_precondition_in_global_terms():
    block = blue(yaw=math.pi / 2)
    # Goal point (0, -0.08) in the block frame = (0.08, 0.25) globally.
    act = actuator(0.08 + 0.005, 0.25)
    a = plan_action(block, act, ((0.0, -0.08), (0.0, 0.005)), SETTINGS)
    # Local +y is global -x for a block turned by 90°.
    assert a.vx == pytest.approx(-0.3) and a.vy == pytest.approx(0.0, abs=1e-9)


def test_without_preconditions_heads_for_the_object_reproducibly():
    act = actuator(0.0, -0.75)
    a1 = plan_action(blue(), act, None, SETTINGS, rng=np.random.default_rng(3))
    a2 = plan_action(blue(), act, None, SETTINGS, rng=np.random.default_rng(3))
    assert a1 == a2
    assert speed(a1) == pytest.approx(0.3)
    # The random part is at most 0.5 per axis; the object is 1 m up: still heading up.
    assert a1.vy > 0.0


def test_target_difference_is_local_and_wrapped():
    block = blue(0.0, 0.25, -math.pi + 0.01)
    diff = target_difference(block, Target("blue", 0.0, 0.25, math.pi))
    assert diff == pytest.approx((0.0, 0.0, -0.01))
    assert target_reached(block, Target("blue", 0.0, 0.25, math.pi), 0.011)
    turned = blue(yaw=math.pi / 2)
    assert target_difference(turned, Target("blue", 0.0, 0.35, math.pi / 2)) == \
        pytest.approx((0.1, 0.0, 0.0))


def test_yaw_follower_keeps_the_turning_direction_across_the_seam():
    # Target yaw 3.1415 from a block at rest: +3.1415 first; after a bump to yaw -0.001 the
    # wrapped difference is -3.1405, but the follower keeps asking for the +3.1425 turn.
    follower = YawFollower(margin=0.5)
    assert follower.follow(3.1415) == pytest.approx(3.1415)
    assert follower.follow(3.1415 + 0.001 - 2 * math.pi) == pytest.approx(3.1425)
    # Turning on the positive way shrinks it as usual.
    assert follower.follow(2.0) == pytest.approx(2.0)


def test_yaw_follower_takes_the_short_way_once_turned_past_the_margin():
    follower = YawFollower(margin=0.5)
    follower.follow(3.0)
    assert follower.follow(-3.0) == pytest.approx(2 * math.pi - 3.0)  # 3.28 < pi + 0.5
    # Turned 0.7 rad the wrong way: -2.6 wrapped, its +2pi branch 3.68 > pi + 0.5.
    assert follower.follow(-2.6) == pytest.approx(-2.6)


def test_yaw_follower_reset_forgets_the_branch():
    follower = YawFollower()
    follower.follow(3.1)
    follower.reset()
    assert follower.follow(-3.1) == pytest.approx(-3.1)


def test_yaw_follower_turns_mirrored_targets_near_the_seam_the_same_way():
    # Targets at +-(pi - 0.05) from a block at rest: within seam_margin 0.1 of the seam
    # both take the branch of the fixed direction, one of them 0.1 rad longer than wrapped.
    for direction, expected in ((-1, (-math.pi - 0.05, -math.pi + 0.05)),
                                (1, (math.pi - 0.05, math.pi + 0.05))):
        turned = []
        for wrapped in (math.pi - 0.05, -math.pi + 0.05):
            follower = YawFollower(seam_margin=0.1, seam_direction=direction)
            turned.append(follower.follow(wrapped))
        assert turned == pytest.approx(expected)


def test_yaw_follower_at_the_seam_turns_towards_the_targets_side():
    # seam_direction 0: the sign of ``side`` decides, for both mirrored targets alike.
    for side, sign in ((0.2, 1.0), (-0.2, -1.0)):
        for wrapped in (math.pi - 0.05, -math.pi + 0.05):
            turned = YawFollower(seam_margin=0.1).follow(wrapped, side)
            assert math.copysign(1.0, turned) == sign
            assert abs(turned) == pytest.approx(math.pi - sign * math.copysign(0.05, wrapped))
    # No side (the target on the push line): the wrapped difference.
    assert YawFollower(seam_margin=0.1).follow(-math.pi + 0.05, 0.0) == \
        pytest.approx(-math.pi + 0.05)


def test_target_side_is_the_side_of_the_push_line():
    block, pusher = blue(), actuator(0.0, 0.0)   # pushing along +y
    assert target_side(block, pusher, Target("blue", -0.5, 0.6, 3.0)) > 0  # to the left
    assert target_side(block, pusher, Target("blue", 0.5, -0.6, 3.0)) < 0  # to the right
    assert target_side(block, pusher, Target("blue", 0.0, 0.8, 3.0)) == 0.0
    # The same geometry turned by 90 degrees: the same side.
    turned, behind = blue(x=-0.25, y=0.0, yaw=math.pi / 2), actuator(0.0, 0.0)
    assert target_side(turned, behind, Target("blue", -0.6, -0.5, 3.0)) > 0


def test_yaw_follower_keeps_the_wrapped_difference_outside_the_seam_margin():
    # 0.15 rad short of the seam with a margin of 0.1: the short way, whatever its sign.
    for wrapped in (math.pi - 0.15, -math.pi + 0.15, 1.0, -1.0):
        assert YawFollower(seam_margin=0.1).follow(wrapped, -1.0) == pytest.approx(wrapped)
    # Without a seam margin (the thesis) the first frame's sign decides, as before.
    assert YawFollower().follow(math.pi - 0.01, -1.0) == pytest.approx(math.pi - 0.01)
    # The chosen branch is followed: later frames stay on it as the block turns.
    follower = YawFollower(seam_margin=0.1)
    assert follower.follow(math.pi - 0.05, -1.0) == pytest.approx(-math.pi - 0.05)
    assert follower.follow(math.pi - 0.3, 1.0) == pytest.approx(-math.pi - 0.3)
    assert follower.follow(-2.0) == pytest.approx(-2.0)


def test_straight_path_is_clear_on_the_near_side_and_blocked_through_the_object():
    # Goal point 0.02 m below the block's lower face (y = 0.2 - 0.025 - 0.02).
    assert straight_path_clear(blue(), actuator(0.4, 0.0), 0.0, 0.155, 0.04)
    # Goal point above the block, actuator below it: the straight path crosses the block.
    assert not straight_path_clear(blue(), actuator(0.0, 0.0), 0.0, 0.345, 0.04)


def test_straight_approach_heads_for_the_goal_point_instead_of_circling():
    act = actuator(0.4, 0.0)
    preconditions = ((0.0, -0.07), (0.0, 0.005))         # goal point (0, 0.18), push +y
    circled = plan_action(blue(), act, preconditions, SETTINGS)
    assert circled == circling_action(blue(), act, (0.0, -0.07), SETTINGS)
    straight = plan_action(blue(), act, preconditions,
                           dataclasses.replace(SETTINGS, straight_approach=True))
    norm = math.hypot(0.4, 0.18)
    assert straight.vx == pytest.approx(-0.4 * 0.4 / norm)
    assert straight.vy == pytest.approx(0.18 * 0.4 / norm)


def test_approach_standoff_pushes_from_the_push_line_and_approaches_behind_the_goal():
    settings = dataclasses.replace(SETTINGS, approach_standoff=0.03)
    preconditions = ((0.0, -0.07), (0.0, 0.005))         # goal point (0, 0.18), push +y
    # On the push line 0.025 m behind the goal point: push.
    on_line = plan_action(blue(), actuator(0.0, 0.155), preconditions, settings)
    assert on_line.vx == pytest.approx(0.0) and on_line.vy == pytest.approx(0.3)
    # 0.05 m beside the approach point (0, 0.15): straight there, not to the goal point.
    beside = plan_action(blue(), actuator(0.05, 0.15), preconditions, settings)
    assert beside.vx == pytest.approx(-0.3) and beside.vy == pytest.approx(0.0, abs=1e-12)
    # Without the standoff the same position is 0.058 m from the goal point: towards it.
    direct = plan_action(blue(), actuator(0.05, 0.15), preconditions, SETTINGS)
    assert direct.vy > 0.0


def test_plan_step_names_the_phase_of_every_branch():
    straight = dataclasses.replace(SETTINGS, straight_approach=True)
    assert plan_step(blue(), actuator(0.0, -0.75), None, SETTINGS)[0] == EXPLORE
    # Goal point above the block, actuator below it: circle (the block is in the way).
    far = ((0.0, 0.08), (0.0, -1.0))
    assert plan_step(blue(), actuator(0.0, 0.0), far, straight) == \
        (CIRCLE, circling_action(blue(), actuator(0.0, 0.0), (0.0, 0.08), straight))
    near_side = ((0.0, -0.07), (0.0, 0.005))             # goal point (0, 0.18), push +y
    assert plan_step(blue(), actuator(0.4, 0.0), near_side, straight)[0] == STRAIGHT
    assert plan_step(blue(), actuator(0.05, 0.15), near_side, SETTINGS)[0] == APPROACH
    phase, action = plan_step(blue(), actuator(0.0, 0.18), near_side, SETTINGS)
    assert phase == PUSH and action.vy == pytest.approx(0.3)
    assert plan_action(blue(), actuator(0.0, 0.18), near_side, SETTINGS) == action


def test_near_the_goal_a_clear_straight_path_is_taken_although_contact_is_predicted():
    # Goal point (0, 0.15): 0.025 m below the lower face; the actuator 0.055 m below the face
    # and 0.058 m from the goal point, the path between them keeps >= 0.025 m from the block.
    preconditions = ((0.0, -0.1), (0.0, 0.005))
    act = actuator(0.05, 0.12)
    assert straight_path_clear(blue(), act, 0.0, 0.15, SETTINGS.circle_min_distance)
    seen = []

    def touching(action):
        seen.append(action)
        return True

    phase, action = plan_step(blue(), act, preconditions,
                              dataclasses.replace(SETTINGS, straight_approach=True),
                              contact_predicted=touching)
    norm = math.hypot(0.05, 0.03)
    assert phase == APPROACH and seen == []
    assert action.vx == pytest.approx(-0.3 * 0.05 / norm)
    assert action.vy == pytest.approx(0.3 * 0.03 / norm)
    # Without the straight approach the gate decides (Alg. A.1 circling, thesis §4.3.2).
    assert plan_step(blue(), act, preconditions, SETTINGS, contact_predicted=touching)[0] == \
        CIRCLE
    assert len(seen) == 1


def test_near_the_goal_a_path_past_a_corner_still_asks_the_gate():
    # Goal point beside the right end (local (0.285, 0)), actuator below that end: 0.096 m
    # apart, the straight path grazes the corner (0.25, 0.2).
    preconditions = ((0.285, 0.0), (-0.005, 0.0))
    act = actuator(0.24, 0.165)
    assert not straight_path_clear(blue(), act, 0.285, 0.25, SETTINGS.circle_min_distance)
    settings = dataclasses.replace(SETTINGS, straight_approach=True)
    assert plan_step(blue(), act, preconditions, settings,
                     contact_predicted=lambda action: True)[0] == CIRCLE
    assert plan_step(blue(), act, preconditions, settings,
                     contact_predicted=lambda action: False)[0] == APPROACH


def test_an_actuator_drifted_beside_the_push_line_at_the_goal_point_pushes_on_and_steers_back():
    settings = dataclasses.replace(SETTINGS, approach_standoff=0.03, push_line_band=0.02)
    preconditions = ((0.0, -0.07), (0.0, 0.005))         # goal point (0, 0.18), push +y
    # 0.015 m to the right of the goal point: push, with a sideways part 0.015 / 0.04
    # of the forward part towards the line (-x).
    phase, action = plan_step(blue(), actuator(0.015, 0.18), preconditions, settings)
    norm = math.hypot(1.0, 0.375)
    assert phase == PUSH
    assert action.vx == pytest.approx(-0.3 * 0.375 / norm)
    assert action.vy == pytest.approx(0.3 / norm)
    # Mirrored on the left: steering to +x.
    left = plan_step(blue(), actuator(-0.015, 0.18), preconditions, settings)[1]
    assert left.vx == pytest.approx(0.3 * 0.375 / norm) and left.vy == pytest.approx(action.vy)
    # The band turned off: the same actuator backs off towards the approach point (0, 0.15).
    off = dataclasses.replace(settings, push_line_band=0.0)
    phase, back = plan_step(blue(), actuator(0.015, 0.18), preconditions, off)
    assert phase == APPROACH and back.vy < 0.0


def test_steering_needs_the_actuator_at_the_goal_point_and_within_the_band():
    settings = dataclasses.replace(SETTINGS, approach_standoff=0.03, push_line_band=0.02)
    preconditions = ((0.0, -0.07), (0.0, 0.005))         # goal point (0, 0.18), push +y
    # Beside the line but 0.025 m behind the goal point (not yet at the object): approach.
    assert plan_step(blue(), actuator(0.015, 0.155), preconditions, settings)[0] == APPROACH
    # At the goal point but 0.025 m beside the line (outside the band): approach.
    assert plan_step(blue(), actuator(0.025, 0.18), preconditions, settings)[0] == APPROACH
    # Within close_enough of the line the push stays straight along it.
    phase, action = plan_step(blue(), actuator(0.005, 0.18), preconditions, settings)
    assert phase == PUSH and action.vx == pytest.approx(0.0) and action.vy == pytest.approx(0.3)


def test_circling_keeps_to_the_configured_band():
    # 0.035 m below the lower face: too close for Alg. A.1's 0.04-0.06 m (back off), inside
    # the default preset's 0.03-0.05 m (circle, here towards the goal point on the right).
    act = actuator(0.0, 0.25 - 0.05 - 0.025 - 0.035)
    backs_off = circling_action(blue(), act, (0.35, 0.0), SETTINGS)
    assert backs_off.vx == pytest.approx(0.0) and backs_off.vy == pytest.approx(-0.4)
    narrow = dataclasses.replace(SETTINGS, circle_min_distance=0.03, circle_max_distance=0.05)
    circles = circling_action(blue(), act, (0.35, 0.0), narrow)
    assert circles.vx == pytest.approx(0.4) and circles.vy == pytest.approx(0.0, abs=1e-12)


def test_rounded_circling_distance_reads_0_0396_m_as_inside_the_band():
    # Actuator 0.0396 m below the block's lower face (y = 0.2): below the 0.04 m band it
    # backs off radially; rounded to 3 decimals (the reference implementation) it reads
    # 0.040 and circles counter-clockwise towards the goal point on the block's +x side.
    act = actuator(0.0, 0.2 - 0.025 - 0.0396)
    backs_off = circling_action(blue(), act, (0.35, 0.0), SETTINGS)
    assert backs_off.vx == pytest.approx(0.0) and backs_off.vy == pytest.approx(-0.4)
    circles = circling_action(blue(), act, (0.35, 0.0), SETTINGS, distance_decimals=3)
    assert circles.vx == pytest.approx(0.4) and circles.vy == pytest.approx(0.0)
    assert plan_action(blue(), act, ((0.35, 0.0), (-1.0, 0.0)), SETTINGS,
                       distance_decimals=3) == circles


def test_a_precondition_without_motion_stops_at_the_goal_point_when_asked():
    # At the goal point 0.1 m below the block's centre with a zero push direction.
    act = actuator(0.0, 0.15)
    through_centre = plan_action(blue(), act, ((0.0, -0.1), (0.0, 0.0)), SETTINGS)
    assert through_centre.vx == pytest.approx(0.0) and through_centre.vy == pytest.approx(0.3)
    assert plan_step(blue(), act, ((0.0, -0.1), (0.0, 0.0)), SETTINGS,
                     zero_push_stops=True) == (PUSH, Action(0.0, 0.0))
    # Farther away the actuator still approaches the goal point.
    phase, approach = plan_step(blue(), actuator(0.0, 0.1), ((0.0, -0.1), (0.0, 0.0)),
                                SETTINGS, zero_push_stops=True)
    assert phase == APPROACH
    assert approach.vx == pytest.approx(0.0) and approach.vy == pytest.approx(0.3)
