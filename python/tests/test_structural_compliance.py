"""The deflection compensation (docs/controllers.md, "Deflection compensation"): the setting is
checked where it is set, and on the realistic robot (whose arms have their first mode at 80 Hz,
encoders on the motors) it lowers the true arm error of the Ex-Fast NMPC-PD at speed."""

from __future__ import annotations

import math

import pytest

import veloce_rt as vr
from veloce_rt.config import ControllerSpec
from veloce_rt.fair import speed_scenario
from veloce_rt.tuning import STRUCTURAL_MODE_HZ, case_metrics, realistic_plant


@pytest.mark.parametrize("make", [vr.ExFastNmpcPd, vr.PDFeedforward])
@pytest.mark.parametrize("value", [-1.0, 0.5, 2e4, math.nan, math.inf])
def test_a_bad_structural_mode_is_a_value_error_naming_it(make, value):
    with pytest.raises(ValueError, match="structural_mode_hz"):
        make(structural_mode_hz=value)


@pytest.mark.parametrize("make", [vr.ExFastNmpcPd, vr.PDFeedforward])
def test_a_structural_mode_must_be_a_number(make):
    with pytest.raises((TypeError, ValueError), match="structural_mode_hz"):
        make(structural_mode_hz="80 Hz")


def test_the_tuning_is_told_the_realistic_robots_mode():
    assert STRUCTURAL_MODE_HZ == vr.PlantOptions.realistic(0).structural_mode_hz == 80


def test_compensation_lowers_the_true_arm_error_of_exfast_on_the_realistic_robot():
    scenario = speed_scenario(0.2)  # 2.9 g
    rigid = case_metrics(ControllerSpec("exfast"), scenario, realistic_plant(100))
    compensated = case_metrics(ControllerSpec("exfast", {"structural_mode_hz": 80.0}), scenario, realistic_plant(100))
    assert not rigid["tripped"] and not compensated["tripped"]
    # Measured: 0.137 -> 0.063 mm and 0.0334 -> 0.0154 deg (Table II's settings, robot 100).
    assert compensated["true_rmse_tra_mm"] < 0.6 * rigid["true_rmse_tra_mm"]
    assert compensated["true_rmse_q_deg"] < 0.5 * rigid["true_rmse_q_deg"]


# --- the rotor-inertia estimate (docs/controllers.md, "The rotor-inertia estimate") ---------


@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf, 1e3])  # 1e3 Hz: above the observer's bandwidth
def test_a_bad_inertia_adaptation_rate_is_a_value_error_naming_it(value):
    with pytest.raises(ValueError, match="inertia_adaptation_hz"):
        vr.ExFastNmpcPd(inertia_adaptation_hz=value)


def test_the_inertia_estimate_needs_the_observers_offset():
    with pytest.raises(ValueError, match="inertia_adaptation_hz"):
        vr.ExFastNmpcPd(inertia_adaptation_hz=1.0, estimate_disturbance=False)
    with pytest.raises((TypeError, ValueError), match="inertia_adaptation_hz"):
        vr.ExFastNmpcPd(inertia_adaptation_hz="fast")


def test_the_inertia_estimate_learns_heavier_rotors_and_evens_out_the_robots():
    """Robot 102 has rotors 7.4 % heavier than the model's: the estimate finds about that, and the
    errors of robots 102 and 103 (rotors -1.3 %), far apart without it, come together."""
    scenario = speed_scenario(0.2)  # 2.9 g
    settings = {"structural_mode_hz": 80.0, "kp": 962.0, "kd": 101.6, "observer_bandwidth_hz": 45.4}  # near the tuned point
    errors = {}
    for rate in (0.0, 3.0):
        spec = ControllerSpec("exfast", {**settings, "inertia_adaptation_hz": rate})
        errors[rate] = [case_metrics(spec, scenario, realistic_plant(seed))["above_floor_rmse_tra_mm"] for seed in (102, 103)]
    truth = vr.Plant.realistic(102).true_params.actuator_inertia / vr.VeloceParams().actuator_inertia - 1.0
    controller = ControllerSpec("exfast", {**settings, "inertia_adaptation_hz": 3.0}).build()
    result = vr.simulate(controller, scenario.build(), vr.Plant.realistic(102), duration=scenario.duration)
    assert not result.tripped
    assert controller.estimated_inertia_error == pytest.approx(truth, abs=0.04)
    spread_off = abs(errors[0.0][0] - errors[0.0][1])
    spread_on = abs(errors[3.0][0] - errors[3.0][1])
    assert spread_on < 0.5 * spread_off, (errors, truth)


@pytest.mark.parametrize(
    "name, value",
    [("drive_delay_periods", -1), ("drive_delay_periods", 5), ("drive_torque_bandwidth_hz", -1.0),
     ("drive_torque_bandwidth_hz", math.nan), ("drive_torque_bandwidth_hz", math.inf)],
)  # fmt: skip
def test_a_bad_drive_setting_is_a_value_error_naming_it(name, value):
    with pytest.raises(ValueError, match=name):
        vr.ExFastNmpcPd(**{name: value})
    with pytest.raises(ValueError, match=name):
        ControllerSpec("exfast", {name: value}).build()


@pytest.mark.parametrize("name, value", [("drive_delay_periods", 1.5), ("drive_delay_periods", "one"), ("drive_model", "yes")])
def test_a_drive_setting_of_the_wrong_type_is_refused_naming_it(name, value):
    with pytest.raises((TypeError, ValueError), match=name):
        vr.ExFastNmpcPd(**{name: value})


def test_the_drive_settings_default_to_the_realistic_robots_datasheet_values():
    s = vr.ExFastNmpcPd().settings
    assert s.observer.drive_delay_periods == 1 and s.observer.drive_model is False and s.observer.start_from_encoders is False
    assert s.observer.drive_torque_bandwidth_hz == vr.PlantOptions.realistic().torque_bandwidth_hz
