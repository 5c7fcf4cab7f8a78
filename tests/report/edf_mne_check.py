"""The EDF+ export read by a second, independent reader: MNE-Python's EDF
reader (Debian's python3-mne; pure Python, no EDFlib), plus the header's
fixed-width fields parsed here by hand.

Usage: edf_mne_check.py WRITE_EDF_SAMPLE DIR
Exits 77 (ctest: skipped) when mne or numpy cannot be imported.
"""
import datetime
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from edf_header import EdfHeader  # noqa: E402

try:
    import mne
    import numpy as np
except ImportError as e:
    print(f"skipped: {e} (install python3-mne)")
    sys.exit(77)

writer, folder = sys.argv[1], sys.argv[2]
subprocess.run([writer, folder], check=True)
edf = os.path.join(folder, "sample.edf")
with open(os.path.join(folder, "sample.json"), encoding="utf-8") as f:
    want = json.load(f)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


# The header's fixed-width ASCII fields (EDF spec), read directly.
header = EdfHeader(edf)
head, ns, field = header.head, header.signals, header.field

check(head[192:197] == b"EDF+C", f"reserved field {head[192:236]!r}")
check(ns == 2, f"{ns} signals, want Volume and EDF Annotations")
check(field(0, 16, 0) == "Volume", f"label {field(0, 16, 0)!r}")
check(field(0, 16, 1) == "EDF Annotations", f"label {field(0, 16, 1)!r}")
check(field(96, 8, 0) == "mL", f"unit {field(96, 8, 0)!r}")
check(float(field(104, 8, 0)) == want["physical_min_ml"], f"physical min {field(104, 8, 0)}")
check(float(field(112, 8, 0)) == want["physical_max_ml"], f"physical max {field(112, 8, 0)}")
check(int(field(216, 8, 0)) == want["samples_per_record"], "samples per record")
check(int(head[236:244]) == want["records"], "records")
check(float(head[244:252]) == want["data_record_s"], "record duration")

raw = mne.io.read_raw_edf(edf, preload=True, verbose="error")
check(raw.ch_names == ["Volume"], f"MNE channels {raw.ch_names}")
check(raw.info["sfreq"] == want["sample_rate_hz"], f"MNE rate {raw.info['sfreq']}")
data = raw.get_data()[0]  # unit "mL" is not one MNE scales: physical values as stored
volume = np.array(want["volume_ml"])
check(data.shape == volume.shape, f"MNE samples {data.shape}, want {volume.shape}")
if data.shape == volume.shape:
    err = np.abs(data - volume).max()
    check(err <= want["step_ml"] / 2 + 1e-9, f"MNE samples off by up to {err} mL")

# Start, to the second (MNE 1.3 drops the fraction).
start = datetime.datetime.fromisoformat(want["start_utc"].replace("Z", "+00:00"))
meas = raw.info["meas_date"]
check(meas == start.replace(microsecond=0), f"MNE start {meas}, want {start}")

notes = raw.annotations
check(len(notes) == len(want["annotations"]),
      f"MNE read {len(notes)} annotations, want {len(want['annotations'])}")
for got_onset, got_duration, got_text, a in zip(notes.onset, notes.duration, notes.description,
                                                want["annotations"]):
    onset = a["t_s"] - want["t0_s"]  # MNE: from the first sample
    check(abs(got_onset - max(onset, 0)) <= 1e-4 + 1e-9, f"{a['text']}: onset {got_onset}, want {onset}")
    check(got_text == a["text"], f"text {got_text!r}, want {a['text']!r}")
    if a["duration_s"] is not None:
        check(abs(got_duration - a["duration_s"]) <= 1e-4, f"{a['text']}: duration {got_duration}")

if failures:
    print("\n".join(failures))
    sys.exit(1)
print(f"MNE {mne.__version__} read {data.size} samples and {len(notes)} annotations as written")
