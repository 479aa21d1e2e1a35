"""`python -m trinocular ARGS...` runs the `trinocular` command (built beside the library
this package loaded, or on PATH) with ARGS and exits with its exit code."""
import subprocess
import sys

from ._lib import Error
from .experiments import command


def main() -> int:
    try:
        exe = command()
    except Error as exc:
        print(exc, file=sys.stderr)
        return 2
    return subprocess.call([exe, *sys.argv[1:]])


def main_exit() -> None:
    """The console script `trinocular` of an installed wheel."""
    sys.exit(main())


if __name__ == "__main__":
    main_exit()
