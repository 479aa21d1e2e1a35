"""A pure-numpy statement of the residuals (PHT Eq. 16-18) from the 27 full parameters,
independent of the C kernels: the oracle of their tests (it also runs on complex
parameters, for complex-step derivatives) and the numpy peer of their benchmark."""
from __future__ import annotations

import numpy as np

__all__ = ["numpy_residuals"]


def numpy_residuals(p, tr, collinear: bool) -> np.ndarray:
    """Signed residuals (n, 9) or (n, 12) of pixel triplets tr (n, 6) for the 27 full
    parameters p (rows pi21 pi31 pi41 pi12 pi32 pi42 pi13|omega3 pi23|pi33 pi43); p may be
    complex."""
    R = p.reshape(9, 3)  # rows pi21 pi31 pi41 pi12 pi32 pi42 pi13|w pi23|pi33 pi43
    u = [np.c_[tr[:, 2 * j], tr[:, 2 * j + 1], np.ones(len(tr))] for j in range(3)]
    y = [u[q // 3] @ R[q] for q in range(9)]  # (n,) each

    def dist(l, uu):  # l: (n, 3)
        return (l * uu).sum(1) / np.sqrt(l[:, 0] ** 2 + l[:, 1] ** 2)

    def F(a, b, c, d):  # a b^T - c d^T
        return np.outer(a, b) - np.outer(c, d)

    if not collinear:
        F12, F13, F23 = F(R[2], R[4], R[1], R[5]), F(R[2], R[7], R[0], R[8]), F(R[5], R[6], R[3], R[8])
    else:
        F12, F13, F23 = F(R[2], R[4], R[1], R[5]), F(R[2], R[7], R[1], R[8]), F(R[5], R[7], R[4], R[8])
    epi = [dist(u[1] @ F12.T, u[0]), dist(u[2] @ F13.T, u[0]), dist(u[2] @ F23.T, u[1]),
           dist(u[0] @ F12, u[1]), dist(u[0] @ F13, u[2]), dist(u[1] @ F23, u[2])]
    o = lambda s, row: s[:, None] * row[None, :]
    if not collinear:
        y21, y31, y12, y32, y13, y23 = y[0], y[1], y[3], y[4], y[6], y[7]
        t1 = o(y32 * y13, R[0]) - o(y12 * y23, R[1])
        t2 = o(y21 * y13, R[4]) - o(y31 * y23, R[3])
        t3 = o(y21 * y32, R[6]) - o(y31 * y12, R[7])
        tri = [dist(t1, u[0]), dist(t2, u[1]), dist(t3, u[2])]
    else:
        tri = []
        yw, y21, y12 = y[6], y[0], y[3]
        lines = {}
        for name, a1, a2, a3 in (("A", 1, 4, 7), ("B", 2, 5, 8)):
            ya1, ya2, ya3 = y[a1], y[a2], y[a3]
            lines[name] = (o(ya2 * yw + ya3 * y12, R[a1]) - o(ya3 * ya2, R[0]),
                           o(ya1 * yw - ya3 * y21, R[a2]) + o(ya3 * ya1, R[3]),
                           o(ya1 * ya2, R[6]) + o(ya1 * y12 - y21 * ya2, R[a3]))
        for i in range(3):
            tri += [dist(lines["A"][i], u[i]), dist(lines["B"][i], u[i])]
    return np.stack(epi + tri, axis=1)
