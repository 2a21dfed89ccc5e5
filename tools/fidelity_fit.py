#!/usr/bin/env python
"""Refit the shipped bicycle with the weave-cycle frequency and / or the wobble phase added to the targets
(`analysis.fidelity.fit_extra_targets`; the NS / LPC speeds linearised inside the loop, exact at the end).

    nice -n 10 python tools/fidelity_fit.py --variant cycle --out fit-cycle.json   # ~10 min
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

SEVEN = ["H_wobble_m_s", "H_weave_m_s", "wobble_frequency_hz", "weave_frequency_13_5_hz", "NS_wobble_m_s",
         "NS_weave_m_s", "LPC_weave_m_s"]
SIX = [k for k in SEVEN if k != "weave_frequency_13_5_hz"]  # the linear weave frequency replaced by the cycle's
VARIANTS = {"cycle": SEVEN + ["weave_cycle_13_5_hz"], "phase": SEVEN + ["wobble_phase_15_deg"],
            "six_cycle": SIX + ["weave_cycle_13_5_hz"],
            "six_both": SIX + ["weave_cycle_13_5_hz", "wobble_phase_15_deg"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bike", default="racing-hands-on")
    ap.add_argument("--sensitivities", default="analysis/data/fidelity_sensitivities_racing-hands-on.json")
    ap.add_argument("--variant", choices=sorted(VARIANTS), required=True)
    ap.add_argument("--steps", type=int, default=8, help="trust-region steps (>= 1)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    if args.steps < 1:
        print(f"--steps must be >= 1, got {args.steps}", file=sys.stderr)
        return 2
    from analysis.fidelity import Sensitivities, fit_extra_targets
    from bikes import load_bike
    from bikes._io import atomic_write_text

    data = json.loads(Path(args.sensitivities).read_text())
    res = fit_extra_targets(load_bike(args.bike), Sensitivities(base=data["base"], rows=data["rows"]),
                            VARIANTS[args.variant], max_nfev=args.steps,
                            checkpoint=Path(args.out).with_suffix(".checkpoint.json"))
    res["variant"], res["steps"] = args.variant, args.steps
    atomic_write_text(Path(args.out), json.dumps(res, indent=1, default=float))
    print(json.dumps(res["achieved"], default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
