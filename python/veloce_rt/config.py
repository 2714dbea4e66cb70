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

The TOML tables of settings are checked by pydantic models generated from the settings
classes' ``schema()``, which the bindings generate from the C++ field lists
(docs/architecture.md, "Settings: one field list"): the names and types come from C++, the
ranges are checked once, by the C++ constructor. A controller table takes the flat keywords
(``horizon = 5``) or sub-tables named like the C++ structs (``[controller.cost]``).
"""

from __future__ import annotations

import copy
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

from . import _core as vr
from .jsonable import plain

# --- controllers ----------------------------------------------------------------------

#: Controller kinds: name -> (label, class name in veloce_rt, fixed settings).
CONTROLLER_KINDS: dict[str, tuple] = {
    "pd": ("Standard PD", "PD", {}),
    "pd_ff": ("PD + feedforward", "PDFeedforward", {}),
    "exfast": ("Ex-Fast NMPC-PD", "ExFastNmpcPd", {}),
    "exfast_ff": ("Ex-Fast NMPC-PD + feedforward", "ExFastNmpcPd", {"reference_feedforward": True}),
    "pd_observer": ("PD on observer (no NMPC)", "ExFastNmpcPd", {"nmpc": False}),
    "nlopt": ("NLopt parameterized NMPC-PD", "NloptParameterizedNmpc", {}),
    "classical": ("Classical NMPC", "ClassicalNmpc", {}),
}

#: Other spellings accepted for a kind.
KIND_ALIASES = {
    "ablation": "pd_observer",
    "pd-observer": "pd_observer",
    "ex-fast": "exfast",
    "ex_fast": "exfast",
    "exfastnmpcpd": "exfast",
    "classical_nmpc": "classical",
    "pd-ff": "pd_ff",
    "pdff": "pd_ff",
    "pd_feedforward": "pd_ff",
    "pdfeedforward": "pd_ff",
}


def _class_of(kind: str):
    return getattr(vr, CONTROLLER_KINDS[kind][1])


def available_kinds() -> list[str]:
    """Every controller kind (NLopt is a required dependency: each class exists in every build)."""
    return list(CONTROLLER_KINDS)


def canonical_kind(kind: str) -> str:
    k = str(kind).strip().lower()
    k = KIND_ALIASES.get(k, k)
    if k not in CONTROLLER_KINDS:
        raise ValueError(f"controller: unknown kind {kind!r}; expected one of {', '.join(CONTROLLER_KINDS)}")
    return k


#: The settings class of each controller class (its field_names are the keyword settings).
SETTINGS_CLASSES = {
    "PD": "PdSettings",
    "PDFeedforward": "PdFeedforwardSettings",
    "ExFastNmpcPd": "ExFastSettings",
    "NloptParameterizedNmpc": "NloptNmpcSettings",
    "ClassicalNmpc": "ClassicalNmpcSettings",
}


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


# --- values from text -------------------------------------------------------------------


#: What a RecursionError of tomllib (or of the checks after it) means to the user.
_TOO_DEEP = "arrays or tables nested thousands deep; no setting is nested more than one level"


def parse_value(text: str) -> Any:
    """A value written on the command line: TOML syntax (1, 2.5, true, [1, 2, 3, 4], "s"),
    and anything else as a plain string (so ``momentum=constant`` works)."""
    text = text.strip()
    if text == "":
        raise ValueError("empty value")
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:  # tomllib recurses once per bracket: a value nested thousands deep
        raise ValueError(f"value nested too deeply ({_TOO_DEEP})") from None


def split_top_level(text: str, sep: str = ",") -> list[str]:
    """Splits on sep outside brackets and quotes: 'a=1,b=[1,2]' -> ['a=1', 'b=[1,2]']."""
    parts, depth, quote, cur = [], 0, "", []
    for ch in text:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "[({":
            depth += 1
        elif ch in "])}":
            depth -= 1
        if ch == sep and depth == 0 and not quote:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts.append("".join(cur))
    return [p.strip() for p in parts if p.strip()]


def parse_assignment(text: str, what: str = "setting") -> tuple:
    """'name=value' -> (name, value)."""
    if "=" not in text:
        raise ValueError(f"{what} {text!r}: expected NAME=VALUE")
    name, value = text.split("=", 1)
    name = name.strip()
    if not name:
        raise ValueError(f"{what} {text!r}: expected NAME=VALUE")
    try:
        return name, parse_value(value)
    except ValueError as e:
        raise ValueError(f"{what} {text!r}: {e}") from None


def parse_assignments(items: Sequence[str] | None, what: str = "setting") -> dict[str, Any]:
    """['name=value', ...] -> {name: value}; TypeError naming ``what`` for anything but a list of
    strings (a bare string would be read character by character)."""
    if isinstance(items, (str, bytes)) or not (items is None or all(isinstance(i, str) for i in items)):
        raise TypeError(f"{what}: expected a list of 'NAME=VALUE' strings, got {items!r}"[:200])
    out: dict[str, Any] = {}
    for item in items or ():
        for part in split_top_level(item):
            name, value = parse_assignment(part, what)
            out[name] = value
    return out


def parse_controller(text: str) -> ControllerSpec:
    """'KIND[:name=value,...]' -> ControllerSpec, e.g. 'exfast:horizon=5,lambda_=100'.
    A 'label=...' entry names the controller in tables and legends."""
    if not isinstance(text, str):
        raise TypeError(f"controller: expected a str such as 'exfast:horizon=5', got {type(text).__name__}")
    kind, _, rest = text.partition(":")
    settings = parse_assignments([rest], f"controller {kind.strip()} setting") if rest.strip() else {}
    label = str(settings.pop("label", ""))
    kind = canonical_kind(kind.strip())
    # Flat keywords and dotted C++ paths, as the harness takes them; none given, nothing to check
    # (and pydantic, some 14 MB, is not imported by `--controller pd`).
    if settings:
        try:
            settings = validate_settings(settings_class(kind), settings, f"controller {kind} setting")
        except RecursionError:  # a value just under tomllib's limit: the model's checks recursed
            raise ValueError(f"controller {kind} setting: {_TOO_DEEP}") from None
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


# --- settings schemas from the C++ field lists ----------------------------------------

def _leaf_type(leaf: Mapping[str, Any]) -> Any:
    """The pydantic type of one leaf of a settings class's schema()."""
    import pydantic  # heavy (some 10 MB): imported when a settings table is first checked

    _NUMBER = Union[pydantic.StrictInt, pydantic.StrictFloat]
    kind = leaf["type"]
    finite = pydantic.AfterValidator(_finite(leaf["keyword"], bool(leaf["allow_inf"])))
    if kind == "float":
        t: Any = Annotated[_NUMBER, finite]
        return Optional[t] if leaf["allow_inf"] else t  # None: no limit (inf)
    if kind == "int":
        return pydantic.StrictInt
    if kind == "bool":
        return pydantic.StrictBool
    if kind == "str":
        return pydantic.StrictStr
    if kind == "enum":
        return Literal[tuple(leaf["choices"])]
    four = Annotated[list[Annotated[_NUMBER, finite]], pydantic.Field(min_length=4, max_length=4)]
    if kind == "vec4":
        return Union[Annotated[_NUMBER, finite], four]
    if kind == "float4":
        return four
    return Annotated[list[pydantic.StrictBool], pydantic.Field(min_length=4, max_length=4)]  # bool4


def _finite(name: str, allow_inf: bool):
    def check(v: Any) -> Any:
        if isinstance(v, float) and (math.isnan(v) or (math.isinf(v) and not allow_inf)):
            raise ValueError(f"{name} must be finite")
        return v

    return check


_MODELS: dict[str, Any] = {}


def settings_model(settings_cls: Any) -> Any:
    """A pydantic model of a settings class: its flat keywords, and one sub-table per nested
    C++ struct (``cost``, ``observer``, ...) with the leaves' C++ names; every field optional
    (absent: the default). Generated from ``settings_cls.schema()`` and cached."""
    import pydantic

    name = settings_cls.__name__
    if name in _MODELS:
        return _MODELS[name]
    _STRICT = pydantic.ConfigDict(extra="forbid", strict=True)
    leaves = settings_cls.schema()
    fields: dict[str, Any] = {}
    groups: dict[str, dict[str, Any]] = {}
    for leaf in leaves:
        t = _leaf_type(leaf)
        fields.setdefault(leaf["keyword"], (Optional[t], None))
        group, dot, _ = leaf["path"].rpartition(".")
        if dot:
            groups.setdefault(group, {})[leaf["name"]] = (Optional[t], None)
    for group, sub in groups.items():
        sub_model = pydantic.create_model(f"{name}_{group.replace('.', '_')}", __config__=_STRICT, **sub)
        # A group name that is also a flat keyword ("observer"): the keyword's value or the table.
        flat = fields.get(group)
        fields[group] = (Optional[Union[flat[0], sub_model]] if flat else Optional[sub_model], None)
    model = pydantic.create_model(f"{name}Schema", __config__=_STRICT, **fields)
    model.veloce_leaves = leaves  # type: ignore[attr-defined]
    _MODELS[name] = model
    return model


def _pydantic_message(error: Any, names: Sequence[str], keywords: Sequence[str] = ()) -> str:
    """'horizon: Input should be a valid integer': the first error at the names the user
    typed (pydantic's locations also carry union branches and list indices). An unknown name
    at the top of the table lists the valid ones: "unknown name 'x'; valid names: ..."."""
    errors = error.errors()
    # An unknown name first (as a typo is the likelier mistake), then the first error.
    first = next((e for e in errors if e["type"] == "extra_forbidden" and len(e["loc"]) == 1), errors[0])
    if first["type"] == "extra_forbidden" and len(first["loc"]) == 1:
        return f"unknown name {str(first['loc'][0])!r}; valid names: {' '.join(keywords)}"
    parts = [str(p) for p in first["loc"] if isinstance(p, str) and p in names]
    if first["type"] == "extra_forbidden" and first["loc"]:
        parts.append(str(first["loc"][-1]))  # the unknown name itself
    loc = ".".join(parts)
    return f"{loc}: {first['msg']}" if loc else first["msg"]


def _nested(values: Mapping[str, Any], leaves: Sequence[Mapping[str, Any]], groups: set) -> dict[str, Any]:
    """Dotted C++ paths as sub-tables (``"cost.horizon": 5`` -> ``{"cost": {"horizon": 5}}``),
    and a group's C++ names in their Python spelling (``lambda`` -> ``lambda_``)."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        group, dot, name = key.rpartition(".")
        if dot and group in groups:
            out.setdefault(group, {})
            if isinstance(out[group], dict):
                out[group][name] = value
                continue
        if key in groups and isinstance(value, Mapping) and isinstance(out.get(key), dict):
            out[key].update(value)
        else:
            out[key] = dict(value) if isinstance(value, Mapping) else value
    for group in groups & set(out):
        if isinstance(out[group], dict):
            names = {leaf["name"] for leaf in leaves if leaf["path"].rpartition(".")[0] == group}
            out[group] = {(n + "_" if n not in names and n + "_" in names else n): v for n, v in out[group].items()}
    return out


def validate_settings(settings_cls: Any, values: Mapping[str, Any], what: str) -> dict[str, Any]:
    """The flat keyword settings of a TOML table checked against the settings class's schema:
    unknown names and wrong types raise ValueError naming them; a sub-table of a nested struct
    becomes its flat keywords (``[controller.cost] horizon = 5`` -> ``horizon=5``). Nothing
    given, nothing to check (and pydantic, some 14 MB, is not imported)."""
    if not values:
        return {}
    import pydantic

    model = settings_model(settings_cls)
    leaves = model.veloce_leaves
    keywords = list(dict.fromkeys(leaf["keyword"] for leaf in leaves))
    groups = {leaf["path"].rpartition(".")[0] for leaf in leaves} - {""}
    values = _nested(values, leaves, groups)
    try:
        model.model_validate(dict(values))  # the one check of names and types (extra="forbid")
    except pydantic.ValidationError as e:
        names = {*keywords, *groups, *(leaf["name"] for leaf in leaves)}
        message = _pydantic_message(e, sorted(names), keywords)
        raise ValueError(f"{what}: {message}" if message.startswith("unknown name") else f"{what} {message}") from None
    out: dict[str, Any] = {}
    for key, value in values.items():
        if key in groups and isinstance(value, Mapping):
            for name, v in value.items():
                out[next(leaf["keyword"] for leaf in leaves if leaf["path"].rpartition(".")[0] == key
                         and leaf["name"] == name)] = v  # fmt: skip
        else:
            out[key] = value
    return out


def settings_class(kind: str) -> Any:
    """The settings class of a (canonical) controller kind, e.g. ``ExFastSettings`` for exfast."""
    return getattr(vr, SETTINGS_CLASSES[CONTROLLER_KINDS[kind][1]])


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


def _settings_validator(settings_cls: Any, what: str) -> Any:
    """A pydantic AfterValidator that checks a table against the generated model of a C++
    settings class (``validate_settings``) and gives its flat keywords."""
    import pydantic

    return pydantic.AfterValidator(lambda v: validate_settings(settings_cls, v, what))


def _controller_table(table: dict[str, Any]) -> ControllerSpec:
    """[controller]: kind, label, [controller.model] and the kind's settings (its generated model)."""
    t = dict(table)
    kind = t.pop("kind", "exfast")
    if not isinstance(kind, str):
        raise ValueError(f"kind: expected a string, got {kind!r}")
    kind = canonical_kind(kind)
    label = t.pop("label", "")
    if not isinstance(label, str):
        raise ValueError(f"label: expected a string, got {label!r}")
    model = t.pop("model", {})
    if not isinstance(model, dict):
        raise ValueError(f"model: expected a table, got {type(model).__name__}")
    settings = validate_settings(settings_class(kind), t, f"controller {kind} setting")
    return ControllerSpec(kind, settings, validate_settings(vr.VeloceParams, model, "model parameter"), label)


def _robot_error(values: dict[str, Any]) -> dict[str, Any]:
    names = vr.VeloceParams.field_names
    for name in values:
        if name not in names:
            raise ValueError(f"robot_error parameter: unknown name {name!r}; valid names: {' '.join(names)}")
    return values


_EXPERIMENT_MODEL: list[Any] = []


def experiment_model() -> Any:
    """The pydantic model of an experiment file (docs/experiments.md, "TOML settings"):
    the top level, [scenario], [plant] and [sweep] declared here, the settings tables (a
    controller's, the plant's options, the robots' parameters) checked by the models generated
    from the C++ field lists (``settings_model``). Built on first use (pydantic is imported
    only when a file or a setting is read) and cached."""
    if _EXPERIMENT_MODEL:
        return _EXPERIMENT_MODEL[0]
    import pydantic
    from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictFloat, StrictInt, StrictStr

    # Optional and Union, not X | None: pydantic evaluates these annotations when the classes are
    # made, on Python 3.9 too (hence the noqa).
    strict = ConfigDict(extra="forbid", strict=True)
    number = Union[StrictFloat, StrictInt]  # a number: "Input should be a valid number" first
    positive = Annotated[number, Field(gt=0, allow_inf_nan=False)]
    finite = Annotated[number, Field(allow_inf_nan=False)]
    table = dict[str, Any]
    ControllerTable = Annotated[table, pydantic.AfterValidator(_controller_table)]

    def preset_known(v: str) -> str:
        if v not in SCENARIO_PRESETS:
            raise ValueError(f"unknown preset {v!r}; expected one of {', '.join(p for p in SCENARIO_PRESETS if p != 'custom')}")
        return v

    class Scenario(BaseModel):
        model_config = strict
        preset: Annotated[StrictStr, pydantic.AfterValidator(preset_known)] = "paper"
        waypoints_mm_deg: Optional[Annotated[list[Annotated[list[finite], Field(min_length=4, max_length=4)]], Field(min_length=2)]] = None  # noqa: UP007, UP045
        move_time: positive = 0.5
        dwell: positive = 0.5
        duration: Optional[positive] = None  # noqa: UP007, UP045
        time_scaling: Union[StrictBool, dict[StrictStr, finite]] = False  # noqa: UP007

        @pydantic.model_validator(mode="after")
        def custom_has_waypoints(self) -> Any:
            if self.preset == "custom" and self.waypoints_mm_deg is None:
                raise ValueError("preset 'custom' needs waypoints")
            # Waypoints make the scenario custom: beside another preset one of the two would be
            # dropped (it was the preset, silently).
            if self.waypoints_mm_deg is not None and "preset" in self.model_fields_set and self.preset != "custom":
                raise ValueError(f"preset {self.preset!r} and waypoints_mm_deg: give one or the other "
                                 "(waypoints are the preset 'custom')")  # fmt: skip
            return self

    class Plant(BaseModel):
        # The keys of its own, and every PlantOptions field (the generated model checks those).
        model_config = ConfigDict(extra="allow", strict=True)
        ideal: StrictBool = False
        realistic: StrictBool = False
        label: StrictStr = ""
        seed: Annotated[StrictInt, Field(ge=0)] = 0
        robot: Annotated[table, _settings_validator(vr.VeloceParams, "robot parameter")] = {}
        robot_error: Annotated[dict[str, number], pydantic.AfterValidator(_robot_error)] = {}
        options: dict[str, Any] = {}

        @pydantic.model_validator(mode="after")
        def check(self) -> Any:
            if self.ideal and self.realistic:
                raise ValueError("ideal and realistic exclude each other")
            extra = dict(self.model_extra or {})
            self.__pydantic_extra__ = {}
            self.options = validate_settings(vr.PlantOptions, extra, "plant option")
            return self

    class Sweep(BaseModel):
        model_config = strict
        params: dict[str, Union[Annotated[list[Any], Field(min_length=1)], dict[str, Any]]] = {}  # noqa: UP007, UP045
        samples: Annotated[StrictInt, Field(ge=0)] = 0
        reference: Optional[ControllerTable] = None  # noqa: UP007, UP045
        candidate: Optional[ControllerTable] = None  # noqa: UP007, UP045

    class Experiment(BaseModel):
        model_config = ConfigDict(extra="forbid", strict=True, arbitrary_types_allowed=True)
        seed: Annotated[StrictInt, Field(ge=0)] = 0
        scenario: Scenario = Scenario()
        plant: Plant = Plant()
        controller: Optional[ControllerTable] = None  # noqa: UP007, UP045
        controllers: Optional[Annotated[list[ControllerTable], Field(min_length=1)]] = None  # noqa: UP007, UP045
        sweep: Optional[Sweep] = None  # noqa: UP007, UP045

        @pydantic.model_validator(mode="after")
        def one_controller_table(self) -> Any:
            if self.controller is not None and self.controllers is not None:
                raise ValueError("give either [controller] or [[controllers]], not both")
            return self

    _EXPERIMENT_MODEL.append(Experiment)
    return Experiment


def plant_from_table(table: Mapping[str, Any]) -> PlantSpec:
    """A PlantSpec from a [plant] table (its own keys, robot, robot_error and PlantOptions
    fields) or the command line's plant options, checked by the experiment model's [plant]."""
    import pydantic

    try:
        pl = experiment_model().model_validate({"plant": dict(table)}).plant
    except pydantic.ValidationError as e:
        raise ValueError(_experiment_message(e)) from None
    return PlantSpec(pl.ideal, pl.options, pl.robot, pl.robot_error, pl.label, pl.realistic, pl.seed)


def scenario_from_table(table: Mapping[str, Any]) -> ScenarioSpec:
    """A ScenarioSpec from a [scenario] table or the command line's options, checked by the
    experiment model's [scenario] (ValueError naming the key)."""
    import pydantic

    try:
        sc = experiment_model().model_validate({"scenario": dict(table)}).scenario
    except pydantic.ValidationError as e:
        raise ValueError(_experiment_message(e)) from None
    return _scenario_spec(sc)


def _scenario_spec(sc: Any) -> ScenarioSpec:
    """The ScenarioSpec of a checked [scenario] model: its preset defaults to "paper", and
    beside waypoints (which the model allows only with no preset or "custom") it is "custom"."""
    preset = "custom" if sc.waypoints_mm_deg is not None else sc.preset
    return ScenarioSpec(preset, sc.waypoints_mm_deg, sc.move_time, sc.dwell, sc.duration, sc.time_scaling)


def _where(loc: Sequence[Any]) -> str:
    """'[controller]', '[[controllers]] #2', '[plant.robot]', '[sweep.candidate]' of a location."""
    if not loc:
        return ""
    head = str(loc[0])
    if head == "controllers":
        return f"[[controllers]] #{loc[1] + 1}" if len(loc) > 1 and isinstance(loc[1], int) else "[[controllers]]"
    if head in ("plant", "sweep") and len(loc) > 1 and loc[1] in ("robot", "robot_error", "reference", "candidate", "params"):
        return f"[{head}.{loc[1]}]"
    return f"[{head}]" if head in ("scenario", "plant", "controller", "sweep") else ""


#: Location parts that name a table, not a key; and pydantic's names of union branches.
_TABLES = ("scenario", "plant", "controller", "controllers", "sweep", "robot", "robot_error", "reference", "candidate", "params")
_BRANCHES = ("int", "float", "str", "bool", "none")


def _experiment_message(error: Any) -> str:
    """One line for the first error of the experiment model: where (the table), what (the key)
    and why; an unknown key lists the valid ones."""
    errors = error.errors()
    first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    loc = [p for p in first["loc"] if not (isinstance(p, str) and (p in _BRANCHES or "[" in p))]
    where = _where(loc)
    msg = str(first["msg"]).removeprefix("Value error, ")
    if first["type"] == "extra_forbidden":
        valid = {(): TOP_LEVEL_KEYS, ("scenario",): SCENARIO_KEYS, ("sweep",): SWEEP_KEYS}.get(tuple(loc[:-1]), ())
        label = "top-level key" if len(loc) == 1 else f"{where} key"
        return f"{label}: unknown name {str(loc[-1])!r}; valid names: {' '.join(valid)}"
    keys = [str(p) for p in loc if isinstance(p, str) and p not in _TABLES]
    body = f"{keys[-1]}: {msg}" if keys else msg
    return f"{where}: {body}" if where else body


def config_from_dict(data: Mapping[str, Any], source: str = "") -> ExperimentConfig:
    """An ExperimentConfig from parsed TOML (see docs/experiments.md for the format), checked
    once, by ``experiment_model()``: ValueError naming the table and the key."""
    import pydantic

    try:
        doc = experiment_model().model_validate(dict(data))
    except pydantic.ValidationError as e:
        raise ValueError(_experiment_message(e)) from None
    sc, pl = doc.scenario, doc.plant
    cfg = ExperimentConfig(source=source, given=frozenset(data), seed=doc.seed)
    cfg.scenario = _scenario_spec(sc) if "scenario" in data else ScenarioSpec()
    cfg.plant = PlantSpec(pl.ideal, pl.options, pl.robot, pl.robot_error, pl.label, pl.realistic, pl.seed)
    if doc.controller is not None:
        cfg.controllers = [doc.controller]
    if doc.controllers is not None:
        cfg.controllers = list(doc.controllers)
    if doc.sweep is not None:
        cfg.sweep = {k: getattr(doc.sweep, k) for k in SWEEP_KEYS if k in data["sweep"]}  # roles: ControllerSpecs
    return cfg


def controller_from_table(table: Mapping[str, Any], where: str) -> ControllerSpec:
    """A ControllerSpec from a TOML table ([controller], a [sweep] role), checked by the
    controller kind's generated settings model; ValueError prefixed with ``where``."""
    if not isinstance(table, Mapping):
        raise ValueError(f"{where}: expected a table, got {type(table).__name__}")
    try:
        return _controller_table(dict(table))
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None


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
    except RecursionError:  # nested just under tomllib's limit: the validation recursed too deep
        raise ValueError(f"config {p}: not valid here: {_TOO_DEEP}") from None
