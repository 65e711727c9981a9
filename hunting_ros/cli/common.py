"""
What the verbs share: the parser class, number parsing, argument groups, progress bars and
the writing of ``--json``, ``--csv`` and ``--plot`` (the same meaning on every verb).

``--json [FILE]``, ``--csv FILE``: a file, or ``-`` for standard output (``--json`` alone
means ``-``); the verb's readable lines then go to standard error, so the data on
standard output stays parseable. ``--plot FILE``: a PNG file.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable
from pathlib import Path

from ..model.config.params import ParameterError, check, load_config, parse_assignment
from ..model.config.schema import BY_NAME

MODELS = BY_NAME["model"].choices
CONTACTS = BY_NAME["contact"].choices
STDOUT = "-"


class Parser(argparse.ArgumentParser):
    """argparse that reports a bad argument in one line and exits 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


# ----- values -----
def number(cast, minimum, exclusive: bool):
    """An argparse type: a finite ``cast`` number above (or at least) ``minimum``."""
    kind = "an integer" if cast is int else "a number"

    def parse(text: str):
        try:
            value = cast(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {kind}: {text!r}") from None
        if not math.isfinite(value) or value < minimum or (exclusive and value == minimum):
            bound = f"above {minimum}" if exclusive else f"at least {minimum}"
            raise argparse.ArgumentTypeError(f"must be {kind} {bound}, got {text!r}")
        return value
    return parse


positive = number(float, 0.0, exclusive=True)
whole = number(int, 1, exclusive=False)


def parameter(name: str):
    """An argparse type: a value of the schema parameter ``name``, validated by it."""
    def parse(text: str) -> float:
        try:
            return check(name, float(text))
        except (ValueError, ParameterError) as exc:
            raise argparse.ArgumentTypeError(f"invalid {name.replace('_', ' ')} {text!r}: "
                                             f"{exc}") from None
    return parse


def comma_list(kind: str, convert):
    """An argparse type: a comma list of ``convert``ed values, at least one."""
    def parse(text: str):
        try:
            values = [convert(v.strip()) for v in text.split(",") if v.strip()]
        except (ValueError, ParameterError, argparse.ArgumentTypeError) as exc:
            raise argparse.ArgumentTypeError(f"invalid {kind} list {text!r}: {exc}") from None
        if not values:
            raise argparse.ArgumentTypeError(f"empty {kind} list")
        return values
    return parse


def choice(allowed):
    """A converter that accepts only the ``allowed`` words."""
    def convert(value: str) -> str:
        if value not in allowed:
            raise ValueError(f"{value!r} is not one of {', '.join(allowed)}")
        return value
    return convert


def _assignment(text: str) -> tuple[str, object]:
    try:
        return parse_assignment(text)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


# ----- argument groups -----
def add_config(parser: argparse.ArgumentParser) -> None:
    """--config FILE and --set NAME=VALUE (repeatable)."""
    parser.add_argument("--config", metavar="FILE", help="parameter file (default "
                        "config/wheelset.yaml)")
    add_set(parser)


def add_set(parser: argparse.ArgumentParser) -> None:
    """--set NAME=VALUE (repeatable), validated by the schema."""
    parser.add_argument("--set", type=_assignment, action="append", metavar="NAME=VALUE",
                        help="override any parameter of docs/PARAMETERS.md, validated like "
                        "the node does (repeatable), e.g. --set lam=0.1 --set Ky=1e5")


def add_model(parser: argparse.ArgumentParser) -> None:
    """--model and --contact, one of each."""
    parser.add_argument("--model", choices=MODELS, default="3dof", help="equations of motion")
    parser.add_argument("--contact", choices=CONTACTS, default="dcc",
                        help="static (scc) or dynamic (dcc) creep coefficients")


def add_work(parser: argparse.ArgumentParser, jobs: int | None = None,
             jobs_help: str = "local worker processes (default: all cores)") -> None:
    """--jobs, --scheduler, --config, --set and --no-progress."""
    parser.add_argument("--jobs", type=whole, default=jobs or os.cpu_count() or 1,
                        metavar="N", help=jobs_help)
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run on a Dask distributed scheduler, e.g. tcp://host:8786")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_config(parser)


def add_duration(parser: argparse.ArgumentParser) -> None:
    """--duration S of each simulated point."""
    parser.add_argument("--duration", type=positive, default=20.0, metavar="S",
                        help="simulated seconds per point (default 20; unconverged runs are "
                        "extended up to 4x)")


def add_cases(parser: argparse.ArgumentParser, speed_min: float) -> None:
    """--model, --contact, --axle-loads (comma lists: every combination) and the speeds."""
    parser.add_argument("--model", type=comma_list("model", choice(MODELS)),
                        default=["3dof"],
                        help="comma list of 2dof, 3dof, bogie, car (default 3dof)")
    parser.add_argument("--contact", type=comma_list("contact", choice(CONTACTS)),
                        default=["dcc"], help="comma list of scc, dcc (default dcc)")
    parser.add_argument("--axle-loads", type=comma_list("axle load", parameter("axle_load")),
                        default=[0.0], metavar="N,N", help="comma list of axle loads [N]")
    add_speed_range(parser, speed_min, 60.0)


def add_speed_range(parser: argparse.ArgumentParser, low: float, high: float,
                    what: str = "") -> None:
    """--speed-min and --speed-max [m/s]."""
    parser.add_argument("--speed-min", type=positive, default=low,
                        help=f"[m/s] {what}(default {low:g})")
    parser.add_argument("--speed-max", type=positive, default=high,
                        help=f"[m/s] {what.replace('lower', 'upper')}(default {high:g})")


def add_outputs(parser: argparse.ArgumentParser, json_help: str | None = None,
                csv_help: str | None = None, plot_help: str | None = None) -> None:
    """The outputs the verb writes: --json [FILE], --csv FILE, --plot FILE."""
    if json_help:
        parser.add_argument("--json", nargs="?", const=STDOUT, metavar="FILE",
                            help=f"{json_help} (FILE, or - / no FILE for standard output)")
    if csv_help:
        parser.add_argument("--csv", metavar="FILE", help=f"{csv_help} (- for standard "
                            "output)")
    if plot_help:
        parser.add_argument("--plot", metavar="FILE", type=_png, help=plot_help)


def _png(text: str) -> str:
    if text == STDOUT:
        raise argparse.ArgumentTypeError("a plot is a PNG file: give a file name, not -")
    return text


def cases(args: argparse.Namespace) -> list[tuple[str, str, float]]:
    """Every (model, contact, axle load) of --model, --contact, --axle-loads."""
    return [(m, c, w) for m in args.model for c in args.contact for w in args.axle_loads]


def check_speed_range(args: argparse.Namespace) -> None:
    """--speed-max at or above --speed-min."""
    if args.speed_max < args.speed_min:
        raise ParameterError(f"--speed-max {args.speed_max:g} is below --speed-min "
                             f"{args.speed_min:g}")


# ----- the configuration -----
def config_of(args: argparse.Namespace, **fixed):
    """The config file with ``--set`` overrides, then the verb's own flags."""
    return load_config(getattr(args, "config", None), **dict(getattr(args, "set", None) or []),
                       **fixed)


def track_asked(args: argparse.Namespace) -> list[str]:
    """The ``--set`` names of the ``track`` section (the irregularity: track_irregularity,
    track_scale, ...): sweeps and paper-figures run on the seed's perfect track unless
    one is given. Not the track geometry of ``wheel_rail`` (track_gauge).
    """
    return [name for name, _ in (getattr(args, "set", None) or [])
            if name in BY_NAME and BY_NAME[name].section == "track"]


def perfect_track_only(args: argparse.Namespace, what: str) -> None:
    """Refuse a --set of the track irregularity for a method that follows the seed's
    perfect track.
    """
    asked = track_asked(args)
    if asked:
        raise ParameterError(f"{what} the seed's perfect track; drop the --set "
                             f"{', '.join(asked)} override")


# ----- progress -----
class Progress:
    """tqdm bar on stderr fed by the analysis' progress(done, total) callback."""

    def __init__(self, desc: str, enabled: bool, unit: str = "run") -> None:
        self.bar = None
        self.desc = desc
        self.enabled = enabled
        self.unit = unit

    def __call__(self, done: float, total: float) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm
            self.bar = tqdm(total=total, desc=self.desc, unit=self.unit, file=sys.stderr,
                            bar_format=None if self.unit != "m/s" else
                            "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} {unit} "
                            "[{elapsed}<{remaining}]")
        if self.bar.total != total:
            self.bar.total = total
            self.bar.refresh()
        self.bar.update(done)

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *_exc) -> None:
        if self.bar is not None:
            self.bar.close()


def progress(args: argparse.Namespace, desc: str, unit: str = "run") -> Progress:
    """The bar of a long verb (off with --no-progress)."""
    return Progress(desc, not getattr(args, "no_progress", False), unit)


# ----- writing -----
def _to_stdout(args: argparse.Namespace) -> bool:
    return STDOUT in (getattr(args, "json", None), getattr(args, "csv", None))


def say(args: argparse.Namespace, text: str) -> None:
    """The verb's readable lines: standard output, or standard error when data goes there."""
    if text:
        print(text, file=sys.stderr if _to_stdout(args) else sys.stdout)


def write_text(target: str, text: str) -> None:
    """``text`` into the file ``target``, or onto standard output for ``-``."""
    if target == STDOUT:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
    else:
        with open(target, "w", newline="") as handle:
            handle.write(text)


def write_json(args: argparse.Namespace, data) -> None:
    """``data`` to --json: indented in a file, one line on standard output."""
    if getattr(args, "json", None):
        write_text(args.json, json.dumps(data) if args.json == STDOUT
                   else json.dumps(data, indent=1))


def write_csv(args: argparse.Namespace, text: str | Callable[[], str]) -> None:
    """CSV text (or a function making it) to --csv."""
    if getattr(args, "csv", None):
        write_text(args.csv, text() if callable(text) else text)


def write_plot(args: argparse.Namespace, draw: Callable[[str], object]) -> None:
    """``draw(path)`` if --plot was given."""
    if getattr(args, "plot", None):
        draw(args.plot)


def sibling(path: str, suffix: str) -> str:
    """``path`` with ``suffix`` before its extension: out.csv -> out_continuation.csv."""
    p = Path(path)
    return str(p.with_name(p.stem + suffix + p.suffix))


# ----- the equivalent cones beside a profile model (`critical-speed`, `continuation`) -----
def add_equivalent_cone(parser: argparse.ArgumentParser) -> None:
    """--equivalent-cone [MM]."""
    parser.add_argument("--equivalent-cone", nargs="?", const=3.0, default=None,
                        type=positive, metavar="MM",
                        help="beside the profile model: the cone of its equivalent "
                        "conicity at MM mm amplitude (EN 15302, 1-10 mm; default 3) and the "
                        "cone of its centre slope")


def equivalent_cone_ok(args: argparse.Namespace, verb: str) -> bool:
    """False (having said why) if --equivalent-cone's amplitude is outside EN 15302's."""
    amplitude = getattr(args, "equivalent_cone", None)
    if amplitude is not None and not 1.0 <= amplitude <= 10.0:
        print(f"hunting {verb}: error: --equivalent-cone {amplitude:g}: the amplitude must "
              "be 1-10 mm (EN 15302's range)", file=sys.stderr)
        return False
    return True


# ----- continuation, for `continuation` and `sweep --method continuation|both` -----
def continuation_run(args: argparse.Namespace, config, sweeps: list) -> int:
    """Continuation of every case of the arguments: the table of special points, JSON
    (with the sweep's objects for ``sweeps``), CSV and the diagram with ``sweeps`` overlaid.
    """
    from ..analysis.continuation import continuation_cases
    from ..analysis.plots import continuation_figure
    from ..analysis.report import continuation_csv, continuation_table, sweep_csv
    from ..analysis.results import SweepWithContinuation
    from ..model.wheel_rail.kernel_table import flange_clearance

    check_speed_range(args)
    perfect_track_only(args, "continuation follows periodic orbits of")
    from_runs = tuple(getattr(args, "from_run", None) or ())
    outside = [v for v, _ in from_runs if not args.speed_min <= v <= args.speed_max]
    if outside:
        raise ParameterError(f"--from-run {outside[0]:g} m/s is outside --speed-min "
                             f"{args.speed_min:g} to --speed-max {args.speed_max:g}")
    one_bogie = [f"{v:g}:{which}" for v, which in from_runs if which != "all"]
    if one_bogie and args.model != ["car"]:
        raise ParameterError(f"--from-run {one_bogie[0]}: one bogie hunting needs --model "
                             f"car (not {','.join(args.model)})")
    hopf_branch = not getattr(args, "runs_only", False)
    if not hopf_branch and not from_runs:
        raise ParameterError("--runs-only needs --from-run: no branch would be followed")
    if sweeps and getattr(args, "csv", None) == STDOUT:
        raise ParameterError("--csv - with both methods would write two tables; give a file "
                             "name (the continuation's goes beside it, *_continuation.csv)")
    partial_path = partial = None
    target = getattr(args, "json", None)
    if (target and target != STDOUT and getattr(args, "jobs", 1) <= 1
            and not getattr(args, "scheduler", None)):
        partial_path = Path(sibling(target, ".partial"))

        def partial(done: list) -> None:  # the branches so far: a stopped run keeps them
            scratch = partial_path.with_name(partial_path.name + ".tmp")
            scratch.write_text(json.dumps([r.to_json() for r in done], indent=1))
            os.replace(scratch, partial_path)
    with progress(args, "continuation", unit="m/s") as bar:
        results = continuation_cases(cases(args), config, args.speed_min, args.speed_max,
                                     args.jobs, args.scheduler,
                                     not getattr(args, "no_period_two", False), bar,
                                     from_runs, hopf_branch,
                                     not getattr(args, "no_asymmetric", False), partial)
    say(args, continuation_table(results))
    if sweeps:  # both methods: the sweep's objects, each with its continuation
        write_json(args, [SweepWithContinuation(r, c).to_json()
                          for r, c in zip(sweeps, results)])
        write_csv(args, lambda: sweep_csv(sweeps))
        if getattr(args, "csv", None):
            write_text(sibling(args.csv, "_continuation"), continuation_csv(results))
    else:
        write_json(args, [r.to_json() for r in results])
        write_csv(args, lambda: continuation_csv(results))
    if partial_path is not None:
        partial_path.unlink(missing_ok=True)  # the whole result is written
    write_plot(args, lambda path: continuation_figure(results, path,
                                                      delta=flange_clearance(config),
                                                      sweeps=sweeps))
    return 0 if all(r.success for r in results) else 1
