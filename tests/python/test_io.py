"""trinocular.io: the readers on the repository's real data (counts from the data's own
READMEs and files), round trips of the writers, and the errors naming file and line."""
import numpy as np
import pytest

import trinocular as trn


def test_read_vgg_both_namings(data_dir):
    t, P = trn.read_vgg(data_dir / "vgg-wadham-college")  # nview-corners, 001.corners
    assert t.shape == (1331, 5, 2) and P.shape == (5, 3, 4)
    t, P = trn.read_vgg(data_dir / "vgg-corridor")  # bt.nview-corners, bt.000.corners
    assert t.shape == (737, 11, 2) and P.shape == (11, 3, 4)
    # every track is seen somewhere, unseen entries are NaN in both coordinates
    seen = np.isfinite(t).all(axis=2)
    assert seen.any(axis=1).all() and (np.isnan(t).all(axis=2) == ~seen).all()
    # the same points as vgg_triplets: views 0, 1, 2
    u, _ = trn.vgg_triplets(data_dir / "vgg-corridor", (0, 1, 2))
    both = seen[:, :3].all(axis=1)
    assert np.array_equal(t[both][:, :3].reshape(-1, 6), u)


def test_read_vgg_without_cameras(tmp_path, data_dir):
    src = data_dir / "vgg-wadham-college"
    for f in src.iterdir():
        if f.suffix != ".P":
            (tmp_path / f.name).write_bytes(f.read_bytes())
    t, P = trn.read_vgg(tmp_path)
    assert t.shape == (1331, 5, 2) and P is None


def test_read_tracks_dinosaur(data_dir):
    t = trn.read_tracks(data_dir / "vgg-dinosaur" / "viff.xy")
    assert t.shape == (4983, 36, 2)
    assert int(np.isfinite(t).all(axis=2).sum()) == 16432


def test_tracks_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    t = rng.uniform(0, 640, size=(50, 7, 2))
    t[rng.uniform(size=(50, 7)) < 0.4] = np.nan
    trn.write_tracks(tmp_path / "x.xy", t)
    back = trn.read_tracks(tmp_path / "x.xy")
    assert back.shape == t.shape
    assert np.array_equal(np.isnan(back), np.isnan(t))
    assert np.array_equal(back[np.isfinite(back)], t[np.isfinite(t)])  # repr: exact


def test_read_bal_ladybug(data_dir):
    b = trn.read_bal(data_dir / "bal-ladybug-49" / "problem-49-7776-pre.txt")
    assert (len(b.cameras), len(b.points), len(b.observations)) == (49, 7776, 31843)
    assert b.cameras.shape == (49, 9) and b.points.shape == (7776, 3) and b.observations.shape == (31843, 2)
    P = b.projection_matrices()
    assert P.shape == (49, 3, 4)
    # the projective camera reproduces BAL's model without distortion: -f (R X + t)_xy / z
    k = 123
    c, X = b.cameras[b.camera_index[k]], b.points[b.point_index[k]]
    x = P[b.camera_index[k]] @ np.append(X, 1.0)
    from trinocular.io import _rodrigues
    p = _rodrigues(c[:3]) @ X + c[3:6]
    assert np.allclose(x[:2] / x[2], -c[6] * p[:2] / p[2], rtol=1e-12)
    tr = b.tracks()
    assert tr.shape == (7776, 49, 2) and int(np.isfinite(tr).all(axis=2).sum()) == 31843


def test_colmap_round_trip(tmp_path):
    """write_colmap then read_colmap: the cameras K [R | t] and the tracks as written."""
    P, X, t = trn.synthetic_scene(n=30, seed=4, noise=0.0)[:3]
    rng = np.random.default_rng(2)
    m = 4
    K = np.array([[[800 + 10 * v, 0, 320], [0, 790 + 10 * v, 240], [0, 0, 1]] for v in range(m)], dtype=float)
    R, tt = [], []
    for v in range(m):
        q = rng.normal(size=4)
        from trinocular.io import _quat_to_R
        R.append(_quat_to_R(q))
        tt.append(rng.normal(size=3))
    Pk = np.stack([K[v] @ np.hstack([R[v], tt[v][:, None]]) for v in range(m)])
    tracks = rng.uniform(0, 640, size=(30, m, 2))
    tracks[rng.uniform(size=(30, m)) < 0.3] = np.nan
    tracks[np.isnan(tracks).all(axis=2).all(axis=1)] = 1.0  # every point seen somewhere
    trn.write_colmap(tmp_path, tracks, K, R, tt, names=[f"v{v}.jpg" for v in range(m)])
    back, cams, names = trn.read_colmap(tmp_path)
    assert names == [f"v{v}.jpg" for v in range(m)]
    assert back.shape == tracks.shape and np.array_equal(np.isnan(back), np.isnan(tracks))
    assert np.array_equal(back[np.isfinite(back)], tracks[np.isfinite(tracks)])
    for v in range(m):  # up to scale and sign (a quaternion's sign)
        a, b = cams[v] / np.linalg.norm(cams[v]), Pk[v] / np.linalg.norm(Pk[v])
        assert min(np.abs(a - b).max(), np.abs(a + b).max()) < 1e-12


def test_colmap_documented_lines(tmp_path):
    """The example lines of COLMAP's text format documentation, an image without points."""
    (tmp_path / "cameras.txt").write_text(
        "# Camera list with one line of data per camera:\n"
        "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
        "1 SIMPLE_PINHOLE 3072 2304 2559.81 1536 1152\n"
        "2 PINHOLE 3072 2304 2560.56 2560.56 1536 1152\n")
    (tmp_path / "images.txt").write_text(
        "# Image list with two lines of data per image:\n"
        "1 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 1 P1180141.JPG\n"
        "2362.39 248.498 -1 1784.7 268.254 1 1784.7 268.254 -1\n"
        "2 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 2 P1180142.JPG\n"
        "\n")
    (tmp_path / "points3D.txt").write_text(
        "# 3D point list with one line of data per point:\n"
        "1 1.2 2.3 3.4 255 128 0 0.5 1 1\n")
    tracks, cams, names = trn.read_colmap(tmp_path)
    assert names == ["P1180141.JPG", "P1180142.JPG"] and cams.shape == (2, 3, 4)
    assert tracks.shape == (1, 2, 2)
    assert np.array_equal(tracks[0, 0], [1784.7, 268.254]) and np.isnan(tracks[0, 1]).all()
    assert np.allclose(cams[0][:, :3] @ np.linalg.inv(cams[0][:, :3]), np.eye(3))


@pytest.mark.parametrize("text,where", [
    ("1 2 3 4\n4 5\n", ":2: 1 views where the first track has 2"),   # ragged
    ("1 2 x 4\n", ":1: expected numbers"),
    ("1 2 3\n", ":1: expected pairs"),
    ("1 2\n\0 3 4\n", ":2: a NUL byte"),
    ("1 2 inf 4\n", ":1: a number is not finite"),
    ("# nothing\n", "no tracks"),
])
def test_read_tracks_errors(tmp_path, text, where):
    f = tmp_path / "bad.xy"
    f.write_text(text)
    with pytest.raises(trn.InputError) as exc:
        trn.read_tracks(f)
    assert str(f) in str(exc.value) and where in str(exc.value)


def test_reader_errors_name_the_file(tmp_path):
    with pytest.raises(trn.InputError, match="no such file|No such file"):
        trn.read_tracks(tmp_path / "absent.xy")
    (tmp_path / "p.txt").write_text("1 1 1\n0 0 1.0 2.0\n" + "0 " * 11 + "\n")
    with pytest.raises(trn.InputError, match=r"p.txt: expected 12 camera and point parameters"):
        trn.read_bal(tmp_path / "p.txt")
    (tmp_path / "p.txt").write_text("1 1 1\n0 3 1.0 2.0\n" + "0 " * 12 + "\n")
    with pytest.raises(trn.InputError, match=r"p.txt:2: camera or point index out of range"):
        trn.read_bal(tmp_path / "p.txt")
    with pytest.raises(trn.InputError, match="no nview-corners"):
        trn.read_vgg(tmp_path)
    (tmp_path / "cameras.txt").write_text("1 KANNALA 10 10 1 2 3\n")
    with pytest.raises(trn.InputError, match=r"cameras.txt:1: camera model KANNALA"):
        trn.read_colmap(tmp_path)
