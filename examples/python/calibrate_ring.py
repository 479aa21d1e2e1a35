"""A turntable of 36 uncalibrated views calibrated from its tracks (CDKS): loop constraints,
registration, bundle adjustment; compared with the true cameras by d_proj (Eq. 23).
Run: python3 examples/python/calibrate_ring.py"""
import trinocular as trn

P, X, tracks = trn.ring_scene(36, 2160, seed=1, noise=0.5)  # tracks (t, m, 2), NaN = unseen
approach = "lp" if "glpk" in trn.build_features() else "none"
cameras, report = trn.calibrate_network(tracks, approach=approach)
print(f"{report['triplets']} triplets; loop-closure error {report['closure_initial']:.2e} -> "
      f"{report['closure_final']:.2e}")
print(f"RMSE {report['rmse']:.3f} px, after bundle adjustment {report['rmse_ba']:.3f} px; "
      f"d_proj {trn.dproj(cameras, P):.1e}")
assert report["rmse_ba"] < 0.75
