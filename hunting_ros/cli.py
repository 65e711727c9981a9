"""
``hunting``: the command line of hunting_ros (no ROS needed), DESIGN.md section 6.

A thin layer: each subcommand parses its flags, calls a plain function of ``analysis``
and prints a line or ``--json``. Errors in arguments or config: one line, exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from .model.params import ParameterError, check, load_config, parse_assignment
from .model.schema import BY_NAME
from .recording import RecordingError

MODELS = BY_NAME["model"].choices
CONTACTS = BY_NAME["contact"].choices


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad argument in one line and exits 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _axle_load(text: str) -> float:
    try:
        return check("axle_load", float(text))
    except (ValueError, ParameterError) as exc:
        raise argparse.ArgumentTypeError(f"invalid axle load {text!r}: {exc}") from None


def _assignment(text: str) -> tuple[str, object]:
    try:
        return parse_assignment(text)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _track_asked(args: argparse.Namespace) -> bool:
    """Whether ``--set`` asked for a track irregularity: sweeps and paper-figures run on
    the seed's perfect track unless it did.
    """
    return any(name.startswith("track_") for name, _ in (args.set or []))


def _config(args: argparse.Namespace, **fixed):
    """The config file with ``--set`` overrides, then the subcommand's own flags."""
    return load_config(args.config, **dict(args.set or []), **fixed)


def _cmd_critical_speed(args: argparse.Namespace) -> int:
    from .analysis.critical_speed import (
        critical_speed_table,
        linear_critical_speed,
        markdown_table,
    )

    if args.table:
        rows = critical_speed_table(_config(args))
        if args.json:
            print(json.dumps([r.as_json() for r in rows], indent=1))
        else:
            print(markdown_table(rows))
        return 0 if all(r.success for r in rows) else 1
    config = _config(args, model=args.model, contact=args.contact, axle_load=args.axle_load)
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


def _csv_list(kind, convert):
    def parse(text: str):
        try:
            values = [convert(v.strip()) for v in text.split(",") if v.strip()]
        except (ValueError, ParameterError) as exc:
            raise argparse.ArgumentTypeError(f"invalid {kind} list {text!r}: {exc}") from None
        if not values:
            raise argparse.ArgumentTypeError(f"empty {kind} list")
        return values
    return parse


def _choice(allowed):
    def convert(value: str) -> str:
        if value not in allowed:
            raise ValueError(f"{value!r} is not one of {', '.join(allowed)}")
        return value
    return convert


def _number(cast, minimum, exclusive: bool):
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


_positive = _number(float, 0.0, exclusive=True)
_jobs = _number(int, 1, exclusive=False)


class _Progress:
    """tqdm bar on stderr fed by the analysis' progress(done, total) callback."""

    def __init__(self, desc: str, enabled: bool, unit: str = "run") -> None:
        self.bar = None
        self.desc = desc
        self.enabled = enabled
        self.unit = unit

    def __call__(self, done: int, total: int) -> None:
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

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _summary_line(r) -> str:
    def f(v):
        return "   -  " if v is None else f"{v:6.2f}"
    return (f"{r.case.label:22} linear {f(r.linear_critical_speed)}  onset "
            f"{f(r.sweep_onset_speed)}  nonlinear {f(r.nonlinear_critical_speed)} "
            f"(ramp {f(r.nonlinear_critical_speed_ramp)})  flange {f(r.flange_onset_speed)}  "
            f"{r.hopf_type or '-':12} period doubling {f(r.period_doubling_speed)} m/s")


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .analysis.plots import bifurcation_figure
    from .analysis.steady import WINDOW
    from .analysis.sweep import Case, speed_grid, sweep

    config = _config(args)
    if args.duration < 3 * WINDOW:
        raise ParameterError(f"--duration must be at least {3 * WINDOW:g} s, "
                             f"got {args.duration:g}")
    if args.speed_max < args.speed_min:
        raise ParameterError(f"--speed-max {args.speed_max:g} is below --speed-min "
                             f"{args.speed_min:g}")
    if args.method == "continuation":
        return _continuation(args, config, [])
    speeds = speed_grid(args.speed_min, args.speed_max, args.speed_step)
    cases = [Case(m, c, w) for m in args.model for c in args.contact for w in args.axle_loads]
    bar = _Progress("sweep", not args.no_progress)
    try:
        results = sweep(cases, speeds, args.duration, config, args.jobs, args.scheduler,
                        bar, ramp=not args.no_ramp, keep_track=_track_asked(args))
    finally:
        bar.close()
    for r in results:
        print(_summary_line(r))
    if args.method == "both":
        return _continuation(args, config, results)
    if args.json:
        Path(args.json).write_text(json.dumps([r.as_json() for r in results], indent=1))
    if args.csv:
        _write_csv(args.csv, results)
    if args.plot:
        bifurcation_figure(results, args.plot, delta=config.wheelset.delta)
    return 0


def _continuation(args: argparse.Namespace, config, sweeps: list) -> int:
    """Continuation of every case (``hunting continuation``, ``sweep --method``): the
    table of special points, JSON, CSV and the diagram with ``sweeps`` overlaid.
    """
    from .analysis.continuation import continuation_cases
    from .analysis.plots import continuation_figure

    if args.speed_max < args.speed_min:
        raise ParameterError(f"--speed-max {args.speed_max:g} is below --speed-min "
                             f"{args.speed_min:g}")
    if _track_asked(args):
        raise ParameterError("continuation follows periodic orbits of the seed's perfect "
                             "track; drop the --set track_... override")
    cases = [(m, c, w) for m in args.model for c in args.contact for w in args.axle_loads]
    bar = _Progress("continuation", not args.no_progress, unit="m/s")
    try:
        results = continuation_cases(cases, config, args.speed_min, args.speed_max,
                                     args.jobs, args.scheduler,
                                     not getattr(args, "no_period_two", False), bar)
    finally:
        bar.close()
    print(continuation_table(results))
    if args.json:
        if sweeps:  # both methods: the sweep's objects, each with its continuation
            out = [{**r.as_json(), "continuation": c} for r, c in zip(sweeps, results)]
        else:
            out = results
        Path(args.json).write_text(json.dumps(out, indent=1))
    if args.csv:
        if sweeps:
            _write_csv(args.csv, sweeps)
        path = args.csv if not sweeps else str(Path(args.csv).with_suffix("")) + \
            "_continuation.csv"
        _write_continuation_csv(path, results)
    if args.plot:
        continuation_figure(results, args.plot, delta=config.wheelset.delta, sweeps=sweeps)
    return 0 if all(c["branches"][0]["success"] for c in results) else 1


def continuation_table(results: list[dict]) -> str:
    """One line per case, then one per special point (plain text)."""
    def f(v):
        return "   -  " if v is None else f"{v:6.2f}"
    lines = []
    for c in results:
        label = f"{c['model']} {c['contact']} {c['axle_load_n'] / 1000:g} kN"
        main = c["branches"][0]
        lines.append(f"{label:22} Hopf {f(c['hopf_speed_mps'])} ({c['hopf_type'] or '-'})  "
                     f"nonlinear {f(c['nonlinear_critical_speed_mps'])}  flange "
                     f"{f(c['flange_onset_speed_mps'])}  points "
                     f"{sum(len(b['points']) for b in c['branches'])}: {main['message']}")
    lines.append("")
    lines.append(f"{'case':22} {'branch':26} {'special point':16} {'V [m/s]':>8} "
                 f"{'period [s]':>10} {'max|y| [mm]':>11}")
    for c in results:
        label = f"{c['model']} {c['contact']} {c['axle_load_n'] / 1000:g} kN"
        for b in c["branches"]:
            for s in b["special_points"]:
                lines.append(f"{label:22} {b['label']:26} {s['kind']:16} "
                             f"{s['speed_mps']:8.3f} {s['period_s']:10.4f} "
                             f"{1000 * s['amplitude_y_m']:11.3f}")
    return "\n".join(lines)


def _write_continuation_csv(path: str, results: list[dict]) -> None:
    import csv

    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["model", "contact", "axle_load_n", "branch", "speed_mps", "period_s",
                         "frequency_hz", "amplitude_y_m", "amplitude_yaw_rad", "stable",
                         "flange_contact", "largest_multiplier_abs", "trivial_multiplier_abs"])
        for c in results:
            for b in c["branches"]:
                for p in b["points"]:
                    writer.writerow([
                        c["model"], c["contact"], c["axle_load_n"], b["label"], p["speed_mps"],
                        p["period_s"], p["frequency_hz"], p["amplitude_y_m"],
                        p["amplitude_yaw_rad"], p["stable"], p["flange_contact"],
                        max(math.hypot(*m) for m in p["multipliers"]),
                        math.hypot(*p["trivial_multiplier"])])


def _load_sweep_json(path: str) -> list:
    """CaseResults (points only) from a ``hunting sweep --json`` file, for the overlay."""
    from .analysis.sweep import Case, CaseResult

    try:
        data = json.loads(Path(path).read_text())
        return [CaseResult(Case(d["model"], d["contact"], float(d["axle_load_n"])),
                           list(d["points"])) for d in data]
    except (ValueError, KeyError, TypeError) as exc:
        raise ParameterError(f"--sweep-json {path}: not a hunting sweep JSON file ({exc})"
                             ) from None


def _cmd_continuation(args: argparse.Namespace) -> int:
    config = _config(args)
    sweeps = _load_sweep_json(args.sweep_json) if args.sweep_json else []
    return _continuation(args, config, sweeps)


def _write_csv(path: str, results) -> None:
    import csv

    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["model", "contact", "axle_load_n", "speed_mps", "branch",
                         "max_abs_y_m", "max_abs_psi_rad", "frequency_hz", "flange_contact",
                         "hunting", "steady", "y_peaks_m"])
        for r in results:
            for p in sorted(r.points + r.refined, key=lambda q: (q["speed_mps"], q["branch"])):
                writer.writerow([r.case.model, r.case.contact, r.case.axle_load,
                                 p["speed_mps"], p["branch"], p["max_abs_y_m"],
                                 p["max_abs_psi_rad"], p["frequency_hz"], p["flange_contact"],
                                 p["hunting"], p["steady"],
                                 " ".join(f"{v:.6g}" for v in p["y_peaks_m"])])


def _cmd_paper_figures(args: argparse.Namespace) -> int:
    from .analysis.paper import paper_figures

    config = _config(args, time_step=args.time_step)
    if args.method != "brute-force" and _track_asked(args):
        raise ParameterError("continuation follows periodic orbits of the seed's perfect "
                             "track; drop the --set track_... override")
    bar = _Progress("paper-figures", not args.no_progress,
                    unit="m/s" if args.method == "continuation" else "run")
    try:
        results = paper_figures(args.outdir, config, args.jobs, args.scheduler,
                                args.duration, progress=bar, keep_track=_track_asked(args),
                                method=args.method)
    finally:
        bar.close()
    for r in results:
        print(_summary_line(r))
    if args.method != "brute-force":
        print((Path(args.outdir) / "continuation.md").read_text(), end="")
    print(f"figures and tables in {args.outdir}")
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    import numpy as np

    from .analysis.maps import parse_axis, speed_grid_of, stability_map
    from .analysis.plots import map_figure

    if _track_asked(args):
        raise ParameterError("a map is of the seed's perfect track; drop the --set track_... "
                             "override")
    if not args.vary:
        raise ParameterError("give one or two --vary NAME=LOW:HIGH:COUNT")
    axes = [parse_axis(text) for text in args.vary]
    config = _config(args)
    cache = None if args.no_cache else (args.cache or "default")
    bar = _Progress("map", not args.no_progress, unit="point")
    try:
        result = stability_map(config, args.model, args.contact, axes, args.nonlinear,
                               args.speed_min, args.speed_max, args.jobs, args.scheduler,
                               cache, bar)
    finally:
        bar.close()
    linear = speed_grid_of(result)
    nominal = result["nominal"]
    found = linear[np.isfinite(linear)]
    shape = " x ".join(f"{len(a.values)} {a.name}" for a in axes)
    print(f"{args.model} {args.contact} map over {shape}: linear critical speed "
          + (f"{found.min():.2f} to {found.max():.2f} m/s" if found.size else "none found")
          + f" ({linear.size - found.size} points without); nominal "
          f"{nominal['linear_critical_speed_mps']} m/s")
    if args.nonlinear != "none":
        nl = speed_grid_of(result, "nonlinear_critical_speed_mps")
        ok = nl[np.isfinite(nl)]
        print(f"  nonlinear ({args.nonlinear}): "
              + (f"{ok.min():.2f} to {ok.max():.2f} m/s" if ok.size else "none found")
              + f"; nominal {nominal.get('nonlinear_critical_speed_mps')} m/s")
    if result["cache"]:
        print(f"  points kept in {result['cache']} (a rerun of the same request resumes)")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1))
    if args.csv:
        import csv

        with open(args.csv, "w", newline="") as handle:
            writer = csv.writer(handle)
            names = [a.name for a in axes]
            keys = ["linear_critical_speed_mps", "hunting_frequency_hz"] + (
                ["nonlinear_critical_speed_mps"] if args.nonlinear != "none" else [])
            writer.writerow(names + keys)
            for point in result["points"]:
                writer.writerow([point["values"][n] for n in names]
                                + [point.get(k) for k in keys])
    if args.plot:
        map_figure(result, args.plot)
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from .recording.reader import info

    data = info(args.run)
    if args.json:
        print(json.dumps({k: data[k] for k in ("message_count", "duration_s", "topics",
                                                "complete", "needs_repair", "lost", "files",
                                                "configuration")}))
        return 0
    print(f"{args.run}: {data['message_count']} messages over {data['duration_s']:.3f} s, "
          f"{'complete' if data['complete'] else 'INCOMPLETE'}")
    for name, topic in sorted(data["topics"].items()):
        print(f"  {name:36} {topic['type']:40} {topic['count']:8d}")
    conf = data["configuration"]
    try:
        cfg = json.loads(conf.get("configuration", "{}"))
        if not isinstance(cfg, dict):
            raise ValueError("not an object")
    except ValueError:
        print("  configuration: stored, but not readable JSON")
    else:
        if cfg:
            print(f"  configuration: {cfg.get('model')} {cfg.get('contact')}, V = "
                  f"{cfg.get('speed')} m/s, W_ext = {cfg.get('axle_load')} N, time step "
                  f"{cfg.get('time_step')} s, track {cfg.get('track_irregularity', 'none')} "
                  f"(hunting_ros {conf.get('version', '?')})")
    for line in data["lost"]:
        print(f"  lost: {line}")
    if data["needs_repair"]:
        print(f"  this bag needs repair for other readers: hunting repair {args.run}")
    return 0


def _cmd_repair(args: argparse.Namespace) -> int:
    from .recording.repair import repair

    result = repair(args.run, args.output)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"wrote {result['out']}: {result['messages']} messages on "
              f"{len(result['topics'])} topics, complete and indexed")
        for line in result["lost"]:
            print(f"  not recoverable: {line}")
    return 0


def _cmd_resim(args: argparse.Namespace) -> int:
    from .recording.runs import load_run, resimulate

    run = load_run(args.run)
    if args.set:
        run.config = run.config.replace(**dict(args.set))
    result = resimulate(run)
    result["commands"] = len(run.commands)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"re-simulated {result['samples']} samples with {result['commands']} commands: "
              f"largest deviation |y| {result['max_abs_y_deviation_m']:.3g} m, |psi| "
              f"{result['max_abs_yaw_deviation_rad']:.3g} rad")
    return 0


def _cmd_analyze(args: argparse.Namespace) -> int:
    from .analysis.critical_speed import linear_critical_speed
    from .analysis.recorded import analyze_ramp, ramp_figure
    from .model.safety import Limits
    from .recording.runs import load_run

    run = load_run(args.run)

    def limits(load: float) -> Limits:
        return Limits.of(run.config, load)
    results = analyze_ramp(run.t, run.y, run.vy, run.speed, run.axle_load,
                           run.config.wheelset.delta, run.safety, limits)
    opt = run.config.options
    out, linear = [], {}
    for res in results:
        linear[res.axle_load] = linear_critical_speed(run.config, res.axle_load).speed
        out.append(res.as_json(opt.model, opt.contact, linear[res.axle_load]))
        crit = linear[res.axle_load]
        exceeded = ", ".join(f"{k} from {v:.2f} m/s" for k, v in
                             res.limit_exceeded_speed.items() if v is not None) or "none"
        print(f"{opt.model} {opt.contact} {res.axle_load / 1000:g} kN: linear "
              f"{crit if crit is None else round(crit, 2)} m/s, nonlinear (down) "
              f"{res.nonlinear_critical_speed} m/s, onset (up) {res.onset_speed_up} m/s; "
              f"running-safety limits exceeded: {exceeded}")
    for line in run.lost:
        print(f"  lost: {line}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    if args.plot:
        loads = ", ".join(f"{r.axle_load / 1000:g}" for r in results)
        ramp_figure(results, run.t, run.y, run.vy, args.plot,
                    title=f"{opt.model} {opt.contact}, axle loads {loads} kN, track "
                    f"{run.config.track.track_irregularity}", delta=run.config.wheelset.delta,
                    linear=linear, limits=limits)
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    # the ROS layer runs as its own process: the CLI never imports it (DESIGN.md section 2)
    import importlib.util
    import subprocess

    if importlib.util.find_spec("rclpy") is None:
        print("hunting replay: error: needs rclpy (the ROS 2 wheels or a ROS install)",
              file=sys.stderr)
        return 1
    ros_args = ["--ros-args", "-p", f"bag:={args.run}", "-p", f"rate:={float(args.rate)}",
                "-p", f"loop:={str(args.loop).lower()}", "-p",
                f"start_offset:={float(args.start_offset)}", "-p",
                f"publish_clock:={str(args.clock).lower()}"]
    if args.topics:
        ros_args += ["-p", f"topics:={args.topics}"]
    child = subprocess.Popen([sys.executable, "-m", "hunting_ros.ros.replay_node", *ros_args])
    try:
        return child.wait()
    except KeyboardInterrupt:  # Ctrl-C reached the child too: let it close in order
        return child.wait()


def _add_set_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--set", type=_assignment, action="append", metavar="NAME=VALUE",
                        help="override any parameter of docs/PARAMETERS.md, validated like "
                        "the node does (repeatable), e.g. --set lam=0.1 --set Ky=1e5")


def _cmd_params(args: argparse.Namespace) -> int:
    from .model import schema

    if args.yaml:
        sys.stdout.write(schema.yaml_text())
    elif args.markdown:
        sys.stdout.write(schema.markdown_text())
    elif args.json:
        print(json.dumps([{"name": s.name, "section": s.section, "kind": s.kind,
                           "default": s.default, "unit": s.unit, "description": s.description,
                           "low": s.low, "high": s.high, "low_open": s.low_open,
                           "high_open": s.high_open, "choices": list(s.choices),
                           "runtime": s.runtime} for s in schema.SCHEMA], indent=1))
    else:
        for s in schema.SCHEMA:
            allowed = (s.interval if s.kind in ("float", "int") else
                       "|".join(s.choices) if s.kind == "choice" else s.kind)
            print(f"{s.name:30} {schema.yaml_value(s.default):>12} {s.unit:10} "
                  f"{allowed:24} {'run time' if s.runtime else '':8} {s.description}")
    return 0


def _add_run_flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--duration", type=_positive, default=20.0, metavar="S",
                        help="simulated seconds per point (default 20; unconverged runs are "
                        "extended up to 4x)")
    _add_work_flags(parser)


def _add_case_flags(parser: argparse.ArgumentParser, speed_min: float) -> None:
    """--model, --contact, --axle-loads (comma lists: every combination) and the speeds."""
    parser.add_argument("--model", type=_csv_list("model", _choice(MODELS)),
                        default=["3dof"], help="comma list of 2dof, 3dof (default 3dof)")
    parser.add_argument("--contact", type=_csv_list("contact", _choice(CONTACTS)),
                        default=["dcc"], help="comma list of scc, dcc (default dcc)")
    parser.add_argument("--axle-loads", type=_csv_list("axle load", lambda v: check(
        "axle_load", float(v))), default=[0.0], metavar="N,N",
        help="comma list of axle loads [N]")
    parser.add_argument("--speed-min", type=_positive, default=speed_min,
                        help=f"[m/s] (default {speed_min:g})")
    parser.add_argument("--speed-max", type=_positive, default=60.0,
                        help="[m/s] (default 60)")


def _add_work_flags(parser: argparse.ArgumentParser, jobs: int | None = None,
                    jobs_help: str = "local worker processes (default: all cores)") -> None:
    """--jobs, --scheduler, --config, --no-progress and --set."""
    parser.add_argument("--jobs", type=_jobs, default=jobs or os.cpu_count() or 1,
                        metavar="N", help=jobs_help)
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run on a Dask distributed scheduler, e.g. tcp://host:8786")
    parser.add_argument("--config", metavar="FILE", help="parameter file (default "
                        "config/wheelset.yaml)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_set_flag(parser)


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
    _add_set_flag(crit)
    crit.add_argument("--table", action="store_true",
                      help="every model x contact x axle load 0, 18, 120 kN (the README "
                      "table); ignores --model, --contact, --axle-load")
    crit.set_defaults(func=_cmd_critical_speed)

    sw = sub.add_parser(
        "sweep", help="brute-force bifurcation diagrams and nonlinear critical speeds",
        description="Simulate every model x contact x axle load at each speed from a small "
        "and a large disturbance; report the steady amplitude, Poincare peaks, frequency and "
        "flange contact per point, and the linear, nonlinear (brute force and one-run ramp) "
        "and flange-onset critical speeds per case (docs/ANALYSIS.md).")
    _add_case_flags(sw, speed_min=10.0)
    sw.add_argument("--speed-step", type=_positive, default=1.0, help="[m/s] (default 1)")
    _add_run_flags(sw)
    sw.add_argument("--json", metavar="FILE", help="write all cases and points as JSON")
    sw.add_argument("--csv", metavar="FILE", help="write one row per point as CSV")
    sw.add_argument("--plot", metavar="FILE", help="write the bifurcation diagram as PNG")
    sw.add_argument("--no-ramp", action="store_true",
                    help="skip the one-run deceleration method")
    sw.add_argument("--method", choices=("brute-force", "continuation", "both"),
                    default="brute-force", help="brute-force simulation (default), limit-"
                    "cycle continuation (as `hunting continuation`), or both, the sweep's "
                    "points overlaid on the branches in --plot")
    sw.set_defaults(func=_cmd_sweep)

    co = sub.add_parser(
        "continuation", help="limit-cycle branches with Floquet stability",
        description="From the Hopf point of each model x contact x axle load, follow the "
        "hunting limit cycle in speed by pseudo-arclength continuation of periodic orbits "
        "(single shooting on the compiled RK4), through flange contact, with the Floquet "
        "multipliers of every cycle; locate folds, period doubling (and follow the period-2 "
        "branch), torus bifurcations and the flange onset to 0.01 m/s. Seed's perfect "
        "track (docs/ANALYSIS.md).")
    _add_case_flags(co, speed_min=30.0)
    _add_work_flags(co, 1, "local worker processes over cases (default 1: a progress bar "
                    "in m/s along each branch)")
    co.add_argument("--no-period-two", action="store_true",
                    help="do not follow period-2 branches from period doublings")
    co.add_argument("--json", metavar="FILE", help="write every branch and point as JSON")
    co.add_argument("--csv", metavar="FILE", help="write one row per cycle as CSV")
    co.add_argument("--plot", metavar="FILE", help="write the bifurcation diagram as PNG")
    co.add_argument("--sweep-json", metavar="FILE", help="overlay the points of a "
                    "`hunting sweep --json` file on the plot")
    co.set_defaults(func=_cmd_continuation)

    mp = sub.add_parser(
        "map", help="stability map: critical speeds over a grid of one or two parameters",
        description="Linear (eigenvalue) critical speed, and on request the nonlinear one, "
        "at every point of a grid of one or two schema parameters (e.g. --vary "
        "lam=0.02:0.40:20 --vary axle_load=0:150000:16), for one model and contact on the "
        "seed's perfect track. Finished points are cached: an interrupted map resumes.")
    mp.add_argument("--model", choices=MODELS, default="3dof", help="equations of motion")
    mp.add_argument("--contact", choices=CONTACTS, default="dcc",
                    help="static (scc) or dynamic (dcc) creep coefficients")
    mp.add_argument("--vary", action="append", metavar="NAME=LOW:HIGH:COUNT",
                    help="a parameter and its values (COUNT equally spaced, ends included; "
                    "or NAME=V1,V2,...); once or twice")
    mp.add_argument("--nonlinear", choices=("none", "ramp", "continuation"), default="none",
                    help="also the nonlinear critical speed: one-run ramp or continuation "
                    "(default none)")
    mp.add_argument("--speed-min", type=_positive, default=10.0,
                    help="[m/s] lower end of the nonlinear search (default 10)")
    mp.add_argument("--speed-max", type=_positive, default=100.0,
                    help="[m/s] upper end of the nonlinear search (default 100)")
    _add_work_flags(mp)
    mp.add_argument("--cache", metavar="FILE", help="keep finished points here (default "
                    "~/.cache/hunting_ros/map-<request>.jsonl)")
    mp.add_argument("--no-cache", action="store_true", help="keep nothing between runs")
    mp.add_argument("--json", metavar="FILE", help="write the map as JSON")
    mp.add_argument("--csv", metavar="FILE", help="write one row per grid point as CSV")
    mp.add_argument("--plot", metavar="FILE", help="write the map as PNG (heat map for two "
                    "parameters)")
    mp.set_defaults(func=_cmd_map)

    pf = sub.add_parser(
        "paper-figures", help="regenerate seed Figs. 6-13 and a table of critical speeds",
        description="One sweep of {2dof, 3dof} x {scc, dcc} x {0, 18, 120} kN over 10-60 m/s, "
        "drawn as seed Figs. 6-12, phase portraits at 55 m/s (seed Fig. 13), and "
        "critical_speeds.json / .md.")
    pf.add_argument("outdir", help="folder for the PNG, JSON and Markdown files")
    pf.add_argument("--method", choices=("brute-force", "continuation", "both"),
                    default="brute-force", help="brute-force sweep (the paper's method, "
                    "default), limit-cycle continuation (continuation_*.png, .json, .md), "
                    "or both with the sweep overlaid on the branches")
    _add_run_flags(pf)
    pf.add_argument("--time-step", type=_positive, default=0.001, metavar="S",
                    help="integration step [s] (default 0.001; halving it moves the critical "
                    "speeds by < 0.1 m/s, test_sweep.py)")
    pf.set_defaults(func=_cmd_paper_figures)

    inf = sub.add_parser("info", help="topics, counts, duration, configuration and damage "
                         "of a recording", description="Read a recording (bag folder or "
                         ".mcap) with the crash-tolerant reader; report what it holds and "
                         "what was lost.")
    inf.add_argument("run", help="bag folder or .mcap file")
    inf.add_argument("--json", action="store_true", help="print one JSON object")
    inf.set_defaults(func=_cmd_info)

    rp_ = sub.add_parser("repair", help="rewrite a killed or damaged bag into a complete one",
                         description="Read every recoverable message of a killed, disk-full "
                         "or damaged bag and write them into a new, complete and indexed bag "
                         "(summary, metadata.yaml with the right counts) that rosbags, "
                         "mcap and Foxglove open, as ros2 bag reindex / mcap recover do.")
    rp_.add_argument("run", help="bag folder or .mcap file")
    rp_.add_argument("-o", "--output", metavar="FOLDER",
                     help="the new bag folder (default RUN_repaired; must not exist)")
    rp_.add_argument("--json", action="store_true", help="print one JSON object")
    rp_.set_defaults(func=_cmd_repair)

    rs = sub.add_parser("resim", help="re-simulate a recording and compare",
                        description="Re-run the stored configuration with the recorded "
                        "commands and print the largest deviation from the recorded states.")
    rs.add_argument("run", help="bag folder or .mcap file")
    rs.add_argument("--json", action="store_true", help="print one JSON object")
    _add_set_flag(rs)
    rs.set_defaults(func=_cmd_resim)

    an = sub.add_parser("analyze", help="bifurcation diagram and critical speeds of a ramp "
                        "recording", description="From a recording in which the speed was "
                        "ramped (up and down, at one or several loads): amplitude and "
                        "frequency against speed in both directions, the nonlinear critical "
                        "speed read on the way down, and the whole run's phase portrait.")
    an.add_argument("run", help="bag folder or .mcap file")
    an.add_argument("--json", metavar="FILE", help="write the analysis as JSON")
    an.add_argument("--plot", metavar="FILE", help="write the figure as PNG")
    an.set_defaults(func=_cmd_analyze)

    pa = sub.add_parser("params", help="every parameter: default, unit, range, meaning",
                        description="The parameter schema (docs/PARAMETERS.md): what "
                        "config files, sim_node and --set accept.")
    form = pa.add_mutually_exclusive_group()
    form.add_argument("--yaml", action="store_true",
                      help="print the default parameter file (config/wheelset.yaml)")
    form.add_argument("--markdown", action="store_true",
                      help="print docs/PARAMETERS.md")
    form.add_argument("--json", action="store_true", help="print the schema as JSON")
    pa.set_defaults(func=_cmd_params)

    rp = sub.add_parser("replay", help="republish a recording on ROS 2 (needs rclpy)",
                        description="Start replay_node on a recording: original timing and "
                        "QoS, payload bytes unchanged.")
    rp.add_argument("run", help="bag folder or .mcap file")
    rp.add_argument("--rate", type=_positive, default=1.0, help="speed factor (default 1)")
    rp.add_argument("--loop", action="store_true", help="start again at the end")
    rp.add_argument("--start-offset", type=float, default=0.0, metavar="S",
                    help="skip the first S seconds")
    rp.add_argument("--topics", default="", help="comma list of topics (default all)")
    rp.add_argument("--clock", action="store_true", help="publish /clock")
    rp.set_defaults(func=_cmd_replay)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except BrokenPipeError:  # `hunting params | head`: the reader left, nothing is wrong
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - the interpreter closes it
        return 0
    except ParameterError as exc:
        print(f"hunting {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (RecordingError, OSError) as exc:  # unreadable recording or output path
        print(f"hunting {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
