"""Three cameras from numpy arrays of pixel triplets (PHT): a synthetic scene, the
estimate with the trinocular-epipolar error, its Table 1 distances and geometric error.
Run: python3 examples/python/estimate_numpy.py"""
import numpy as np

import trinocular as trn

P, X, t = trn.synthetic_scene(n=60, seed=3, noise=0.5)
wrong = np.arange(0, len(t), 15)
t[wrong, 4:] += 40.0  # four wrong matches: RANSAC drops them
fit = trn.estimate(t)  # six-point RANSAC, then LM on the trinocular-epipolar error
print(f"{fit.inliers.sum()} of {len(t)} triplets kept")
print("mean distances (px):", {k: round(v, 3) for k, v in fit.table.items()})
g = trn.geometric_error(fit.cameras, t[fit.inliers])
print(f"geometric error (Eq. 15) {g:.3f} px")
assert not fit.inliers[wrong].any() and fit.inliers.sum() >= 50 and g < 1.0
