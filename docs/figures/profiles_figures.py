"""The tables and figures of docs/ANALYSIS.md's S1002 / 60E1 study from the JSON files of
docs/figures/profiles_study.sh: profiles_continuation_{2dof,3dof}.png and the Markdown
table of critical speeds (printed).

    python docs/figures/profiles_figures.py [DIR]   # DIR: where the JSON files are
"""

import json
import sys
from pathlib import Path

from hunting_ros.analysis.plots import continuation_figure
from hunting_ros.analysis.results import CaseResult, ContinuationCase


def _cases(path: Path) -> dict:
    return {(c.model, c.contact, c.axle_load): c for c in
            (ContinuationCase.from_json(d) for d in json.loads(path.read_text()))}


def _v(speed) -> str:
    return "-" if speed is None else f"{speed:.2f}"


def main(where: Path) -> None:
    profiles = _cases(where / "profiles_continuation.json")
    cone = _cases(where / "profiles_cone3mm_continuation.json")
    centre = _cases(where / "profiles_centre_cone_continuation.json")
    sweeps = {(r.case.model, r.case.contact, r.case.axle_load): r for r in
              (CaseResult.from_json(d) for d in
               json.loads((where / "profiles_sweep.json").read_text()))}
    cones = json.loads((where / "profiles_cones.json").read_text())
    out = Path(__file__).parent
    for model in ("2dof", "3dof"):
        chosen = [c for k, c in profiles.items() if k[0] == model]
        continuation_figure(chosen, out / f"profiles_continuation_{model}.png",
                            delta=0.0062, title=f"{model.upper()} on S1002 / 60E1 1:40, "
                            "1435 / 1360 mm, perfect track")
    lam3, lam0 = cones["equivalent_conicity"], cones["centre_conicity"]
    print("| case | linear (Hopf) | Hopf type | nonlinear, continuation | nonlinear, brute "
          "force large | flange onset | folds | cone tan γe(3 mm) = "
          f"{lam3:.3f}: Hopf / nonlinear | cone of the centre slope {lam0:.3f}: Hopf / "
          "nonlinear |")
    print("|---|---:|---|---:|---:|---:|---|---:|---:|")
    for key, c in profiles.items():
        s, a, b = sweeps.get(key), cone[key], centre[key]
        folds = ", ".join(f"{v:.2f}" for v in c.fold_speeds) or "-"
        print(f"| {c.label} | {_v(c.hopf_speed or c.linear_critical_speed)} | "
              f"{c.hopf_type or '-'} | {_v(c.nonlinear_critical_speed)} | "
              f"{_v(s.nonlinear_critical_speed if s else None)} | "
              f"{_v(c.flange_onset_speed)} | {folds} | {_v(a.hopf_speed)} / "
              f"{_v(a.nonlinear_critical_speed)} | {_v(b.hopf_speed)} / "
              f"{_v(b.nonlinear_critical_speed)} |")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        sys.exit(__doc__)
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent)
