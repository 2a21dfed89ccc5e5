#!/usr/bin/env python
"""Lateral acceleration at candidate sensor points of both models on the paper's cycles (docs/calibration.md,
"Where the 5-10 g come from"). Writes a JSON record (after every run; resumes) and prints a markdown table.

    nice -n 10 python tools/sensor_points.py --out sensor-points.json   # ~10 min on 2 busy cores
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

RUNS = [("reduced", 14.1, 500.0), ("reduced", 14.18, 1500.0), ("reduced", 15.0, 500.0),
        ("multibody", 15.0, 120.0), ("multibody", 14.1, 480.0), ("multibody", 14.18, 600.0)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bike", default="racing-hands-on")
    ap.add_argument("--out", required=True, help="JSON record (resumes)")
    args = ap.parse_args(argv)
    from tqdm import tqdm

    from analysis.sensor_points import candidate_points, read_points, run_model
    from bikes import load_bike
    from bikes._io import atomic_write_text

    bike = load_bike(args.bike)
    points = candidate_points(bike)
    out = Path(args.out)
    rec = json.loads(out.read_text()) if out.exists() else {"bike": bike.name, "points": [], "runs": []}
    rec["points"] = [{"name": p.name, "body": p.body, "x_m": p.x_m, "z_m": p.z_m} for p in points]
    done = {(r["model"], r["speed_m_s"]) for r in rec["runs"]}
    for model, v, dur in tqdm([r for r in RUNS if (r[0], r[1]) not in done], desc="runs"):
        res = run_model(bike, model, v, dur)
        if res.status != "completed":
            rec["runs"].append({"model": model, "speed_m_s": v, "duration_s": dur, "regime": res.status,
                                "message": res.message})
        else:
            rec["runs"].append(read_points(res, bike, points, model, v).to_dict())
        atomic_write_text(out, json.dumps(rec, indent=1, default=float))
    for r in rec["runs"]:
        if "points_g" not in r:
            print(r)
            continue
        a = r["amplitudes"]
        head = r.get("model_head_tube_g")
        print(f"{r['model']:9s} {r['speed_m_s']:5.2f} {r['regime']:13s} f={r['frequencies_hz']} "
              f"steer {a['steer_deg']:.3f} beta {a['beta_deg']:.3f} roll rate {a['roll_rate_deg_s']:.2f} "
              f"yaw rate {a['yaw_rate_deg_s']:.2f} deg/s; model IMU {r['model_imu_g']:.3f} g, model head tube "
              + ("-" if head is None else f"{head:.3f} g"))
        for name, g in r["points_g"].items():
            print(f"    {name:40s} {g:7.3f} g")
    return 0


if __name__ == "__main__":
    sys.exit(main())
