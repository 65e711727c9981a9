"""``hunting continuation``: limit-cycle branches with Floquet stability."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..model.config.params import ParameterError
from .common import (
    add_cases,
    add_equivalent_cone,
    add_outputs,
    add_work,
    cases,
    comma_list,
    config_of,
    continuation_run,
    equivalent_cone_ok,
    positive,
    progress,
    say,
    sibling,
    write_csv,
    write_json,
    write_plot,
    write_text,
)

NAME = "continuation"
HELP = "limit-cycle branches with Floquet stability"
DESCRIPTION = (
    "From the Hopf point of each model x contact x axle load, follow the hunting limit cycle "
    "in speed by pseudo-arclength continuation of periodic orbits (single shooting on the "
    "compiled RK4), through flange contact, with the Floquet multipliers of every cycle; "
    "locate folds, period doubling (and follow the period-2 branch), torus bifurcations, "
    "symmetry-breaking pitchforks (and follow the asymmetric branch) and the flange onset "
    "to 0.002 m/s. Seed's perfect track (docs/ANALYSIS.md).")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's flags."""
    add_cases(parser, speed_min=30.0)
    add_work(parser, 1, "local worker processes over cases (default 1: a progress bar in m/s "
             "along each branch)")
    parser.add_argument("--no-period-two", action="store_true",
                        help="do not follow period-2 branches from period doublings")
    parser.add_argument("--no-asymmetric", action="store_true",
                        help="do not follow the asymmetric branches from symmetry-breaking "
                        "pitchforks")
    parser.add_argument("--from-run", type=comma_list("run start", run_start), default=[],
                        metavar="V[:BOGIE],...", help="also follow, down and up in speed, the "
                        "cycle a run settles on at each speed V [m/s] (30 s from 11 mm at "
                        "--speed-max, down at 0.5 m/s^2 to V, 30 s there): the large cycle, "
                        "where it is not joined to the Hopf point's branch within the range "
                        "(a car); V:leading or V:trailing (a car): the other bogie and the car "
                        "body set at rest at V first, the branch where one bogie hunts")
    parser.add_argument("--runs-only", action="store_true", help="with --from-run: follow "
                        "only those branches (the Hopf speed is still found and reported)")
    add_outputs(parser, json_help="write every branch and point as JSON (run serially, "
                "the branches so far go to FILE's .partial sibling as each ends: a stopped "
                "run keeps them; removed when FILE is written)",
                csv_help="write one row per cycle as CSV",
                plot_help="write the bifurcation diagram as PNG")
    parser.add_argument("--sweep-json", metavar="FILE", help="overlay the points of a "
                        "`hunting sweep --json` file on the plot")
    add_equivalent_cone(parser)


def run_start(text: str) -> tuple[float, str]:
    """A --from-run entry: V or V:leading / V:trailing."""
    from ..analysis.continuation import HUNTING

    speed, _, which = text.partition(":")
    which = which.strip() or "all"
    if which not in HUNTING:
        raise argparse.ArgumentTypeError(f"{text!r}: V, V:leading or V:trailing")
    return positive(speed), which


def _load_sweep_json(path: str) -> list:
    """The cases (points only) of a ``hunting sweep --json`` file, for the overlay."""
    from ..analysis.results import CaseResult

    try:
        return [CaseResult.from_json(d) for d in json.loads(Path(path).read_text())]
    except (ValueError, KeyError, TypeError) as exc:
        raise ParameterError(f"--sweep-json {path}: not a hunting sweep JSON file ({exc})"
                             ) from None


def run(args: argparse.Namespace) -> int:
    """Follow every case's branches, then report."""
    if not equivalent_cone_ok(args, NAME):
        return 2
    config = config_of(args)
    if args.equivalent_cone is not None:
        return _beside_the_cones(args, config)
    sweeps = _load_sweep_json(args.sweep_json) if args.sweep_json else []
    return continuation_run(args, config, sweeps)


def _beside_the_cones(args: argparse.Namespace, config) -> int:
    """Every case on the profiles, on the cone of tan gamma_e at the amplitude asked for
    and on the cone of the centre slope (``critical_speed.cone_configs``): the three tables,
    one JSON object, CSV files (the cones' beside --csv: _cone, _centre_cone) and one
    diagram.
    """
    from ..analysis.continuation import continuation_cases
    from ..analysis.critical_speed import cone_configs
    from ..analysis.plots import continuation_figure
    from ..analysis.report import continuation_csv, continuation_table
    from ..model.wheel_rail.kernel_table import flange_clearance

    amplitude = args.equivalent_cone / 1000.0
    lam, cone, centre, centre_cone = cone_configs(config, amplitude)
    variants = (("profiles", "profiles", config),
                ("cone", f"cone of tan gamma_e({args.equivalent_cone:g} mm) = {lam:.4f}", cone),
                ("centre_cone", f"cone of the centre slope {centre:.4f}", centre_cone))
    results = {}
    with progress(args, "continuation", unit="m/s") as bar:
        for key, _, variant in variants:
            results[key] = continuation_cases(cases(args), variant, args.speed_min,
                                              args.speed_max, args.jobs, args.scheduler,
                                              not args.no_period_two,
                                              lambda done, total: bar(done, 3 * total))
    say(args, "\n\n".join(f"{title}:\n{continuation_table(results[key])}"
                          for key, title, _ in variants))
    write_json(args, {"amplitude_m": amplitude, "conicity": lam, "centre_conicity": centre,
                      **{key: [r.to_json() for r in results[key]] for key, _, _ in variants}})
    write_csv(args, lambda: continuation_csv(results["profiles"]))
    if getattr(args, "csv", None) and args.csv != "-":
        for key in ("cone", "centre_cone"):
            write_text(sibling(args.csv, f"_{key}"), continuation_csv(results[key]))
    everything = [r for key, _, _ in variants for r in results[key]]
    labels = [f"{r.label}, {title}" for key, title, _ in variants for r in results[key]]
    write_plot(args, lambda path: continuation_figure(
        everything, path, labels=labels, delta=flange_clearance(config),
        title="profiles beside their equivalent cones (the cones' flange: the seed's delta)"))
    return 0 if all(r.success for r in everything) else 1
