"""Nodes that end with the script that started them, even a SIGKILLed one.

The shell scripts start every node in its own session (scripts/lib/graph.sh, so that a
Ctrl-C reaches each node once, from the script) and stop them from their EXIT trap. A script
killed with SIGKILL runs no trap: its nodes would run on, the recorder with its bag open.
``graph_start`` therefore names the script in ``PUSHLEARN_STOP_WITH_PID``; a node that finds
it there watches that process and, once it has ended, sends itself SIGTERM, so that it stops
the way the script would have stopped it (the recorder closes its bag). Without the variable
nothing is watched.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

STOP_WITH_VARIABLE = "PUSHLEARN_STOP_WITH_PID"
POLL_PERIOD = 0.25  # s between two looks at the starter


def process_alive(pid: int) -> bool:
    """True while the process ``pid`` exists (signal 0 is not sent, only checked)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # it exists, under another user
    return True


def starter_pid(environ=os.environ) -> int | None:
    """The pid ``PUSHLEARN_STOP_WITH_PID`` names, None when unset; ValueError (one line) for
    a value that is no pid."""
    text = environ.get(STOP_WITH_VARIABLE, "").strip()
    if not text:
        return None
    if not text.isdigit() or int(text) <= 1:
        raise ValueError(f"{STOP_WITH_VARIABLE}={text!r} is not a process id")
    return int(text)


def stop_with_starter(name: str, environ=os.environ) -> int | None:
    """Watch the starter ``PUSHLEARN_STOP_WITH_PID`` names from a daemon thread: once it has
    ended, say so on stderr and send this process SIGTERM. Returns the watched pid (None
    when the variable is unset, or invalid: then the line on stderr says it is ignored)."""
    try:
        pid = starter_pid(environ)
    except ValueError as err:
        print(f"[{name}] {err}: ignored", file=sys.stderr, flush=True)
        return None
    if pid is None:
        return None

    def watch():
        while process_alive(pid):
            time.sleep(POLL_PERIOD)
        print(f"[{name}] the script that started it (pid {pid}) has ended: stopping",
              file=sys.stderr, flush=True)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name="starter-watch", daemon=True).start()
    return pid
