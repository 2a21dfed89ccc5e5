#!/usr/bin/env python
"""Sensitivities of the weave-cycle frequency (13.5 m/s), the wobble roll/yaw-rate phase (15 m/s) and the
seven calibration targets to the bicycle's parameters (`analysis.fidelity`); JSON record, resumes.

    nice -n 10 python tools/fidelity_sensitivities.py --record fidelity-sensitivities.json   # ~10 min
"""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bike", default="racing-hands-on")
    ap.add_argument("--record", required=True)
    args = ap.parse_args(argv)
    from analysis.fidelity import sensitivities
    from bikes import load_bike

    sens = sensitivities(load_bike(args.bike), record=args.record)
    keys = ("weave_cycle_13_5_hz", "wobble_phase_15_deg", "wobble_eigvec_phase_15_deg", "weave_frequency_13_5_hz",
            "H_wobble_m_s", "H_weave_m_s", "wobble_frequency_hz", "NS_wobble_m_s", "NS_weave_m_s", "LPC_weave_m_s")
    print("| parameter | " + " | ".join(keys) + " |")
    for p in sens.rows:
        cells = [sens.derivative(p, k) for k in keys]
        print(f"| {p} | " + " | ".join("none" if c is None else f"{c:+.4g}" for c in cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
