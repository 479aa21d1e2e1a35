"""From OpenCV's own structures to cameras and back: cv2.KeyPoint lists and cv2.DMatch
matches across three views in, cameras for cv2.triangulatePoints out.
Run (needs opencv-python or python3-opencv): python3 examples/python/opencv_three_views.py"""
import cv2
import numpy as np

import trinocular as trn

P, X, t = trn.synthetic_scene(n=50, seed=4, noise=0.3)
rng = np.random.default_rng(0)
# three keypoint lists, each in its own (shuffled) order, as a detector would return them
order = [rng.permutation(len(t)) for _ in range(3)]
keypoints = [[None] * len(t) for _ in range(3)]
for v in range(3):
    for i, k in enumerate(order[v]):
        keypoints[v][k] = cv2.KeyPoint(float(t[i, 2 * v]), float(t[i, 2 * v + 1]), 3.0)
m12 = [cv2.DMatch(int(order[0][i]), int(order[1][i]), 0.0) for i in range(len(t))]
m23 = [cv2.DMatch(int(order[1][i]), int(order[2][i]), 0.0) for i in range(len(t))]

fit, (P1, P2, P3), idx = trn.estimate_from_opencv(*keypoints, m12, m23)
pts1 = np.array([keypoints[0][i].pt for i in idx[:, 0]]).T
pts2 = np.array([keypoints[1][i].pt for i in idx[:, 1]]).T
Xh = cv2.triangulatePoints(P1, P2, pts1, pts2)  # 4 x n homogeneous points
x3 = P3 @ Xh
x3 = (x3[:2] / x3[2]).T
observed = np.array([keypoints[2][i].pt for i in idx[:, 2]])
rms = np.sqrt(np.mean(np.sum((x3 - observed) ** 2, axis=1)))
print(f"{len(idx)} triplets; points triangulated by OpenCV from views 1-2 reproject into view 3 at {rms:.3f} px RMS")
assert len(idx) == len(t) and rms < 2.0
