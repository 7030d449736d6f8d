#!/usr/bin/env python3
"""Calibrates the Design-1 weights of a preset to the thesis's per-mode gain reductions.

Design-1 with the thesis's forms (4.6): W1 = W2 the modal shape (gain g, zeta_num, zeta_den at
the default modal frequencies), We = k_e sigma / (s + omega_e) with sigma = omega_e, and the
noise scaling epsilon. The thesis gives the forms, not the numbers, so they are fitted: each
candidate is designed by `bladesim --json design --live` on the preset's plant and scored by
the distance of its mode-1 and mode-2 reductions to Tables 5.1, 5.3, 5.5, with penalties for a
design that fails, lifts a higher mode (spillover) or leaves (4.8) uncovered over the design
band. Nelder-Mead (scipy) on the logarithms of the six parameters, from the thesis-form
defaults. The result is printed as the preset's `controller.weights` JSON (docs/model.md §6).

    cargo build --release -p sim-core --bin bladesim
    python3 assets/controllers/calibrate_weights.py mr-patch-h2hinf --iterations 300 \
        --cover-margin 1.3
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.optimize import minimize

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.path.join(ROOT, "target", "release", "bladesim")

# Tables 5.1, 5.3 (MR patch, PZT) and 5.5 (MR-filled), modes 1 and 2, dB.
THESIS_DB = {
    "mr-patch-h2hinf": (36.15, 9.67),
    "pzt-patch-h2hinf": (29.82, 14.19),
    "mr-filled-h2hinf": (15.83, 13.07),
}
# Parameters: We DC gain, We corner over the first mode, W1 = W2 gain, their numerator and
# denominator dampings, epsilon. Start: the thesis-form defaults of synthesis::weights.
NAMES = ("we_gain", "we_corner_over_w1", "w12_gain", "zeta_num", "zeta_den", "epsilon")
START = (0.5, 2.0, 0.5, 0.5, 0.015, 0.05)


def weights_json(p, w1_rad_s, cover_margin=None):
    ke, corner, g, zn, zd, eps = p
    modal = {"kind": "modal", "gain": g, "zeta_num": zn, "zeta_den": zd}
    omega = corner * w1_rad_s
    w1 = dict(modal, cover_margin=cover_margin) if cover_margin else modal
    return {
        "epsilon": eps,
        "w1": w1,
        "w2": modal,
        "we": {"kind": "lowpass", "gain": ke, "sigma": omega, "omega_rad_s": omega},
    }


def design(scenario):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(scenario, f)
        path = f.name
    try:
        out = subprocess.run(
            [BIN, "--json", "design", "--live", "--scenario", path],
            capture_output=True, text=True, timeout=120,
        )
    finally:
        os.unlink(path)
    if out.returncode != 0:
        return None
    return json.loads(out.stdout)


def score(d, target, full_band=False):
    """Distance to the thesis (dB^2) plus penalties: spillover, the (4.8) cover, failure."""
    if d is None:
        return 1e4
    r = d["gain_reduction_db"]
    cost = (r[0] - target[0]) ** 2 + (r[1] - target[1]) ** 2
    cost += 100.0 * sum(max(0.0, -x) ** 2 for x in r[2:])
    # (4.8) over the full-order band when the weight has its cover peaks, else the design band.
    bands = d.get("delta_m_cover") or {}
    cover = bands.get("full_band" if full_band else "design_band") or {}
    ratio = cover.get("worst_ratio", 1.0)
    cost += 100.0 * max(0.0, ratio - 1.0) ** 2
    return cost


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("preset", choices=sorted(THESIS_DB))
    ap.add_argument("--iterations", type=int, default=300)
    ap.add_argument("--start", type=float, nargs=len(NAMES), metavar="X", default=START,
                    help="start point, in the order " + " ".join(NAMES))
    ap.add_argument("--cover-margin", type=float,
                    help="give W1 the (4.8) cover peaks at the neglected modes with this margin")
    ap.add_argument("--sensor-position-m", type=float,
                    help="move the sensor (the thesis gives no position; presets 0.7 m)")
    args = ap.parse_args()
    with open(os.path.join(ROOT, "assets", "presets", args.preset + ".json")) as f:
        base = json.load(f)
    base["controller"].pop("shipped", None)
    if args.sensor_position_m is not None:
        base["sensor"]["position_m"] = args.sensor_position_m
    target = THESIS_DB[args.preset]
    first = design(base)
    if first is None:
        sys.exit(f"the preset {args.preset} does not design")
    w1_rad_s = 2.0 * math.pi * first["mode_freqs_hz"][0]
    best = {"cost": math.inf}

    def f(logp):
        p = np.exp(logp)
        sc = json.loads(json.dumps(base))
        sc["controller"]["weights"] = weights_json(p, w1_rad_s, args.cover_margin)
        d = design(sc)
        c = score(d, target, args.cover_margin is not None)
        if c < best["cost"]:
            best.update(cost=c, p=p, red=d and d["gain_reduction_db"][:4])
            print(f"cost {c:9.4f}  reduction {best['red']}  "
                  + " ".join(f"{n}={v:.4g}" for n, v in zip(NAMES, p)), flush=True)
        return c

    minimize(f, np.log(args.start), method="Nelder-Mead",
             options={"maxfev": args.iterations, "xatol": 1e-3, "fatol": 1e-3})
    print(json.dumps(weights_json(best["p"], w1_rad_s, args.cover_margin), indent=2))


if __name__ == "__main__":
    main()
