#!/usr/bin/env python3
"""Vt and IT of `breathcam analyse` on curves whose expiration lies outside
the breath fit's families (docs/breath.md, "The braked fall").

Each curve: 60 s, sinusoidal inspiration over 0.4 of the period, then an
Erlang-k expiration (the share left (sum_{j<=k} x^j/j!) e^-x, x = s/tau: k = 0
passive, k = 1 the expiratory flow peaks tau after the peak, k = 2 at 2 tau),
tau set so that 98 % is out by the next onset; period CV 3 %, Vt 500 mL CV
5 %; white noise. Per curve: the report's Vt against the true mean, each
breath's Vt error (median), and its IT error (rms and mean), breaths matched
to the truth by their peaks.

usage: expiration_falls.py BREATHCAM [--out DIR] [--seed N]
"""
import argparse
import json
import math
import os
import random
import statistics
import subprocess
import tempfile


def remaining(x, k):
    return math.exp(-x) * sum(x ** j / math.factorial(j) for j in range(k + 1))


def tau_for(te, k, target=0.02):
    lo, hi = 1e-3, te
    for _ in range(60):
        m = (lo + hi) / 2
        if remaining(te / m, k) > target:
            hi = m
        else:
            lo = m
    return (lo + hi) / 2


def write_curve(path, k, period, fps, sigma, seed, duration=60.0):
    """Writes the curve; returns the true breaths (t0, t_peak, t_end, insp, exp)."""
    rng = random.Random(seed)
    breaths, t, level = [], -period * rng.uniform(0, 1), 0.0
    while t < duration + period:
        p = period * (1 + 0.03 * rng.gauss(0, 1))
        vt = 500 * (1 + 0.05 * rng.gauss(0, 1))
        ti = 0.4 * p
        te = p - ti
        tau = tau_for(te, k)
        breaths.append((t, p, vt, ti, te, tau, level))
        level = (level + vt) * remaining(te / tau, k)
        t += p

    def value(tt):
        for t0, p, vt, ti, te, tau, lv in breaths:
            if t0 <= tt < t0 + p:
                s = tt - t0
                if s < ti:
                    return lv + vt * (1 - math.cos(math.pi * s / ti)) / 2
                return (lv + vt) * remaining((s - ti) / tau, k)
        return 0.0

    noise = random.Random(seed * 7919 + 13)
    n = int(duration * fps)
    with open(path, "w") as f:
        f.write("t_s,volume_ml\n")
        for i in range(n):
            tt = i / fps
            f.write("%.6f,%.4f\n" % (tt, value(tt) + sigma * noise.gauss(0, 1)))
    truth = []
    for j, (t0, p, vt, ti, te, tau, lv) in enumerate(breaths):
        if t0 < 0 or t0 + p > (n - 1) / fps:
            continue
        truth.append((t0, t0 + ti, t0 + p, vt, lv + vt - breaths[j + 1][6]))
    return truth


def score(report, truth):
    breaths = report.get("breaths", [])
    vt_err, it_err = [], []
    for t0, tp, te, insp, exp in truth:
        if not breaths:
            break
        b = min(breaths, key=lambda b: abs(b["t_peak_s"] - tp))
        if abs(b["t_peak_s"] - tp) > 0.3 * (te - t0) or b.get("vt_ml") is None:
            continue
        vt_err.append(100 * (b["vt_ml"] - (insp + exp) / 2) / ((insp + exp) / 2))
        it_err.append(b["it_s"] - (tp - t0))
    true_vt = statistics.mean((a[3] + a[4]) / 2 for a in truth)
    vt = report.get("vt_ml")
    return {
        "vt_pct": None if vt is None else 100 * (vt - true_vt) / true_vt,
        "matched": len(vt_err),
        "true": len(truth),
        "breath_vt_median_pct": statistics.median(vt_err) if vt_err else None,
        "it_rms_s": math.sqrt(sum(x * x for x in it_err) / len(it_err)) if it_err else None,
        "it_mean_s": statistics.mean(it_err) if it_err else None,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("breathcam")
    ap.add_argument("--out", help="keep the curves and reports here")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="expiration_falls_")
    os.makedirs(out, exist_ok=True)
    print("| k | period (s) | fps | σ (mL) | Vt | breaths matched | breath Vt median | IT rms (s) | IT mean (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    fmt = lambda v, f: "null" if v is None else f % v
    for k in (0, 1, 2, 3):
        for period in (3, 5):
            for fps in (15, 30):
                for sigma in (0, 10, 50):
                    name = "k%d_p%d_%d_s%d" % (k, period, fps, sigma)
                    csv = os.path.join(out, name + ".csv")
                    truth = write_curve(csv, k, period, fps, sigma, a.seed)
                    rdir = os.path.join(out, "r_" + name)
                    subprocess.run([a.breathcam, "analyse", csv, "-o", rdir], check=True,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                    with open(os.path.join(rdir, "report.json")) as f:
                        r = score(json.load(f), truth)
                    print("| %d | %d | %d | %d | %s | %d/%d | %s | %s | %s |" % (
                        k, period, fps, sigma, fmt(r["vt_pct"], "%+.1f %%"), r["matched"], r["true"],
                        fmt(r["breath_vt_median_pct"], "%+.1f %%"), fmt(r["it_rms_s"], "%.3f"),
                        fmt(r["it_mean_s"], "%+.3f")), flush=True)


if __name__ == "__main__":
    main()
