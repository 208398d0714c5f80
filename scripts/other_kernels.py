"""The second numpy / OpenBLAS kernel set of ``scripts/test.sh``: the tests marked
``cpu_kernels`` run again with ``NPY_DISABLE_CPU_FEATURES=X86_V3`` (numpy's SSE4.2 loops
instead of its AVX2 / FMA ones) and ``OPENBLAS_CORETYPE=Prescott`` (OpenBLAS's SSE3 kernels
instead of the ones it picks for this CPU), so that a result that holds on one CPU only
cannot land. Prints the assignments that apply on this machine on one line (none: nothing
to vary here) and, on stderr, why any other is left out.

numpy refuses to start when told to disable a feature of its baseline, and ignores one the
CPU lacks (the default run then used the older loops already).
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys

NUMPY_FEATURE = ("NPY_DISABLE_CPU_FEATURES", "X86_V3")
OPENBLAS_CORE = ("OPENBLAS_CORETYPE", "Prescott")


def numpy_leaves_out() -> str | None:
    """Why disabling X86_V3 would change nothing here, or None when it applies."""
    import numpy

    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # numpy 1.x
        from numpy.core import _multiarray_umath as umath
    name = NUMPY_FEATURE[1]
    if name in umath.__cpu_baseline__:
        return f"{name} is in numpy {numpy.__version__}'s baseline: it cannot be disabled"
    if name not in umath.__cpu_dispatch__:
        return f"numpy {numpy.__version__} has no {name} loops on this platform"
    if not umath.__cpu_features__.get(name):
        return f"{name} is not in use here (the CPU lacks it or it is disabled already)"
    return None


def starts_with(assignments: list[tuple[str, str]]) -> bool:
    """Whether numpy imports and multiplies with these variables set."""
    env = dict(os.environ, **dict(assignments))
    probe = "import numpy; numpy.ones(4) @ numpy.ones((4, 4))"
    return subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                          check=False).returncode == 0


def main() -> int:
    chosen = []
    reason = numpy_leaves_out()
    if reason is None:
        chosen.append(NUMPY_FEATURE)
    else:
        print(f"[test] {NUMPY_FEATURE[0]}={NUMPY_FEATURE[1]} left out: {reason}", file=sys.stderr)
    if platform.machine().lower() in ("x86_64", "amd64"):
        chosen.append(OPENBLAS_CORE)
    else:
        print(f"[test] {OPENBLAS_CORE[0]}={OPENBLAS_CORE[1]} left out: an x86-64 kernel, "
              f"this is {platform.machine()}", file=sys.stderr)
    if chosen and not starts_with(chosen):
        print("[test] numpy does not start with " + " ".join(f"{k}={v}" for k, v in chosen)
              + ": left out", file=sys.stderr)
        chosen = []
    print(" ".join(f"{k}={v}" for k, v in chosen))
    return 0


if __name__ == "__main__":
    sys.exit(main())
