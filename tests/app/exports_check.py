"""A processed session's FHIR and EDF+ exports read back against its own
report.json and volume.csv (issue 16: "FHIR and EDF+ files of a demo session
validate and read back exactly"; the schema check is validate.mjs's).

FHIR: each Observation's value is the report's figure to the export's
resolution, and a null figure has a dataAbsentReason and no value. EDF+
(through MNE-Python, an independent reader; skipped without it): the signal
is the curve linearly interpolated at t0 + k / rate, t0 the first sample
rounded up to 100 µs, within half a digital step; one "Inspiration" and one
"Expiration" per breath of the report, at its times to 100 µs; the start to
the second.

Usage: exports_check.py FHIR.json EDF VOLUME.csv REPORT.json START_UTC
"""
import csv
import datetime
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "report"))
from edf_header import EdfHeader  # noqa: E402

fhir_path, edf_path, csv_path, report_path, start_utc = sys.argv[1:6]
with open(report_path, encoding="utf-8") as f:
    report = json.load(f)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


# FHIR: code → (report field, resolution), as docs/fhir.md's table.
figures = {"9279-1": ("rr_bpm", 0.1), "13621006": ("vt_ml", 1), "60740-8": ("it_s", 0.01),
           "60739-0": ("te_s", 0.01), "75931-6": ("ie_ratio", 0.01),
           "20139-2": ("minute_volume_l_min", 0.01)}
with open(fhir_path, encoding="utf-8") as f:
    bundle = json.load(f)
seen = set()
for e in bundle["entry"]:
    r = e["resource"]
    if r["resourceType"] != "Observation":
        continue
    code = r["code"]["coding"][0]["code"]
    key, resolution = figures[code]
    seen.add(code)
    want = report[key]
    if want is None:
        check("valueQuantity" not in r and "dataAbsentReason" in r, f"{key}: null, yet {r}")
    else:
        got = r.get("valueQuantity", {}).get("value")
        check(got is not None and abs(got - want) <= resolution / 2 + 1e-9,
              f"{key}: FHIR {got}, report {want}")
check(seen == set(figures), f"FHIR Observations {sorted(seen)}")
print(f"FHIR: {len(seen)} Observations against report.json")

try:
    import mne
    import numpy as np
except ImportError as e:
    print(f"EDF+ not read back: {e} (install python3-mne)")
    mne = None

if mne is not None:
    with open(csv_path, encoding="utf-8") as f:
        rows = list(csv.reader(f))[1:]
    t = np.array([float(r[0]) for r in rows])
    v = np.array([float(r[1]) for r in rows])
    step = EdfHeader(edf_path).step(0)
    raw = mne.io.read_raw_edf(edf_path, preload=True, verbose="error")
    data = raw.get_data()[0]  # "mL" is not a unit MNE scales
    rate = raw.info["sfreq"]
    t0 = math.ceil(t[0] * 1e4 - 1e-6) / 1e4
    tk = t0 + np.arange(data.size) / rate
    inside = tk <= t[-1] + 1e-9
    err = np.abs(data[inside] - np.interp(tk[inside], t, v))
    # volume.csv holds t to 1 µs and volume to 0.1 µL: its own rounding, moved
    # along each segment's slope, is allowed besides half a step.
    seg = np.clip(np.searchsorted(t, tk[inside]), 1, t.size - 1)
    slope = np.abs((v[seg] - v[seg - 1]) / (t[seg] - t[seg - 1]))
    allowed = step / 2 + 5e-5 + slope * 5e-7 * 2 + 1e-9
    worst = int(np.argmax(err - allowed))
    check((err <= allowed).all(), f"EDF sample {worst} off by {err[worst]:.6f} mL "
          f"(allowed {allowed[worst]:.6f}: half a step {step / 2:.6f} and volume.csv's rounding)")
    check(inside.sum() >= t.size * rate / (t.size / (t[-1] - t[0])) - 2, "EDF shorter than the curve")
    notes = list(zip(raw.annotations.onset, raw.annotations.duration, raw.annotations.description))
    for text, a, b in (("Inspiration", "t_start_s", "t_peak_s"), ("Expiration", "t_peak_s", "t_end_s")):
        got = [(o, d) for o, d, x in notes if x == text]
        want = [(br[a] - t0, br[b] - br[a]) for br in report["breaths"]]
        check(len(got) == len(want), f"{len(got)} {text} annotations, {len(want)} breaths")
        for (go, gd), (wo, wd) in zip(got, want):
            check(abs(go - max(wo, 0)) <= 1e-4 + 1e-9 and abs(gd - wd) <= 1e-4 + 1e-9,
                  f"{text} at {go:.4f} s for {gd:.4f} s, want {wo:.4f} s for {wd:.4f} s")
    start = datetime.datetime.fromisoformat(start_utc.replace("Z", "+00:00"))
    start += datetime.timedelta(seconds=t0 - t[0])
    check(raw.info["meas_date"] == start.replace(microsecond=0),
          f"EDF start {raw.info['meas_date']}, want {start}")
    print(f"EDF+ (MNE {mne.__version__}): {int(inside.sum())} samples against volume.csv, worst "
          f"{err.max():.5f} mL (half a step {step / 2:.5f}); {len(report['breaths'])} breaths")

if failures:
    print("\n".join(failures))
    sys.exit(1)
