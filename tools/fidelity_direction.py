#!/usr/bin/env python
"""Walk from the shipped bicycle along the first-order direction that moves one quantity (the weave-cycle
frequency or the wobble phase) while holding others (`analysis.fidelity.constrained_rate`) and evaluate the
model exactly at each step (`analysis.fidelity.quantities`): what the added target really costs the others.

    nice -n 10 python tools/fidelity_direction.py --sensitivities S.json --record D.json   # ~6 min
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

SPEEDS = ["H_wobble_m_s", "H_weave_m_s", "NS_wobble_m_s", "NS_weave_m_s", "LPC_weave_m_s"]
WALKS = {"weave cycle, 6 targets held": ("weave_cycle_13_5_hz", SPEEDS + ["wobble_frequency_hz"], +1.0),
         "wobble phase, 5 speeds held": ("wobble_phase_15_deg", SPEEDS, -1.0)}
STEPS_WIDTHS = (0.25, 0.5)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bike", default="racing-hands-on")
    ap.add_argument("--sensitivities", required=True)
    ap.add_argument("--record", required=True)
    args = ap.parse_args(argv)
    from analysis.calibration import PLAUSIBLE_BOUNDS
    from analysis.fidelity import TOLERANCES, Sensitivities, constrained_rate, paper_values, quantities
    from bikes import load_bike
    from bikes._io import atomic_write_text
    from bikes.parameters import BikeParameterError

    bike = load_bike(args.bike)
    data = json.loads(Path(args.sensitivities).read_text())
    sens = Sensitivities(base=data["base"], rows=data["rows"])
    out = Path(args.record)
    rec = json.loads(out.read_text()) if out.exists() else {}
    paper = paper_values()
    for name, (quantity, keep, sign) in WALKS.items():
        rate, direction = constrained_rate(sens, quantity, keep)
        for a in STEPS_WIDTHS:
            key = f"{name}, {a} widths"
            if key in rec:
                continue
            values = {p: bike.get(p) + sign * a * c * (PLAUSIBLE_BOUNDS[p][1] - PLAUSIBLE_BOUNDS[p][0])
                      for p, c in direction.items()}
            try:
                got = quantities(bike.with_overrides(values))
            except BikeParameterError as exc:
                rec[key] = {"values": values, "error": str(exc)}
                continue
            rec[key] = {"values": values, "first_order_change": sign * a * rate,
                        "achieved": {q: got.get(q) for q in TOLERANCES},
                        "misfit_in_tolerances": {q: None if got.get(q) is None else (got[q] - paper[q]) / TOLERANCES[q]
                                                 for q in TOLERANCES}}
            atomic_write_text(out, json.dumps(rec, indent=1, default=float))
    keys = list(TOLERANCES)
    print("| walk | " + " | ".join(keys) + " |")
    for key, v in rec.items():
        if "error" in v:
            print(f"| {key} | {v['error']} |")
            continue
        m = v["misfit_in_tolerances"]
        print(f"| {key} | " + " | ".join("none" if v["achieved"][k] is None else f"{v['achieved'][k]:.3f} ({m[k]:+.1f})"
                                      for k in keys) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
