"""Every example under examples/python runs and checks its own results (exit 0). The
OpenCV one needs cv2, which CI installs (opencv-python-headless); without it that test is
skipped and says why. The C example is run by ctest (test_example_c)."""
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import trinocular as trn

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "python"


def run_example(name):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(trn.__file__).resolve().parents[1]) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, env=env,
                          timeout=300)


@pytest.mark.parametrize("name", ["estimate_numpy.py", "calibrate_ring.py"])
def test_example_runs(name):
    out = run_example(name)
    assert out.returncode == 0, out.stderr


def test_opencv_example():
    if importlib.util.find_spec("cv2") is None:
        if os.environ.get("CI"):
            pytest.fail("cv2 is not installed under CI (scripts/install-deps.sh installs it)")
        pytest.skip("cv2 is not installed")
    out = run_example("opencv_three_views.py")
    assert out.returncode == 0, out.stderr
    assert "reproject into view 3" in out.stdout


class _KP:
    def __init__(self, x, y):
        self.pt = (x, y)


class _M:
    def __init__(self, q, t, d=0.0):
        self.queryIdx, self.trainIdx, self.distance = q, t, d


def test_triplets_from_matches_without_opencv():
    k1 = [_KP(0, 0), _KP(1, 1), _KP(2, 2)]
    k2 = [_KP(10, 10), _KP(11, 11)]
    k3 = [_KP(20, 20), _KP(21, 21)]
    t, idx = trn.triplets_from_matches(k1, k2, k3, [_M(0, 1), _M(2, 0, 5.0), _M(2, 1, 1.0)], [_M(1, 0)])
    # 0 -> 1 -> 0 and 2 -> 1 (the better of its two matches) -> 0
    assert idx.tolist() == [[0, 1, 0], [2, 1, 0]]
    np.testing.assert_array_equal(t[0], [0, 0, 11, 11, 20, 20])
    with pytest.raises(trn.Error, match="out of range"):
        trn.triplets_from_matches(k1, k2, k3, [_M(5, 0)], [])
    with pytest.raises(trn.Error, match="keypoints"):
        trn.triplets_from_matches([1, 2], k2, k3, [], [])
    with pytest.raises(trn.Error, match="shape"):
        trn.opencv_cameras(np.zeros((2, 3, 4)))
