"""Experiment settings: which controller, which plant, which scenario.

Three plain specs, each a dataclass of JSON-friendly values that builds its C++ object on
demand, so a spec can be stored in a log, sent to a worker process or a Dask cluster, and
rebuilt identically:

- ``ControllerSpec(kind, settings, model)``: ``kind`` one of ``CONTROLLER_KINDS``, ``settings``
  the controller's flat keyword settings (``ExFastSettings.field_names``), ``model`` the
  ``VeloceParams`` overrides of the controller's *model* of the robot.
- ``PlantSpec(ideal, options, robot, robot_error)``: the simulated robot. ``options`` are
  ``PlantOptions`` fields on top of the defaults (or of ``PlantOptions.ideal()``), ``robot``
  the true robot's ``VeloceParams`` and ``robot_error`` relative errors of them against the
  nominal robot (0.1: the true value is 10 % larger than the controller's model assumes).
- ``ScenarioSpec(preset, waypoints, move_time, dwell, duration)``: the reference motion.

They come from the command line (``KIND:key=value,...``, ``key=value``) or a TOML file
(``load_toml``; the format is in docs/experiments.md). Every bad name or value raises
``ValueError`` with a one-line message naming it.

This module orchestrates: the kinds, the spec language and every table of settings are read
by the one C++ reader (cpp/include/veloce/settings/, docs/architecture.md "Settings: one
reader"), which the harness uses too; the names and types are checked when the text is read,
the ranges once, by the C++ constructor. A controller table takes the flat keywords
(``horizon = 5``), dotted C++ paths or sub-tables named like the C++ structs
(``[controller.cost]``).
"""

from __future__ import annotations

import copy
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

from . import _core as vr
from .jsonable import plain

# --- controllers ----------------------------------------------------------------------

#: The kinds of the one registry (cpp/include/veloce/settings/controller_kinds.hpp, shared with
#: the harness), but the harness's baseline "none": name -> (label, class name in veloce_rt,
#: fixed settings).
CONTROLLER_KINDS: dict[str, tuple] = {k["name"]: (k["label"], k["class_name"], k["fixed_settings"]) for k in vr.controller_kinds() if k["class_name"]}
#: Other spellings accepted for a kind (the registry's).
KIND_ALIASES: dict[str, str] = vr.controller_kind_aliases()
_SETTINGS_CLASSES = {k["name"]: k["settings_class"] for k in vr.controller_kinds()}


def _class_of(kind: str):
    return getattr(vr, CONTROLLER_KINDS[kind][1])


def available_kinds() -> list[str]:
    """Every controller kind (NLopt is a required dependency: each class exists in every build)."""
    return list(CONTROLLER_KINDS)


def canonical_kind(kind: str) -> str:
    """The canonical name of a kind or alias (stripped, any case); ValueError for an unknown one."""
    return vr.canonical_kind(str(kind))


def settings_class(kind: str) -> Any:
    """The settings class of a (canonical) controller kind, e.g. ``ExFastSettings`` for exfast."""
    return getattr(vr, _SETTINGS_CLASSES[kind])


def setting_names(kind: str) -> tuple:
    """The keyword settings a controller kind accepts."""
    return tuple(settings_class(canonical_kind(kind)).field_names)


def _construct(what: str, make):
    """Calls make(); the bindings' TypeError for an unknown keyword becomes a ValueError."""
    try:
        return make()
    except TypeError as e:
        raise ValueError(f"{what}: {e}") from None


def _params(overrides: Mapping[str, Any], what: str) -> vr.VeloceParams | None:
    if not overrides:
        return None
    return _construct(what, lambda: vr.VeloceParams(**dict(overrides)))


@dataclass
class ControllerSpec:
    """A controller: its kind, keyword settings and the VeloceParams of its model."""

    kind: str = "exfast"
    settings: dict[str, Any] = field(default_factory=dict)
    model: dict[str, Any] = field(default_factory=dict)
    label: str = ""

    def __post_init__(self) -> None:
        self.kind = canonical_kind(self.kind)
        self.settings = plain(dict(self.settings))
        self.model = plain(dict(self.model))

    @property
    def display_label(self) -> str:
        return self.label or CONTROLLER_KINDS[self.kind][0]

    def all_settings(self) -> dict[str, Any]:
        """The settings passed to the constructor: the kind's fixed ones, then the user's."""
        return {**CONTROLLER_KINDS[self.kind][2], **self.settings}

    def build(self) -> vr.Controller:
        """The C++ controller. Its constructor is the one check of names (keywords) and values;
        the text a spec came from (TOML, the command line) was checked for names and types once,
        when it was read."""
        cls = _class_of(self.kind)
        settings = self.all_settings()
        what = f"controller {self.kind}"
        if self.kind == "pd":
            if self.model:
                raise ValueError("controller pd: has no model (it is model-free); remove its [model] settings")
            return _construct(what, lambda: cls(**settings))
        params = _params(self.model, f"controller {self.kind} model")
        if params is None:
            return _construct(what, lambda: cls(**settings))
        return _construct(what, lambda: cls(params=params, **settings))

    def resolved_settings(self, built: vr.Controller | None = None) -> dict[str, Any]:
        """Every setting of the built controller (defaults included), for the logs: of
        ``built`` when given (the controller this spec built), else of a new one."""
        return resolved_settings(built if built is not None else self.build())

    def with_settings(self, **settings: Any) -> ControllerSpec:
        return ControllerSpec(self.kind, {**self.settings, **settings}, dict(self.model), self.label)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "label": self.display_label, "settings": dict(self.settings), "model": dict(self.model)}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ControllerSpec:
        return cls(d.get("kind", "exfast"), dict(d.get("settings", {})), dict(d.get("model", {})), d.get("label", ""))


def resolved_settings(controller: vr.Controller) -> dict[str, Any]:
    """Every setting of a controller (defaults included), JSON-ready."""
    return {k: plain(v) for k, v in controller.settings.to_dict().items()}


# --- plant ------------------------------------------------------------------------------

#: PlantOptions of "ideal sensors": exact joint angles and velocities, every other effect kept.
IDEAL_SENSORS = {"encoder_counts_per_rev": 0, "velocity": "exact", "velocity_filter_hz": 0.0}


@dataclass
class PlantSpec:
    """The simulated robot: PlantOptions on top of the defaults (or of ideal()), and the true
    robot's VeloceParams (absolute overrides, then relative errors against the nominal)."""

    ideal: bool = False
    options: dict[str, Any] = field(default_factory=dict)
    robot: dict[str, Any] = field(default_factory=dict)
    robot_error: dict[str, Any] = field(default_factory=dict)
    label: str = ""
    #: PlantOptions.realistic(seed): model error, actuator dynamics, Stribeck friction and the
    #: arm's structural mode, drawn from the seed (docs/model.md); options go on top of it.
    realistic: bool = False
    #: PlantOptions.seed, whatever the preset: the true robot's draws (the tolerances' model
    #: error, ripple phases), as the harness reads ``[plant] seed``. An options["seed"] moves here.
    seed: int = 0

    def __post_init__(self) -> None:
        # Text (TOML, the command line) is checked when it is read (experiment_model); a spec made
        # in code is checked by the C++ constructors when it is built.
        options = plain(dict(self.options))
        if "seed" in options:
            given = options.pop("seed")
            if self.seed not in (0, given):
                raise ValueError(f"plant: seed given twice, {self.seed!r} and options seed {given!r}")
            self.seed = given
        self.options = options
        self.seed = plain(self.seed)
        self.robot = plain(dict(self.robot))
        self.robot_error = plain(dict(self.robot_error))

    def true_params(self) -> vr.VeloceParams | None:
        """The plant's VeloceParams, or None for the nominal robot."""
        if not self.robot and not self.robot_error:
            return None
        values = dict(self.robot)
        nominal = vr.VeloceParams().to_dict()
        for name, err in self.robot_error.items():
            # Read text was checked by experiment_model (names, numbers); the nominal value and
            # the product are what the relative error needs, the C++ checks the result.
            if name not in nominal:
                raise ValueError(f"plant robot_error: unknown name {name!r}; valid names: {' '.join(nominal)}")
            base = values.get(name, plain(nominal[name]))
            try:
                values[name] = [b * (1.0 + float(err)) for b in base] if isinstance(base, list) else base * (1.0 + float(err))
            except (TypeError, ValueError):
                raise ValueError(f"plant robot_error: {name}: expected a number, got {err!r}") from None
        return _params(values, "plant robot")

    def build(self) -> vr.Plant:
        """The C++ plant (its constructor checks the option names and values)."""
        if self.ideal and self.realistic:
            raise ValueError("plant: ideal and realistic exclude each other")
        params = self.true_params()
        opts = dict(self.options)
        if not self.realistic:
            opts["seed"] = self.seed  # realistic() takes it as its argument
        if self.ideal:
            return _construct("plant", lambda: vr.Plant.ideal(params=params, **opts))
        if self.realistic:
            return _construct("plant", lambda: vr.Plant.realistic(seed=self.seed, params=params, **opts))
        return _construct("plant", lambda: vr.Plant(params=params, **opts))

    def describe(self) -> str:
        if self.label:
            return self.label
        if self.realistic:
            parts = [f"realistic robot (seed {self.seed})"]
        else:
            parts = ["ideal plant" if self.ideal else "default plant"]
            if self.seed:
                parts.append(f"seed {self.seed}")
        parts += [f"{k}={v}" for k, v in self.options.items()]
        parts += [f"robot.{k}={v}" for k, v in self.robot.items()]
        parts += [f"robot.{k} error {float(v) * 100:+g} %" for k, v in self.robot_error.items()]
        return ", ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        return {
            "ideal": self.ideal,
            "options": dict(self.options),
            "robot": dict(self.robot),
            "robot_error": dict(self.robot_error),
            "label": self.label,
            "realistic": self.realistic,
            "seed": self.seed,
            "description": self.describe(),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PlantSpec:
        return cls(
            bool(d.get("ideal", False)),
            dict(d.get("options", {})),
            dict(d.get("robot", {})),
            dict(d.get("robot_error", {})),
            str(d.get("label", "")),
            bool(d.get("realistic", False)),
            d.get("seed", 0),
        )


# --- scenario ---------------------------------------------------------------------------

#: The short scenario of tests and quick runs: S0 -> W1 -> W3 -> W1 of docs/model.md section 7
#: (a rest-to-rest descent, then a translation with a 30 degree rotation and back; 3 s).
SHORT_WAYPOINTS_MM_DEG = ((0.0, 0.0, -580.0, 0.0), (0.0, 0.0, -625.0, 0.0), (100.0, 100.0, -575.0, 30.0), (0.0, 0.0, -625.0, 0.0))

#: Presets: the paper's scenario, the short one, custom waypoints, the pick-and-place cycle
#: (``vr.pick_and_place``: move_time is its speed) and the sampled contour
#: (``vr.contour_scenario``, built with ``Trajectory.from_samples``).
SCENARIO_PRESETS = ("paper", "short", "custom", "pick_and_place", "contour")
#: Presets that are not point-to-point sequences through waypoints.
GENERATED_PRESETS = ("pick_and_place", "contour")


def mm_deg_to_si(points: Any) -> np.ndarray:
    """Waypoints (n, 4) in mm and degrees -> metres and radians (their shape and values are
    checked where they are read, by experiment_model, and by the C++ trajectory)."""
    try:
        return np.asarray(points, dtype=float) * np.array([1e-3, 1e-3, 1e-3, math.pi / 180.0])
    except (TypeError, ValueError):
        raise ValueError("waypoints: expected rows of 4 numbers (x, y, z [mm], alpha [deg])") from None


def si_to_mm_deg(points: Any) -> np.ndarray:
    return np.asarray(points, dtype=float) * np.array([1e3, 1e3, 1e3, 180.0 / math.pi])


@dataclass
class ScenarioSpec:
    """The reference motion: a preset or custom waypoints (mm, deg), the timing, and how
    long the closed loop runs (None: the trajectory's whole duration)."""

    #: None (the default): "custom" with waypoints, else "paper"
    preset: str | None = None
    waypoints_mm_deg: list[list[float]] | None = None
    move_time: float = 0.5
    dwell: float = 0.5
    duration: float | None = None
    #: The time-scaling governor between the trajectory and the controller (docs/time_scaling.md):
    #: False: none; True: its defaults (the controller's torque limit); a dict: TimeScalingSettings.
    time_scaling: bool | dict[str, Any] = False

    def __post_init__(self) -> None:
        # Text (TOML, the command line) is checked when it is read (experiment_model); the
        # values of a spec made in code by the C++ trajectory and simulate() when it is built
        # and run. The preset is checked here: every method dispatches on it.
        if self.waypoints_mm_deg is not None:
            # Waypoints are the preset "custom": a preset given beside them (the paper's too)
            # would be dropped, silently.
            if self.preset not in (None, "custom"):
                raise ValueError(f"scenario: preset {self.preset!r} and waypoints_mm_deg: give one or the other "
                                 "(waypoints are the preset 'custom')")  # fmt: skip
            self.waypoints_mm_deg = plain(self.waypoints_mm_deg)
            self.preset = "custom"
        elif self.preset is None:
            self.preset = "paper"
        if self.preset not in SCENARIO_PRESETS or (self.preset == "custom" and self.waypoints_mm_deg is None):
            names = ", ".join(p for p in SCENARIO_PRESETS if p != "custom")
            raise ValueError(f"scenario: unknown preset {self.preset!r}; expected one of {names}, or waypoints")
        self.move_time, self.dwell = plain(self.move_time), plain(self.dwell)
        self.duration = plain(self.duration)
        if isinstance(self.time_scaling, Mapping):
            self.time_scaling = {str(k): plain(v) for k, v in self.time_scaling.items()}
        elif not isinstance(self.time_scaling, bool):
            raise ValueError(f"scenario: time_scaling: expected true, false or a table of TimeScalingSettings, got {self.time_scaling!r}")

    def simulate_time_scaling(self) -> bool | dict[str, Any] | None:
        """simulate()'s time_scaling argument: None without the governor."""
        return self.time_scaling if self.time_scaling else None

    def waypoints(self) -> np.ndarray:
        """Waypoints in SI units (m, rad); a generated preset (pick_and_place, contour) has
        none: ValueError."""
        if self.preset in GENERATED_PRESETS:
            raise ValueError(f"scenario: preset {self.preset!r} has no waypoints")
        if self.preset == "paper":
            return np.asarray(vr.paper_scenario_waypoints())
        if self.preset == "short":
            return mm_deg_to_si(SHORT_WAYPOINTS_MM_DEG)
        return mm_deg_to_si(self.waypoints_mm_deg)

    def build(self) -> vr.Trajectory:
        if self.preset == "pick_and_place":
            return vr.pick_and_place(move_time=self.move_time, dwell=self.dwell)
        if self.preset == "contour":
            return vr.contour_scenario()
        if self.preset == "paper" and self.move_time == 0.5 and self.dwell == 0.5:
            return vr.paper_scenario()
        return vr.Trajectory.point_to_point(self.waypoints(), move_time=self.move_time, dwell=self.dwell)

    def run_duration(self) -> float:
        full = self.build().duration
        return full if self.duration is None else self.duration

    def describe(self) -> str:
        run = f", run for {self.duration:g} s" if self.duration is not None else ""
        if self.time_scaling:
            run += ", time-scaled"
        if self.preset == "pick_and_place":
            return f"pick-and-place cycle: moves of {self.move_time:g} s, {self.dwell:g} s dwell{run}"
        if self.preset == "contour":
            return f"contour sampled from points (Trajectory.from_samples){run}"
        n = len(self.waypoints())
        name = {"paper": "paper scenario (docs/model.md section 7)", "short": "short scenario (S0, W1, W3, W1)"}.get(
            self.preset, f"custom scenario ({n} waypoints)"
        )
        return f"{name}: {n - 1} motions of {self.move_time:g} s, {self.dwell:g} s dwell{run}"

    def to_dict(self) -> dict[str, Any]:
        return {
            "preset": self.preset,
            "waypoints_mm_deg": None if self.preset in GENERATED_PRESETS else plain(np.round(si_to_mm_deg(self.waypoints()), 9)),
            "move_time": self.move_time,
            "dwell": self.dwell,
            "duration": self.duration,
            "time_scaling": self.time_scaling,
            "description": self.describe(),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ScenarioSpec:
        preset = d.get("preset", "paper")
        wps = d.get("waypoints_mm_deg") if preset == "custom" else None
        return cls(preset, wps, d.get("move_time", 0.5), d.get("dwell", 0.5), d.get("duration"), d.get("time_scaling", False))


# --- values from text: the one reader, in C++ (cpp/include/veloce/settings/) ----------------

#: What a RecursionError of tomllib means to the user.
_TOO_DEEP = "arrays or tables nested thousands deep; no setting is nested more than one level"


def parse_value(text: str) -> Any:
    """A value written on the command line: TOML syntax (1, 2.5, true, [1, 2, 3, 4], "s"),
    and anything else as a plain string (so ``momentum=constant`` works)."""
    return vr.parse_value(text)


def split_top_level(text: str) -> list[str]:
    """Splits on commas outside brackets and quotes: 'a=1,b=[1,2]' -> ['a=1', 'b=[1,2]']."""
    return vr.split_assignments(text)


def parse_assignments(items: Sequence[str] | None, what: str = "setting") -> dict[str, Any]:
    """['name=value,...', ...] -> {name: value}; TypeError naming ``what`` for anything but a list
    of strings (a bare string would be read character by character)."""
    if isinstance(items, (str, bytes)) or not (items is None or all(isinstance(i, str) for i in items)):
        raise TypeError(f"{what}: expected a list of 'NAME=VALUE' strings, got {items!r}"[:200])
    out: dict[str, Any] = {}
    for item in items or ():
        out.update(vr.parse_assignments(item, what))
    return out


def validate_settings(settings_cls: Any, values: Mapping[str, Any], what: str) -> dict[str, Any]:
    """The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs)
    sets, by flat keyword, read by the one C++ reader (``settings_cls.read``): ValueError
    "what: key: why" naming the key as typed. Names and types: the ranges are checked once, by
    the C++ constructor that receives the settings."""
    return settings_cls.read(dict(values), what) if values else {}


def parse_controller(text: str) -> ControllerSpec:
    """'KIND[:name=value,...]' -> ControllerSpec, e.g. 'exfast:horizon=5,lambda_=100'.
    A 'label=...' entry names the controller in tables and legends."""
    if not isinstance(text, str):
        raise TypeError(f"controller: expected a str such as 'exfast:horizon=5', got {type(text).__name__}")
    kind, _, rest = text.partition(":")
    settings = vr.parse_assignments(rest, f"controller {kind.strip()} setting")
    label = str(settings.pop("label", ""))
    kind = canonical_kind(kind)
    if settings:
        settings = validate_settings(settings_class(kind), settings, f"controller {kind} setting")
    return ControllerSpec(kind, settings, {}, label)


def parse_waypoints(text: str, what: str = "waypoints") -> list[list[float]]:
    """'x,y,z,a; x,y,z,a; ...' in mm and degrees -> rows; ValueError naming ``what`` for text
    without any row (an empty --waypoints is a mistake, not "no custom waypoints")."""
    if not isinstance(text, str):
        raise TypeError(f"{what}: expected a str of rows 'x,y,z,alpha; ...' (mm, deg), got {type(text).__name__}")
    if not text.strip(" ;\t\n"):
        raise ValueError(f"{what}: no waypoints given; expected rows 'x,y,z,alpha; ...' (mm, deg)")
    rows = []
    for chunk in text.split(";"):
        if not chunk.strip():
            continue
        try:
            rows.append([float(v) for v in chunk.replace(" ", ",").split(",") if v.strip()])
        except ValueError:
            raise ValueError(f"{what}: cannot read {chunk.strip()!r} as x,y,z,alpha (mm, deg)") from None
    return rows


# --- TOML -------------------------------------------------------------------------------


@dataclass
class ExperimentConfig:
    """Everything a command runs: controllers (the first is the reference of improvements),
    the plant, the scenario, the seed and an optional sweep table (read by sweep.py)."""

    controllers: list[ControllerSpec] = field(default_factory=list)
    plant: PlantSpec = field(default_factory=PlantSpec)
    scenario: ScenarioSpec = field(default_factory=ScenarioSpec)
    seed: int = 0
    sweep: dict[str, Any] = field(default_factory=dict)
    source: str = ""
    #: The top-level keys the TOML file gave (the rest are defaults).
    given: frozenset = frozenset()

    def copy(self) -> ExperimentConfig:
        return copy.deepcopy(self)


TOP_LEVEL_KEYS = ("seed", "scenario", "plant", "controller", "controllers", "sweep")
#: The keys of a [scenario] table: ScenarioSpec's fields.
SCENARIO_KEYS = tuple(f.name for f in fields(ScenarioSpec))
#: The keys of a [sweep] table (its parameters are checked by sweep.py's axis model).
SWEEP_KEYS = ("params", "samples", "reference", "candidate")

# The tables of the file without a C++ settings struct (the top level, [scenario], [sweep]) are
# checked here, plainly; every table of settings goes through the C++ reader.


def _table(where: str, table: Any) -> dict[str, Any]:
    if not isinstance(table, Mapping):
        raise ValueError(f"{where}: expected a table, got {type(table).__name__}")
    return dict(table)


def _known(where: str, table: Any, valid: Sequence[str]) -> dict[str, Any]:
    for key in _table(where, table):
        if key not in valid:
            raise ValueError(f"{where}: unknown name {key!r}; valid names: {', '.join(valid)}")
    return dict(table)


def _number(where: str, key: str, v: Any, positive: bool = True) -> Any:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (positive and v <= 0):
        raise ValueError(f"{where}: {key}: expected a {'positive' if positive else 'finite'} number, got {v!r}")
    return v


def _whole(where: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise ValueError(f"{where}: expected a whole number >= 0, got {v!r}")
    return v


def controller_from_table(table: Mapping[str, Any], where: str) -> ControllerSpec:
    """A ControllerSpec from a TOML table ([controller], a [sweep] role): kind, label, a model
    table (VeloceParams) and the kind's settings, read by the C++ reader; ValueError naming
    ``where`` and the key."""
    t = _table(where, table)
    kind, label, model = t.pop("kind", "exfast"), t.pop("label", ""), t.pop("model", {})
    if not isinstance(kind, str):
        raise ValueError(f"{where}: kind: expected a string, got {kind!r}")
    try:
        kind = canonical_kind(kind)
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
    if not isinstance(label, str):
        raise ValueError(f"{where}: label: expected a string, got {label!r}")
    if not isinstance(model, Mapping):
        raise ValueError(f"{where}: model: expected a table, got {type(model).__name__}")
    settings = validate_settings(settings_class(kind), t, f"{where} {kind} setting")
    return ControllerSpec(kind, settings, validate_settings(vr.VeloceParams, model, f"{where} model parameter"), label)


def plant_from_table(table: Mapping[str, Any]) -> PlantSpec:
    """A PlantSpec from a [plant] table (ideal or realistic, label, PlantOptions fields, robot,
    robot_error) or the command line's plant options, read by the C++ reader."""
    p = vr.read_plant(dict(table), "[plant]")
    return PlantSpec(p["ideal"], p["options"], p["robot"], p["robot_error"], p["label"], p["realistic"])


def scenario_from_table(table: Mapping[str, Any]) -> ScenarioSpec:
    """A ScenarioSpec from a [scenario] table or the command line's options (ValueError naming
    the key). The scenario has no C++ settings struct: its keys are checked here; its time
    scaling is TimeScalingSettings' (the C++ reader)."""
    where = "[scenario]"
    t = _known(where, table, SCENARIO_KEYS)
    preset = t.get("preset", "paper")
    if not isinstance(preset, str) or preset not in SCENARIO_PRESETS:
        raise ValueError(f"{where}: preset: unknown preset {preset!r}; expected one of "
                         f"{', '.join(p for p in SCENARIO_PRESETS if p != 'custom')}")  # fmt: skip
    wps = t.get("waypoints_mm_deg")
    if wps is not None:
        rows = wps if isinstance(wps, list) and len(wps) >= 2 else None
        if rows is None or not all(isinstance(r, list) and len(r) == 4 for r in rows):
            raise ValueError(f"{where}: waypoints_mm_deg: expected 2 or more rows of 4 numbers (x, y, z [mm], alpha [deg])")
        for r in rows:
            for v in r:
                _number(where, "waypoints_mm_deg", v, positive=False)
        if "preset" in t and preset != "custom":
            raise ValueError(f"{where}: preset {preset!r} and waypoints_mm_deg: give one or the other "
                             "(waypoints are the preset 'custom')")  # fmt: skip
        preset = "custom"
    elif preset == "custom":
        raise ValueError(f"{where}: preset 'custom' needs waypoints")
    move_time, dwell = (_number(where, k, t.get(k, 0.5)) for k in ("move_time", "dwell"))
    duration = t.get("duration")
    if duration is not None:
        _number(where, "duration", duration)
    ts = t.get("time_scaling", False)
    if isinstance(ts, Mapping):
        ts = vr.TimeScalingSettings.read(dict(ts), f"{where} time_scaling")
    elif not isinstance(ts, bool):
        raise ValueError(f"{where}: time_scaling: expected true, false or a table of TimeScalingSettings, got {ts!r}")
    return ScenarioSpec(preset, wps, move_time, dwell, duration, ts)


def _sweep_table(table: Any) -> dict[str, Any]:
    """[sweep]: its parameters (checked by sweep.py's axis model), samples and the controllers."""
    t = _known("[sweep]", table, SWEEP_KEYS)
    params = _table("[sweep.params]", t.get("params", {}))
    for name, values in params.items():
        if not ((isinstance(values, list) and values) or isinstance(values, Mapping)):
            raise ValueError(f"[sweep.params]: {name}: expected a non-empty list of values or a table, got {values!r}")
    if "samples" in t:
        _whole("[sweep]: samples", t["samples"])
    for role in ("reference", "candidate"):
        if role in t:
            t[role] = controller_from_table(t[role], f"[sweep.{role}]")
    return t


def config_from_dict(data: Mapping[str, Any], source: str = "") -> ExperimentConfig:
    """An ExperimentConfig from parsed TOML (see docs/experiments.md for the format):
    ValueError naming the table and the key."""
    data = _known("top-level key", data, TOP_LEVEL_KEYS)
    if "controller" in data and "controllers" in data:
        raise ValueError("give either [controller] or [[controllers]], not both")
    cfg = ExperimentConfig(source=source, given=frozenset(data), seed=_whole("seed", data.get("seed", 0)))
    if "scenario" in data:
        cfg.scenario = scenario_from_table(data["scenario"])
    if "plant" in data:
        cfg.plant = plant_from_table(_table("[plant]", data["plant"]))
    if "controller" in data:
        cfg.controllers = [controller_from_table(data["controller"], "[controller]")]
    if "controllers" in data:
        tables = data["controllers"]
        if not isinstance(tables, list) or not tables:
            raise ValueError(f"[[controllers]]: expected one or more tables, got {tables!r}")
        cfg.controllers = [controller_from_table(t, f"[[controllers]] #{i + 1}") for i, t in enumerate(tables)]
    if "sweep" in data:
        cfg.sweep = _sweep_table(data["sweep"])
    return cfg


def load_toml(path: Any) -> ExperimentConfig:
    """Reads a TOML experiment file; ValueError (with the file name) on any problem."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise ValueError(f"config {p}: cannot read: {e.strerror or e}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"config {p}: not valid TOML: {e}") from None
    except RecursionError:
        raise ValueError(f"config {p}: not valid here: {_TOO_DEEP}") from None
    try:
        return config_from_dict(data, source=str(p))
    except ValueError as e:
        raise ValueError(f"config {p}: {e}") from None
    except RecursionError:  # nested just under tomllib's limit: the reading recursed too deep
        raise ValueError(f"config {p}: not valid here: {_TOO_DEEP}") from None
