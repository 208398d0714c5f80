"""Packages and executables on AMENT_PREFIX_PATH, found as ros2cli's `ros2 pkg` and
`ros2 run` find them (ament resource index `packages`, executables in <prefix>/lib/<pkg>)."""

import os

from ament_index_python.packages import (
    PackageNotFoundError,
    get_package_prefix,
    get_packages_with_prefixes,
)

from pushlearn_cli.errors import CliError


def package_names():
    """Sorted names of all packages registered in the ament index."""
    return sorted(get_packages_with_prefixes())


def package_prefix(package):
    """The install prefix of `package`; CliError when it is not in the index."""
    try:
        return get_package_prefix(package)
    except (PackageNotFoundError, ValueError):
        raise CliError(f"Package '{package}' not found") from None


def executable_paths(package):
    """Paths of the executable files under <prefix>/lib/<package>, sorted, hidden folders
    skipped."""
    base = os.path.join(package_prefix(package), "lib", package)
    paths = []
    for folder, subfolders, files in os.walk(base):
        subfolders[:] = sorted(d for d in subfolders if not d.startswith("."))
        for name in sorted(files):
            path = os.path.join(folder, name)
            if os.access(path, os.X_OK):
                paths.append(path)
    return paths


def executable_path(package, executable):
    """The one executable named `executable` of `package`; CliError when there is none or
    more than one."""
    matches = [p for p in executable_paths(package) if os.path.basename(p) == executable]
    if not matches:
        raise CliError(f"No executable '{executable}' found in package '{package}'")
    if len(matches) > 1:
        raise CliError("Multiple executables found:" + "".join(f"\n- {p}" for p in matches))
    return matches[0]
