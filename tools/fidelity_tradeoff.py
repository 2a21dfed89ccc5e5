#!/usr/bin/env python
"""Trade-off of adding the weave-cycle frequency (0.91 Hz at 13.5 m/s) and the wobble roll/yaw-rate phase
(180 deg at 15 m/s) to the calibration: one bounded Gauss-Newton step from the shipped bicycle on the
sensitivities of `tools/fidelity_sensitivities.py` (`analysis.fidelity.linear_tradeoff`), each step checked
by evaluating the model there (`analysis.fidelity.quantities`). JSON record, resumes.

    nice -n 10 python tools/fidelity_tradeoff.py --sensitivities S.json --record T.json   # ~5 min
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

SEVEN = ["H_wobble_m_s", "H_weave_m_s", "wobble_frequency_hz", "weave_frequency_13_5_hz", "NS_wobble_m_s",
         "NS_weave_m_s", "LPC_weave_m_s"]
SIX = [k for k in SEVEN if k != "weave_frequency_13_5_hz"]  # the linear weave frequency replaced by the cycle's
VARIANTS = {"7 targets (today)": SEVEN,
            "7 + weave cycle 0.91 Hz": SEVEN + ["weave_cycle_13_5_hz"],
            "6 + weave cycle (instead of the linear weave frequency)": SIX + ["weave_cycle_13_5_hz"],
            "7 + wobble phase 180 deg": SEVEN + ["wobble_phase_15_deg"],
            "7 + weave cycle + wobble phase": SEVEN + ["weave_cycle_13_5_hz", "wobble_phase_15_deg"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bike", default="racing-hands-on")
    ap.add_argument("--sensitivities", required=True)
    ap.add_argument("--record", required=True)
    ap.add_argument("--prior-weight", type=float, default=0.1, help="pull towards the shipped values per bound width")
    args = ap.parse_args(argv)
    from analysis.fidelity import TOLERANCES, Sensitivities, linear_tradeoff, paper_values, quantities
    from bikes import load_bike
    from bikes._io import atomic_write_text
    from bikes.parameters import BikeParameterError

    bike = load_bike(args.bike)
    data = json.loads(Path(args.sensitivities).read_text())
    sens = Sensitivities(base=data["base"], rows=data["rows"])
    out = Path(args.record)
    rec = json.loads(out.read_text()) if out.exists() else {"prior_weight": args.prior_weight, "variants": {}}
    paper = paper_values()
    for name, targets in VARIANTS.items():
        if name in rec["variants"]:
            continue
        if targets == SEVEN:  # today's fit: the shipped bicycle itself
            dp, predicted, shrink, got = {}, dict(sens.base), 1.0, dict(sens.base)
        else:
            dp, predicted = linear_tradeoff(sens, targets, bike, prior_weight=args.prior_weight)
            got, shrink = None, 1.0
            while got is None and shrink > 0.1:  # an impossible body (triangle inequality): a shorter step
                try:
                    candidate = bike.with_overrides({p: bike.get(p) + shrink * d for p, d in dp.items()})
                except BikeParameterError:
                    shrink *= 0.5
                    continue
                got = quantities(candidate)
            dp = {p: shrink * d for p, d in dp.items()}
        values = {p: bike.get(p) + d for p, d in dp.items()}
        rec["variants"][name] = {"targets": targets, "change": dp, "step_fraction": shrink, "values": values,
                                 "predicted": predicted,
                                 "achieved": {q: (got or {}).get(q) for q in TOLERANCES},
                                 "misfit_in_tolerances": {q: None if (got or {}).get(q) is None else
                                                          (got[q] - paper[q]) / TOLERANCES[q] for q in TOLERANCES}}
        atomic_write_text(out, json.dumps(rec, indent=1, default=float))
    keys = list(TOLERANCES)
    print("| variant | " + " | ".join(keys) + " |")
    for name, v in rec["variants"].items():
        cells = [v["achieved"][k] for k in keys]
        m = v["misfit_in_tolerances"]
        texts = ("none" if c is None else f"{c:.3f} ({m[k]:+.1f})" for k, c in zip(keys, cells))
        print(f"| {name} | " + " | ".join(texts) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
