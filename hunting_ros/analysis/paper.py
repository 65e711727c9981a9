"""
``hunting paper-figures``: the seed's studies regenerated in one call (seed Figs. 6-13).

Runs one sweep of every model x contact x paper load, then draws the figures as views of
it, plus phase portraits at 55 m/s and a JSON and Markdown table of all critical speeds.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from ..model.params import Config, to_flat
from .critical_speed import PAPER_LOADS
from .plots import bifurcation_figure, continuation_figure, phase_portrait_figure
from .sweep import Case, CaseResult, run_portrait, run_tasks, speed_grid, sweep

PORTRAIT_SPEED = 55.0  # [m/s] seed Fig. 13


def critical_speed_markdown(results: list[CaseResult]) -> str:
    """Markdown table of the critical speeds of every case."""
    def f(v):
        return "-" if v is None else f"{v:.2f}"
    lines = ["| model | contact | axle load [kN] | linear (Hopf) [m/s] | sweep onset [m/s] | "
             "nonlinear, brute force [m/s] | nonlinear, ramp [m/s] | flange onset [m/s] | "
             "Hopf type | period doubling [m/s] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---|---:|"]
    for r in results:
        lines.append(
            f"| {r.case.model} | {r.case.contact} | {r.case.axle_load / 1000:g} | "
            f"{f(r.linear_critical_speed)} | {f(r.sweep_onset_speed)} | "
            f"{f(r.nonlinear_critical_speed)} | {f(r.nonlinear_critical_speed_ramp)} | "
            f"{f(r.flange_onset_speed)} | {r.hopf_type or '-'} | "
            f"{f(r.period_doubling_speed)} |")
    return "\n".join(lines)


def continuation_markdown(results: list[dict]) -> str:
    """Markdown table of the continuation's speeds of every case."""
    def f(v):
        return "-" if v is None else f"{v:.2f}"

    def fs(values):
        return ", ".join(f"{v:.2f}" for v in values) or "-"
    lines = ["| model | contact | axle load [kN] | Hopf [m/s] | Hopf type | nonlinear [m/s] | "
             "flange onset [m/s] | folds [m/s] | period doubling [m/s] | torus [m/s] |",
             "|---|---|---:|---:|---|---:|---:|---:|---:|---:|"]
    for c in results:
        lines.append(
            f"| {c['model']} | {c['contact']} | {c['axle_load_n'] / 1000:g} | "
            f"{f(c['hopf_speed_mps'])} | {c['hopf_type'] or '-'} | "
            f"{f(c['nonlinear_critical_speed_mps'])} | {f(c['flange_onset_speed_mps'])} | "
            f"{fs(c['fold_speeds_mps'])} | {fs(c['period_doubling_speeds_mps'])} | "
            f"{fs(c['torus_speeds_mps'])} |")
    return "\n".join(lines)


def continuation_figures(outdir: str | Path, config: Config, jobs: int = 1,
                         scheduler: str | None = None, sweeps: list[CaseResult] = (),
                         progress: Callable[[float, float], None] | None = None,
                         speed_min: float = 10.0, speed_max: float = 60.0) -> list[dict]:
    """Continuation of the 12 cases: one diagram per model x contact (three loads, the
    sweep's points overlaid when given), continuation.json and continuation.md.
    """
    from .continuation import continuation_cases

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    cases = [(m, c, w) for m in ("2dof", "3dof") for c in ("scc", "dcc") for w in PAPER_LOADS]
    results = continuation_cases(cases, config, speed_min, speed_max, jobs, scheduler,
                                 progress=progress)
    for model in ("2dof", "3dof"):
        for contact in ("scc", "dcc"):
            continuation_figure([r for r in results if (r["model"], r["contact"]) ==
                                 (model, contact)],
                                out / f"continuation_{model}_{contact}.png",
                                delta=config.wheelset.delta, sweeps=sweeps,
                                title=f"{model.upper()} {contact.upper()}, axle loads 0, 18, "
                                "120 kN")
    (out / "continuation.json").write_text(json.dumps(results))
    (out / "continuation.md").write_text(continuation_markdown(results) + "\n")
    return results


def paper_figures(outdir: str | Path, config: Config | None = None, jobs: int = 1,
                  scheduler: str | None = None, duration: float = 20.0,
                  speeds: list[float] | None = None,
                  progress: Callable[[int, int], None] | None = None,
                  keep_track: bool = False, method: str = "brute-force") -> list[CaseResult]:
    """Sweep all 12 cases and write the figures and tables into ``outdir`` (on the seed's
    perfect track unless ``keep_track``); ``method`` ``both`` adds the continuation's
    diagrams with the sweep overlaid, ``continuation`` writes those alone.
    """
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    config = config or Config()
    if not keep_track:
        config = config.replace(track_irregularity="none")
    if method == "continuation":
        continuation_figures(out, config, jobs, scheduler, progress=progress)
        return []
    speeds = speeds or speed_grid(10.0, 60.0, 1.0)
    cases = [Case(m, c, w) for m in ("2dof", "3dof") for c in ("scc", "dcc")
             for w in PAPER_LOADS]
    results = sweep(cases, speeds, duration, config, jobs, scheduler, progress,
                    keep_track=True)
    by = {(r.case.model, r.case.contact, r.case.axle_load): r for r in results}
    delta = config.wheelset.delta
    bifurcation_figure([by[("2dof", c, w)] for c in ("scc", "dcc") for w in PAPER_LOADS],
                       out / "fig06_simplified_scc_vs_dcc.png", delta=delta, frequency=False,
                       title="seed Fig. 6: simplified (2DOF) model, SCC vs DCC, three loads")
    for number, load in zip((7, 8, 9), PAPER_LOADS):
        bifurcation_figure([by[(m, c, load)] for c in ("scc", "dcc") for m in ("2dof", "3dof")],
                           out / f"fig{number:02d}_2dof_vs_3dof_{load / 1000:g}kN.png",
                           delta=delta, frequency=False,
                           title=f"seed Fig. {number}: 2DOF vs 3DOF, axle load {load / 1000:g} kN")
    for number, load in zip((10, 11, 12), PAPER_LOADS):
        bifurcation_figure([by[("3dof", c, load)] for c in ("scc", "dcc")],
                           out / f"fig{number}_3dof_scc_vs_dcc_{load / 1000:g}kN.png",
                           delta=delta,
                           title=f"seed Fig. {number}: 3DOF, SCC vs DCC, axle load "
                                 f"{load / 1000:g} kN (a) amplitude (b) frequency")
    flat = to_flat(config)
    portrait_cases = [Case("3dof", c, w) for w in PAPER_LOADS for c in ("scc", "dcc")]
    portraits = run_tasks([(run_portrait, (flat, case, PORTRAIT_SPEED)) for case in
                           portrait_cases], jobs, scheduler)
    phase_portrait_figure([(case.label, run) for case, run in zip(portrait_cases, portraits)],
                          out / "fig13_phase_portraits_55mps.png",
                          title=f"seed Fig. 13: 3DOF phase portraits at {PORTRAIT_SPEED:g} m/s "
                                "(from y0 = 1 mm, 30 s)")
    summary = [{k: v for k, v in r.as_json().items() if k != "points"} for r in results]
    (out / "critical_speeds.json").write_text(json.dumps(summary, indent=1))
    (out / "critical_speeds.md").write_text(critical_speed_markdown(results) + "\n")
    (out / "sweep.json").write_text(json.dumps([r.as_json() for r in results]))
    if method == "both":
        continuation_figures(out, config, jobs, scheduler, sweeps=results)
    return results
