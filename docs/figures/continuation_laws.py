"""Draw docs/figures/continuation_creep_laws_{2dof,3dof}_scc_0kN.png from `hunting
continuation --json` files (one per creep law), with the continuation's own plot.

Regenerate (about 1 min):

    for m in 2dof 3dof; do
      hunting continuation --model $m --contact scc --speed-max 70 --json /tmp/$m-linear.json
      for mu in 0.3 0.15; do
        hunting continuation --model $m --contact scc --speed-max 70 \
          --set creep_law=shen_hedrick_elkins --set friction_coefficient=$mu \
          --json /tmp/$m-she-$mu.json
      done
      hunting continuation --model $m --contact scc --speed-max 70 --set creep_law=polach \
        --json /tmp/$m-polach.json
      python docs/figures/continuation_laws.py $m /tmp/$m-*.json
    done
"""

import json
import sys
from pathlib import Path

from hunting_ros.analysis.plots import continuation_figure
from hunting_ros.analysis.results import ContinuationCase


def main(model: str, paths: list[str]) -> None:
    cases = [ContinuationCase.from_json(case) for path in paths
             for case in json.loads(Path(path).read_text())]
    out = Path(__file__).with_name(f"continuation_creep_laws_{model}_scc_0kN.png")
    continuation_figure(cases, out, title=f"{model.upper()} SCC, 0 kN, perfect track: "
                        "creep laws")
    print(out)


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] in ("-h", "--help"):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
