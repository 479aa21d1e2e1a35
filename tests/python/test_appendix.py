"""PHT Appendices I and II through the binding: the join-matrix system (Eq. 19),
reduced minors (Eq. 20-21), Prop. B and the ambiguity family of Prop. A.
Oracles are numpy formulas written here (determinants, SVD), independent of the C code."""
import numpy as np
import pytest

import trinocular as t

TOL = 1e-9
rng = np.random.default_rng(20261)
PAPER_C = [np.array(c, float) for c in [(1, 0, 1, 1), (0, 1, 1, 1), (1, 1, 0, 1)]]
FUNDAMENTAL = [np.array([0, 0, 0, 1.0]), *np.eye(4)[:3]]


def ref_plucker(x, y):
    return np.r_[x[3] * y[:3] - y[3] * x[:3], np.cross(x[:3], y[:3])]


def ref_join(xi):
    u, v = xi[:3], xi[3:]
    return np.array([[0, -u[2], u[1], v[0]], [u[2], 0, -u[0], v[1]],
                     [-u[1], u[0], 0, v[2]], [-v[0], -v[1], -v[2], 0]])


def row(xi, r):
    return ref_join(xi).T @ FUNDAMENTAL[r]


def bil(a, b):
    return a[:3] @ b[3:] + a[3:] @ b[:3]


def D(L, a, b, c):
    return np.linalg.det(L[[a - 1, b - 1, c - 1], :])


def random_line():
    return ref_plucker(rng.normal(size=4), rng.normal(size=4))


def test_reduced_minors_eq20_eq21():
    for _ in range(50):
        lam, mu, nu = random_line(), random_line(), random_line()
        s = np.linalg.norm(lam) * np.linalg.norm(mu) * np.linalg.norm(nu)
        A = {(k, l): t.reduced_minor(lam, mu, nu, 1, 2, k, l) for k in range(4) for l in range(4)}
        for (k, l), a in A.items():
            lit = np.linalg.det(np.array([row(lam, 1), row(lam, 2), row(mu, k), row(nu, l)])) / lam[2]
            assert abs(a - lit) <= 1e-10 * s * np.linalg.norm(lam) / abs(lam[2])
        L = np.c_[lam, mu, nu]
        assert A[1, 1] == pytest.approx(-D(L, 2, 3, 4), abs=1e-12 * s)
        assert A[2, 2] == pytest.approx(-D(L, 3, 1, 5), abs=1e-12 * s)
        assert A[1, 2] + A[2, 1] == pytest.approx(D(L, 1, 3, 4) - D(L, 2, 3, 5), abs=1e-12 * s)
        rhs = lam[2] * bil(mu, nu) - mu[2] * bil(nu, lam) - nu[2] * bil(lam, mu)
        assert A[1, 2] - A[2, 1] == pytest.approx(rhs, abs=1e-12 * s)
        # any other pair of rows divided by (λ | x_i ∨ x_j) gives the same value
        for i, j in [(0, 1), (0, 3), (2, 3), (3, 1)]:
            d = bil(lam, ref_plucker(FUNDAMENTAL[i], FUNDAMENTAL[j]))
            lit = np.linalg.det(np.array([row(lam, i), row(lam, j), row(mu, 2), row(nu, 0)])) / d
            a = t.reduced_minor(lam, mu, nu, i, j, 2, 0)
            assert a == pytest.approx(A[2, 0], abs=1e-13 * s)
            assert abs(a - lit) <= 1e-10 * s * np.linalg.norm(lam) / abs(d)


def test_join_system_against_numpy_svd_and_prop2():
    for config in range(7):
        for seed in range(200):
            lines = t.line_config_example(config, seed)
            M = np.vstack([ref_join(x / np.linalg.norm(x)) for x in lines])
            s = np.linalg.svd(M, compute_uv=False)
            conv, point = t.join_system_converges(*lines)
            assert conv == (s[3] / np.sqrt(3) <= TOL)
            if config in (1, 2):
                assert conv
                assert np.linalg.norm(M @ point) <= 1e-13
                ok, p2 = t.lines_converge(*lines)
                assert ok and np.allclose(point, p2, atol=1e-12)
            elif config >= 3:
                assert not conv and point is None
                assert t.lines_converge(*lines) == (False, None)
            if config > 0:
                ok, pair = t.reduced_minors_converge(*lines)
                assert ok == conv and 0 <= pair[0] < pair[1] <= 3


def test_join_system_errors():
    lam = random_line()
    with pytest.raises(t.Error, match="TRN_ERR_DEGENERATE"):
        t.join_system_converges(lam, 2 * lam, -lam)
    with pytest.raises(t.Error, match="shape"):
        t.join_system_converges(lam[:5], lam, lam)
    with pytest.raises(t.Error, match="real numbers"):
        t.join_system_converges(["a"] * 6, lam, lam)
    with pytest.raises(t.Error, match="TRN_ERR_NOT_A_LINE"):
        t.join_system_converges(np.arange(6.0), lam, random_line())
    with pytest.raises(t.Error):
        t.join_system_converges(np.full(6, np.nan), lam, random_line())
    with pytest.raises(t.Error):
        t.join_system_converges(lam, random_line(), random_line(), tol=-1)


def test_reduced_minor_and_prop_b_errors():
    a, b, c = random_line(), random_line(), random_line()
    for bad in [(1, 1, 0, 0), (0, 4, 0, 0), (1, 2, -1, 0)]:
        with pytest.raises(t.Error, match="TRN_ERR_INVALID_ARGUMENT"):
            t.reduced_minor(a, b, c, *bad)
    with pytest.raises(t.Error, match="integer"):
        t.reduced_minor(a, b, c, 1.5, 2, 0, 0)
    with pytest.raises(t.Error, match="TRN_ERR_INVALID_ARGUMENT"):
        t.reduced_minors_converge(a, b, c, pair=(2, 1))
    with pytest.raises(t.Error, match="two integers"):
        t.reduced_minors_converge(a, b, c, pair=3)
    with pytest.raises(t.Error, match="TRN_ERR_DEGENERATE"):
        t.reduced_minors_converge(a, b, 5 * a)
    # μ through (1, 2, 0, 0), a point of the line x1 x2: the pair (1, 2) is outside Prop. B
    mu = ref_plucker(np.array([1.0, 2, 0, 0]), rng.normal(size=4))
    with pytest.raises(t.Error, match="TRN_ERR_DEGENERATE"):
        t.reduced_minors_converge(a, mu, c, pair=(1, 2))
    ok, pair = t.reduced_minors_converge(a, mu, c)
    assert not ok and pair != (1, 2)


def test_fundamental_quadrics_eq26():
    Q = t.fundamental_quadrics(*PAPER_C)
    assert Q.shape == (3, 6)
    assert np.allclose(Q @ Q.T, np.eye(3), atol=1e-14)
    gens = np.array([[1, 0, 0, 1, -1, 0], [0, 1, 0, 1, 0, -1], [0, 0, 1, 2, -1, -1]], float)
    assert np.linalg.norm(gens - gens @ Q.T @ Q) <= 1e-14
    with pytest.raises(t.Error, match="TRN_ERR_DEGENERATE"):
        t.fundamental_quadrics(PAPER_C[0], [3, 0, 0, 0], PAPER_C[2])


@pytest.mark.parametrize("pinholes", ["paper", "random"])
def test_ambiguous_ray_triples(pinholes):
    cs = PAPER_C if pinholes == "paper" else [rng.normal(size=4) for _ in range(3)]
    X = t.ambiguous_ray_triples(*cs, 300, seed=5)
    assert X.shape == (300, 3, 6)
    T = t.line_minors(X[:, 0], X[:, 1], X[:, 2])
    assert np.abs(T).max() <= 1e-10
    for tri in X[:50]:
        for a in range(3):
            assert abs(bil(tri[a], tri[a])) <= 1e-14
            assert np.linalg.norm(ref_join(tri[a]) @ cs[a]) <= 1e-12 * np.linalg.norm(cs[a])
            for b in range(a + 1, 3):
                assert abs(bil(tri[a], tri[b])) >= 1e-3
        assert t.lines_converge(*tri) == (False, None)
        assert t.join_system_converges(*tri) == (False, None)
        assert t.reduced_minors_converge(*tri)[0] is False
    assert np.array_equal(X, t.ambiguous_ray_triples(*cs, 300, seed=5))
    assert t.ambiguous_ray_triples(*cs, 0).shape == (0, 3, 6)


def test_ambiguous_ray_triples_errors():
    with pytest.raises(t.Error, match="n must be"):
        t.ambiguous_ray_triples(*PAPER_C, -1)
    with pytest.raises(t.Error, match="seed"):
        t.ambiguous_ray_triples(*PAPER_C, 1, seed=-1)
    with pytest.raises(t.Error, match="shape"):
        t.ambiguous_ray_triples(PAPER_C[0][:3], PAPER_C[1], PAPER_C[2], 1)
    with pytest.raises(t.Error, match="TRN_ERR_DEGENERATE"):
        t.ambiguous_ray_triples(PAPER_C[0], 2 * PAPER_C[0], PAPER_C[2], 1)
