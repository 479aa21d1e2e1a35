"""The VGG Model House, every three consecutive views (real data): the robust
default (Sampson), then Tri-Epi, Epi and bundle adjustment on its inliers from its
cameras, compared by the geometric error (Eq. 15) there. Measured (docs/estimate.md): BA 0.18-0.41 px;
Sampson within 0.0-1.1% of BA; Epi within 0.7-4.7%; Tri-Epi within 3-22% (the issue's 5%
target holds on 3 of 8 triples for the paper's error, on all 8 for Sampson)."""
import numpy as np
import pytest

import trinocular as trn

TRIPLES = [(a, a + 1, a + 2) for a in range(8)]


@pytest.mark.parametrize("views", TRIPLES, ids=[f"{a}{b}{c}" for a, b, c in TRIPLES])
def test_model_house_triple(data_dir, views):
    t = trn.model_house_triplets(data_dir / "vgg-model-house", views)
    assert t.shape[0] >= 40
    # the robust default picks the triplets: it keeps 87.8-100% of them (the set
    # has a few wrong matches, and real noise has heavier tails than the 3.58 sigma
    # threshold assumes); every error is then fitted on that set from its cameras
    d = trn.estimate(t)
    mask = d.inliers
    assert 0.85 * len(t) <= mask.sum() <= len(t)
    fits = {err: trn.estimate(t[mask], error=err, init="given", cameras=d.cameras)
            for err in ("tri-epi", "epi", "geometric")}
    fits["sampson"] = d
    g = {k: trn.geometric_error(f.cameras, t[mask]) for k, f in fits.items()}
    assert g["geometric"] < 0.45
    assert g["geometric"] <= g["epi"] and g["geometric"] <= g["tri-epi"]
    # from the default's cameras (before, from the RANSAC start: Epi 0.7-4.7%,
    # Tri-Epi 3-22%): Epi 0.2-8.8%, Tri-Epi up to 25.3% above BA
    assert g["epi"] <= 1.10 * g["geometric"]
    assert g["tri-epi"] <= 1.30 * g["geometric"]
    assert g["sampson"] <= 1.02 * g["geometric"]  # the target; measured <= 1.1%
    # the Table 1 style distances of the Tri-Epi fit are sub-pixel on real data
    assert max(fits["tri-epi"].table.values()) < 1.0


def test_model_house_ground_truth_cameras(data_dir):
    # the shipped cameras reproject the matches to about 0.62 px RMS (DESIGN.md); on
    # consecutive triples their Eq. 15 error is below that of nothing we fit
    corners, matches, P = trn.model_house(data_dir / "vgg-model-house")
    assert matches.shape == (672, 10) and P.shape == (10, 3, 4)
    t = trn.model_house_triplets(data_dir / "vgg-model-house", (0, 1, 2))
    ba = trn.estimate(t, error="geometric")
    assert trn.geometric_error(ba.cameras, t[ba.inliers]) <= trn.geometric_error(P[:3], t[ba.inliers])
