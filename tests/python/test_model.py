"""pytest suite for trinocular.Model (PHT §3-4, App. III). Oracles: closed forms for a
simple rig, the textbook fundamental matrix, the known-answer vectors."""
import json
import re
from pathlib import Path

import numpy as np
import pytest

import trinocular as t

DOCS = Path(__file__).resolve().parents[2] / "docs" / "model.md"
rng = np.random.default_rng(7)


def textbook_F(Pi, Pj):
    c = np.linalg.svd(Pj)[2][-1]
    e = Pi @ c
    ex = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
    return ex @ Pi @ np.linalg.pinv(Pj)


def unit(F):
    F = np.asarray(F, float) / np.linalg.norm(F)
    return F * np.sign(F.flat[np.abs(F).argmax()])


# ------------------------------------------------------------------ known answers


def test_known_answer_vectors(data_dir):
    d = json.loads((data_dir / "vectors" / "trinocular-vectors.json").read_text())
    for cam in d["cameras"]:
        m = t.Model.from_cameras(cam["P"], x0=cam["x0"])
        assert not m.collinear
        for name in ("F12", "F13", "F23"):
            i, j = int(name[1]), int(name[2])
            np.testing.assert_allclose(unit(m.fundamental(i, j)), cam[name], atol=1e-12)
        tr = np.array(cam["triplets"])
        # the vectors are absolute distances in px, printed with ~1e-13 relative precision
        np.testing.assert_allclose(np.abs(m.epipolar_distances(tr)), cam["epipolar_distances"], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(np.abs(m.trinocular_distances(tr)), cam["trinocular_distances"], rtol=1e-9, atol=1e-9)


# ------------------------------------------------------------------ the worked example


def rig():
    P = np.array([np.c_[np.eye(3), -np.array(c, float)] for c in [(0, 0, 0), (1, 0, 0), (0, 1, 0)]])
    return P, np.array([0, 0, 1, 0.0])


def closed_forms(tr):
    x1, y1, x2, y2, x3, y3 = tr

    def meet(p, d, q, e):
        s, _ = np.linalg.solve(np.c_[d, -np.asarray(e)], np.subtract(q, p))
        return np.add(p, s * np.asarray(d))

    o, a, b = np.zeros(2), np.array([1.0, 0]), np.array([0, 1.0])
    p = meet(a, [x2, y2], b, [x3, y3])
    tr1 = (x1 * p[1] - y1 * p[0]) / np.hypot(*p)
    p = meet(o, [x1, y1], b, [x3, y3])
    tr2 = ((p[0] - 1) * y2 - p[1] * x2) / np.hypot(p[0] - 1, p[1])
    p = meet(o, [x1, y1], a, [x2, y2])
    tr3 = (p[0] * y3 - (p[1] - 1) * x3) / np.hypot(p[0], p[1] - 1)
    e23 = (x2 + y2 - x3 - y3) / np.sqrt(2)
    epi = np.abs([y1 - y2, x1 - x3, e23, y2 - y1, x3 - x1, e23])
    return epi, np.abs([tr1, tr2, tr3])


def doc_table():
    rows = {}
    for line in DOCS.read_text().splitlines():
        m = re.match(r"\|\s*([A-Za-z0-9 ()]+?)\s*\|\s*([-0-9. /e]+?)\s*\|$", line)
        if m:
            rows[m.group(1)] = m.group(2)
    return rows


def test_worked_example():
    rows = doc_table()
    P, x0 = rig()
    X = np.array([0.2, 0.3, 4.0, 1.0])
    clean = np.concatenate([(p @ X)[:2] / (p @ X)[2] for p in P])
    tr = clean + np.array([0.01, -0.02, 0.015, 0.005, -0.01, 0.02])
    np.testing.assert_allclose([float(v) for v in rows["triplet"].split()], tr, atol=1e-15)
    epi, tri = closed_forms(tr)
    names_e = ["Epi12", "Epi13", "Epi23", "Epi21", "Epi31", "Epi32"]
    names_t = ["Tr1", "Tr2", "Tr3"]
    np.testing.assert_allclose([float(rows[n]) for n in names_e], epi, atol=1e-12)
    np.testing.assert_allclose([float(rows[n]) for n in names_t], tri, atol=1e-12)
    m = t.Model.from_cameras(P, x0=x0)
    np.testing.assert_allclose(np.abs(m.epipolar_distances(tr)[0]), epi, atol=1e-12)
    np.testing.assert_allclose(np.abs(m.trinocular_distances(tr)[0]), tri, atol=1e-12)
    F = m.fundamental(1, 2)
    F = F / F.flat[np.abs(F).argmax()]
    doc_F = np.array([[float(v) for v in r.split()] for r in rows["F12 (largest entry 1)"].split("/")])
    np.testing.assert_allclose(F, doc_F, atol=1e-12)
    np.testing.assert_allclose(m.x0, x0, atol=1e-15)
    assert m.chart is None  # one orientation: no chart for the minimal form
    with pytest.raises(t.Error) as err:
        m.to_params("minimal")
    assert err.value.status == 7
    assert m.converges(clean) and not m.converges(tr)


# ------------------------------------------------------------------ synthetic scenes


@pytest.mark.parametrize("collinear", [False, True])
def test_noiseless_scenes(collinear):
    worst = 0.0
    for seed in range(100):
        P, X, tr = t.synthetic_scene(20, seed, collinear=collinear)
        m = t.Model.from_cameras(P)
        assert m.collinear == collinear
        e, d = m.epipolar_distances(tr), m.trinocular_distances(tr)
        assert e.shape == (20, 6) and d.shape == (20, 6 if collinear else 3)
        worst = max(worst, np.abs(e).max(), np.abs(d).max())
        assert all(m.converges(r) for r in tr[:5])
    assert worst < 1e-10


@pytest.mark.parametrize("collinear", [False, True])
def test_fundamental_and_cameras(collinear):
    for seed in range(20):
        P, X, tr = t.synthetic_scene(20, seed, collinear=collinear)
        m = t.Model.from_cameras(P)
        for i in (1, 2, 3):
            for j in (1, 2, 3):
                if i != j:
                    np.testing.assert_allclose(unit(m.fundamental(i, j)), unit(textbook_F(P[i - 1], P[j - 1])),
                                               atol=1e-10)
        back = m.cameras()
        for j in range(3):
            np.testing.assert_allclose(unit(back[j]), unit(P[j]), atol=1e-12)
        u = np.r_[tr[0, 2:4], 1.0]
        np.testing.assert_allclose(m.epipolar_line(1, 2, u), m.fundamental(1, 2) @ u)


def test_trinocular_lines_and_distance():
    P, X, tr = t.synthetic_scene(5, 3)
    m = t.Model.from_cameras(P)
    u = [np.r_[tr[0, 2 * j:2 * j + 2], 1.0] + [0.3, -0.2, 0] for j in range(3)]
    L = m.trinocular_lines(*u)
    assert L.shape == (3, 3)
    row = np.concatenate([x[:2] for x in u])
    d = m.trinocular_distances(row)[0]
    for q in range(3):
        assert t.point_line_distance(u[q], L[q]) == pytest.approx(d[q], rel=1e-14)
    Pc, Xc, trc = t.synthetic_scene(5, 3, collinear=True)
    assert t.Model.from_cameras(Pc).trinocular_lines(*u).shape == (6, 3)


def test_convergence_reasons():
    P, X, tr = t.synthetic_scene(5, 4)
    m = t.Model.from_cameras(P)
    assert m.convergence(tr[0]) == t.Convergence.CONVERGENT
    bad = tr[0] + [3, 0, 0, 0, 0, 0]
    assert m.convergence(bad) == t.Convergence.EPIPOLAR
    assert not m.converges(bad)
    assert "skew" in t.Convergence.EPIPOLAR.description


# ------------------------------------------------------------------ parameters


@pytest.mark.parametrize("collinear", [False, True])
def test_params_round_trip(collinear):
    for seed in range(20):
        P, X, tr = t.synthetic_scene(20, seed, collinear=collinear)
        m = t.Model.from_cameras(P)
        assert m.chart is not None
        p = m.to_params("minimal")
        assert p.shape == ((16,) if collinear else (18,))
        assert t.param_count("minimal", collinear) == p.size
        n = m.normal_form()
        back = t.Model.from_params(p, "minimal", collinear=collinear, chart=m.chart, H=n.H)
        np.testing.assert_array_equal(back.pi, n.pi)
        np.testing.assert_allclose(back.cameras(), n.cameras(), atol=1e-15)
        noisy = tr + rng.normal(size=tr.shape)
        np.testing.assert_allclose(np.abs(n.epipolar_distances(noisy)), np.abs(m.epipolar_distances(noisy)),
                                   atol=1e-9)
        rebuilt = t.Model.from_cameras(P, x0=n.x0, x3=n.x3 if collinear else None, collinear=collinear)
        np.testing.assert_allclose(np.abs(rebuilt.trinocular_distances(noisy)),
                                   np.abs(n.trinocular_distances(noisy)), rtol=1e-8, atol=1e-8)
        f = m.to_params("full")
        assert f.shape == (27,)
        np.testing.assert_array_equal(t.Model.from_params(f, "full", collinear=collinear).pi, m.pi)
        chart, q = m.best_chart()
        assert chart == m.chart and 0 < q <= 1
        assert m.chart_quality(chart) == q
        assert m.general_configuration()[0]


def test_model_errors():
    P, X, tr = t.synthetic_scene(5, 1)
    with pytest.raises(t.Error):
        t.Model.from_cameras(P[:2])
    Pn = P.copy()
    Pn[1, 2, 3] = np.nan
    with pytest.raises(t.Error) as err:
        t.Model.from_cameras(Pn)
    assert err.value.status == 4
    Pd = P.copy()
    Pd[1] = 2 * P[0]
    with pytest.raises(t.Error) as err:
        t.Model.from_cameras(Pd)
    assert err.value.status == 7
    Pr = P.copy()
    Pr[2, 2] = Pr[2, 0] + Pr[2, 1]
    with pytest.raises(t.Error) as err:
        t.Model.from_cameras(Pr)
    assert err.value.status == 7
    Pc, _, _ = t.synthetic_scene(5, 1, collinear=True)
    with pytest.raises(t.Error):
        t.Model.from_cameras(Pc, collinear=False)
    m = t.Model.from_cameras(P)
    for bad in (lambda: m.fundamental(1, 1), lambda: m.fundamental(0, 2), lambda: m.epipolar_distances(np.ones((3, 5))),
                lambda: m.to_params("half"), lambda: m.to_params("minimal", chart=(0, 1, 2)),
                lambda: m.convergence(np.ones((2, 6))), lambda: t.Model.from_params(np.ones(17), "minimal"),
                lambda: t.synthetic_scene(0), lambda: t.synthetic_scene(5, colour=1),
                lambda: t.synthetic_scene(5, radius=50)):
        with pytest.raises(t.Error):
            bad()
    with pytest.raises(t.Error) as err:
        m.epipolar_distances(np.r_[tr[0, :5], np.inf])
    assert err.value.status == 4
    assert m.epipolar_distances(np.empty((0, 6))).shape == (0, 6)


@pytest.mark.parametrize("collinear", [False, True])
def test_minimal_round_trip_as_written(collinear):
    """``Model.from_params(m.to_params('minimal'), kind='minimal', collinear=...)`` gives the
    model back (its normal form: the same pi and H), on random models of both kinds, whatever
    chart the model's own is; before, from_params read the numbers in chart (3, 3, 3) with H = I,
    and the epipolar distances moved by up to 3e5 px."""
    charts = set()
    for seed in range(30):
        P, X, tr = t.synthetic_scene(20, 100 + seed, collinear=collinear)
        m = t.Model.from_cameras(P)
        charts.add(m.chart)
        back = t.Model.from_params(m.to_params("minimal"), kind="minimal", collinear=collinear)
        n = m.normal_form()
        np.testing.assert_array_equal(back.pi, n.pi)
        np.testing.assert_array_equal(back.H, n.H)
        noisy = tr + rng.normal(size=tr.shape)
        np.testing.assert_allclose(np.abs(back.epipolar_distances(noisy)), np.abs(m.epipolar_distances(noisy)),
                                   rtol=1e-7, atol=1e-7)  # signed: the normal form may flip a sign
        full = t.Model.from_params(m.to_params("full"), kind="full")
        np.testing.assert_array_equal(full.pi, m.pi)
        np.testing.assert_array_equal(full.H, m.H)
    assert len(charts) > 1 or (3, 3, 3) not in charts  # the round trip was tried off chart (3, 3, 3)
    p = m.to_params("minimal")
    assert type(p + 0.0) is np.ndarray and type(p[:3]) is np.ndarray  # arithmetic and slices: plain arrays
    with pytest.raises(t.InputError, match="kind"):
        t.Model.from_params(p, kind="full")
    with pytest.raises(t.InputError, match="collinear"):
        t.Model.from_params(p, kind="minimal", collinear=not collinear)
