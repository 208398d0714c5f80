"""The one exception type verbs raise for a failure the user should read as one line."""

USAGE_ERROR = 2
RUNTIME_ERROR = 1
INTERRUPTED = 2  # ros2cli returns signal.SIGINT on KeyboardInterrupt


class CliError(Exception):
    """A failure reported as `ros2: error: <message>` on stderr with an exit status:
    RUNTIME_ERROR (1) as ros2cli gives for a bad type, bad YAML or a run-time failure;
    USAGE_ERROR (2) only for malformed command lines (argparse's status)."""

    def __init__(self, message, status=RUNTIME_ERROR):
        super().__init__(message)
        self.status = status
