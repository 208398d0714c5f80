"""QoS command-line options and the subscription QoS that matches a topic's publishers,
as ros2cli Jazzy's `topic echo` chooses it."""

from rclpy.qos import (
    QoSDurabilityPolicy,
    QoSHistoryPolicy,
    QoSPresetProfiles,
    QoSProfile,
    QoSReliabilityPolicy,
)


def add_qos_arguments(parser, entity, default_profile):
    """--qos-profile/-depth/-history/-reliability/-durability for a publisher or
    subscription (`entity` only appears in the help)."""
    parser.add_argument(
        "--qos-profile", choices=QoSPresetProfiles.short_keys(), default=default_profile,
        help=f"Quality of service preset profile to {entity} with (default: {default_profile})")
    parser.add_argument(
        "--qos-depth", metavar="N", type=int, default=None,
        help=f"Queue size setting to {entity} with (overrides depth of --qos-profile)")
    parser.add_argument(
        "--qos-history", choices=QoSHistoryPolicy.short_keys(), default=None,
        help=f"History of samples setting to {entity} with (overrides --qos-profile)")
    parser.add_argument(
        "--qos-reliability", choices=QoSReliabilityPolicy.short_keys(), default=None,
        help=f"Quality of service reliability setting to {entity} with (overrides "
             "--qos-profile; default: match the publishers)")
    parser.add_argument(
        "--qos-durability", choices=QoSDurabilityPolicy.short_keys(), default=None,
        help=f"Quality of service durability setting to {entity} with (overrides "
             "--qos-profile; default: match the publishers)")


def _copy(profile):
    return QoSProfile(history=profile.history, depth=profile.depth,
                      reliability=profile.reliability, durability=profile.durability,
                      lifespan=profile.lifespan, deadline=profile.deadline,
                      liveliness=profile.liveliness,
                      liveliness_lease_duration=profile.liveliness_lease_duration)


def profile_from_arguments(args):
    """The QoSProfile the options in `args` ask for (preset, then explicit overrides)."""
    profile = _copy(QoSPresetProfiles.get_from_short_key(args.qos_profile))
    if args.qos_history is not None:
        profile.history = QoSHistoryPolicy.get_from_short_key(args.qos_history)
    if args.qos_depth is not None:
        profile.depth = args.qos_depth
    if args.qos_reliability is not None:
        profile.reliability = QoSReliabilityPolicy.get_from_short_key(args.qos_reliability)
    if args.qos_durability is not None:
        profile.durability = QoSDurabilityPolicy.get_from_short_key(args.qos_durability)
    return profile


def matching_subscription_profile(args, publisher_profiles):
    """The subscription QoS for a topic with publishers offering `publisher_profiles`.

    Reliable only if every publisher is reliable, transient-local only if every publisher is
    transient-local (so it connects to all of them and gets latched samples); explicit
    --qos-reliability/--qos-durability win. Returns (profile, warnings).
    """
    profile = profile_from_arguments(args)
    warnings = []
    offered = list(publisher_profiles)
    if not offered:
        return profile, warnings
    if args.qos_reliability is None:
        profile.reliability = _policy_of_all(
            [p.reliability for p in offered], QoSReliabilityPolicy.RELIABLE,
            QoSReliabilityPolicy.BEST_EFFORT, "QoSReliabilityPolicy", warnings)
    if args.qos_durability is None:
        profile.durability = _policy_of_all(
            [p.durability for p in offered], QoSDurabilityPolicy.TRANSIENT_LOCAL,
            QoSDurabilityPolicy.VOLATILE, "QoSDurabilityPolicy", warnings)
    return profile, warnings


def _policy_of_all(offered, strong, weak, policy_name, warnings):
    """``strong`` if every publisher offers it, else ``weak`` (which connects to all of them),
    with ros2cli's warning appended to ``warnings`` when only some offer ``strong``."""
    offering = sum(policy == strong for policy in offered)
    if offering == len(offered):
        return strong
    if offering:
        warnings.append(f"Some, but not all, publishers are offering {policy_name}.{strong.name}."
                        f" Falling back to {policy_name}.{weak.name} as it will connect to all "
                        "publishers")
    return weak
