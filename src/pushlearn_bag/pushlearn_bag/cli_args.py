"""Splitting a command line into the executable's own arguments and ROS arguments.

ROS arguments are those inside `--ros-args ... [--]` blocks. The split is done by hand
rather than with rclpy.utilities.remove_ros_args because rcl also takes any bare
`FROM:=TO` outside such a block as a (deprecated) remapping, which would swallow the
player's `--remap FROM:=TO` values.
"""

ROS_ARGS_START = "--ros-args"
ROS_ARGS_END = "--"


def split_ros_args(argv):
    """(own arguments, ROS arguments) of argv without the program name; the ROS arguments
    come back as one `--ros-args ...` block (empty list when there are none)."""
    own, ros = [], []
    inside = False
    for arg in argv:
        if arg == ROS_ARGS_START:
            inside = True
        elif inside and arg == ROS_ARGS_END:
            inside = False
        elif inside:
            ros.append(arg)
        else:
            own.append(arg)
    return own, ([ROS_ARGS_START, *ros] if ros else [])
