"""What trinocular.estimate(triplets) gives with no options, on the real VGG sets
with published cameras (clean, and with 25% of the triplets replaced by wrong matches),
on garbage, and the same cameras through C, Python and the CLI."""
import json
import subprocess

import numpy as np
import pytest

import trinocular as trn

SETS = {"vgg-model-house": 10, "vgg-corridor": 11, "vgg-merton-college-i": 3, "vgg-wadham-college": 5}
TRIPLES = [(name, (a, a + 1, a + 2)) for name, v in SETS.items() for a in range(v - 2)]
TRIPLES += [("vgg-wadham-college", (0, 2, 4))]  # 15 points


def sampson_sq(C, t):
    return (np.asarray(trn.Model.from_cameras(C).residuals(t, kind="sampson")).reshape(len(t), -1) ** 2).sum(1)


def clean_set(P, t):
    """The triplets the published cameras explain: within 3.58 sigma (from the median) of
    the BA from them."""
    C = trn.bundle_adjust(P, t)[0]
    s = sampson_sq(C, t)
    return s <= (3.58 ** 2) * np.median(s) / 2.366


def inject(t, frac, seed):
    rng = np.random.default_rng(seed)
    t = t.copy()
    n = len(t)
    bad = rng.permutation(n)[: int(round(frac * n))]
    for k in bad:
        j = rng.integers(3)
        t[k, 2 * j:2 * j + 2] = t[(k + 1 + rng.integers(n - 1)) % n, 2 * j:2 * j + 2]
    wrong = np.zeros(n, bool)
    wrong[bad] = True
    return t, wrong


@pytest.mark.parametrize("name,views", TRIPLES, ids=[f"{n[4:]}-{''.join(map(str, v))}" for n, v in TRIPLES])
@pytest.mark.parametrize("frac", [0.0, 0.25])
def test_default_on_real_triplets(data_dir, name, views, frac):
    t, P = trn.vgg_triplets(data_dir / name, views)
    clean = clean_set(P, t)
    u, wrong = inject(t, frac, 1000 + views[0])
    keep = clean & ~wrong
    e = trn.estimate(u)
    # the fit is at the optimum of the set it chose: within 1% (clean) / 2% (25% wrong) of
    # BA from the published cameras on that set (measured <= 0.25% on every triple,
    # bench/real_triplets.py)
    own = u[e.inliers]
    ref = trn.geometric_error(trn.bundle_adjust(P, own)[0], own)
    assert trn.geometric_error(e.cameras, own) <= (1.01 if frac == 0 else 1.02) * ref
    # and the set is the published cameras' one: >= 95% of their clean set kept (measured
    # >= 97.4%), no injected wrong match kept (measured 0)
    assert e.inliers[keep].mean() >= 0.95
    assert (e.inliers & wrong).sum() <= max(1, 0.01 * wrong.sum())
    assert e.ransac["noise"] > 0 and e.ransac["threshold"] == pytest.approx(3.58 * e.ransac["noise"], rel=0.01)


def test_garbage_is_refused():
    rng = np.random.default_rng(5)
    for n in (30, 1000):
        with pytest.raises(trn.Error) as exc:
            trn.estimate(rng.uniform(0, 640, size=(n, 6)))
        assert exc.value.status == 13 and "NO_CONSENSUS" in str(exc.value)


def test_options_pass_through():
    _, _, t = trn.synthetic_scene(n=60, seed=3, noise=1.0)
    e = trn.estimate(t, ransac_threshold=3.0)
    assert e.ransac["threshold"] == 3.0
    assert e.ransac["winner"] in ("sampled", "plane-and-parallax", "linear")
    with pytest.raises(trn.Error):
        trn.estimate(t, min_inlier_ratio=2.0)
    with pytest.raises(trn.Error):
        trn.estimate(t, max_threshold="wide")
    with pytest.raises(trn.Error):
        trn.estimate(t, ransac_threshold=-1.0)
    # a consensus of all 60 needs min_inlier_ratio 1: met on clean data
    assert trn.estimate(t, min_inlier_ratio=0.9).inliers.sum() >= 54


def test_cli_python_same_cameras(tmp_path):
    _, _, t = trn.synthetic_scene(n=80, seed=11, noise=1.0)
    t, _ = inject(t, 0.2, 4)
    path = tmp_path / "t.txt"
    np.savetxt(path, t, fmt="%.17g")
    from trinocular.experiments import command

    cli = command()
    out = subprocess.run([cli, "estimate", str(path), "--json"], capture_output=True, text=True, check=True)
    j = json.loads(out.stdout)
    e = trn.estimate(t)
    np.testing.assert_allclose(np.array(j["cameras"]).reshape(3, 3, 4), e.cameras, rtol=0, atol=1e-12)
    assert j["inliers"] == e.inliers.sum()
    assert j["robust"]["winner"] == e.ransac["winner"]
    assert j["robust"]["threshold_px"] == pytest.approx(e.ransac["threshold"], rel=1e-9)  # printed %.10g
