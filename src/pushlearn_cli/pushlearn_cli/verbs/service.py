"""`ros2 service list [-t]`, `ros2 service type|find` and
`ros2 service call <service> <type> [<yaml>]`."""

import time

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph import (
    CliNode,
    spin_until_done,
)
from pushlearn_cli.interface_types import import_interface
from pushlearn_cli.message_yaml import yaml_to_message
from pushlearn_cli.verbs import Verb
from pushlearn_cli.verbs.named_entities import SERVICES, find_verb, list_verb, type_verb


def _add_call_arguments(parser):
    parser.add_argument("service_name",
                        help="Name of the ROS service to call to (e.g. '/add_two_ints')")
    parser.add_argument("service_type",
                        help="Type of the ROS service (e.g. 'std_srvs/srv/Empty')")
    parser.add_argument("values", nargs="?", default="{}",
                        help="Values to fill the service request with in YAML format (e.g. "
                             "'{a: 1, b: 2}'), otherwise the service request will be "
                             "published with default values")
    parser.add_argument("-r", "--rate", metavar="N", type=float, default=None,
                        help="Repeat the call at a specific rate in Hz")
    parser.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                        help="Give up (exit status 1) when the service is not available or "
                             "does not answer within this time; default: wait forever")


def _call_main(args):
    service_class = import_interface(args.service_type, "srv")
    request, _ = yaml_to_message(args.values, service_class.Request)
    if args.rate is not None and not args.rate > 0:
        raise CliError(f"--rate must be positive, got {args.rate:g}")
    deadline = None if args.timeout is None else time.monotonic() + args.timeout
    package, name = args.service_type.split("/")[0], args.service_type.split("/")[-1]
    with CliNode(f"requester_{package}_{name}") as node:
        client = node.create_client(service_class, args.service_name)
        if not client.service_is_ready():
            print("waiting for service to become available...", flush=True)
            while not client.wait_for_service(timeout_sec=0.1):
                if deadline is not None and time.monotonic() > deadline:
                    raise CliError(f"service '{args.service_name}' not available within "
                                   f"{args.timeout:g} s")
        while True:
            print(f"requester: making request: {request!r}\n", flush=True)
            started = time.monotonic()
            response = spin_until_done(node, client.call_async(request), deadline,
                                        "calling service")
            print(f"response:\n{response!r}\n", flush=True)
            if args.rate is None:
                return 0
            time.sleep(max(0.0, started + 1.0 / args.rate - time.monotonic()))


VERBS = {
    "call": Verb("Call a service", _add_call_arguments, _call_main),
    "find": find_verb(SERVICES),
    "list": list_verb(SERVICES),
    "type": type_verb(SERVICES),
}
