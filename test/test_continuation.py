"""Limit-cycle continuation against things it does not use: a second integrator (Radau),
long runs of the ordinary stepper from perturbed cycles, the eigenvalues at the Hopf
point, and halved steps and tolerances (docs/ANALYSIS.md, "Continuation").
"""

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hunting_ros import cli
from hunting_ros.analysis.continuation import (
    Continuation,
    asymmetric_branches,
    continue_case,
    summarise,
)
from hunting_ros.cli import common
from hunting_ros.model import load_config, simulate
from hunting_ros.model.solve.linear import hopf_speed
from hunting_ros.model.solve.periodic import Flow
from hunting_ros.model.vehicles.kernels import deriv
from hunting_ros.model.vehicles.layout import N_OUT, N_STATE, State
from hunting_ros.model.vehicles.pack import pack


def seed(**changes):
    """The seed's perfect-track wheelset (the model continuation follows)."""
    return load_config(track_irregularity="none", **changes)


@pytest.fixture(scope="module")
def nominal():
    """2DOF SCC 0 kN from its Hopf point to 60 m/s: (config, branches)."""
    config = seed(model="2dof", contact="scc", axle_load=0.0)
    return config, continue_case(config, 30.0, 60.0)


def near(branch, speed):
    return min(branch.points, key=lambda p: abs(p.speed - speed))


def full_state(config, point):
    s = np.zeros(N_STATE)
    s[list(Flow(config).states)] = point.state
    return s


def radau_crossings(config, s0, speed, duration):
    """Radau (rtol 1e-10) from s0: times of y_dot = 0 with y > 0 (the orbit's section) and
    the dense solution.
    """
    p = pack(config)
    p_out = np.zeros(N_OUT)

    def rhs(_t, s):
        ds = np.zeros(N_STATE)
        deriv(s, p, ds, p_out)
        return ds

    def section(_t, s):
        return s[State.VY]
    section.direction = -1.0
    sol = solve_ivp(rhs, (0.0, duration), s0, method="Radau", rtol=1e-10, atol=1e-13,
                    events=section, dense_output=True)
    assert sol.success, sol.message
    return sol.t_events[0], sol


@pytest.mark.parametrize("speed", [48.0, 55.0], ids=["free", "flange"])
def test_a_second_integrator_stays_on_the_computed_cycle(nominal, speed):
    """Radau from the computed cycle, 25 periods: the period (mean section interval) within
    1e-6 and max |y| over the last two periods within 1e-5 of the continuation's (the
    issue asks 5e-4 and 1e-3).
    Measured when written: 3e-11 / 1.4e-9 relative (48 m/s), 3.5e-8 / 7.4e-7 (55 m/s,
    flange).
    """
    config, branches = nominal
    point = near(branches[0], speed)
    assert point.flange == (speed > 51.0)
    periods = 25
    times, sol = radau_crossings(config.replace(speed=point.speed), full_state(config, point),
                                 point.speed, periods * point.period * 1.02)
    assert len(times) >= periods, f"only {len(times)} section crossings in {periods} periods"
    period = float(np.mean(np.diff(times[-10:])))
    assert abs(period / point.period - 1.0) < 1e-6, (period, point.period)  # asked: 5e-4
    t = np.linspace(times[-3], times[-1], 4000)
    amplitude = float(np.abs(sol.sol(t)[State.Y]).max())
    assert abs(amplitude / point.amplitude_y - 1.0) < 1e-5, (amplitude, point.amplitude_y)  # 1e-3


def peak_errors(result, amplitude):
    """Successive maxima of y (parabolic refinement) minus the cycle amplitude."""
    y = result.states[:, State.Y]
    k = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0))[0] + 1
    a, b, c = y[k - 1], y[k], y[k + 1]
    peaks = b + 0.125 * (a - c) ** 2 / (2 * b - a - c)
    return peaks - amplitude


def test_the_leading_multiplier_predicts_how_a_perturbed_cycle_returns(nominal):
    """The ordinary stepper from the 48 m/s cycle with y and y_dot scaled by 1.03: the
    amplitude error shrinks per period by the largest non-trivial multiplier (real, about
    0.98 there) to 2 %, and the run ends on the cycle.
    """
    config, branches = nominal
    point = near(branches[0], 48.0)
    mu = point.multipliers[np.argmax(np.abs(point.multipliers))]
    assert point.stable and abs(mu.imag) < 1e-9 and 0.9 < mu.real < 1.0
    s0 = full_state(config, point)
    s0[[State.Y, State.VY]] *= 1.03
    run = simulate(config.replace(speed=point.speed), 200 * point.period, s0)
    assert run.success, run.message
    errors = peak_errors(run, point.amplitude_y)
    assert errors.size > 190 and np.all(errors[:60] > 0)
    rate = math.exp(np.polyfit(np.arange(5, 60), np.log(errors[5:60]), 1)[0])
    assert abs(rate / mu.real - 1.0) < 0.02, (rate, mu.real)
    assert abs(errors[-1]) < 0.05 * errors[0]  # 0.98 ** 200 = 0.018


def test_a_cycle_in_flange_contact_attracts_within_a_few_periods(nominal):
    """At 55 m/s the flange makes the cycle strongly attracting (|mu| about 0.01): a 3 %
    perturbation shrinks by that factor each period (measured when written: 4.9e-4, then
    5.7e-6 of the amplitude) down to the stepper's peak resolution (1e-6).
    """
    config, branches = nominal
    point = near(branches[0], 55.0)
    largest = float(np.abs(point.multipliers).max())
    assert point.flange and largest < 0.05
    s0 = full_state(config, point)
    s0[[State.Y, State.VY]] *= 1.03
    run = simulate(config.replace(speed=point.speed), 8 * point.period, s0)
    errors = np.abs(peak_errors(run, point.amplitude_y)) / point.amplitude_y
    assert errors[0] < 0.03 * 3 * largest, (errors, largest)
    assert errors[1] < 3 * largest * errors[0]
    assert np.all(errors[2:] < 1e-5), errors


def test_near_the_hopf_point_amplitude_is_linear_and_frequency_the_eigenvalue(nominal):
    """Below 2.5 mm the amplitude is a straight line in V whose zero is the Hopf speed
    (within 0.05 m/s; the damper's V|V| term makes the leading nonlinearity quadratic,
    docs/ANALYSIS.md) and the first cycle's frequency is the hunting eigenvalue's (0.2 %).
    """
    config, branches = nominal
    hopf = hopf_speed(config)
    small = [p for p in branches[0].points if p.amplitude_y < 2.5e-3]
    assert len(small) >= 6
    v = np.array([p.speed for p in small])
    a = np.array([p.amplitude_y for p in small])
    slope, intercept = np.polyfit(v, a, 1)
    assert abs(-intercept / slope - hopf.speed) < 0.05
    assert np.abs(slope * v + intercept - a).max() < 0.03 * a.max()
    assert abs(1.0 / small[0].period / hopf.frequency - 1.0) < 2e-3


def test_multipliers_trivial_and_stability_along_the_branch(nominal):
    """The trivial multiplier is 1 within 1e-4 off the flange and 1e-2 on it (difference
    quotients across the flange kink); the seed's wheelset has one stable branch, no
    folds, period doublings or tori, and the flange onset located between the points.
    """
    _, branches = nominal
    (main,) = branches
    assert main.success and main.points[-1].speed >= 60.0
    for p in main.points:
        assert abs(p.trivial - 1.0) < (1e-2 if p.flange else 1e-4), (p.speed, p.trivial)
        assert p.stable
    summary = summarise(branches)
    assert summary["hopf_type"] == "supercritical"
    assert summary["fold_speeds"] == summary["period_doubling_speeds"] == ()
    onset = summary["flange_onset_speed"]
    below = max(p.speed for p in main.points if not p.flange)
    above = min(p.speed for p in main.points if p.flange)
    assert below < onset < above and 50.0 < onset < 52.0


def test_halved_time_step_and_arclength_step_move_the_special_points_little(nominal):
    """Halving the RK4 step and, separately, the largest arclength step moves the Hopf and
    flange-onset speeds by less than 0.01 m/s.
    """
    config, branches = nominal
    reference = summarise(branches)
    finer = summarise(continue_case(config.replace(time_step=config.operating.time_step / 2),
                                    30.0, 55.0))
    shorter = summarise(continue_case(config, 30.0, 55.0, step_max=0.25))
    for other in (finer, shorter):
        for key in ("hopf_speed", "flange_onset_speed"):
            assert abs(other[key] - reference[key]) < 0.01, (key, other[key], reference[key])


@pytest.mark.slow
@pytest.mark.parametrize("model,contact,load,speed", [
    ("2dof", "dcc", 120000.0, 48.0), ("3dof", "scc", 18000.0, 54.0)])
def test_the_brute_force_period_doubling_claims_are_stable_period_one(model, contact, load,
                                                                      speed):
    """paper-figures' isolated two-peak points (2DOF DCC 120 kN at 48 m/s, 3DOF SCC 18 kN
    at 54 m/s) lie on a stable period-1 branch with no real multiplier near -1.
    """
    branches = continue_case(seed(model=model, contact=contact, axle_load=load), 30.0,
                             speed + 2.0)
    summary = summarise(branches)
    assert summary["period_doubling_speeds"] == ()
    for p in branches[0].points:
        if abs(p.speed - speed) < 1.5:
            real = p.multipliers[np.abs(p.multipliers.imag) < 1e-7].real
            assert p.stable and np.all(real > -0.5), (p.speed, p.multipliers)


def test_cli_writes_json_csv_plot_and_a_table(tmp_path, capsys):
    code = cli.main(["continuation", "--model", "2dof", "--contact", "scc", "--axle-loads",
                     "0", "--speed-max", "52", "--no-progress", "--json",
                     str(tmp_path / "c.json"), "--csv", str(tmp_path / "c.csv"), "--plot",
                     str(tmp_path / "c.png")])
    assert code == 0
    text = capsys.readouterr().out
    assert "hopf" in text and "flange_onset" in text and "supercritical" in text
    (case,) = json.loads((tmp_path / "c.json").read_text())
    assert case["hopf_type"] == "supercritical" and case["axle_load_n"] == 0.0
    point = case["branches"][0]["points"][3]
    assert set(point) == {"speed_mps", "period_s", "frequency_hz", "amplitude_y_m",
                          "amplitude_yaw_rad", "multipliers", "trivial_multiplier", "stable",
                          "flange_contact"}
    assert len(point["multipliers"]) == 3  # 2dof: four reduced states, one trivial
    rows = (tmp_path / "c.csv").read_text().splitlines()
    assert len(rows) == 1 + len(case["branches"][0]["points"])
    assert (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("argv,needle", [
    (["--speed-min", "50", "--speed-max", "40"], "--speed-max 40 is below --speed-min 50"),
    (["--set", "track_irregularity=erri_low"], "perfect track"),
    (["--speed-max", "52", "--from-run", "45,55"], "--from-run 55 m/s is outside"),
    (["--runs-only"], "--runs-only needs --from-run"),
    (["--from-run", "45:leading"], "one bogie hunting needs --model car (not 2dof)"),
])
def test_cli_bad_requests_are_named(argv, needle, capsys):
    code = cli.main(["continuation", "--model", "2dof", "--contact", "scc", "--no-progress",
                     *argv])
    captured = capsys.readouterr()
    assert code == 2
    assert needle in captured.err


def test_cli_the_track_gauge_is_not_a_track_irregularity(tmp_path, capsys):
    """``--set track_gauge`` (wheel_rail's geometry) is taken, as ``map --vary
    track_gauge`` takes it; only the track section's names (the irregularity) are
    refused. Before 2026-12-22 every name beginning track_ was, and a sweep given one
    ran on the shipped config's rough track.
    """
    args = cli.build_parser().parse_args(
        ["sweep", "--set", "track_gauge=1.432", "--set", "wheel_profile=s1002"])
    assert common.track_asked(args) == []
    args = cli.build_parser().parse_args(["sweep", "--set", "track_scale=0.5"])
    assert common.track_asked(args) == ["track_scale"]
    code = cli.main(["continuation", "--model", "2dof", "--contact", "scc", "--no-progress",
                     "--set", "wheel_profile=s1002", "--set", "rail_profile=60e1",
                     "--set", "track_gauge=1.436", "--speed-min", "40", "--speed-max", "41",
                     "--json", str(tmp_path / "c.json")])
    assert code == 0, capsys.readouterr().err
    case = json.loads((tmp_path / "c.json").read_text())[0]
    profiles = dict(model="2dof", contact="scc", wheel_profile="s1002", rail_profile="60e1")
    wide = hopf_speed(load_config(**profiles, track_gauge=1.436)).speed
    assert case["linear_critical_speed_mps"] == pytest.approx(wide, abs=1e-3)
    assert abs(wide - hopf_speed(load_config(**profiles)).speed) > 1.0


def test_cli_a_hopf_point_beyond_the_range_is_a_result_not_a_failure(capsys):
    code = cli.main(["continuation", "--model", "2dof", "--contact", "scc", "--no-progress",
                     "--speed-max", "40"])
    assert code == 0
    assert "the Hopf point (46.26 m/s) is above the speed range's end" in capsys.readouterr().out


class Rossler:
    """x' = -y - z, y' = x + a y, z' = b + z (x - c), a = b = 0.2, c in the role of the speed:
    a textbook period-doubling cascade (first doubling at c = 2.832, e.g. Barrio et al.
    2009, or any direct simulation, as below). Fixed-step RK4, phase condition y = 0.
    """

    n, y, vy, yaw = 3, 0, 1, 2
    scales = np.ones(3)
    period_scale = speed_scale = 1.0
    delta = max_amplitude = math.inf
    dt = 0.01

    @staticmethod
    def steps(s, c, h, count):
        x, y, z = s
        a = b = 0.2

        def f(x, y, z):
            return -y - z, x + a * y, b + z * (x - c)
        for _ in range(count):
            k1 = f(x, y, z)
            k2 = f(x + 0.5 * h * k1[0], y + 0.5 * h * k1[1], z + 0.5 * h * k1[2])
            k3 = f(x + 0.5 * h * k2[0], y + 0.5 * h * k2[1], z + 0.5 * h * k2[2])
            k4 = f(x + h * k3[0], y + h * k3[1], z + h * k3[2])
            x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            y += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            z += h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
        return np.array([x, y, z])

    def __call__(self, u, period, c):
        count = max(1, math.ceil(period / self.dt))
        return self.steps(u, c, period / count, count)

    def orbit(self, u, period, c, samples=200, loads=False):
        count = max(samples, math.ceil(period / self.dt))
        count += -count % samples
        out, s = np.empty((samples, self.n)), np.asarray(u, float)
        for k in range(samples):
            out[k] = s
            s = self.steps(s, c, period / count, count // samples)
        return (out, np.ones(samples)) if loads else out  # no wheels: none lifts

    def section_values(self, c, transient=3000.0, crossings=8):
        """X at successive downward crossings of y = 0 after a long run."""
        s = self.steps(np.array([1.0, 1.0, 0.0]), c, self.dt, int(transient / self.dt))
        found = []
        while len(found) < crossings:
            nxt = self.steps(s, c, self.dt, 1)
            if s[1] > 0 >= nxt[1]:
                w = s[1] / (s[1] - nxt[1])
                found.append((1 - w) * s[0] + w * nxt[0])
            s = nxt
        return np.array(found), s


@pytest.mark.slow
def test_period_doubling_is_located_and_the_period_two_branch_followed():
    """On the Rossler system the first period doubling is located at c = 2.832 (within
    0.005), the period-1 cycle beyond it has a real multiplier below -1, and the period-2
    branch started from it is stable at c = 3.2 with the two section values a direct run
    settles on (1e-3), its period twice the period-1 cycle's (1 %).
    """
    flow = Rossler()
    values, state = flow.section_values(2.5, transient=600.0, crossings=1)
    cont = Continuation(None, 2.4, 3.3, flow=flow, step_max=0.2)
    first = cont.start_from(state, 5.75, 2.5)
    assert first is not None and first.stable
    main = cont.follow(first, "period 1")
    (pd,) = [s for s in main.specials if s.kind == "period_doubling"]
    assert abs(pd.speed - 2.832) < 0.005, pd
    beyond = [p for p in main.points if p.speed > 2.9]
    assert beyond and all(not p.stable and p.multipliers.real.min() < -1.0 for p in beyond)
    start = cont.period_two_start(near(main, pd.speed))
    assert start is not None
    two = cont.follow(start, "period 2", 2)
    point = near(two, 3.2)
    assert point.stable and abs(point.period / near(main, point.speed).period - 2) < 0.02
    direct, _ = flow.section_values(point.speed)
    assert abs(direct[0] - direct[1]) > 0.1, "the direct run is not period 2"
    orbit = flow.orbit(point.state, point.period, point.speed, samples=4000)
    x, y = orbit[:, 0], orbit[:, 1]
    k = np.nonzero((y[:-1] > 0) & (y[1:] <= 0))[0]
    cycle = [point.state[0], *(x[k] + (x[k + 1] - x[k]) * y[k] / (y[k] - y[k + 1]))]
    assert len(cycle) == 2, cycle  # the start on the section, one more crossing
    for value in cycle:
        assert np.abs(direct - value).min() < 1e-3, (direct, cycle)


@pytest.mark.slow
def test_saturated_3dof_folds_and_the_bistability_they_imply():
    """3DOF SCC 0 kN with Shen-Hedrick-Elkins at mu = 0.15: the branch folds back at
    51.76 m/s and forward again at 50.13, below its own Hopf speed (51.66; the linear-law
    linearisation says 46.70, MODEL.md 11). Between the folds the ordinary stepper from the
    unstable cycle shrunk by 20 % decays and from it enlarged by 20 % grows to the stable
    cycle (2 %): the nonlinear critical speed is the lower fold.
    """
    config = seed(model="3dof", contact="scc", axle_load=0.0, creep_law="shen_hedrick_elkins",
                  friction_coefficient=0.15)
    branches = continue_case(config, 30.0, 53.0)
    summary = summarise(branches)
    assert abs(summary["hopf_speed"] - 51.66) < 0.02
    low, high = sorted(summary["fold_speeds"])
    assert abs(high - 51.76) < 0.02 and abs(low - 50.13) < 0.02
    assert summary["nonlinear_critical_speed"] == low
    main = branches[0].points
    unstable = min((p for p in main if not p.stable), key=lambda p: abs(p.speed - 51.0))
    upper = sorted((p for p in main if p.stable and p.amplitude_y > 1e-3),
                   key=lambda p: p.speed)  # the stable cycles beyond the lower fold
    assert low < unstable.speed < high and upper[0].speed < unstable.speed
    stable_amplitude = np.interp(unstable.speed, [p.speed for p in upper],
                                 [p.amplitude_y for p in upper])
    flow = Flow(config)
    eq = flow.equilibrium(unstable.speed)
    ends = {}
    for factor in (0.8, 1.2):
        s0 = full_state(config, unstable)
        s0[list(flow.states)] = eq + factor * (unstable.state - eq)
        run = simulate(config.replace(speed=unstable.speed), 300 * unstable.period, s0)
        assert run.success, run.message
        ends[factor] = float(np.abs(run.states[-len(run.t) // 20:, State.Y]).max())
    assert ends[0.8] < 0.5 * unstable.amplitude_y
    assert abs(ends[1.2] / stable_amplitude - 1.0) < 0.02, (ends, stable_amplitude)


def test_a_branch_from_a_run_meets_the_hopf_branchs_folds(capsys):
    """``from_runs``: the saturated 3dof (above) from the cycle a run settles on at
    52.5 m/s from 11 mm, followed down: it is the stable large cycle the Hopf point's
    branch reaches past its lower fold (same amplitude there to 0.5 %), and it passes both
    folds where that branch found them (to 0.005 m/s), up the unstable cycles between them,
    then down the small stable ones until it nears the Hopf point; each fold is summarised
    once. Before the tangent's turn was bounded it stepped over the upper fold (0.23 mm
    wide) and reported a false one at 51.70. Below a supercritical Hopf point a run comes
    to rest: a branch with no points that says so.
    """
    config = seed(model="3dof", contact="scc", axle_load=0.0, creep_law="shen_hedrick_elkins",
                  friction_coefficient=0.15)
    branches = continue_case(config, 30.0, 53.0, from_runs=(52.5,))
    main, down, up = branches
    assert [b.label for b in (down, up)] == ["run at 52.5 m/s, down", "run at 52.5 m/s, up"]
    first = down.points[0]
    assert first.speed == 52.5 and first.stable and first.amplitude_y > 5e-4
    large = sorted((p for p in main.points if p.amplitude_y > 5e-4), key=lambda p: p.speed)
    assert abs(first.amplitude_y / np.interp(52.5, [p.speed for p in large],
                                             [p.amplitude_y for p in large]) - 1) < 5e-3
    hopf_folds = sorted(s.speed for s in main.specials if s.kind == "fold")
    run_folds = sorted(s.speed for s in down.specials if s.kind == "fold")
    assert len(hopf_folds) == len(run_folds) == 2
    assert np.abs(np.subtract(hopf_folds, run_folds)).max() < 0.005, (hopf_folds, run_folds)
    assert down.message.startswith("near the Hopf point")
    assert abs(down.points[-1].speed - summarise(branches)["hopf_speed"]) < 0.1
    assert not any(p.stable for p in down.points if run_folds[0] < p.speed < run_folds[1]
                   and 2.5e-4 < p.amplitude_y < 9e-4)
    assert up.points[-1].speed > 53.0 and all(p.stable for p in up.points)
    summary = summarise(branches)
    assert len(summary["fold_speeds"]) == 2
    assert summary["nonlinear_critical_speed"] == round(min(hopf_folds), 4)
    (rest,) = continue_case(seed(model="3dof"), 30.0, 70.0, from_runs=(50.0,))[1:]
    assert rest.success and not rest.points and "came to rest" in rest.message


def test_distance_to_a_branch_path():
    """The retrace check's distance (continuation._distance_to_path): to the nearest
    segment of the polyline, its ends included, in any dimension.
    """
    from hunting_ros.analysis.continuation import _distance_to_path

    path = [np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([1.0, 2.0, 0.0])]
    assert _distance_to_path(np.array([0.5, 0.3, 0.0]), path) == pytest.approx(0.3)
    assert _distance_to_path(np.array([1.4, 1.0, 0.0]), path) == pytest.approx(0.4)
    assert _distance_to_path(np.array([-3.0, 0.0, 4.0]), path) == pytest.approx(5.0)
    assert _distance_to_path(np.array([1.0, 1.0, 0.0]), path) == 0.0
    assert _distance_to_path(np.array([2.0, 0.0, 0.0]), path[:1]) == 2.0


@pytest.mark.parametrize("only", [False, True])
def test_cli_from_run_prints_the_branches_it_followed(only, tmp_path, capsys):
    """``--from-run 65``: the seed's 3dof, supercritical at 60.90 m/s, from its stable cycle
    at 65 m/s down to the Hopf point's neighbourhood and up out of the range; with
    ``--runs-only`` the Hopf point's branch is not followed but its speed still reported.
    """
    code = cli.main(["continuation", "--model", "3dof", "--contact", "dcc", "--speed-min",
                     "55", "--speed-max", "66", "--from-run", "65", "--no-progress",
                     "--json", str(tmp_path / "c.json")] + ["--runs-only"] * only)
    assert code == 0
    text = capsys.readouterr().out
    assert "run at 65 m/s, down:" in text and "near the Hopf point" in text
    assert "run at 65 m/s, up:" in text and "speed range left" in text
    (case,) = json.loads((tmp_path / "c.json").read_text())
    main, down, up = case["branches"]
    assert abs(case["hopf_speed_mps"] - 60.90) < 0.01
    assert (len(main["points"]) == 0) == only
    assert abs(down["points"][-1]["speed_mps"] - 60.90) < 0.2  # 0.1 mm at 61.07 m/s


def test_sweep_both_methods_overlays_and_keeps_both_results(tmp_path, capsys):
    """``sweep --method both``: the sweep's JSON objects each carry their continuation, the
    CSV of the sweep and a second one of the cycles, and one plot; ``continuation
    --sweep-json`` overlays a saved sweep the same way.
    """
    common = ["--model", "2dof", "--contact", "scc", "--axle-loads", "0", "--speed-min", "45",
              "--speed-max", "48", "--no-progress"]
    code = cli.main(["sweep", *common, "--speed-step", "1", "--duration", "6", "--jobs", "1",
                     "--no-ramp", "--method", "both", "--json", str(tmp_path / "s.json"),
                     "--csv", str(tmp_path / "s.csv"), "--plot", str(tmp_path / "s.png")])
    assert code == 0
    (case,) = json.loads((tmp_path / "s.json").read_text())
    assert len(case["points"]) == 8  # 4 speeds x 2 disturbances
    assert case["continuation"]["hopf_type"] == "supercritical"
    assert (tmp_path / "s_continuation.csv").read_text().count("\n") == 1 + len(
        case["continuation"]["branches"][0]["points"])
    assert (tmp_path / "s.csv").read_text().count("\n") >= 1 + 8  # and refined points
    code = cli.main(["continuation", *common, "--sweep-json", str(tmp_path / "s.json"),
                     "--plot", str(tmp_path / "c.png")])
    assert code == 0 and (tmp_path / "c.png").stat().st_size > 10000
    (tmp_path / "bad.json").write_text('{"not": "a sweep"}')
    assert cli.main(["continuation", *common, "--sweep-json", str(tmp_path / "bad.json")]) == 2
    assert "not a hunting sweep JSON file" in capsys.readouterr().err


def test_dask_continuation_equals_the_local_one():
    """``--scheduler``: the same cases on a Dask LocalCluster give identical branches."""
    distributed = pytest.importorskip("distributed")
    from hunting_ros.analysis.continuation import continuation_cases

    cases = [("2dof", "scc", 0.0), ("2dof", "scc", 120000.0)]
    local = continuation_cases(cases, seed(), 30.0, 50.0, jobs=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        remote = continuation_cases(cases, seed(), 30.0, 50.0,
                                    scheduler=cluster.scheduler_address)
    assert [r.to_json() for r in remote] == [r.to_json() for r in local]


@pytest.mark.slow
def test_folds_move_little_with_a_halved_time_step():
    """The saturated 3dof's two folds (above) move by less than 0.01 m/s when the RK4 step
    is halved.
    """
    config = seed(model="3dof", contact="scc", axle_load=0.0, creep_law="shen_hedrick_elkins",
                  friction_coefficient=0.15)
    folds = []
    for dt in (config.operating.time_step, config.operating.time_step / 2):
        summary = summarise(continue_case(config.replace(time_step=dt), 30.0, 52.5))
        folds.append(sorted(summary["fold_speeds"]))
    assert len(folds[0]) == len(folds[1]) == 2
    assert np.abs(np.subtract(*folds)).max() < 0.01, folds


class CycleWithTransverseOscillator(Rossler):
    """A stable unit cycle (x, y) = (cos t, sin t) with a transverse linear oscillator
    u' = mu u - w v, v' = w u + mu v: the cycle's multipliers are exp(-4 pi) (radial) and
    exp((mu +- i w) 2 pi), so a torus bifurcation happens exactly at mu = 0 (mu in the role
    of the speed). Phase condition y = 0.
    """

    n, y, vy, yaw = 4, 0, 1, 2
    scales = np.ones(4)
    w = 0.37

    def steps(self, s, mu, h, count):
        x, y, u, v = s
        w = self.w

        def f(x, y, u, v):
            r2 = 1.0 - x * x - y * y
            return -y + x * r2, x + y * r2, mu * u - w * v, w * u + mu * v
        for _ in range(count):
            k1 = f(x, y, u, v)
            k2 = f(*(a + 0.5 * h * b for a, b in zip((x, y, u, v), k1)))
            k3 = f(*(a + 0.5 * h * b for a, b in zip((x, y, u, v), k2)))
            k4 = f(*(a + h * b for a, b in zip((x, y, u, v), k3)))
            x, y, u, v = (a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in
                          zip((x, y, u, v), k1, k2, k3, k4))
        return np.array([x, y, u, v])

    def orbit(self, u, period, c, samples=50, loads=False):
        return super().orbit(u, period, c, samples, loads)


def test_a_torus_bifurcation_is_located_where_the_pair_leaves_the_unit_circle():
    """Mu from -0.05 to 0.05: the complex pair |mu| = exp(2 pi mu) crosses 1 at mu = 0, where
    the torus test function changes sign; located within 0.002 (the tolerance of every
    special point), the cycle stable before and unstable after.
    """
    flow = CycleWithTransverseOscillator()
    flow.dt = 0.02
    cont = Continuation(None, -0.05, 0.05, flow=flow, step=0.01, step_max=0.02)
    first = cont.start_from(np.array([1.0, 0.0, 0.0, 0.0]), 2 * math.pi, -0.05)
    assert first is not None and first.stable
    pair = first.multipliers[np.abs(first.multipliers.imag) > 1e-6]
    assert np.allclose(np.abs(pair), math.exp(2 * math.pi * -0.05), rtol=1e-4)
    branch = cont.follow(first, "unit cycle")
    (torus,) = [s for s in branch.specials if s.kind == "torus"]
    assert abs(torus.speed) < 0.002, torus
    assert all(p.stable == (p.speed < 0) for p in branch.points if abs(p.speed) > 0.003)


@pytest.mark.parametrize("c,verdict", [(3.2, "period_doubling"), (2.6, "slow transient")])
def test_the_sweeps_floquet_check_tells_a_doubling_from_a_transient(c, verdict):
    """The sweep's check of two Poincare peaks (sweep.floquet_verdict) on the Rossler
    cascade: beyond the first doubling (c = 3.2, period-2 attractor) the period-1 cycle
    has a multiplier below -1; before it (c = 2.6) it has none.
    """
    from hunting_ros.analysis.sweep import floquet_verdict

    flow = Rossler()
    _, state = flow.section_values(c, transient=600.0, crossings=2)
    cont = Continuation(None, c, c, flow=flow)
    assert floquet_verdict(cont, state, 5.9, c) == verdict


def _cycle(speed: float, stable: bool):
    from hunting_ros.analysis.results import CyclePoint

    m = np.array([0.5 if stable else 1.5 + 0j])
    return CyclePoint(speed, 0.5, 2.0, 1e-3, 1e-4, m, 1.0 + 0j)


def test_summarise_does_not_take_the_hopf_point_for_the_nonlinear_critical_speed():
    """A branch that leaves its Hopf point stable (supercritical), turns at a fold above
    it and runs back unstable until it stops below it (the corrector failed, or the point
    budget): the nonlinear critical speed is unknown (None), not the Hopf speed; had it
    turned stable again below the Hopf point, that fold's side counts as before.
    """
    from hunting_ros.analysis.results import Branch, SpecialPoint

    hopf = SpecialPoint("hopf", 82.3, 0.5, 0.0)
    fold = SpecialPoint("fold", 82.5, 0.5, 2e-4)
    run = (_cycle(82.4, True), _cycle(82.5, True), _cycle(75.0, False), _cycle(66.0, False))
    stalled = Branch("period 1", 1, True, "point budget used", (hopf, fold), run)
    summary = summarise([stalled])
    assert summary["hopf_type"] == "supercritical"
    assert summary["nonlinear_critical_speed"] is None
    turned = Branch("period 1", 1, True, "corrector failed at 70.000 m/s", (hopf, fold),
                    run[:3] + (_cycle(60.0, True), _cycle(70.0, False)))
    assert summarise([turned])["nonlinear_critical_speed"] == 60.0


def test_cycles_whose_monodromy_cannot_tell_are_counted_not_trusted(capsys):
    """A cycle whose trivial Floquet multiplier is off 1 by more than TRIVIAL_TOL (the
    3DOF's flange cycles on profiles: 0-1.6, docs/ANALYSIS.md) is not taken for a stable
    cycle (no nonlinear critical speed from it), no torus or period doubling is sought
    beside it, and the case counts such cycles with their speeds' range, on its line of
    the table and in JSON.
    """
    from hunting_ros.analysis import continuation as cm
    from hunting_ros.analysis.report import continuation_table
    from hunting_ros.analysis.results import Branch, ContinuationCase, SpecialPoint

    hopf = SpecialPoint("hopf", 30.0, 0.5, 0.0)
    doubt = replace(_cycle(12.0, True), trivial=1.3 + 0j)
    run = (_cycle(29.0, False), _cycle(20.0, True), doubt, _cycle(25.0, True))
    branch = Branch("period 1", 1, True, "speed range left", (hopf,), run)
    summary = summarise([branch])
    assert summary["nonlinear_critical_speed"] == 20.0  # not 12.0
    assert summary["unresolved_points"] == 1
    assert summary["unresolved_speeds"] == (12.0, 12.0)
    case = ContinuationCase("3dof", "dcc", 0.0, "linear", 0.3, 5.0, 60.0, 5e-4, 30.0,
                            **summary, branches=(branch,))
    line = continuation_table([case]).splitlines()[0]
    assert "stability unresolved at 1 cycles, 12.00-12.00 m/s" in line
    assert ContinuationCase.from_json(case.to_json()).unresolved_points == 1
    # a complex pair through the unit circle between a resolved and an unresolved cycle:
    # not a torus bifurcation
    inside = replace(_cycle(21.0, True), multipliers=np.array([0.9 + 0.3j, 0.9 - 0.3j]),
                     tangent=np.ones(6))
    outside = replace(inside, multipliers=np.array([1.1 + 0.3j, 1.1 - 0.3j]),
                      trivial=0.7 + 0j)
    cont = cm.Continuation.__new__(cm.Continuation)
    cont.n, cont.flow = 4, type("F", (), {"delta": 1.0})()
    tests = cont._tests(inside), cont._tests(outside)
    assert tests[0]["torus"] * tests[1]["torus"] < 0  # the sign change is there
    cont._pack = lambda p: np.zeros(6)
    assert cont._specials_between(inside, outside, np.zeros(6), np.zeros(6)) == []


def test_cycles_that_lift_a_wheel_are_counted_not_taken():
    """A stable cycle that keeps a wheel unloaded half of its orbit or more (the 3DOF at a
    1432 mm gauge, docs/ANALYSIS.md) is outside the model: not taken for the nonlinear
    critical speed, and counted with its speeds' range on the case's line and in JSON; a
    fold beside it is not beside a stable cycle. The flow's orbit gives the normal loads
    as the stepper's snapshot does.
    """
    from hunting_ros.analysis import continuation as cm
    from hunting_ros.analysis.report import continuation_table
    from hunting_ros.analysis.results import Branch, ContinuationCase, SpecialPoint, lifted
    from hunting_ros.model import Stepper, load_config
    from hunting_ros.model.solve.periodic import Flow

    assert lifted(np.array([-1.0, 1.0])) and not lifted(np.array([-1.0, 1.0, 1.0]))
    hopf = SpecialPoint("hopf", 30.0, 0.5, 0.0)
    up = replace(_cycle(18.0, True), wheel_lift=True)
    run = (_cycle(29.0, False), _cycle(21.9, True), up, _cycle(25.0, True))
    branch = Branch("period 1", 1, True, "speed range left", (hopf,), run)
    summary = summarise([branch])
    assert summary["nonlinear_critical_speed"] == 21.9  # not 18.0
    assert (summary["wheel_lift_points"], summary["wheel_lift_speeds"]) == (1, (18.0, 18.0))
    case = ContinuationCase("3dof", "dcc", 0.0, "linear", 0.3, 5.0, 60.0, 5e-4, 30.0,
                            **summary, branches=(branch,))
    line = continuation_table([case]).splitlines()[0]
    assert "a wheel lifts at 1 cycles, 18.00-18.00 m/s (outside the model" in line
    assert ContinuationCase.from_json(case.to_json()).wheel_lift_points == 1
    # a fold between an unstable cycle and a stable one that lifts: not beside a stable one
    cont = cm.Continuation.__new__(cm.Continuation)
    cont.n, cont.flow = 4, type("F", (), {"delta": 1.0})()
    a = replace(_cycle(18.2, False), tangent=np.array([0, 0, 0, 0, 0, 1.0]))
    b = replace(up, tangent=np.array([0, 0, 0, 0, 0, -1.0]))
    cont._pack = lambda p: np.zeros(6)
    cont._locate = lambda kind, *args: (kind, args[-1])
    assert cont._specials_between(a, b, np.zeros(6), np.zeros(6)) == [("fold", False)]
    # the orbit's normal loads: the 3dof on S1002/60E1 from a state at 8 mm, 0.2 s
    config = load_config(model="3dof", contact="dcc", speed=20.0, wheel_profile="s1002",
                         rail_profile="60e1", track_irregularity="none")
    flow = Flow(config)
    stepper = Stepper(config.replace(initial_lateral_displacement=0.004))
    u = stepper.state[flow._index]
    _, loads = flow.orbit(u, 0.2, 20.0, samples=2, loads=True)
    snap = stepper.snapshot()
    assert loads[0] == pytest.approx(min(snap.left.normal_load, snap.right.normal_load),
                                     rel=1e-9)


def test_a_real_multiplier_through_one_is_a_branch_point_only_where_the_branch_goes_on():
    """The branch-point test function changes sign where a real non-trivial multiplier
    passes +1; between two cycles that also straddle a fold (dV/ds changes sign) it is
    the fold's and no branch point is reported, else one is (located by _locate).
    """
    import types

    from hunting_ros.analysis.continuation import Continuation
    from hunting_ros.analysis.results import CyclePoint

    cont = object.__new__(Continuation)
    cont.n = 2
    cont.flow = types.SimpleNamespace(delta=1.0)
    cont.scale = np.ones(4)
    located = []
    cont._locate = lambda kind, *args: located.append(kind) or kind

    def cycle(mu: float, dv: float) -> CyclePoint:
        return CyclePoint(60.0, 0.3, 1 / 0.3, 1e-3, 1e-4,
                          np.array([mu, 0.2 + 0.1j, 0.2 - 0.1j]),
                          1.0 + 0j, state=np.zeros(2), tangent=np.array([0.0, 0.0, 0.1, dv]))

    a, b = cycle(0.95, 0.3), cycle(1.05, 0.3)
    assert cont._tests(a)["branch_point"] * cont._tests(b)["branch_point"] < 0
    assert cont._tests(a)["fold"] * cont._tests(b)["fold"] > 0
    found = cont._specials_between(a, b, np.zeros(4), np.zeros(4))
    assert found == ["branch_point"]
    located.clear()
    assert "branch_point" not in cont._specials_between(a, cycle(1.05, -0.3), np.zeros(4),
                                                        np.zeros(4))
    assert cont._specials_between(a, cycle(0.97, 0.3), np.zeros(4), np.zeros(4)) == []
    # a branch standing still in V (the cone's linear creep: every multiplier at 1)
    assert cont._specials_between(cycle(0.999, 1e-4), cycle(1.001, 1e-4), np.zeros(4),
                                  np.zeros(4)) == []


class MirrorPair(Rossler):
    """A circular cycle x = cos t, v = -sin t (x' = v, v' = -x + (1 - x^2 - v^2) v) with a
    transverse coordinate w' = c w - w^3 (c in the role of the speed), all three odd under
    the mirror R = -I: the symmetric cycle (w = 0) has Phi(T/2) = R u; its half-period
    map's w-multiplier is -exp(c pi), through -1 at c = 0, where the asymmetric pair
    w = +-sqrt(c) (one mirror image of the other) is born: a symmetry-breaking pitchfork,
    exactly at c = 0. Phase condition v = 0 at x's maximum.
    """

    n, y, vy, yaw = 3, 0, 1, 2
    scales = np.ones(3)
    mirror = -np.ones(3)
    dt = 0.02

    def steps(self, s, c, h, count):
        def f(x, v, w):
            return v, -x + (1.0 - x * x - v * v) * v, c * w - w ** 3
        x, v, w = s
        for _ in range(count):
            k1 = f(x, v, w)
            k2 = f(*(a + 0.5 * h * b for a, b in zip((x, v, w), k1)))
            k3 = f(*(a + 0.5 * h * b for a, b in zip((x, v, w), k2)))
            k4 = f(*(a + h * b for a, b in zip((x, v, w), k3)))
            x, v, w = (a + h / 6 * (b + 2 * p + 2 * q + e) for a, b, p, q, e in
                       zip((x, v, w), k1, k2, k3, k4))
        return np.array([x, v, w])


def test_a_symmetry_breaking_pitchfork_is_told_from_a_fold_and_a_branch_point():
    """MirrorPair (pitchfork at c = 0): the symmetric cycle followed from c = -0.3 is
    symmetric (asymmetry below 1e-9), its half-period map's w-multiplier -exp(c pi); its
    branch point is located at c = 0 within 0.002 and reported as a pitchfork. The
    asymmetric cycle at c = 0.3 (w = sqrt(0.3)) is asymmetric (Phi(T/2) - R u of size
    2 w); followed down in c it folds at c = 0 and runs onto its mirror images
    (w < 0): the branch stops there, the fold reported as the pitchfork, no cycle with
    w < 0 kept. Without the mirror (a flow that cannot tell) the same point is a fold
    and a branch point, as before.
    """
    flow = MirrorPair()
    cont = Continuation(None, -0.3, 0.3, flow=flow, step=0.05, step_max=0.1)
    first = cont.start_from(np.array([1.0, 0.0, 0.0]), 2 * math.pi, -0.3)
    assert first is not None and first.stable
    w = cont._pack(first)
    assert cont.asymmetry(w) < 1e-9
    g = cont.half_period_multipliers(w)
    assert np.min(np.abs(g - 1.0)) < 1e-5  # the trivial one
    assert np.min(np.abs(g + math.exp(-0.3 * math.pi))) < 1e-4
    symmetric = cont.follow(first, "symmetric")
    (fork,) = [s for s in symmetric.specials if s.kind in ("pitchfork", "branch_point")]
    assert fork.kind == "pitchfork" and abs(fork.speed) < 0.002, fork
    # the asymmetric branch started there: w = sqrt(c), stable, to the range's end
    ends = []
    same, born = asymmetric_branches(cont, symmetric, done=ends.append)
    assert same == symmetric and born.label == "asymmetric from 0.00 m/s"
    assert len(ends) == 1 and ends[0] == [symmetric, born]
    assert born.points[0].speed < 0.01 and born.points[-1].speed > 0.3
    for p in born.points:
        assert abs(abs(p.state[2]) - math.sqrt(max(p.speed, 0.0))) < 1e-3, p.speed
        assert p.stable or p.speed < 0.01
    assert not [s for s in born.specials if s.kind != "flange_onset"]

    start = cont.start_from(np.array([1.0, 0.0, math.sqrt(0.3)]), 2 * math.pi, 0.3)
    assert start is not None and start.stable
    assert abs(start.state[2] - math.sqrt(0.3)) < 1e-4
    assert cont.asymmetry(cont._pack(start)) == pytest.approx(
        2 * math.sqrt(0.3) / math.sqrt(1.0 + 0.3), rel=1e-3)
    down = cont.follow(replace(start, tangent=-start.tangent), "asymmetric, down")
    kinds = [s.kind for s in down.specials]
    assert kinds == ["pitchfork"], (kinds, down.message)
    assert abs(down.specials[0].speed) < 0.002
    assert "mirror images" in down.message
    assert all(p.state[2] > -1e-3 for p in down.points)
    assert min(p.speed for p in down.points) < 0.01

    class Unmirrored(MirrorPair):
        mirror = None

    plain = Continuation(None, -0.3, 0.3, flow=Unmirrored(), step=0.05, step_max=0.1)
    first = plain.start_from(np.array([1.0, 0.0, 0.0]), 2 * math.pi, -0.3)
    kinds = [s.kind for s in plain.follow(first, "symmetric").specials]
    assert kinds == ["branch_point"]
    assert plain.asymmetry(plain._pack(first)) is None


def test_cli_a_stopped_run_keeps_the_branches_it_finished(tmp_path, monkeypatch, capsys):
    """--json FILE, run serially: as each branch ends the cases so far go to FILE's
    .partial sibling (a whole JSON of ContinuationCase objects, written by replace); a run
    stopped in its second branch (here a KeyboardInterrupt from the follower, as Ctrl-C
    would) leaves the first one there, points and summary, and no FILE; a run that ends
    writes FILE and removes the .partial file.
    """
    from hunting_ros.analysis import continuation
    from hunting_ros.analysis.results import ContinuationCase

    argv = ["continuation", "--model", "2dof", "--contact", "scc", "--axle-loads", "0",
            "--speed-max", "52", "--from-run", "50", "--no-progress", "--json",
            str(tmp_path / "c.json")]
    follow = continuation.Continuation.follow
    calls = []

    def stopping(self, first, label, *args, **kwargs):
        calls.append(label)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return follow(self, first, label, *args, **kwargs)
    monkeypatch.setattr(continuation.Continuation, "follow", stopping)
    with pytest.raises(KeyboardInterrupt):
        cli.main(argv)
    assert not (tmp_path / "c.json").exists()
    (case,) = [ContinuationCase.from_json(d)
               for d in json.loads((tmp_path / "c.partial.json").read_text())]
    (branch,) = case.branches
    assert branch.label == "period 1" and len(branch.points) > 10
    assert case.hopf_type == "supercritical" and case.flange_onset_speed is not None
    monkeypatch.setattr(continuation.Continuation, "follow", follow)
    assert cli.main(argv) == 0
    assert not (tmp_path / "c.partial.json").exists()
    (case,) = json.loads((tmp_path / "c.json").read_text())
    assert [b["label"] for b in case["branches"]] == [
        "period 1", "run at 50 m/s, down", "run at 50 m/s, up"]


def test_the_mirror_is_the_models_own():
    """Flow.mirror: -1 on every lateral, yaw and roll coordinate and rate, +1 on the 3dof's
    x, x_dot and spin rate, for the wheelsets and the bogie on the seed's cone and on
    profiles; None where the model does not commute with the mirror (unequal wheel radii
    on the profiles: a radius difference rolls the wheelset to one side).
    """
    assert Flow(load_config(model="2dof", contact="scc")).mirror.tolist() == [-1.0] * 4
    three = Flow(load_config(model="3dof", contact="dcc"))
    assert dict(zip(three.labels, three.mirror)) == {
        "x": 1.0, "y": -1.0, "yaw": -1.0, "vx": 1.0, "vy": -1.0, "vyaw": -1.0, "vspin": 1.0}
    assert set(Flow(load_config(model="bogie", contact="scc")).mirror) == {-1.0}
    profiles = dict(model="3dof", contact="dcc", contact_geometry="profiles")
    assert Flow(load_config(**profiles)).mirror is not None
    assert Flow(load_config(**profiles, wheel_radius_left=0.46,
                            wheel_radius_right=0.4605)).mirror is None
