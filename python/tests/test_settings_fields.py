"""One field list per settings struct (docs/architecture.md, "Settings: one field list"): the
Python classes, their flat keywords, the TOML schema and the harness's input and report are
generated from the C++ lists, and a construction validates once."""

import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import veloce_rt as vr
from veloce_rt import _core, config, harness
from veloce_rt.tuning import load_tuned

ROOT = Path(__file__).resolve().parents[2]
SETTINGS = [vr.PdSettings, vr.PdFeedforwardSettings, vr.ExFastSettings, vr.NloptNmpcSettings,
            vr.ClassicalNmpcSettings, vr.NloptSettings, vr.PlantOptions, vr.VeloceParams]  # fmt: skip


def _nested(obj, path):
    for part in path.split("."):
        obj = getattr(obj, part if part != "lambda" else "lambda_")
    return obj


@pytest.mark.parametrize("cls", SETTINGS, ids=lambda c: c.__name__)
def test_the_flat_keywords_are_the_schema_and_each_reaches_its_nested_field(cls):
    schema = cls.schema()
    keywords = list(dict.fromkeys(leaf["keyword"] for leaf in schema))
    assert list(cls.field_names) == keywords  # derived from the list, no hand table
    s = cls()
    for leaf in schema:
        flat, nested = getattr(s, leaf["keyword"]), _nested(s, leaf["path"])
        if leaf["keyword"] == "observer":  # the nested struct takes the name; its enabled is the keyword
            flat = s.observer.enabled
        assert np.array_equal(np.asarray(flat), np.asarray(nested)), leaf["path"]
        assert np.array_equal(np.asarray(nested), np.asarray(leaf["default"])), leaf["path"]


def test_nested_attributes_are_the_cpp_structs_and_write_through():
    s = vr.ExFastSettings()
    s.cost.horizon = 7
    s.solver.diagonal_scaling = False
    s.parameterization.lambda_ = 150.0
    assert s.horizon == 7 and s.diagonal_scaling is False and s.lambda_ == 150.0
    assert isinstance(s.observer, vr.ObserverSettings) and isinstance(s.cost, vr.NmpcCostSettings)
    s.observer = False  # a bool sets the flat field (observer.enabled)
    assert s.observer.enabled is False and not s.observer
    s.observer = vr.ObserverSettings(bandwidth_hz=25.0)
    assert s.observer_bandwidth_hz == 25.0 and s.observer.enabled is True
    assert s.nmpc_enabled is True and s.nmpc is True  # the C++ name of a renamed keyword


def test_diagonal_scaling_is_a_setting_everywhere():
    c = vr.ExFastNmpcPd(diagonal_scaling=False)
    assert c.settings.solver.diagonal_scaling is False
    assert "diagonal_scaling" in vr.ExFastSettings.field_names
    assert c.settings.to_dict()["diagonal_scaling"] is False


def test_the_control_period_is_one_setting():
    s = vr.ExFastNmpcPd(period=2e-4).settings
    assert s.period == 2e-4
    c = vr.ClassicalNmpc(period=2e-4).settings
    assert c.period == 2e-4
    # No part carries its own T_e that would have to agree with it.
    for part in (vr.ParameterizationSettings, vr.ObserverSettings, vr.TorqueSequenceSettings):
        assert "period" not in part.field_names, part
    with pytest.raises(ValueError, match="period"):
        vr.ExFastNmpcPd(period=0.0)
    with pytest.raises(ValueError, match="bandwidth_hz is too high for the period"):
        vr.ExFastNmpcPd(period=1e-2)


@pytest.mark.parametrize(
    "make, structs",
    [
        # Each struct once: the settings, and the Params of the model (none for the PD); the
        # plant's options and its robot's Params.
        (lambda: vr.PD(kp=3000), 1),
        (lambda: vr.PDFeedforward(kd=50), 2),
        (lambda: vr.ExFastNmpcPd(horizon=5, lambda_=150), 2),
        (lambda: vr.ExFastNmpcPd(vr.ExFastSettings(horizon=2), observer=False), 2),
        (lambda: vr.NloptParameterizedNmpc(algorithm="LD_MMA"), 2),
        (lambda: vr.ClassicalNmpc(horizon=2), 2),
        (lambda: vr.Plant(substeps=8), 2),
        (lambda: vr.Plant.realistic(seed=3), 2),
        (lambda: vr.Veloce(), 1),
    ],
)
def test_a_controller_construction_validates_once(make, structs):
    before = _core._settings_validations()
    make()
    assert _core._settings_validations() - before == structs


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(lambda_=-1.0), "lambda_"),
        (dict(horizon=0), "horizon"),
        (dict(fk_max_iterations=0), "fk_max_iterations"),
        (dict(observer_bandwidth_hz=-1.0), "observer_bandwidth_hz"),
        (dict(beta=2.0, momentum="constant"), "beta"),
        (dict(nmpc_torque_limit=-1.0), "nmpc_torque_limit"),
    ],
)
def test_a_cpp_message_names_the_python_keyword(kwargs, name):
    with pytest.raises(ValueError) as e:
        vr.ExFastNmpcPd(**kwargs)
    assert str(e.value).startswith(f"{name} "), str(e.value)


def test_the_toml_schema_comes_from_the_field_list():
    cfg = config.config_from_dict({"controller": {"kind": "exfast", "horizon": 3, "cost": {"move_weight": 0.01},
                                                  "solver": {"diagonal_scaling": False}, "observer": False}})  # fmt: skip
    spec = cfg.controllers[0]
    assert spec.settings == {"horizon": 3, "move_weight": 0.01, "diagonal_scaling": False, "observer": False}
    s = spec.build().settings
    assert s.cost.move_weight == 0.01 and s.solver.diagonal_scaling is False and not s.observer
    with pytest.raises(ValueError, match=r"horizon: expected a whole number, got 2\.5"):
        config.config_from_dict({"controller": {"kind": "exfast", "horizon": 2.5}})
    with pytest.raises(ValueError, match=r"cost\.horizn"):
        config.config_from_dict({"controller": {"kind": "exfast", "cost": {"horizn": 2}}})
    with pytest.raises(ValueError, match=r"momentum: expected one of 'nesterov' or 'constant', got 'fast'"):
        config.config_from_dict({"controller": {"kind": "exfast", "momentum": "fast"}})
    with pytest.raises(ValueError, match=r"velocity: expected one of 'exact' or 'backward_difference', got 'tacho'"):
        config.config_from_dict({"plant": {"velocity": "tacho"}})


# --- a settings struct that exists only in this test ------------------------------------


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    """python/tests/settings_probe/probe_module.cpp compiled against the bindings' generic code."""
    cxx = shutil.which("c++") or shutil.which("g++")
    if cxx is None:
        pytest.skip("no C++ compiler")
    pybind11 = pytest.importorskip("pybind11")
    out = tmp_path_factory.mktemp("probe")
    target = out / f"settings_probe{sysconfig.get_config_var('EXT_SUFFIX')}"
    command = [cxx, "-O0", "-std=c++17", "-shared", "-fPIC", f"-I{pybind11.get_include()}",
               f"-I{sysconfig.get_paths()['include']}", f"-I{ROOT / 'cpp' / 'include'}", f"-I{ROOT / 'bindings'}",
               "-isystem", "/usr/include/eigen3", str(ROOT / "python/tests/settings_probe/probe_module.cpp"),
               "-o", str(target)]  # fmt: skip
    subprocess.run(command, check=True, capture_output=True, timeout=300)
    sys.path.insert(0, str(out))
    try:
        import settings_probe

        yield settings_probe
    finally:
        sys.path.remove(str(out))


def test_a_field_added_to_a_list_shows_up_in_python_and_the_toml_schema(probe):
    cls = probe.ProbeSettings
    assert "added_later" in cls.field_names
    leaf = next(leaf for leaf in cls.schema() if leaf["keyword"] == "added_later")
    assert leaf["path"] == "added_later" and leaf["type"] == "float" and leaf["default"] == 0.25
    s = cls(added_later=0.5, inner_gain=2.0, probe=False, mode="slow", weights=1.0, limit=None)
    assert s.added_later == 0.5 and s.inner.gain == 2.0 and s.enabled is False and s.mode == "slow"
    assert s.limit == float("inf") and list(s.weights) == [1.0] * 4
    assert s.to_dict()["added_later"] == 0.5
    with pytest.raises(ValueError, match="^added_later must be >= 0"):
        cls(added_later=-1.0)
    with pytest.raises(ValueError, match="^steps must be >= 1"):
        cls(steps=0)
    # The TOML schema of veloce_rt.config, generated from the same list.
    assert config.validate_settings(cls, {"added_later": 2.0, "inner": {"gain": 3.0}}, "probe") == {
        "added_later": 2.0, "inner_gain": 3.0}  # fmt: skip
    with pytest.raises(ValueError, match="added_later: expected a number, got 'x'"):
        config.validate_settings(cls, {"added_later": "x"}, "probe")
    # A controller built on the struct takes the field as a keyword, beside a settings object.
    c = probe.ProbeController(added_later=0.75, inner_gain=4.0)
    assert c.settings.added_later == 0.75 and c.settings.inner.gain == 4.0 and c.settings.inner.steps == 3
    assert probe.ProbeController(cls(added_later=0.125)).settings.added_later == 0.125
    with pytest.raises(ValueError, match="^added_later must be >= 0"):
        probe.ProbeController(added_later=-2.0)
    with pytest.raises(TypeError, match="^ProbeController: unknown setting 'added_latr'"):  # as f(bogus=1)
        probe.ProbeController(added_latr=1.0)


# --- the harness ------------------------------------------------------------------------

QUIET = dict(priority=0, cpu_dma_latency_us=-1)


def test_the_harness_runs_a_spec_and_reports_every_setting():
    report = harness.run("pd_observer:horizon=2,delta_max=0.02,solver.diagonal_scaling=false", duration_s=0.05, **QUIET)
    s = report["controller"]["settings"]
    assert report["controller"]["kind"] == "pd_observer"
    assert s["nmpc_enabled"] is False and s["cost"]["horizon"] == 2 and s["solver"]["diagonal_scaling"] is False
    assert s["parameterization"]["delta_max"] == [0.02] * 4
    leaves = {leaf["path"] for leaf in vr.ExFastSettings.schema()}
    for path in leaves:
        node = s
        for part in path.split("."):
            node = node[part]
    options = report["plant"]["options"]
    assert set(options) == set(vr.PlantOptions.field_names)  # friction included
    assert options["coulomb_friction"] == [0.02] * 4


def test_the_harness_reads_the_tuned_toml():
    tuned = Path(config.__file__).with_name("tuned.toml")
    report = harness.run("exfast", config=tuned, duration_s=0.05, **QUIET)
    kp = load_tuned(tuned)["exfast"]["settings"]["kp"]  # the same file the Python side reads
    assert report["controller"]["settings"]["pd"]["kp"] == pytest.approx(kp)


def test_the_harness_reads_an_experiment_toml(tmp_path):
    p = tmp_path / "exp.toml"
    p.write_text("[controller]\nkind = 'exfast'\nhorizon = 4\n[controller.solver]\nrestart = false\n"
                 "[plant]\npayload_mass = 0.05\n")  # fmt: skip
    report = harness.run("exfast", config=p, duration_s=0.05, **QUIET)
    assert report["controller"]["settings"]["cost"]["horizon"] == 4
    assert report["controller"]["settings"]["solver"]["restart"] is False
    assert report["plant"]["options"]["payload_mass"] == 0.05


@pytest.mark.parametrize("kind", sorted(config.CONTROLLER_KINDS))
def test_the_harness_knows_every_kind_of_the_cli(kind):
    report = harness.run(kind, cycles=20, **QUIET)
    assert report["controller"]["kind"] == kind


@pytest.mark.parametrize(
    "spec, message",
    [
        ("exfast:bogus=1", "unknown name 'bogus'"),
        ("exfast:horizon=0", "horizon must lie in [1, 64]"),
        ("exfast:lambda_=x", "lambda_: expected a number"),
        ("mpc", "controller: expected one of"),
    ],
)
def test_a_bad_spec_is_a_one_line_value_error(spec, message):
    with pytest.raises(ValueError) as e:
        harness.run(spec, cycles=20, **QUIET)
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_a_cli_spec_takes_flat_keywords_and_cpp_paths_as_the_harness_does():
    spec = config.parse_controller("exfast:horizon=3,solver.diagonal_scaling=false,parameterization.lambda=150")
    assert spec.settings == {"horizon": 3, "diagonal_scaling": False, "lambda_": 150}
    s = spec.build().settings
    assert s.cost.horizon == 3 and s.solver.diagonal_scaling is False and s.parameterization.lambda_ == 150
    with pytest.raises(ValueError, match=r"unknown name 'cost\.horizn'; valid names: "):
        config.parse_controller("exfast:cost.horizn=3")


def test_forward_kinematics_settings_come_from_the_field_list():
    # The C++ validation, [1, 100] (cpp/src/model.cpp), not a hand copy that drifted (>= 0).
    with pytest.raises(ValueError, match=r"^max_iterations must lie in \[1, 100\], got 500$"):
        vr.ForwardKinematicsSettings(max_iterations=500)
    with pytest.raises(ValueError, match="^tolerance must be positive"):
        vr.ForwardKinematicsSettings(tolerance=0.0)
    assert [leaf["name"] for leaf in vr.ForwardKinematicsSettings.schema()] == ["max_iterations", "tolerance"]
    assert vr.ForwardKinematicsSettings.field_names == ("max_iterations", "tolerance")
    s = vr.ForwardKinematicsSettings(max_iterations=100)
    assert s.validation_error() == ""
    s.max_iterations = 101  # set after construction: the solve still checks
    assert "max_iterations" in s.validation_error()
    with pytest.raises(ValueError, match=r"^settings: max_iterations must lie in \[1, 100\]"):
        vr.Veloce().forward_kinematics(np.zeros(4), settings=s)


def _structs_with_field_lists():
    names = set()
    for header in (ROOT / "cpp" / "include" / "veloce").rglob("*.hpp"):
        names.update(re.findall(r"field_list_for<S, (\w+)>", header.read_text()))
    return sorted(names)


# Bound only through the classes derived from it (ExFastNmpcPdSettings, NloptParameterizedNmpcSettings).
NOT_BOUND_ALONE = {"ParameterizedNmpcPdSettings"}


def test_every_cpp_settings_struct_name_resolves():
    names = _structs_with_field_lists()
    assert "ExFastNmpcPdSettings" in names and "Params" in names  # the scan finds the lists
    for name in names:
        if name in NOT_BOUND_ALONE:
            continue
        cls = getattr(vr, name, None)
        assert cls is not None, name
        assert name in vr.__all__, name
        assert callable(getattr(cls, "schema", None)), name
    # The old Python names stay, the same classes.
    assert vr.ExFastNmpcPdSettings is vr.ExFastSettings
    assert vr.NloptParameterizedNmpcSettings is vr.NloptNmpcSettings
    assert vr.Params is vr.VeloceParams
