"""Speed and agreement of the bifurcation analysis: continuation vs AUTO-07p (vs brute force).

Run:  python benchmarks/bench_bifurcation.py [--bike racing-hands-on] [--ntst 40] [--auto-ntst 80]
                                             [--repeats 2] [--skip-two-parameter] [--skip-full]
                                             [--brute-force] [--tol 1e-3]

In one process, on one core (OMP/OpenBLAS/numba threads = 1), on the same model (default: the shipped
racing-hands-on):
  one-parameter : analysis.bifurcation.one_parameter_diagram over 5..25 m/s (ntst stated) against
                  AUTO-07p running the files `shimmy export --format auto07p` writes (NTST stated):
                  straight running, then the cycles from every HB (LP, TR = NS, PD, BP).
  two-parameter : the five curves of Figure 10 (H_wo, H_we, NS_wo, NS_we, LPC_we) over k_beta
                  3500..6000 against AUTO-07p's HB / LP / TR continuations (ISW = 2) of the same export.
  full          : `two_parameter_diagram` with the regions (what `shimmy bifurcation2` computes).
  brute force   : (optional) simulations + bisection on the NS_wo onset; runs are streamed (a coarse output
                  step until the last windows), so memory stays flat.
Times are CPU seconds of each side (this process / AUTO's child processes), best of --repeats, with the wall
times beside them.  Points are matched in both directions at 1e-6 m/s (equal accuracy); each side's points
without a partner are listed with the distance to the nearest point of the other side.
Targets: one-parameter ours/AUTO <= 1; two-parameter ours/AUTO <= 0.5; full diagram < 90 s; peak memory < 1 GB.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_v, "1")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from bikes import load_bike  # noqa: E402
from bikes.reduced import STATE_NAMES, ReducedBicycle  # noqa: E402

OURS_FOR_AUTO = {"HB": "H", "LP": "LPC", "TR": "NS", "PD": "PD", "BP": "BPC"}
MATCH_TOL_M_S = 1e-6
BOX = (3500.0, 6000.0)


def cpu_self() -> float:
    return time.process_time()


def cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def peak_rss_mb(who=resource.RUSAGE_SELF) -> float:
    return resource.getrusage(who).ru_maxrss / 1024.0


def best_of(repeats, fn):
    """(result of the last run, best CPU s, wall s of that run)."""
    best, wall, out = math.inf, math.nan, None
    for _ in range(repeats):
        c0, w0 = cpu_self(), time.perf_counter()
        out = fn()
        c = cpu_self() - c0
        if c < best:
            best, wall = c, time.perf_counter() - w0
    return out, best, wall


# ---- AUTO-07p --------------------------------------------------------------------------------------------

def auto_available() -> bool:
    return all(shutil.which(t) for t in ("auto-07p", "gfortran", "gcc"))


def run_auto(model, speeds, ntst, k_betas=None, repeats=1) -> dict:
    """Export, compile once (a warm-up run), then run the export's own script ``repeats`` times;
    CPU of AUTO's processes, wall time, and its JSON result."""
    from analysis.export import export_model

    work = Path(tempfile.mkdtemp(prefix="shimmy_auto_"))
    export_model(model, "auto07p", work, name="bike", speeds=speeds, k_betas=k_betas)
    if k_betas is None:
        (work / "c.bike.po").write_text((work / "c.bike.po").read_text().replace("NTST = 80", f"NTST = {ntst}"))

    def once():
        c0, w0 = cpu_children(), time.perf_counter()
        out = subprocess.run(["auto-07p", "bike.auto"], cwd=work, capture_output=True, text=True,
                             stdin=subprocess.DEVNULL)
        if out.returncode != 0:
            raise RuntimeError(f"AUTO-07p failed: {out.stderr[-500:]}")
        line = [s for s in out.stdout.splitlines() if s.startswith("SHIMMY_AUTO_RESULT ")][0]
        return json.loads(line.split(" ", 1)[1]), cpu_children() - c0, time.perf_counter() - w0

    once()                                         # compiles bike.c
    runs = [once() for _ in range(repeats)]
    data, cpu, wall = min(runs, key=lambda r: r[1])
    return {"data": data, "cpu_s": cpu, "wall_s": wall, "dir": str(work)}


# ---- matching ---------------------------------------------------------------------------------------------

def match_points(ours, theirs, tol=MATCH_TOL_M_S):
    """Pairs (ours, theirs, difference) within ``tol``, then the unmatched of each side with the distance to
    the nearest point of the same type on the other side."""
    pairs, used = [], set()
    for o in ours:
        cands = [(abs(t["speed_m_s"] - o["speed_m_s"]), i) for i, t in enumerate(theirs)
                 if t["type"] == o["type"] and i not in used]
        if cands and min(cands)[0] < tol:
            d, i = min(cands)
            used.add(i)
            pairs.append((o, theirs[i], o["speed_m_s"] - theirs[i]["speed_m_s"]))
    matched_ours = {id(p[0]) for p in pairs}

    def nearest(p, others):
        ds = [abs(q["speed_m_s"] - p["speed_m_s"]) for q in others if q["type"] == p["type"]]
        return min(ds) if ds else math.inf

    only_ours = [(o, nearest(o, theirs)) for o in ours if id(o) not in matched_ours]
    only_theirs = [(t, nearest(t, ours)) for i, t in enumerate(theirs) if i not in used]
    return pairs, only_ours, only_theirs


def auto_points(data) -> list:
    out, seen = [], set()
    for p in data["points"]:
        ty = OURS_FOR_AUTO.get(p["type"])
        key = (ty, round(p["speed_m_s"], 9))
        if ty is None or key in seen:
            continue
        seen.add(key)
        out.append({"type": ty, "speed_m_s": p["speed_m_s"], "name": f"AUTO {p['type']} ({p['branch']})"})
    return out


def print_matching(title, pairs, only_ours, only_theirs):
    print(f"  {title}: {len(pairs)} matched within {MATCH_TOL_M_S:g} m/s; "
          f"{len(only_ours)} only ours, {len(only_theirs)} only AUTO")
    for o, t, d in pairs:
        print(f"    {o['name']:9s} {o['speed_m_s']:.9f}  {t['name']:22s} {t['speed_m_s']:.9f}  diff {d:+.1e} m/s")
    for o, d in only_ours:
        print(f"    only ours: {o['name']:9s} {o['type']:4s} v = {o['speed_m_s']:.9f} "
              f"(nearest AUTO {o['type']}: {d:.2e} m/s)")
    for t, d in only_theirs:
        print(f"    only AUTO: {t['name']:22s} v = {t['speed_m_s']:.9f} (nearest ours: {d:.2e} m/s)")


# ---- sections ---------------------------------------------------------------------------------------------

def one_parameter(model, speeds, args):
    from analysis.bifurcation import one_parameter_diagram

    d, cpu, wall = best_of(args.repeats, lambda: one_parameter_diagram(model, speeds, ntst=args.ntst,
                                                                       progress=False))
    print(f"\none-parameter diagram, {speeds[0]:g}..{speeds[1]:g} m/s")
    print(f"  ours: ntst = {args.ntst}, ncol = 4, adapt_mesh = 5: CPU {cpu:.2f} s (wall {wall:.2f} s), "
          f"{sum(len(b.branch) for b in d.branches)} orbits")
    ours = [{"type": p.type, "speed_m_s": p.speed_m_s, "name": p.name} for p in d.points
            if p.type in OURS_FOR_AUTO.values()]
    if not auto_available():
        print("  AUTO-07p not installed (apt-get install auto-07p gfortran): no comparison")
        return d, None
    a = run_auto(model, speeds, args.auto_ntst, repeats=args.repeats)
    print(f"  AUTO-07p: NTST = {args.auto_ntst}, NCOL = 4 (the export's constants): CPU {a['cpu_s']:.2f} s "
          f"(wall {a['wall_s']:.2f} s)")
    print_matching("special points", *match_points(ours, auto_points(a["data"])))
    ratio = cpu / a["cpu_s"]
    print(f"  ours / AUTO-07p CPU time: {ratio:.2f} (target <= 1: {'met' if ratio <= 1 else 'NOT met'})")
    return d, a


def _our_curves(model, d, speeds, ntst):
    """The Hopf curves from the reference Hopf points and the NS / LPC curves from its points (their
    orbits moved to ``ntst`` intervals)."""
    from analysis.bifurcation.curves2d import cycle_curve, hopf_curve

    out = [hopf_curve(model, h.label, h.point, speeds, BOX, 400) for h in d.hopf]
    out += [cycle_curve(model, p, speeds, BOX, 5, 400, ntst=ntst) for p in d.points if p.type in ("NS", "LPC")]
    for c in out:
        c["name"] = f"{c['type']}_{c['branch'][:2]}"
    return out


def _curve_ends(c):
    """(type, v, k) of both ends of one of our curves."""
    out = []
    for e in c["curve"].ends:
        if e is not None:
            out.append((e.type, float(e.parameters[0]), float(e.parameters[1])))
    return out


def two_parameter(model, d, a1, speeds, args):
    curves, cpu, wall = best_of(args.repeats, lambda: _our_curves(model, d, speeds, args.curve_ntst))
    print(f"\ntwo-parameter curves over k_beta {BOX[0]:g}..{BOX[1]:g} (H_wo, H_we, NS_wo, NS_we, LPC_we)")
    print(f"  ours: CPU {cpu:.2f} s (wall {wall:.2f} s); orbits on ntst = {args.curve_ntst} (NS_we ends at an R1 "
          f"next to another: 40 intervals merge the two)")
    for c in curves:
        ends = ", ".join(f"{t} ({v:.9f}, {k:.4f})" for t, v, k in _curve_ends(c))
        print(f"    {c['name']:7s} {len(c['k_beta']):4d} points, "
              f"k {np.min(c['k_beta']):.2f}..{np.max(c['k_beta']):.2f}; "
              f"ends: {ends}")
    if a1 is None:
        return curves, None
    a2 = run_auto(model, speeds, args.auto_ntst, k_betas=BOX, repeats=1)
    cpu_auto = a2["cpu_s"] - a1["cpu_s"]
    print(f"  AUTO-07p: HB / LP / TR continued with ISW = 2, NTST = {args.auto_ntst}, DSMAX = 20, NMX = 600: "
          f"CPU {cpu_auto:.2f} s (its whole run {a2['cpu_s']:.2f} s minus the one-parameter run; wall of the "
          f"curves {a2['data']['times'].get('two_parameter_s', math.nan):.2f} s)")
    for c in a2["data"]["curves"]:
        v, k = c["speed_m_s"], c["k_beta"]
        last = [s["type"] for s in c["special"]][-1:] or ["?"]
        print(f"    AUTO {c['type']} from {c['from']:9s} DS {c['direction']:+.2f}: {len(v):4d} points, "
              f"k {min(k):.2f}..{max(k):.2f}, ends {last[0]} at ({v[-1]:.9f}, {k[-1]:.4f})")
    _compare_edges(curves, a2["data"]["curves"])
    ratio = cpu / cpu_auto
    print(f"  ours / AUTO-07p CPU time: {ratio:.2f} (target <= 0.5: {'met' if ratio <= 0.5 else 'NOT met'})")
    return curves, a2


def _compare_edges(curves, auto_curves):
    """Where a curve of each side ends on the same edge of the box: the speeds there, both ways."""
    ours = [(c["name"], v, k) for c in curves for t, v, k in _curve_ends(c) if t == "EP"]
    theirs = [(f"AUTO {c['type']} {c['from']}", c["speed_m_s"][-1], c["k_beta"][-1]) for c in auto_curves
              if c["special"] and c["special"][-1]["type"] in ("UZ", "EP")]
    print("  ends on the edge of the box, matched both ways (same k_beta edge, speeds within 1e-6 m/s):")
    for side, a, b in (("ours", ours, theirs), ("AUTO", theirs, ours)):
        for name, v, k in a:
            cand = [(abs(v2 - v), n2) for n2, v2, k2 in b if abs(k2 - k) < 1e-3 and abs(v2 - v) < 1e-3]
            if cand:
                dv, n2 = min(cand)
                if side == "ours":
                    verdict = "ok" if dv < MATCH_TOL_M_S else "OFF"
                    print(f"    {name:7s} ({v:.9f}, {k:.1f}) ~ {n2}: diff {dv:.1e} m/s {verdict}")
            else:
                print(f"    only {side}: {name} ends at ({v:.9f}, {k:.4f})")


def full_diagram(model, speeds, args):
    from analysis.bifurcation import two_parameter_diagram

    d2, cpu, wall = best_of(1, lambda: two_parameter_diagram(model, speeds, BOX, progress_bar=False))
    print(f"\nfull two-parameter diagram with regions (shimmy bifurcation2 --k-beta {BOX[0]:g}:{BOX[1]:g}): "
          f"CPU {cpu:.1f} s, wall {wall:.1f} s (target < 90 s: {'met' if wall < 90 and cpu < 90 else 'NOT met'})")
    print("  " + ", ".join(f"{k} {v:.1f}" for k, v in d2.timings.items()))
    print(f"  {len(d2.hopf_curves)} Hopf and {len(d2.cycle_curves)} NS/LPC curves, {len(d2.codim2_points)} codim-2 "
          f"points, {len(d2.slices)} slices, regions {sorted(d2.regions['legend'])}")
    return d2


# ---- brute force ------------------------------------------------------------------------------------------

def _simulate_tail(model, v, duration, tail, step=5e-4):
    """The last ``tail`` seconds of a ``duration`` s run from the default kick, sampled every ``step``;
    the run before is integrated with a 1 s output step (memory stays flat), or None if it fell."""
    lead = duration - tail
    x = None
    if lead > 0:
        res = model.simulate(v, lead, output_step_s=min(1.0, lead))
        if not res.success:
            return None
        x = {name: float(res.states[i, -1]) for i, name in enumerate(STATE_NAMES)}
    res = model.simulate(v, tail, initial=x, output_step_s=step)
    return res if res.success else None


def wobble_is_stable(model, v, duration, window=5.0):
    """Does a run from the default kick settle on a stable (constant-amplitude) wobble cycle?  The steer
    peaks of a wobble cycle have one height; on a torus the weave modulates them.  Judged on the last two
    windows: stable if the modulation is below 1e-3 or still shrinking (by > 20 %)."""
    res = _simulate_tail(model, v, duration, 2 * window + 1.0)
    if res is None:
        return False
    t, s = res.t_s, res.states[6]

    def modulation(a, b):
        x = s[(t >= a) & (t < b)]
        pk = x[1:-1][(x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])]
        if pk.size < 10 or pk.mean() < 1e-4:
            return math.inf
        return (pk.max() - pk.min()) / pk.mean()

    m1 = modulation(t[-1] - 2 * window, t[-1] - window)
    m2 = modulation(t[-1] - window, t[-1] + 1.0)
    return bool(m2 < 1e-3 or m2 < 0.8 * m1)


def brute_force_ns(model, lo, hi, tol, duration, grid=9, max_duration=8000.0):
    """Bracket by a speed grid, bisect the stable-wobble onset to ``tol``; double the simulated time until
    two successive onsets agree to ``tol``.  Returns (speed, runs, [(duration, speed)])."""
    runs = 0
    vs = np.linspace(lo, hi, grid)
    flags = [wobble_is_stable(model, v, duration) for v in vs]
    runs += grid
    k = next((i for i in range(len(vs) - 1) if not flags[i] and flags[i + 1]), None)
    if k is None:
        return None, runs, []
    a, b = vs[k], vs[k + 1]
    history, v_prev = [], None
    while True:
        while b - a > tol:
            m = 0.5 * (a + b)
            runs += 1
            a, b = (a, m) if wobble_is_stable(model, m, duration) else (m, b)
        v = 0.5 * (a + b)
        history.append((duration, v))
        if (v_prev is not None and abs(v - v_prev) < tol) or 2 * duration > max_duration:
            return v, runs, history
        width = max(4 * tol, 2 * abs(v - v_prev)) if v_prev is not None else (b - a)
        a, b, v_prev, duration = v - width, v + width, v, 2 * duration


def brute_force(model, d, t_one, args):
    ns = [p for p in d.points if p.type == "NS" and p.branch == "wobble"]
    if not ns:
        print("\nbrute force: the diagram has no wobble NS point to look for")
        return
    v_ns = ns[0].speed_m_s
    t0 = time.perf_counter()
    v_bf, runs, hist = brute_force_ns(model, max(5.0, v_ns - 0.6), min(25.0, v_ns + 0.4), args.tol, args.duration)
    t_bf = time.perf_counter() - t0
    print(f"\nbrute force (grid + bisection to {args.tol:g} m/s, runs streamed): {t_bf:.1f} s, {runs} runs")
    for dur, vv in hist:
        print(f"  runs of {dur:6.0f} s: onset {vv:.6f} m/s")
    if v_bf is not None:
        print(f"  NS_wo: brute force {v_bf:.6f} m/s, continuation {v_ns:.9f} m/s, difference {v_bf - v_ns:+.2e} m/s; "
              f"brute force / continuation time {t_bf / t_one:.1f}x")


# ---- main -------------------------------------------------------------------------------------------------

def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bike", default="racing-hands-on",
                    help="bike name or TOML (default: the shipped racing-hands-on)")
    ap.add_argument("--ntst", type=int, default=40, help="our collocation intervals")
    ap.add_argument("--auto-ntst", type=int, default=80, help="AUTO-07p's NTST")
    ap.add_argument("--curve-ntst", type=int, default=80, help="our collocation intervals on the NS / LPC curves")
    ap.add_argument("--repeats", type=int, default=2, help="best of this many runs")
    ap.add_argument("--skip-two-parameter", action="store_true")
    ap.add_argument("--skip-full", action="store_true")
    ap.add_argument("--brute-force", action="store_true", help="also the simulation bisection (minutes)")
    ap.add_argument("--tol", type=float, default=1e-3, help="brute-force bisection tolerance, m/s")
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds per brute-force run")
    args = ap.parse_args()

    model = ReducedBicycle(load_bike(args.bike))
    model.simulate(15.0, 0.1)                      # numba compilation outside the timings
    speeds = (5.0, 25.0)
    print(f"bike {model.bike.name}, k_beta = {model.k_beta_Nm_rad:g} N m/rad, c_delta = {model.c_delta_Nms_rad:g} "
          f"N m s/rad; one thread; times in CPU seconds of each side, best of {args.repeats}")
    d, a1 = one_parameter(model, speeds, args)
    if not args.skip_two_parameter:
        two_parameter(model, d, a1, speeds, args)
    if not args.skip_full:
        full_diagram(model, speeds, args)
    if args.brute_force:
        brute_force(model, d, max(1e-9, d.seconds), args)
    print(f"\npeak memory: this process {peak_rss_mb():.0f} MB, AUTO-07p's processes "
          f"{peak_rss_mb(resource.RUSAGE_CHILDREN):.0f} MB (target < 1 GB)")


if __name__ == "__main__":
    main()
