"""``hunting continuation``: limit-cycle branches with Floquet stability."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..model.params import ParameterError
from .common import add_cases, add_outputs, add_work, config_of, continuation_run

NAME = "continuation"
HELP = "limit-cycle branches with Floquet stability"
DESCRIPTION = (
    "From the Hopf point of each model x contact x axle load, follow the hunting limit cycle "
    "in speed by pseudo-arclength continuation of periodic orbits (single shooting on the "
    "compiled RK4), through flange contact, with the Floquet multipliers of every cycle; "
    "locate folds, period doubling (and follow the period-2 branch), torus bifurcations and "
    "the flange onset to 0.01 m/s. Seed's perfect track (docs/ANALYSIS.md).")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's flags."""
    add_cases(parser, speed_min=30.0)
    add_work(parser, 1, "local worker processes over cases (default 1: a progress bar in m/s "
             "along each branch)")
    parser.add_argument("--no-period-two", action="store_true",
                        help="do not follow period-2 branches from period doublings")
    add_outputs(parser, json_help="write every branch and point as JSON",
                csv_help="write one row per cycle as CSV",
                plot_help="write the bifurcation diagram as PNG")
    parser.add_argument("--sweep-json", metavar="FILE", help="overlay the points of a "
                        "`hunting sweep --json` file on the plot")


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
    config = config_of(args)
    sweeps = _load_sweep_json(args.sweep_json) if args.sweep_json else []
    return continuation_run(args, config, sweeps)
