"""The one exception type verbs raise for a failure the user should read as one line."""

USAGE_ERROR = 2
RUNTIME_ERROR = 1


class CliError(Exception):
    """A failure reported as `ros2: error: <message>` on stderr with an exit status:
    USAGE_ERROR (2) for bad arguments, types or YAML, RUNTIME_ERROR (1) otherwise."""

    def __init__(self, message, status=RUNTIME_ERROR):
        super().__init__(message)
        self.status = status
