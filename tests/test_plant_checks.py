"""The checks of plant.md ("Checks it must pass") on the real FMU through real fmpy.

Signs are ISO 8855: y, yaw and steering angles positive to the left. Alignment values are
Table 3.10's nominals unless a test changes them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from driftdoe.errors import RunFailure
from driftdoe.fmu import build_fmu
from driftdoe.fmu.probe import PlantBench

FREE_OF_FRICTION = {"steering_friction": 0.0, "steering_stiction": 0.0}


@pytest.fixture(scope="module")
def bench():
    b = PlantBench(fmu=build_fmu(), outputs=("y", "yaw", "yaw_rate", "steering_wheel_angle",
                                             "kingpin_moment", "friction_torque"))
    yield b
    b.close()


def y_end(bench, params=None, t=20.0, inputs=None) -> float:
    return float(bench.run(params, stop_time=t, inputs=inputs)["y"][-1])


# 1. symmetric vehicle --------------------------------------------------------------------
def test_symmetric_vehicle_keeps_its_lane(bench):
    r = bench.run({}, stop_time=30.0)
    assert np.max(np.abs(r["y"])) < 1e-3


# 2. mirror symmetry ------------------------------------------------------------------------
PAIRS = [("toe_fl", "toe_fr"), ("camber_fl", "camber_fr"), ("caster_fl", "caster_fr"),
         ("toe_rl", "toe_rr"), ("camber_rl", "camber_rr")]
WHEELS = [("fl", "fr"), ("rl", "rr")]


def mirrored(params: dict, inputs: dict) -> tuple[dict, dict]:
    p = dict(params)
    for a, b in PAIRS:
        p[a], p[b] = params[b], params[a]
    for kind in ("residual_force", "residual_torque"):
        for a, b in WHEELS:
            p[f"{kind}_{a}"] = -params[f"{kind}_{b}"]
            p[f"{kind}_{b}"] = -params[f"{kind}_{a}"]
    for offset in ("cg_lateral_offset", "front_axle_lateral_offset", "front_trail_asymmetry"):
        if offset in params:
            p[offset] = -params[offset]
    return p, {k: -v for k, v in inputs.items()}


angle = st.floats(-0.5, 0.5, allow_nan=False)


@settings(max_examples=12, derandomize=True, deadline=None)
@given(toe=st.tuples(angle, angle, angle, angle), camber=st.tuples(angle, angle, angle, angle),
       caster=st.tuples(st.floats(1.0, 2.2), st.floats(1.0, 2.2)),
       res=st.tuples(*[st.floats(-50, 50)] * 4), tres=st.tuples(*[st.floats(-5, 5)] * 4),
       crown=st.floats(-0.5, 0.5), wind=st.floats(-100, 100), cg=st.floats(-0.05, 0.05),
       front_cg=st.floats(-0.05, 0.05), trail=st.floats(-0.3, 0.3))
def test_mirror_left_right_negates_the_drift(bench, toe, camber, caster, res, tres, crown, wind,
                                             cg, front_cg, trail):
    p = {"toe_fl": 0.11 + toe[0], "toe_fr": 0.11 + toe[1], "toe_rl": 0.15 + toe[2],
         "toe_rr": 0.15 + toe[3], "camber_fl": -0.61 + camber[0], "camber_fr": -0.61 + camber[1],
         "camber_rl": -1.0 + camber[2], "camber_rr": -1.0 + camber[3],
         "caster_fl": caster[0], "caster_fr": caster[1], "cg_lateral_offset": cg,
         "front_axle_lateral_offset": front_cg, "front_trail_asymmetry": trail}
    for i, w in enumerate(("fl", "fr", "rl", "rr")):
        p[f"residual_force_{w}"] = res[i]
        p[f"residual_torque_{w}"] = tres[i]
    inputs = {"road_crown": crown, "wind_force": wind}
    a = bench.run(p, stop_time=8.0, inputs=inputs)["y"]
    mp, mi = mirrored(p, inputs)
    b = bench.run(mp, stop_time=8.0, inputs=mi)["y"]
    assert np.max(np.abs(a + b)) <= 1e-9 * max(np.max(np.abs(a)), 1e-6)


# 3. directions -----------------------------------------------------------------------------
def test_more_positive_camber_on_one_side_pulls_to_that_side(bench):
    # Camber thrust acts toward the side the top leans to: a left wheel with less negative
    # camber pushes less to the right, its partner's inward lean wins and the van goes left.
    assert y_end(bench, {"camber_fl": -0.11}) > 1.0
    assert y_end(bench, {"camber_fr": -0.11}) < -1.0


def test_less_caster_on_one_side_pulls_to_that_side(bench):
    # Caster acts only through the steering: the load Fz on each wheel has a moment about its
    # steering axis that grows with that side's caster, and the two no longer cancel. With the
    # default steering friction the moment (about 1 N.m at the kingpins) stays below break-away,
    # so only the pre-sliding compliance lets the wheel turn: a small but definite left pull.
    # Without friction the same moment steers the wheels freely and the pull is clear.
    assert y_end(bench, {"caster_fl": 1.1}) > 0.05
    assert y_end(bench, {"caster_fl": 1.1, **FREE_OF_FRICTION}) > 2.0
    assert y_end(bench, {"caster_fr": 1.1, **FREE_OF_FRICTION}) < -2.0


def test_rear_thrust_angle_to_the_right_heads_the_van_left(bench):
    # Both rear wheels pointing right push the tail right (their lateral force is to the right
    # of the travel); with the steering held straight the nose yaws left.
    r = bench.run({"toe_rl": 0.3, "toe_rr": 0.0, "steering_locked": True}, stop_time=10.0)
    assert r["yaw"][-1] > 0.01 and r["y"][-1] > 1.0


def test_a_centre_of_gravity_left_of_the_centreline_pulls_right_through_the_steering(bench):
    # A driver in the left seat loads the left wheels more. The heavier left front wheel's load
    # has the larger moment about its steering axis (caster and kingpin inclination), as more
    # caster on that side would: the two no longer cancel, the free steering turns right and
    # the van goes right (the caster rule). Linear in a small offset. Held straight, the
    # tyres' toe and camber forces under the unequal loads take it slightly the other way.
    y1, y2 = y_end(bench, {"cg_lateral_offset": 0.01}), y_end(bench, {"cg_lateral_offset": 0.02})
    assert y1 < -0.5 and y2 == pytest.approx(2.0 * y1, rel=0.05)
    r = bench.run({"cg_lateral_offset": 0.01}, stop_time=20.0)
    assert r["kingpin_moment"][0] < 0 and r["steering_wheel_angle"][-1] < 0
    locked = y_end(bench, {"cg_lateral_offset": 0.01, "steering_locked": True})
    assert 0 < locked < abs(y1)


def test_a_longer_left_trail_makes_toe_in_pull_left_and_toe_out_pull_right(bench):
    # Toed in, each front tyre pushes inward at its trail behind the steering axis, and its
    # aligning moment turns it back toward straight ahead; equal trails cancel at the rack. With
    # the left tyre's trail the longer (front_trail_asymmetry > 0) the left wheel's moment wins:
    # the free steering turns left, by more the more toe-in (linear in the total toe), and a
    # toed-out pair pulls the other way. With mirror-symmetric tyres toe alone keeps the lane.
    def y(toe, asym):
        return y_end(bench, {"toe_fl": toe, "toe_fr": toe, "front_trail_asymmetry": asym,
                             **FREE_OF_FRICTION})

    assert abs(y(0.11, 0.0)) < 1e-6
    y1, y2 = y(0.11, 0.2), y(0.22, 0.2)
    assert y1 > 0.5 and y2 == pytest.approx(2.0 * y1, rel=0.1)
    assert y(-0.11, 0.2) == pytest.approx(-y1, rel=0.1)


def test_crown_pulls_downhill(bench):
    assert y_end(bench, inputs={"road_crown": 0.5}) < -1.0   # falls away to the right
    assert y_end(bench, inputs={"road_crown": -0.5}) > 1.0


def test_residuals_pull_their_way(bench):
    # A front residual force to the left is a lateral force at the front axle: the van turns
    # left. The moment it has about the steering axes (force x trail, about 4 N.m) is held by the
    # steering friction, so the wheels stay nearly straight.
    assert y_end(bench, {"residual_force_fl": 100.0}) > 1.0
    # A rear residual force to the left pushes the tail left: the nose yaws right (as rear toe
    # pointing left would).
    assert y_end(bench, {"residual_force_rr": 100.0}) < -1.0
    # A residual aligning torque about +z turns the front wheels left through the kingpins and
    # yaws the body left directly; at the rear only the direct yaw moment acts.
    assert y_end(bench, {"residual_torque_fr": 10.0}) > 1.0
    assert y_end(bench, {"residual_torque_rl": 10.0}) > 0.2
    assert y_end(bench, inputs={"wind_force": 200.0}) > 1.0


# 4. linear bicycle limit -------------------------------------------------------------------
def linear_bicycle_yaw_gain(p: dict) -> float:
    """Steady yaw rate per road-wheel angle of the linear single-track model, with the axle
    cornering stiffness and pneumatic trail of the same PAC2002 coefficients at the static
    loads (Pacejka, Tyre and Vehicle Dynamics, 2nd ed., eq. 4.E25 and 4.E33 at zero slip)."""
    g, fz0 = 9.80665, 3800.0
    L, m = p["wheelbase"], p["mass"]
    b = L * p["front_axle_load_share"]
    a = L - b

    def kya(fz):
        return 12.536 * fz0 * math.sin(2 * math.atan(fz / (1.3856 * fz0))) * p["tyre_cornering_scale"]

    def trail(fz):
        return (fz * (0.14332 - 0.0062385 * (fz - fz0) / fz0) * p["tyre_unloaded_radius"] / fz0
                * p["tyre_trail_scale"])

    fzf, fzr = m * g * b / L / 2, m * g * a / L / 2
    cf, cr, tf, tr = 2 * kya(fzf), 2 * kya(fzr), trail(fzf), trail(fzr)
    u = p["speed_set"]
    # unknowns v, r with alpha_f = delta - (v + a r)/u, alpha_r = -(v - b r)/u, delta = 1
    A = np.array([[-(cf + cr) / u, -(cf * a - cr * b) / u - m * u],
                  [-(cf * (a - tf) - cr * (b + tr)) / u,
                   -(cf * (a - tf) * a + cr * (b + tr) * b) / u]])
    rhs = -np.array([cf, cf * (a - tf)])
    return float(np.linalg.solve(A, rhs)[1])


def test_linear_limit_matches_the_bicycle_model(bench):
    from fmpy import read_model_description

    md = read_model_description(str(build_fmu()))
    p = {v.name: float(v.start) for v in md.modelVariables
         if v.causality == "parameter" and v.type == "Real"}
    straight = {k: 0.0 for k in ("toe_fl", "toe_fr", "toe_rl", "toe_rr", "camber_fl",
                                 "camber_fr", "camber_rl", "camber_rr")}
    sw = 2.0
    r = bench.run({**straight, "steering_locked": True, "steering_lock_angle": sw}, 8.0)
    gain = r["yaw_rate"][-1] / math.radians(sw / p["steering_ratio"])
    assert abs(r["yaw_rate"][-1] - r["yaw_rate"][-21]) < 1e-4 * abs(r["yaw_rate"][-1])  # steady
    assert gain == pytest.approx(linear_bicycle_yaw_gain(p), rel=0.02)


# 5. released steering ----------------------------------------------------------------------
def _swings(sw, per=10, n=None):
    """Largest swing of each half second (10 points of 0.05 s)."""
    n = n or len(sw) // per
    return [float(np.ptp(sw[k:k + per])) for k in range(0, n * per, per)]


def test_released_steering_dies_away_and_settles_near_straight_ahead(bench):
    # the default steering: no Coulomb friction (road dither), centring stiffness, damping
    r = bench.run({"steering_wheel_angle_start": 20.0}, stop_time=10.0)
    sw = r["steering_wheel_angle"]
    assert sw[0] == 20.0
    swings = _swings(sw, n=14)
    assert all(b <= a + 1e-9 for a, b in zip(swings, swings[1:]))  # every swing smaller
    assert np.max(np.abs(sw[-20:] - sw[-1])) < 1e-3          # at rest for the last second
    assert abs(sw[-1]) < 0.01                                 # where the symmetric van sits


def test_released_steering_with_friction_settles_inside_its_friction_band(bench):
    friction = {"steering_friction": 1.2, "steering_stiction": 1.5}
    r = bench.run({**friction, "steering_wheel_angle_start": 20.0}, stop_time=5.0)
    sw, kp = r["steering_wheel_angle"], r["kingpin_moment"]
    assert sw[0] == 20.0
    assert np.max(np.abs(sw[-20:] - sw[-1])) < 1e-3          # at rest for the last second
    assert abs(sw[-1]) < 5.0                                  # returned toward the centre
    # it stays where the kingpin and centring moments at the steering wheel no longer beat
    # the stiction
    centring = 1.5 * math.radians(sw[-1])
    assert abs(kp[-1] / 17.0 - centring) <= 1.5
    swings = _swings(sw, n=6)
    assert all(b <= a + 1e-9 for a, b in zip(swings, swings[1:]))


# 6. solver independence --------------------------------------------------------------------
CASE = {"toe_fl": 0.04, "toe_fr": 0.18, "camber_fl": -0.3, "caster_fr": 1.8}


def test_co_simulation_agrees_with_model_exchange_under_cvode(bench):
    from fmpy import simulate_fmu

    cs = y_end(bench, CASE, t=10.0)
    me = simulate_fmu(str(build_fmu()), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-8, stop_time=10.0, output_interval=0.05,
                      start_values=CASE, output=["y"])["y"][-1]
    assert abs(cs) > 1.0 and abs(me - cs) < 1e-3


@pytest.mark.parametrize("case", [
    CASE, {"steering_wheel_angle_start": 20.0},
    {"steering_wheel_angle_start": 20.0, "steering_friction": 1.2, "steering_stiction": 1.5,
     "solver_step": 0.0025}],
    ids=["asymmetric", "released-at-20-deg", "released-at-20-deg-with-friction"])
def test_halving_the_internal_step_moves_y_by_less_than_0_1_mm(bench, case):
    a = y_end(bench, case, t=10.0)
    b = y_end(bench, {**case, "solver_step": 0.00025}, t=10.0)
    assert abs(a - b) < 1e-4


# 7. bad values -----------------------------------------------------------------------------
@pytest.mark.parametrize("value, word", [(5.0, "maximum"), (-5.0, "minimum"),
                                         (float("nan"), "nan"), (float("inf"), "inf")])
def test_bad_parameter_is_fmi2error_naming_variable_value_and_range(bench, value, word):
    with pytest.raises(RunFailure) as err:
        bench.run({"toe_fl": value}, stop_time=0.1)
    text = str(err.value)
    assert "fmi2SetReal" in text and "toe_fl" in text and "[-2, 2]" in text
    assert word in text.lower()
    bench.run({}, stop_time=0.1)   # the instance is usable again after fmi2Reset


def test_bad_input_during_a_run_is_rejected(bench):
    with pytest.raises(RunFailure, match=r"wind_force.*5000"):
        bench.run({}, stop_time=0.1, inputs={"wind_force": 1e6})


def test_diverging_run_returns_fmi2error_not_numbers(bench):
    # a stiff steering friction with the coarsest internal step makes RK4 unstable
    with pytest.raises(RunFailure, match=r"fmi2DoStep.*(diverged|range)"):
        bench.run({"steering_bristle_stiffness": 1e5, "solver_step": 0.01,
                   "steering_friction": 1.2, "steering_stiction": 1.5,
                   "steering_wheel_angle_start": 20.0}, stop_time=2.0)
    bench.run({}, stop_time=0.1)
