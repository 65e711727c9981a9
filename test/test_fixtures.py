"""The CLI writes what main wrote before issue 19 (test/fixtures, made by make_fixtures.py
on 2507d19): JSON numbers equal to REL / ABS (the fixtures' machine rounded differently),
CSV and text equal, exit statuses equal;
and JSON written then loads with each result's ``from_json`` and writes back unchanged.

The intended differences: a sweep point's ``frequency_hz`` is now read on the analysed
(settled) window only (issue 19), so it is left out of the comparison of sweep points; a
continuation case's NEW_KEYS are new (issue 21) and checked apart; a
map's resume key hashes the whole configuration, which gained the ``wheel_rail`` section
(issue 20) and the node's Foxglove and executor settings (issue 22), so it is checked apart
(old key = the key without them). A continuation's cycles are more (issue 35: a step whose
tangent turns by more than 30 degrees is halved), so its points are held to lie on the old
branches and its special points and summary to be the old ones (POINTS_CHANGED).
"""

import contextlib
import io
import json
import math
import sys
from pathlib import Path

import pytest

from hunting_ros.analysis.maps import request_key
from hunting_ros.analysis.results import (
    Axis,
    CaseResult,
    ContinuationCase,
    CriticalSpeed,
    StabilityMap,
)
from hunting_ros.cli import main
from hunting_ros.model import load_config
from hunting_ros.model.config.params import SCHEMA, to_flat
from hunting_ros.recording.results import RecordingInfo, Resimulation

HERE = Path(__file__).resolve().parent / "fixtures"
CHANGED = {"frequency_hz"}  # keys of sweep points the issue changes on purpose
# keys a continuation case gained since (issue 21: cycles whose stability the monodromy
# cannot tell), with the value every fixture case must have: none such
NEW_KEYS = {"unresolved_points": 0, "unresolved_speed_range_mps": [], "wheel_lift_points": 0,
            "wheel_lift_speed_range_mps": []}
# schema sections added since the fixtures were made
NEW_SECTIONS = ("wheel_rail", "sensors", "actuators", "controller", "bogie",  # issue 33
                "car")  # issue 35
NEW_PARAMETERS = ("foxglove_port", "foxglove_host", "executor",  # and parameters (issue 22)
                  "publisher_thread", "stepping", "synchronous", "control_period",
                  "sync_timeout",  # (issue 36)
                  "frame_peak_limit", "frame_peak_count", "frame_imu_height",  # (issue 34)
                  "spin_moment", "load_transfer", "primary_vertical_seat_height",
                  "secondary_vertical_seat_height", "car_body_vertical_seat_depth",
                  "free_spin")  # (35)

# case -> argv, as make_fixtures.py ran them (FILE.x: the case's output file, RUN: the run)
sys.path.insert(0, str(HERE))
from make_fixtures import CASES  # noqa: E402

LOADERS = {"critical_speed": CriticalSpeed, "critical_speed_table": CriticalSpeed,
           "sweep": CaseResult, "continuation": ContinuationCase, "map": StabilityMap,
           "info": RecordingInfo, "resim": Resimulation}


def _without(data, keys):
    """``data`` with ``keys`` removed from every object inside it."""
    if isinstance(data, dict):
        return {k: _without(v, keys) for k, v in data.items() if k not in keys}
    if isinstance(data, list):
        return [_without(v, keys) for v in data]
    return data


REL, ABS = 1e-6, 1e-9  # JSON numbers agree to these: the fixtures were written on another
# CPU, and the kernels' rounding differs between machines (an AMD EPYC gave periods 1e-12
# apart, speeds beside a fold 5e-9)
MULTIPLIER_ABS = 1e-5  # Floquet multipliers, from forward-difference Jacobians: 1.2e-6
# apart beside a fold on that machine, those at the roundoff level (1e-10) 3e-8


def _same(new, old, path="") -> list[str]:
    """Where ``new`` and ``old`` (JSON values) differ: structure, strings, flags and
    integers exactly, floats to REL / ABS; the empty list if nowhere.
    """
    if isinstance(old, dict) and isinstance(new, dict):
        if set(new) != set(old):
            return [f"{path}: keys {sorted(set(new) ^ set(old))}"]
        return [d for k in old for d in _same(new[k], old[k], f"{path}.{k}")]
    if isinstance(old, list) and isinstance(new, list):
        if len(new) != len(old):
            return [f"{path}: {len(new)} items against {len(old)}"]
        return [d for k, (a, b) in enumerate(zip(new, old)) for d in _same(a, b, f"{path}[{k}]")]
    if isinstance(old, float) and isinstance(new, (int, float)) and not isinstance(new, bool):
        tol = MULTIPLIER_ABS if "multiplier" in path else ABS
        return [] if math.isclose(new, old, rel_tol=REL, abs_tol=tol) else [
            f"{path}: {new!r} against {old!r}"]
    return [] if new == old and type(new) is type(old) else [f"{path}: {new!r} against {old!r}"]


def test_the_comparison_sees_a_difference():
    """``_same`` names a float beyond the tolerance, a flipped flag and a missing key."""
    old = {"a": [1.0, 2.0], "b": True, "c": "x"}
    assert _same(old, old) == [] and _same({"a": [1.0, 2.0 + 1e-9], "b": True, "c": "x"},
                                           old) == []
    assert _same({"a": [1.0, 2.001], "b": True, "c": "x"}, old) == [".a[1]: 2.001 against 2.0"]
    assert _same({"a": [1.0, 2.0], "b": False, "c": "x"}, old) == [".b: False against True"]
    assert _same({"a": [1.0, 2.0], "b": True}, old) == [": keys ['c']"]


def _csv_without(text: str, column: str | None) -> list[list[str]]:
    import csv

    rows = list(csv.reader(io.StringIO(text)))
    if column is not None and column in rows[0]:
        k = rows[0].index(column)
        rows = [r[:k] + r[k + 1:] for r in rows]
    return rows


def _csv_same(new: list[list[str]], old: list[list[str]]) -> list[str]:
    """``_same`` for CSV rows: the header exactly, cells that read as numbers as floats
    (named by their column), others exactly.
    """
    if not old or new[:1] != old[:1] or len(new) != len(old):
        return [f"header or rows: {new[:1]} ({len(new)}) against {old[:1]} ({len(old)})"]

    def cell(text: str):
        try:
            return float(text)
        except ValueError:
            return text
    return [d for k, (a, b) in enumerate(zip(new[1:], old[1:]))
            for name, x, y in zip(old[0], a, b) for d in _same(cell(x), cell(y),
                                                               f"row {k + 1} {name}")]


def _run(case: str, tmp_path: Path) -> tuple[int, str]:
    argv = [str(tmp_path / ("out." + a[5:])) if a.startswith("FILE.") else
            str(HERE / "run") if a == "RUN" else a for a in CASES[case]]
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        status = main(argv)
    return status, text.getvalue()


@pytest.mark.parametrize("case", list(CASES))
def test_cli_writes_what_main_wrote(case, tmp_path):
    """Exit status, standard output and every --json / --csv file as the fixture."""
    want = HERE / case
    status, stdout = _run(case, tmp_path)
    assert status == int((want / "status.txt").read_text())
    skip = CHANGED if case == "sweep" else {"request"} if case == "map" else set()
    old_out = (want / "stdout.txt").read_text()
    if "--json" in CASES[case] and "FILE.json" not in CASES[case]:  # JSON on stdout
        assert _same(json.loads(stdout), json.loads(old_out)) == []
    elif case == "continuation":  # the count of cycles changed on purpose (POINTS_CHANGED)
        assert _points_count_out(stdout) == _points_count_out(old_out)
    else:
        assert stdout == old_out
    for name in ("out.json", "out.csv"):
        if not (want / name).exists():
            continue
        new, old = (tmp_path / name).read_text(), (want / name).read_text()
        if name.endswith(".json"):
            new_json = json.loads(new)
            if case == "continuation":
                assert all(c[k] == v for c in new_json for k, v in NEW_KEYS.items())
                skip = skip | set(NEW_KEYS) | {"points", "special_points",
                                               "flange_onset_speed_mps"}
                _on_the_old_branches(new_json, json.loads(old))
            assert _same(_without(new_json, skip), _without(json.loads(old), skip)) == []
        elif case == "continuation":
            continue  # one row per cycle: the cycles are compared in the JSON
        else:
            column = "frequency_hz" if skip else None
            assert _csv_same(_csv_without(new, column), _csv_without(old, column)) == []


def _points_count_out(text: str) -> str:
    """The continuation's table without its count of cycles ("points N")."""
    import re

    return re.sub(r"points \d+", "points N", text)


def _on_the_old_branches(new: list, old: list) -> None:
    """POINTS_CHANGED: a continuation's cycles lie on the fixture's branches (max |y| and
    frequency within 3 % of the old cycles' interpolated linearly at the new speeds: the
    old cycles are sparse where the branch bends at the flange onset, 1.6 % off there at
    50.85 m/s), and the
    special points and every summary value are the old ones (compared by the caller).
    """
    import numpy as np

    for case_new, case_old in zip(new, old, strict=True):
        onset_new, onset_old = (c["flange_onset_speed_mps"] for c in (case_new, case_old))
        assert (onset_new is None) == (onset_old is None)
        assert onset_new is None or abs(onset_new - onset_old) < 0.002  # LOCATE_TOL
        for b_new, b_old in zip(case_new["branches"], case_old["branches"], strict=True):
            specials = list(zip(b_new["special_points"], b_old["special_points"], strict=True))
            assert all(a["kind"] == b["kind"] and abs(a["speed_mps"] - b["speed_mps"]) < 0.002
                       for a, b in specials), specials
            old_v = [p["speed_mps"] for p in b_old["points"]]
            order = np.argsort(old_v)
            for key in ("amplitude_y_m", "frequency_hz"):
                old_k = np.array([p[key] for p in b_old["points"]])[order]
                for p in b_new["points"]:
                    if min(old_v) <= p["speed_mps"] <= max(old_v):
                        ref = np.interp(p["speed_mps"], np.array(old_v)[order], old_k)
                        assert abs(p[key] - ref) <= 0.03 * abs(ref) + 1e-9, (key, p, ref)


def test_map_request_key_changed_by_the_new_sections_only(tmp_path):
    """The map's resume key hashes the whole configuration, which gained the sections of
    NEW_SECTIONS and NEW_PARAMETERS: the fixture's key is this run's key of the
    configuration without them, and the key written now is that of the whole configuration.
    """
    status, _ = _run("map", tmp_path)
    assert status == 0
    new = json.loads((tmp_path / "out.json").read_text())
    old = json.loads((HERE / "map" / "out.json").read_text())
    flat = to_flat(load_config())
    added = {s.name for s in SCHEMA if s.section in NEW_SECTIONS} | set(NEW_PARAMETERS)
    assert set(NEW_PARAMETERS) <= {s.name for s in SCHEMA}
    assert added, "no parameters in NEW_SECTIONS: the test checks nothing"
    args = (old["model"], old["contact"], [Axis.from_json(a) for a in old["axes"]],
            old["nonlinear_method"], old["speed_min_mps"], old["speed_max_mps"])
    assert request_key({k: v for k, v in flat.items() if k not in added}, *args) == \
        old["request"]
    assert request_key(flat, *args) == new["request"] != old["request"]


@pytest.mark.parametrize("case", list(CASES))
def test_json_of_main_loads_and_writes_back(case):
    """JSON the pre-refactor main wrote reads with ``from_json``; ``to_json`` gives it back
    (a continuation case with NEW_KEYS at their defaults).
    """
    want = HERE / case
    path = want / "out.json"
    data = json.loads(path.read_text() if path.exists() else (want / "stdout.txt").read_text())
    loader = LOADERS[case]
    items = data if isinstance(data, list) else [data]
    back = [loader.from_json(item).to_json() for item in items]
    if case == "continuation":  # written back with the keys added since, at their defaults
        assert all(b[k] == v for b in back for k, v in NEW_KEYS.items())
        back = _without(back, set(NEW_KEYS))
    assert (back if isinstance(data, list) else back[0]) == data


def test_paper_figures_tables_as_main_wrote(tmp_path):
    """paper_figures with the fixture's speeds: critical_speeds.json equal; sweep.json equal
    but for the frequencies; critical_speeds.md equal row by row but for its header, which
    now names each column's method.
    """
    from hunting_ros.analysis.paper import paper_figures

    args = json.loads((HERE / "paper_figures" / "args.json").read_text())
    paper_figures(tmp_path, jobs=1, duration=args["duration"], speeds=args["speeds"])
    old = HERE / "paper_figures"
    assert _same(json.loads((tmp_path / "critical_speeds.json").read_text()), json.loads(
        (old / "critical_speeds.json").read_text())) == []
    assert _same(_without(json.loads((tmp_path / "sweep.json").read_text()), CHANGED),
                 _without(json.loads((old / "sweep.json").read_text()), CHANGED)) == []
    new_rows = (tmp_path / "critical_speeds.md").read_text().splitlines()
    old_rows = (old / "critical_speeds.md").read_text().splitlines()
    assert new_rows[1:] == old_rows[1:] and new_rows[0] != old_rows[0]
    assert "brute force" in new_rows[0] and "Floquet" in new_rows[0]
    for item in json.loads((old / "sweep.json").read_text()):
        assert CaseResult.from_json(item).to_json() == item
    for item in json.loads((old / "critical_speeds.json").read_text()):  # no points
        assert _without(CaseResult.from_json(item).to_json(), {"points"}) == item
