"""A processed session's FHIR and EDF+ exports read back against its own
report.json and volume.csv (issue 16: "FHIR and EDF+ files of a demo session
validate and read back exactly"; the schema check is validate.mjs's).

FHIR: each Observation's value is the report's figure to the export's
resolution, and a null figure has a dataAbsentReason and no value; with
"regions" in the report, the regional figures too (docs/fhir.md), and
without, none. EDF+ (through MNE-Python, an independent reader; skipped
without it): each signal (Volume, and with regions Thorax, Abdomen, Left,
Right from volume.csv's regional columns) is its column linearly
interpolated at t0 + k / rate, t0 the first sample rounded up to 100 µs,
within half its digital step; one "Inspiration" and one "Expiration" per
breath of the report, at its times to 100 µs; the start to the second.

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
# The regional figures, in breathcam's code system: code → (report.json's
# "regions" field, resolution).
breathcam_codes = "http://breathcam.example/fhir/CodeSystem/breathcam"
regional = {"thorax-share-vt": ("thorax_share_pct", 0.1), "left-share-vt": ("left_share_pct", 0.1),
            "taa-phase-angle": ("taa_deg", 1)}
regions = report.get("regions")
want_regional = set()
if regions is not None:
    want_regional = {"thorax-share-vt", "taa-phase-angle"}
    # The left side's share when the curves have sides: breathcam's own split always.
    if "centre_m" in regions or regions["left_share_pct"] is not None or any(
            "left_ml" in br for br in report["breaths"]):
        want_regional.add("left-share-vt")
with open(fhir_path, encoding="utf-8") as f:
    bundle = json.load(f)
seen, seen_regional = set(), set()
for e in bundle["entry"]:
    r = e["resource"]
    if r["resourceType"] != "Observation":
        continue
    coding = r["code"]["coding"][0]
    code = coding["code"]
    if code in regional:
        check(coding["system"] == breathcam_codes, f"{code}: system {coding['system']}")
        check(regions is not None, f"{code} without regions in the report")
        key, resolution = regional[code]
        seen_regional.add(code)
        want = regions[key] if regions is not None else None
    else:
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
check(seen_regional == want_regional,
      f"FHIR regional Observations {sorted(seen_regional)}, want {sorted(want_regional)}")
# The breath figures' count first (tests/app/cli_test.sh looks for "FHIR: 6 Observations").
print(f"FHIR: {len(seen)} Observations against report.json"
      + (f", and {len(seen_regional)} regional against its regions" if regions is not None else ""))

try:
    import mne
    import numpy as np
except ImportError as e:
    print(f"EDF+ not read back: {e} (install python3-mne)")
    mne = None

if mne is not None:
    with open(csv_path, encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    t = np.array([float(r[0]) for r in rows])
    # The EDF signal of each volume.csv column: Volume, then the regions' with regions.
    channels = [("Volume", "volume_ml")]
    if regions is not None:
        channels += [(label, column) for label, column in (
            ("Thorax", "thorax_ml"), ("Abdomen", "abdomen_ml"), ("Left", "left_ml"),
            ("Right", "right_ml")) if column in header]
        check(len(channels) >= 3, f"report has regions, volume.csv's columns {header}")
    edf_header = EdfHeader(edf_path)
    raw = mne.io.read_raw_edf(edf_path, preload=True, verbose="error")
    check(raw.ch_names == [label for label, _ in channels],
          f"EDF signals {raw.ch_names}, want {[label for label, _ in channels]}")
    rate = raw.info["sfreq"]
    t0 = math.ceil(t[0] * 1e4 - 1e-6) / 1e4
    worst_ml = {}
    for i, (label, column) in enumerate(channels):
        if i >= len(raw.ch_names):
            break
        v = np.array([float(r[header.index(column)]) for r in rows])
        step = edf_header.step(i)
        data = raw.get_data()[i]  # "mL" is not a unit MNE scales
        tk = t0 + np.arange(data.size) / rate
        inside = tk <= t[-1] + 1e-9
        err = np.abs(data[inside] - np.interp(tk[inside], t, v))
        # volume.csv holds t to 1 µs and volumes to 0.1 µL: its own rounding,
        # moved along each segment's slope, is allowed besides half a step.
        seg = np.clip(np.searchsorted(t, tk[inside]), 1, t.size - 1)
        slope = np.abs((v[seg] - v[seg - 1]) / (t[seg] - t[seg - 1]))
        allowed = step / 2 + 5e-5 + slope * 5e-7 * 2 + 1e-9
        worst = int(np.argmax(err - allowed))
        check((err <= allowed).all(), f"EDF {label} sample {worst} off by {err[worst]:.6f} mL "
              f"(allowed {allowed[worst]:.6f}: half a step {step / 2:.6f} and volume.csv's rounding)")
        check(inside.sum() >= t.size * rate / (t.size / (t[-1] - t[0])) - 2,
              f"EDF {label} shorter than the curve")
        worst_ml[label] = err.max()
        if i == 0:
            volume_step, volume_samples = step, int(inside.sum())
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
    print(f"EDF+ (MNE {mne.__version__}): {volume_samples} samples against volume.csv, worst "
          f"{worst_ml['Volume']:.5f} mL (half a step {volume_step / 2:.5f})"
          + "".join(f", {label} {w:.5f}" for label, w in worst_ml.items() if label != "Volume")
          + f"; {len(report['breaths'])} breaths")

if failures:
    print("\n".join(failures))
    sys.exit(1)
