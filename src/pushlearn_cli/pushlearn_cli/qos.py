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
        reliable = sum(p.reliability == QoSReliabilityPolicy.RELIABLE for p in offered)
        if reliable == len(offered):
            profile.reliability = QoSReliabilityPolicy.RELIABLE
        else:
            if reliable:
                warnings.append("Some, but not all, publishers are offering "
                                "QoSReliabilityPolicy.RELIABLE. Falling back to "
                                "QoSReliabilityPolicy.BEST_EFFORT as it will connect to all "
                                "publishers")
            profile.reliability = QoSReliabilityPolicy.BEST_EFFORT
    if args.qos_durability is None:
        latched = sum(p.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL for p in offered)
        if latched == len(offered):
            profile.durability = QoSDurabilityPolicy.TRANSIENT_LOCAL
        else:
            if latched:
                warnings.append("Some, but not all, publishers are offering "
                                "QoSDurabilityPolicy.TRANSIENT_LOCAL. Falling back to "
                                "QoSDurabilityPolicy.VOLATILE as it will connect to all "
                                "publishers")
            profile.durability = QoSDurabilityPolicy.VOLATILE
    return profile, warnings
