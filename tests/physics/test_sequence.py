"""The multi-sequence ground motion (excitation.type = "sequence", Abbas & Takewaki, thesis
Eqs. 2.8-2.9) through the engine, on the sdof oscillator (omega = 2 pi, zeta = 0.05) with the
thesis' two sequences (0-25 s and 65-85 s):

* the quiet interval carries no ground motion: the free vibration left by sequence 1
  decays as exp(-zeta omega t) (to ~1e-5 of its level in 35 s), so rms(x) at 62 s is tiny
  against its level in sequence 1 -- a ground motion leaking into the gap would keep it at
  the level the filter's stationary variance gives;
* the two sequences are independent processes: across realizations, x at 10 s (sequence 1)
  and x at 72 s (sequence 2) are uncorrelated within 4/sqrt(R); the same estimator finds
  the strong correlation of x with itself 0.5 s later (about -0.85), so it can see one."""
import math

import h5py
import numpy as np

import pagoda_physics as pp

R = 2000


def test_sequences_are_quiet_between_and_independent(tmp_path):
    job = dict(
        job=dict(name="sequence", model="sdof", seed=77, realizations=R, dt=0.005, duration=90.0,
                 output_every=100),
        model=dict(omega=2.0 * math.pi, zeta=0.05),
        excitation=dict(type="sequence", units="SI"),
        output=dict(per_realization=False, samples=R))
    out = pp.run_job(tmp_path, job, "sequence")
    with h5py.File(out, "r") as f:
        t = f["/time"][...]
        x = f["/samples/x"][0]          # [R][T]
        rms = f["/results/x/rms"][0]
    at = {s: int(np.argmin(np.abs(t - s))) for s in (10.0, 10.5, 62.0, 72.0)}
    level = rms[at[10.0]]
    print(f"rms x: {level:.3e} at 10 s, {rms[at[62.0]]:.3e} at 62 s, {rms[at[72.0]]:.3e} at 72 s")
    assert rms[at[72.0]] > 0.3 * level, "sequence 2 must excite the oscillator again"
    assert rms[at[62.0]] < 1e-3 * level, "the quiet interval must carry no ground motion"
    r_between = np.corrcoef(x[:, at[10.0]], x[:, at[72.0]])[0, 1]
    r_within = np.corrcoef(x[:, at[10.0]], x[:, at[10.5]])[0, 1]
    print(f"correlation of x(10 s) with x(72 s): {r_between:+.4f} (4/sqrt(R) = {4 / math.sqrt(R):.4f}); "
          f"with x(10.5 s): {r_within:+.3f}")
    assert abs(r_between) < 4.0 / math.sqrt(R)
    assert abs(r_within) > 0.5
