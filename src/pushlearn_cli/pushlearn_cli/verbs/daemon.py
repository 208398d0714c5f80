"""`ros2 daemon status|start|stop`: pushlearn's ros2 uses no daemon (graph queries wait for
discovery themselves), so each answers so and exits 0."""

from pushlearn_cli.verbs import Verb, no_arguments

NOT_RUNNING = "The daemon is not running"


def _status_main(args):
    print(NOT_RUNNING)
    return 0


def _start_main(args):
    print("No daemon is used: graph queries wait for discovery themselves")
    return 0


VERBS = {
    "start": Verb("Start the daemon if it isn't running (none is used)", no_arguments,
                  _start_main),
    "status": Verb("Output the status of the daemon", no_arguments, _status_main),
    "stop": Verb("Stop the daemon if it is running (none is)", no_arguments, _status_main),
}
