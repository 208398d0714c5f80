"""Running a launch description's processes as launch does: each one's output lines on
stdout prefixed with its process name (`[sim_node-1] ...`), launch's own messages as
`[INFO] [launch]: ...`, and on Ctrl-C (SIGINT) or SIGTERM a shutdown that sends SIGINT to
every process, SIGTERM to those still running after `sigterm_timeout` (5 s, launch's
default) and SIGKILL after another `sigkill_timeout` (5 s). A process with on_exit=shutdown
shuts the others down the same way when it exits. The launch ends when every process has.

Each process runs in its own session (so that a signal reaches it exactly once, from here)
and gets SIGTERM from the kernel should this process die without stopping it
(PR_SET_PDEATHSIG), so that none is left running."""

import ctypes
import os
import selectors
import signal
import subprocess
import sys
import time

SIGTERM_TIMEOUT = 5.0
SIGKILL_TIMEOUT = 5.0
POLL_PERIOD = 0.05
PR_SET_PDEATHSIG = 1


def log(level, source, message):
    """A line in launch's format, `[LEVEL] [source]: message`, on stdout."""
    print(f"[{level}] [{source}]: {message}", flush=True)


def _die_with_parent():
    """preexec_fn: SIGTERM this child when the launching process dies."""
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


class _Process:
    def __init__(self, description, number):
        self.description = description
        self.name = f"{description.name}-{number}"
        self.popen = subprocess.Popen(
            list(description.command), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, start_new_session=True, preexec_fn=_die_with_parent)
        self.partial = {}

    def signal(self, signum):
        try:
            os.killpg(self.popen.pid, signum)
        except ProcessLookupError:
            pass


class LaunchRun:
    """Starts the processes of a LaunchDescription and supervises them until all ended."""

    def __init__(self, description, sigterm_timeout=SIGTERM_TIMEOUT,
                 sigkill_timeout=SIGKILL_TIMEOUT):
        self.descriptions = description.processes
        self.sigterm_timeout = sigterm_timeout
        self.sigkill_timeout = sigkill_timeout
        self.selector = selectors.DefaultSelector()
        self.running = []
        self.shutdown_at = None
        self.escalated = set()
        self.sigint_received = False
        self.signals = []  # received, acted on in the loop (no printing in a handler)

    def _on_signal(self, signum, _frame):
        self.signals.append(signum)

    def _handle_signals(self):
        while self.signals:
            self._handle_signal(self.signals.pop(0))

    def _handle_signal(self, signum):
        if signum == signal.SIGINT:
            if self.sigint_received:
                log("WARNING", "launch", "user interrupted with ctrl-c (SIGINT) again, "
                                         "ignoring...")
                return
            self.sigint_received = True
            log("WARNING", "launch", "user interrupted with ctrl-c (SIGINT)")
        else:
            log("WARNING", "launch", f"received {signal.Signals(signum).name}, shutting down")
        self.shut_down()

    def shut_down(self):
        """Start the shutdown: SIGINT to every running process (once)."""
        if self.shutdown_at is not None:
            return
        self.shutdown_at = time.monotonic()
        for process in self.running:
            process.signal(signal.SIGINT)

    def run(self):
        """Start everything, supervise until every process has ended; returns 0."""
        previous = {signum: signal.signal(signum, self._on_signal)
                    for signum in (signal.SIGINT, signal.SIGTERM)}
        try:
            for number, description in enumerate(self.descriptions, start=1):
                self._handle_signals()
                if self.shutdown_at is not None:
                    break
                self._start(description, number)
            while self.running:
                self._forward_output(POLL_PERIOD)
                self._handle_signals()
                self._reap()
                self._escalate()
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
            for process in self.running:  # only after an exception here
                process.signal(signal.SIGKILL)
        return 0

    def _start(self, description, number):
        try:
            process = _Process(description, number)
        except OSError as error:  # as launch: reported, the other processes go on
            log("ERROR", f"{description.name}-{number}", "exception occurred while executing "
                f"process: {description.command[0]}: {error.strerror}")
            return
        self.running.append(process)
        for stream in (process.popen.stdout, process.popen.stderr):
            os.set_blocking(stream.fileno(), False)
            self.selector.register(stream, selectors.EVENT_READ, process)
        log("INFO", process.name, f"process started with pid [{process.popen.pid}]")

    def _forward_output(self, timeout):
        for key, _ in self.selector.select(timeout):
            self._read(key.fileobj, key.data)

    def _read(self, stream, process, final=False):
        """Print the complete lines available on `stream` with the process's prefix (and, when
        `final`, the last unterminated one); True when more may be read at once."""
        try:
            data = os.read(stream.fileno(), 65536)
        except BlockingIOError:
            if final:  # a process of its own still holds the pipe: stop reading it
                data = b""
            else:
                return False
        text = process.partial.pop(stream, "") + data.decode(errors="replace")
        *lines, rest = text.split("\n")
        for line in lines:
            print(f"[{process.name}] {line}")
        if rest and (final or not data):
            print(f"[{process.name}] {rest}")
        elif rest:
            process.partial[stream] = rest
        sys.stdout.flush()
        if not data:
            self.selector.unregister(stream)
            stream.close()
        return bool(data)

    def _reap(self):
        for process in list(self.running):
            returncode = process.popen.poll()
            if returncode is None:
                continue
            for stream in (process.popen.stdout, process.popen.stderr):
                while not stream.closed and self._read(stream, process, final=True):
                    pass
            self.running.remove(process)
            pid = process.popen.pid
            if returncode == 0:
                log("INFO", process.name, f"process has finished cleanly [pid {pid}]")
            else:
                command = " ".join(process.description.command)
                log("ERROR", process.name, f"process has died [pid {pid}, exit code "
                                           f"{returncode}, cmd '{command}'].")
            if process.description.shutdown_on_exit and self.shutdown_at is None:
                log("INFO", "launch", f"process[{process.name}] was required: shutting down "
                                      "launched system")
                self.shut_down()

    def _escalate(self):
        if self.shutdown_at is None:
            return
        waited = time.monotonic() - self.shutdown_at
        for sent, escalation, timeout, deadline in (
                ("SIGINT", signal.SIGTERM, self.sigterm_timeout, self.sigterm_timeout),
                ("SIGTERM", signal.SIGKILL, self.sigkill_timeout,
                 self.sigterm_timeout + self.sigkill_timeout)):
            if waited < deadline or escalation in self.escalated:
                continue
            self.escalated.add(escalation)
            for process in self.running:
                log("ERROR", process.name,
                    f"process[{process.name}] failed to terminate '{float(timeout)}' seconds after "
                    f"receiving '{sent}', escalating to '{escalation.name}'")
                process.signal(escalation)
