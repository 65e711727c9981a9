"""
``hunting``: the command line of hunting_ros (no ROS needed), DESIGN.md section 6.

A thin layer: each subcommand parses its flags, calls a plain function of ``analysis``
and prints a line or ``--json``. Errors in arguments or config: one line, exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from .model.params import CONTACTS, MODELS, ParameterError, check_axle_load, load_config


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad argument in one line and exits 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _axle_load(text: str) -> float:
    try:
        return check_axle_load(float(text))
    except (ValueError, ParameterError) as exc:
        raise argparse.ArgumentTypeError(f"invalid axle load {text!r}: {exc}") from None


def _cmd_critical_speed(args: argparse.Namespace) -> int:
    from .analysis.critical_speed import (critical_speed_table, linear_critical_speed,
                                          markdown_table)

    if args.table:
        rows = critical_speed_table(load_config(args.config))
        if args.json:
            print(json.dumps([r.as_json() for r in rows], indent=1))
        else:
            print(markdown_table(rows))
        return 0 if all(r.success for r in rows) else 1
    config = load_config(args.config, model=args.model, contact=args.contact,
                         axle_load=args.axle_load)
    result = linear_critical_speed(config, args.axle_load)
    if args.json:
        print(json.dumps(result.as_json()))
    elif result.speed is None:
        print(f"{args.model} {args.contact} axle load {args.axle_load:.0f} N: "
              f"no linear critical speed ({result.message})")
    else:
        print(f"{args.model} {args.contact} axle load {args.axle_load:.0f} N: linear critical "
              f"speed {result.speed:.2f} m/s ({result.speed * 3.6:.1f} km/h), hunting "
              f"frequency {result.frequency:.3f} Hz")
    return 0 if result.success else 1


def build_parser() -> argparse.ArgumentParser:
    """The ``hunting`` argument parser with all subcommands."""
    parser = _Parser(prog="hunting", description="Railway wheelset hunting analysis "
                     "(seed: dynamic creep coefficients and external load).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    crit = sub.add_parser(
        "critical-speed", help="linear (Hopf) critical speed from the eigenvalues",
        description="Speed at which the real part of the hunting eigenvalue of the model "
        "linearised about the centred equilibrium crosses zero (to 0.01 m/s).")
    crit.add_argument("--model", choices=MODELS, default="3dof", help="equations of motion")
    crit.add_argument("--contact", choices=CONTACTS, default="dcc",
                      help="static (scc) or dynamic (dcc) creep coefficients")
    crit.add_argument("--axle-load", type=_axle_load, default=0.0, metavar="N",
                      help="external vertical axle load [N] (default 0)")
    crit.add_argument("--config", metavar="FILE", help="parameter file (default "
                      "config/wheelset.yaml)")
    crit.add_argument("--json", action="store_true", help="print one JSON object")
    crit.add_argument("--table", action="store_true",
                      help="every model x contact x axle load 0, 18, 120 kN (the README "
                      "table); ignores --model, --contact, --axle-load")
    crit.set_defaults(func=_cmd_critical_speed)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ParameterError as exc:
        print(f"hunting {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
