"""Step convergence table: scenario x plant step -> outcome and cost (docs/physics.md).

    .venv/bin/python benchmarks/convergence.py                       # default episode + scripted grasp
    .venv/bin/python benchmarks/convergence.py drake_prosthesis/diagrams/*.yaml --steps 0.0005 0.001 0.002 0.003
    .venv/bin/python benchmarks/convergence.py drake_prosthesis/diagrams/*.yaml --contact-mode fidelity --steps 0.001

Episodes run their first attempt only (a second attempt would hide a failed first). Each row
gives success, score, object slip while lifting and rotating, mean grasp force and epsilon while
holding (scripted grasps), real-time factor and wall time; the last column lists the
convergence criteria (``drake_prosthesis.simulation.convergence.TOLERANCES``) the scenario breaks against
its finest step.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drake_prosthesis.simulation.convergence import convergence_failures, outcome_at_step
from drake_prosthesis.simulation.scenario import default_scenario_path, load_scenario, scripted_scenario_path


def _fmt(v, spec):
    return "-".rjust(int(spec.split(".")[0])) if v is None else format(v, spec)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", type=Path,
                    default=[default_scenario_path(), scripted_scenario_path()])
    ap.add_argument("--steps", nargs="+", type=float, default=[0.0005, 0.001, 0.002, 0.003])
    ap.add_argument("--contact-mode", choices=["fast", "fidelity"], default=None,
                    help="run every scenario in this contact mode (default: each file's own)")
    a = ap.parse_args(argv)
    print(f"{'scenario':28s} {'step':>6s} {'ok':>3s} {'score':>5s} {'slipL mm':>8s} {'deg':>5s} "
          f"{'slipR mm':>8s} {'deg':>5s} {'force N':>7s} {'eps':>6s} {'rtf':>5s} {'wall s':>6s}")
    all_ok = True
    for path in a.scenarios:
        sc = load_scenario(path)
        rows = []
        for dt in a.steps:
            o = outcome_at_step(sc, dt, contact_mode=a.contact_mode)
            rows.append(o)
            print(f"{path.name:28s} {dt * 1e3:5.2g}ms {'yes' if o['success'] else 'NO':>3s} {o['score']:5d} "
                  f"{o['slip_lifting_m'] * 1e3:8.2f} {o['slip_lifting_deg']:5.2f} {o['slip_rotating_m'] * 1e3:8.2f} "
                  f"{o['slip_rotating_deg']:5.2f} {_fmt(o['grasp_force_N'], '7.1f')} {_fmt(o['epsilon'], '6.3f')} "
                  f"{o['real_time_factor']:5.2f} {o['wall_s']:6.1f}", flush=True)
        bad = convergence_failures(rows)
        all_ok &= not bad
        print(f"{path.name:28s} converged: {'yes' if not bad else 'NO -- ' + '; '.join(bad)}", flush=True)
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
