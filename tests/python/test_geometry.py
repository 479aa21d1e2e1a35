"""pytest suite for the line geometry binding (PHT §2). Oracles are numpy formulas
written here (determinants, cross products), independent of the C code."""
import json
import re

import numpy as np
import pytest

import trinocular as t

TOL = 1e-9
rng = np.random.default_rng(20260)


def lines_of(points_pairs):
    return [t.plucker(x, y) for x, y in points_pairs]


def ref_plucker(x, y):
    return np.r_[x[3] * y[:3] - y[3] * x[:3], np.cross(x[:3], y[:3])]


def ref_minors(a, b, c):
    M = np.c_[a, b, c]
    rows = [(4, 5, 6), (2, 3, 4), (3, 1, 5), (1, 2, 6)]
    return np.array([np.linalg.det(M[[i - 1, j - 1, k - 1], :]) for i, j, k in rows])


# ------------------------------------------------------------------ known answers


def test_known_answer_vectors(data_dir):
    """Conventions pinned by the independent vectors of ../shared/data/vectors."""
    d = json.loads((data_dir / "vectors" / "trinocular-vectors.json").read_text())
    assert len(d["lines"]) >= 5
    for case in d["lines"]:
        xy = t.plucker(case["x"], case["y"])
        zw = t.plucker(case["z"], case["w"])
        ab = t.plucker(case["a"], case["b"])
        np.testing.assert_allclose(xy, case["plucker_xy"], rtol=0, atol=1e-13)
        assert t.bilinear(xy, zw) == pytest.approx(case["bilinear_xy_zw"], abs=1e-12)
        np.testing.assert_allclose(t.join_matrix(xy), case["join_xy"], rtol=0, atol=1e-13)
        np.testing.assert_allclose(t.line_minors(xy, zw, ab), case["minors_T0_T3"], rtol=0, atol=1e-12)


# ------------------------------------------------------------------ Eq. 1, 2, 3


def test_plucker_and_bilinear():
    for _ in range(100):
        x, y, z, w = rng.normal(size=(4, 4))
        l, m = t.plucker(x, y), t.plucker(z, w)
        np.testing.assert_allclose(l, ref_plucker(x, y), rtol=0, atol=1e-14 * np.linalg.norm(l))
        assert abs(t.bilinear(l, l)) <= 1e-15 * l @ l
        assert t.is_line(l)
        # (x∨y | z∨w) = -det[x y z w]
        assert t.bilinear(l, m) == pytest.approx(-np.linalg.det(np.c_[x, y, z, w]), abs=1e-13)
        assert not t.lines_coplanar(l, m)
        assert t.lines_coplanar(l, t.plucker(x, z))


def test_join_matrix():
    for _ in range(50):
        x, y, z = rng.normal(size=(3, 4))
        xi = t.plucker(x, y)
        J = t.join_matrix(xi)
        assert J.shape == (4, 4)
        np.testing.assert_array_equal(J, -J.T)
        s = np.linalg.svd(J, compute_uv=False)
        np.testing.assert_allclose(s, [np.linalg.norm(xi)] * 2 + [0, 0], atol=1e-13)
        p = 0.3 * x - 1.7 * y
        assert np.linalg.norm(J @ p) <= 1e-14 * np.linalg.norm(xi) * np.linalg.norm(p)
        assert t.point_on_line(xi, p)
        assert not t.point_on_line(xi, z)
        plane = t.plane_through_line_point(xi, z)
        np.testing.assert_allclose(plane, J @ z, rtol=1e-14, atol=1e-14)
        for q in (x, y, z):
            assert abs(plane @ q) <= 1e-13 * np.linalg.norm(plane) * np.linalg.norm(q)


def test_ray():
    for _ in range(50):
        c, u = rng.normal(size=4), rng.normal(size=3)
        Pi = rng.normal(size=(4, 3))
        xi = t.ray(c, Pi, u)
        np.testing.assert_allclose(xi, ref_plucker(c, Pi @ u), atol=1e-13)
        assert t.point_on_line(xi, c) and t.point_on_line(xi, Pi @ u)


def test_line_minors_single_and_batch():
    for _ in range(50):
        a, b, c = rng.normal(size=(3, 6))  # any 6-vectors
        np.testing.assert_allclose(t.line_minors(a, b, c), ref_minors(a, b, c), atol=1e-13)
    n = 33
    A, B, C = rng.normal(size=(3, n, 6))
    T = t.line_minors(A, B, C)
    assert T.shape == (n, 4)
    for k in range(n):
        np.testing.assert_array_equal(T[k], t.line_minors(A[k], B[k], C[k]))
    # a single line broadcast against a batch
    Tb = t.line_minors(A, B[0], C)
    for k in range(n):
        np.testing.assert_array_equal(Tb[k], t.line_minors(A[k], B[0], C[k]))
    # non-contiguous input is accepted (copied)
    wide = rng.normal(size=(n, 12))
    np.testing.assert_array_equal(t.line_minors(wide[:, ::2], B, C), t.line_minors(wide[:, ::2].copy(), B, C))
    assert t.line_minors(np.empty((0, 6)), B[:0], C[:0]).shape == (0, 4)


@pytest.mark.parametrize("j", [0, 1, 2, 3])
def test_lemma3(j):
    """A transversal through x_j makes T_j = 0; the other minors stay non-zero."""
    xj = np.zeros(4)
    xj[3 if j == 0 else j - 1] = 1.0
    for _ in range(20):
        P = rng.normal(size=4)
        lines = [t.plucker(s * xj + r * P, rng.normal(size=4)) for s, r in rng.normal(size=(3, 2))]
        T = t.line_minors(*lines)
        scale = np.prod([np.linalg.norm(l) for l in lines])
        for m in range(4):
            if m == j:
                assert abs(T[m]) / scale < 1e-14
            else:
                assert abs(T[m]) / scale > 1e-8


# ------------------------------------------------------------------ Lemma 1, Prop. 2


def constructed(config, H=None):
    P = rng.normal(size=(6, 4))
    P[5] = 0.7 * P[1] - 1.3 * P[2]
    if H is not None:
        P = P @ H.T
    pairs = {
        0: [(0, 1), (2, 3), (0, 1)],
        1: [(0, 1), (0, 2), (0, 3)],
        2: [(0, 1), (0, 2), (0, 5)],
        3: [(0, 1), (1, 2), (2, 0)],
        4: [(3, 0), (0, 1), (1, 4)],
        5: [(0, 3), (0, 4), (1, 2)],
        6: [(0, 1), (2, 3), (4, 5)],
    }[config]
    return [t.plucker(P[i], P[k]) for i, k in pairs]


@pytest.mark.parametrize("config", range(7))
def test_classify_constructed(config):
    for trial in range(30):
        H = np.eye(4) + 0.4 * rng.normal(size=(4, 4)) if trial % 2 else None
        lines = constructed(config, H)
        scales = 10.0 ** rng.uniform(-3, 3, size=3) * rng.choice([-1, 1], size=3)
        lines = [s * l for s, l in zip(scales, lines)]
        got = t.classify_lines(*lines, tol=TOL)
        assert isinstance(got, t.LineConfig) and got == config
        if config == 0:
            with pytest.raises(t.Error) as err:
                t.lines_converge(*lines)
            assert err.value.status == 7 and "DEGENERATE" in str(err.value)
        else:
            ok, point = t.lines_converge(*lines, tol=TOL)
            assert ok == (config <= 2)
            assert (point is None) == (not ok)


@pytest.mark.parametrize("config", range(7))
def test_examples_and_strings(config):
    for seed in range(20):
        lines = t.line_config_example(config, seed)
        assert lines.shape == (3, 6)
        assert t.classify_lines(*lines) == config
    np.testing.assert_array_equal(t.line_config_example(config, 5), t.line_config_example(config, 5))
    assert t.line_config_string(config) != t.line_config_string((config + 1) % 7)
    assert t.transversal_family_string(1) == "a bundle of lines"


def test_converge_point():
    for _ in range(30):
        P = rng.normal(size=4)
        lines = [t.plucker(P, rng.normal(size=4)) for _ in range(3)]
        ok, point = t.lines_converge(*lines)
        assert ok
        assert np.linalg.norm(point) == pytest.approx(1.0, abs=1e-14)
        cos = abs(point @ P) / np.linalg.norm(P)
        assert cos == pytest.approx(1.0, abs=1e-12)
        assert np.abs(point).argmax() == np.argmax(point)  # largest entry positive


def test_trifocal_plane_counterexample():
    """PHT Fig. 1 right: rays in the trifocal plane, pairwise coplanar, not convergent."""
    for _ in range(20):
        c = rng.normal(size=(3, 4))
        Pi = rng.normal(size=(3, 4, 3))
        tau = np.linalg.svd(c)[2][-1]  # plane through the three pinholes
        rays = []
        for j in range(3):
            u = np.cross(Pi[j].T @ tau, rng.normal(size=3))  # Pi u lies in tau
            rays.append(t.ray(c[j], Pi[j], u))
        for a in range(3):
            for b in range(a + 1, 3):
                assert t.lines_coplanar(rays[a], rays[b])
        assert t.classify_lines(*rays) == t.LineConfig.TRIANGLE
        assert t.lines_converge(*rays) == (False, None)


# ------------------------------------------------------------------ errors


def test_error_type_and_messages():
    assert issubclass(t.Error, ValueError)
    with pytest.raises(t.Error) as err:
        t.plucker([1, 2, 3, 4], [2, 4, 6, 8])
    assert err.value.status == 7
    assert "TRN_ERR_DEGENERATE" in str(err.value) and "plucker" in str(err.value)
    assert t.status_string(0).startswith("TRN_OK")
    assert t.status_string(999) == "unknown"


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite(bad):
    l, m, n = t.line_config_example(1, 3)
    lb = l.copy()
    lb[2] = bad
    calls = [
        lambda: t.bilinear(lb, m),
        lambda: t.is_line(lb),
        lambda: t.join_matrix(lb),
        lambda: t.line_minors(lb, m, n),
        lambda: t.line_minors(np.stack([l, lb]), m, n),
        lambda: t.classify_lines(lb, m, n),
        lambda: t.lines_converge(l, m, lb),
        lambda: t.plucker([1, bad, 0, 1], [0, 0, 1, 1]),
        lambda: t.ray([1, 0, 0, 1], np.eye(4, 3), [bad, 0, 1]),
    ]
    for call in calls:
        with pytest.raises(t.Error) as err:
            call()
        assert err.value.status == 4


def test_not_a_line_and_zero():
    v = np.array([1.0, 0, 0, 1, 0, 0])
    l, m, n = t.line_config_example(6, 1)
    for call in (lambda: t.join_matrix(v), lambda: t.classify_lines(l, m, v), lambda: t.lines_converge(v, m, n)):
        with pytest.raises(t.Error) as err:
            call()
        assert err.value.status == 6
    assert not t.is_line(v)
    with pytest.raises(t.Error) as err:
        t.classify_lines(l, np.zeros(6), n)
    assert err.value.status == 5
    with pytest.raises(t.Error) as err:
        t.classify_lines(l, m, n, tol=-1.0)
    assert err.value.status == 2


@pytest.mark.parametrize(
    "call",
    [
        lambda: t.plucker([1, 2, 3], [1, 2, 3, 4]),
        lambda: t.plucker(np.ones((2, 4)), [1, 2, 3, 4]),
        lambda: t.bilinear(np.ones(5), np.ones(6)),
        lambda: t.join_matrix(np.ones((6, 1))),
        lambda: t.ray([1, 0, 0, 1], np.eye(3), [1, 0, 1]),
        lambda: t.line_minors(np.ones((3, 5)), np.ones(6), np.ones(6)),
        lambda: t.line_minors(np.ones((3, 6)), np.ones((4, 6)), np.ones(6)),
        lambda: t.line_minors(np.ones((2, 3, 6)), np.ones(6), np.ones(6)),
        lambda: t.classify_lines(np.ones(6), np.ones(6), "abcdef"),
        lambda: t.lines_converge(np.ones(6) * 1j, np.ones(6), np.ones(6)),
        lambda: t.classify_lines(*t.line_config_example(1), tol="small"),
        lambda: t.line_config_example(1, seed=-1),
        lambda: t.line_config_example(9),
    ],
)
def test_wrong_shapes_and_types(call):
    with pytest.raises(t.Error):
        call()


def test_integer_and_list_input():
    np.testing.assert_array_equal(t.plucker([1, 0, 0, 1], [0, 1, 0, 1]), [-1.0, 1.0, 0.0, 0.0, 0.0, 1.0])


def test_version():
    assert re.fullmatch(r"\d+\.\d+\.\d+", t.version())
    assert t.__version__ == t.version()
    assert "lapacke" in t.build_features()
