import os
import sys
from pathlib import Path

import pytest

# Always test this checkout's package (an installed trinocular, even an editable install
# of another clone, must not shadow it).
_PY = Path(__file__).resolve().parents[2] / "python"
sys.path.insert(0, str(_PY))


@pytest.fixture(scope="session")
def data_dir():
    """The folder named by TRINOCULAR_DATA, else the repository's data/. Missing: a loud
    skip, or a failure under CI."""
    root = os.environ.get("TRINOCULAR_DATA") or str(Path(__file__).resolve().parents[2] / "data")
    if root and Path(root).is_dir():
        return Path(root)
    msg = f"TRINOCULAR_DATA is not set to a folder (got {root!r}): real-data tests cannot run"
    if os.environ.get("CI") or os.environ.get("TRINOCULAR_REQUIRE_DATA"):
        pytest.fail(msg)
    pytest.skip(msg)
