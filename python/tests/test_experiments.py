"""veloce-rt reproduce end to end (quick), the run logs, Table III, plot DIR and TOML settings."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import veloce_rt as vr
from veloce_rt import _core, cli, comparison, config, reproduce, runs
from veloce_rt.config import ControllerSpec, PlantSpec, ScenarioSpec

FIGURES = (
    "fig4_timing.png",
    "fig5_desired_trajectory.png",
    "fig6_tracking.png",
    "fig7_cartesian_errors.png",
    "fig8_joint_errors.png",
    "fig9_cartesian_errors_zoom.png",
    "fig10_joint_errors_zoom.png",
    "fig11_torques.png",
    "fig12_variants.png",
)
TABLE_FILES = ("table3.json", "table3.md", "timing.json", "timing.md", "harness.json", "manifest.json", "report.html")
ROW_KEYS = ("rmse_tra_mm", "rmse_rot_deg", "rmse_q_deg", "improvement_tra_pct", "improvement_rot_pct", "improvement_q_pct")
SHORT = ScenarioSpec("short", duration=0.3)


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory) -> Path:
    """One `veloce-rt reproduce --quick` (the short scenario), shared by the tests below."""
    out = tmp_path_factory.mktemp("repro") / "out"
    assert cli.main(["reproduce", "--quick", "--out", str(out), "--no-progress"]) == 0
    return out


def test_reproduce_writes_every_file(reproduced):
    for name in TABLE_FILES + FIGURES:
        assert (reproduced / name).is_file(), name
        assert (reproduced / name).stat().st_size > 0, name
    logs = sorted(p.name for p in (reproduced / "logs").glob("*.npz"))
    expected = {f"{v}_{c.kind}.npz" for v, _, _ in reproduce.REPRODUCE_VARIANTS for c in reproduce.REPRODUCE_CONTROLLERS}
    assert set(logs) == expected


def test_table3_json_has_every_controller_with_the_expected_keys(reproduced):
    table = json.loads((reproduced / "table3.json").read_text())
    for kind in ("pd", "exfast", "pd_observer"):
        row = table["controllers"][kind]
        for key in ROW_KEYS:
            assert key in row, (kind, key)
        for key in ROW_KEYS[:3]:
            assert np.isfinite(row[key]) and row[key] >= 0.0
    pd, ex = table["controllers"]["pd"], table["controllers"]["exfast"]
    for metric, short in (("rmse_tra_mm", "tra"), ("rmse_rot_deg", "rot"), ("rmse_q_deg", "q")):
        expected = 100.0 * (pd[metric] - ex[metric]) / pd[metric]
        assert ex[f"improvement_{short}_pct"] == pytest.approx(expected)
        assert pd[f"improvement_{short}_pct"] == 0.0
        assert table["improvement_pct"][metric] == pytest.approx(expected)
    assert table["paper"]["improvement_pct"] == {"rmse_tra_mm": 35.81, "rmse_rot_deg": 32.68, "rmse_q_deg": 32.36}
    assert set(table["variants"]) == {"nominal", "payload_0.1kg", "ideal_sensors", "ideal_plant", "realistic"}
    for v in table["variants"].values():
        assert set(v["controllers"]) == {"pd", "exfast", "pd_observer"}
    assert set(table["gain_split"]) == {"rmse_tra_mm", "rmse_rot_deg", "rmse_q_deg"}


def test_table3_markdown_sets_ours_beside_the_paper_and_says_the_rotation_figures_are_not_physical(reproduced):
    md = (reproduced / "table3.md").read_text()
    for figure in ("3.63", "2.33", "35.81 %", "242.18", "163.04", "32.68 %", "13.29", "8.99", "32.36 %"):
        assert figure in md
    assert "not physical" in md
    assert "PD on observer" in md and "payload" in md and "ideal sensors" in md


def test_the_logs_reproduce_the_table(reproduced):
    table = json.loads((reproduced / "table3.json").read_text())
    log = runs.RunLog.load(reproduced / "logs" / "nominal_exfast.npz")
    for key in runs.LOG_ARRAYS:
        assert key in log.arrays
    e = log["X_d"] - log["X"]
    rmse_tra = 1e3 * np.sqrt(np.mean(np.sum(e[:, :3] ** 2, axis=1)))
    rmse_q = np.degrees(np.sqrt(np.mean(np.sum((log["q_d"] - log["q"]) ** 2, axis=1))))
    # Table III is over every simulated period (SimResult.metrics()); the log keeps every
    # REPRODUCE_LOG_EVERY-th, whose RMSE is a close subsample of it.
    row = table["controllers"]["exfast"]
    assert row["rmse_tra_mm"] == pytest.approx(log.meta["run_metrics"]["rmse_tra_mm"], rel=1e-12)
    assert row["rmse_q_deg"] == pytest.approx(log.meta["run_metrics"]["rmse_q_deg"], rel=1e-12)
    assert log.meta["steps"] == (log.meta["simulated_steps"] - 1) // reproduce.REPRODUCE_LOG_EVERY + 1
    assert rmse_tra == pytest.approx(row["rmse_tra_mm"], rel=0.1)
    assert rmse_q == pytest.approx(row["rmse_q_deg"], rel=0.1)
    assert log.meta["controller"]["kind"] == "exfast"
    assert log.meta["scenario"]["preset"] == "short"


def test_timing_and_harness_outputs_are_json_with_a_source_or_a_note(reproduced):
    timing = json.loads((reproduced / "timing.json").read_text())
    assert timing  # the NLopt comparison of veloce_rt.timing, or the fallback with its reason
    harness = json.loads((reproduced / "harness.json").read_text())
    assert isinstance(harness["ran"], bool)
    assert harness["ran"] or harness["note"]
    manifest = json.loads((reproduced / "manifest.json").read_text())
    assert manifest["main_runs"] == ["nominal_pd", "nominal_exfast"]
    assert manifest["quick"] is True


def test_report_is_self_contained(reproduced):
    page = (reproduced / "report.html").read_text()
    sources = re.findall(r'src="([^"]*)"', page)
    assert len(sources) >= len(FIGURES)
    assert all(s.startswith("data:image/png;base64,") for s in sources)
    assert "<link" not in page and "http://" not in page and "https://" not in page
    assert "Table III" in page and "<table>" in page


def test_report_renders_our_markdown_with_python_markdown():
    from veloce_rt import report

    page = report.markdown_to_html("# Title\n\nSome `code` and **bold**.\n\n| a | b |\n|---|---:|\n| x | 1.5 |\n\n- one\n- two\n",
                                   heading_offset=2)  # fmt: skip
    assert "<h3>Title</h3>" in page and "<code>code</code>" in page and "<strong>bold</strong>" in page
    assert "<table>" in page and "<th>a</th>" in page and '<td style="text-align: right;">1.5</td>' in page
    assert "<li>one</li>" in page and "<li>two</li>" in page


def test_plot_redraws_every_figure_from_the_saved_data(reproduced, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(reproduced, out)
    for name in FIGURES:
        (out / name).unlink()
    (out / "report.html").unlink()
    assert cli.main(["plot", str(out)]) == 0
    for name in FIGURES:
        assert (out / name).is_file(), name
    assert (out / "report.html").is_file()


def test_run_log_round_trip(tmp_path):
    log = runs.run(ControllerSpec("exfast", {"horizon": 2}), PlantSpec(), SHORT, name="x")
    assert log.meta["steps"] == 3000 and log.meta["error"] == ""
    path = log.save(tmp_path / "x.npz")
    back = runs.RunLog.load(path)
    assert back.name == "x"
    assert back.meta["metrics"] == log.meta["metrics"]
    assert back.meta["controller_settings"]["horizon"] == 2
    for key in runs.LOG_ARRAYS:
        if key in runs.LOG_FLOAT32:  # stored as float32: exact up to that rounding
            np.testing.assert_array_equal(back[key], np.asarray(log[key]).astype(np.float32))
        else:
            np.testing.assert_array_equal(back[key], log[key])


def test_runs_are_deterministic():
    a = runs.run(ControllerSpec("exfast"), PlantSpec(), SHORT)
    b = runs.run(ControllerSpec("exfast"), PlantSpec(), SHORT)
    assert a.metrics == b.metrics
    np.testing.assert_array_equal(a["tau"], b["tau"])


def test_step_statistics_cover_every_step_whatever_log_every_keeps():
    """Status counts, iterations and computation times come from C++ over every simulated step:
    a log thinned to a tenth of its rows gives the same counts and iterations as the full log
    (an Ex-Fast NMPC-PD capped at two linearizations, its box QPs solved by the fast gradient
    method alone, so two statuses occur: with the default active-set phase no step reaches that
    cap), and the full log's own columns agree with them."""
    spec = ControllerSpec("exfast", {"horizon": 10, "max_linearizations": 2, "active_set_solves": 0})
    scenario = ScenarioSpec("paper", duration=1.5)
    full = runs.run(spec, scenario=scenario, log_every=1)
    thinned = runs.run(spec, scenario=scenario, log_every=10)
    assert thinned.meta["steps"] == 1500 and full.meta["steps"] == 15000
    counts = full.meta["status_counts"]
    assert set(counts) == {"OK", "MAX_ITERATIONS"} and sum(counts.values()) == 15000
    assert thinned.meta["status_counts"] == counts
    status = full.arrays["status"]
    assert counts == {name: int(np.count_nonzero(status == int(s))) for name, s in vr.ControllerStatus.__members__.items() if name in counts}
    for key in ("mean_iterations", "max_iterations"):
        assert thinned.meta[key] == full.meta[key]
    assert full.meta["mean_iterations"] == pytest.approx(full.arrays["iterations"].mean(), rel=1e-12)
    assert full.meta["max_iterations"] == int(full.arrays["iterations"].max())
    c, column = full.meta["compute"], full.arrays["compute_us"]
    assert np.float32(c["max_us"]) == column.max()
    assert c["mean_us"] == pytest.approx(float(column.mean(dtype=np.float64)), rel=1e-6)
    sorted_us = np.sort(column.astype(np.float64))
    for key, p in (("median_us", 50), ("p99_us", 99)):  # nearest rank, within the histogram's 0.481 %
        exact = sorted_us[max(0, int(np.ceil(p / 100 * sorted_us.size - 1e-9)) - 1)]
        assert c[key] == pytest.approx(exact, rel=0.00481 + 1e-6)
    assert runs.compute_stats(full) == c
    with pytest.raises(ValueError, match="compute_stats: expected a SimResult or a RunLog"):
        runs.compute_stats(column)


def test_compare_builds_each_object_once(monkeypatch):
    """A 2-controller compare builds 2 controllers, 2 plants (one per run: both have state) and
    1 trajectory (shared: it is read-only), and checks the settings given on the command line
    once (it built 8 controllers, 5 plants and 5 trajectories, and checked names 27 times)."""
    counts = {"controllers": 0, "plants": 0, "trajectories": 0, "validations": 0}

    def counting(group, fn):
        def wrapper(*args, **kwargs):
            counts[group] += 1
            return fn(*args, **kwargs)

        return wrapper

    for name in ("PD", "ExFastNmpcPd"):
        monkeypatch.setattr(_core, name, counting("controllers", getattr(_core, name)))
    monkeypatch.setattr(_core, "Plant", counting("plants", _core.Plant))
    monkeypatch.setattr(_core, "paper_scenario", counting("trajectories", _core.paper_scenario))
    monkeypatch.setattr(config, "validate_settings", counting("validations", config.validate_settings))
    specs = [config.parse_controller("pd"), config.parse_controller("exfast:horizon=2")]
    comparison.compare(specs, scenario=ScenarioSpec("paper", duration=0.01), progress=False, figures=False, log=lambda s: None)
    assert counts == {"controllers": 2, "plants": 2, "trajectories": 1, "validations": 1}


def test_run_log_load_rejects_other_files(tmp_path):
    p = tmp_path / "other.npz"
    np.savez(p, a=np.zeros(3))
    with pytest.raises(ValueError, match="not a veloce-rt run log"):
        runs.RunLog.load(p)


def test_improvement_pct():
    assert runs.improvement_pct(4.0, 3.0) == pytest.approx(25.0)
    assert runs.improvement_pct(2.0, 3.0) == pytest.approx(-50.0)
    assert np.isnan(runs.improvement_pct(0.0, 1.0))
    assert np.isnan(runs.improvement_pct(1e-15, 0.1))


def test_plant_spec_mismatch_and_sensors():
    nominal = vr.VeloceParams()
    p = PlantSpec(robot_error={"actuator_inertia": 0.1}, robot={"plate_mass": 0.3}).true_params()
    assert p.actuator_inertia == pytest.approx(nominal.actuator_inertia * 1.1)
    assert p.plate_mass == pytest.approx(0.3)
    plant = PlantSpec(options=dict(config.IDEAL_SENSORS)).build()
    assert plant.options.encoder_counts_per_rev == 0 and plant.options.velocity == "exact"
    assert PlantSpec(ideal=True).build().options.coulomb_friction.tolist() == [0.0] * 4
    with pytest.raises(ValueError, match="plant: Plant: unknown option 'bogus'"):  # a spec made in code: the C++ check
        PlantSpec(options={"bogus": 1}).build()


def test_controller_spec_builds_each_kind_and_rejects_bad_settings():
    assert isinstance(ControllerSpec("pd").build(), vr.PD)
    assert ControllerSpec("ablation").build().settings.nmpc is False
    assert ControllerSpec("exfast", {"horizon": 3}, {"payload_mass": 0.05}).build().settings.horizon == 3
    with pytest.raises(ValueError, match="unknown kind"):
        ControllerSpec("fuzzy")
    with pytest.raises(ValueError, match="controller exfast: ExFastNmpcPd: unknown setting 'bogus'"):  # the C++ check
        ControllerSpec("exfast", {"bogus": 1}).build()
    with pytest.raises(ValueError, match="horizon"):
        ControllerSpec("exfast", {"horizon": 0}).build()
    with pytest.raises(ValueError, match="model-free"):
        ControllerSpec("pd", {}, {"plate_mass": 0.3}).build()


def test_command_line_values_and_controller_strings():
    assert config.parse_value("1") == 1 and config.parse_value("2.5") == 2.5 and config.parse_value("true") is True
    assert config.parse_value("[1, 2, 3, 4]") == [1, 2, 3, 4]
    assert config.parse_value("constant") == "constant"
    spec = config.parse_controller("exfast:horizon=5,delta_max=[0.1,0.1,0.1,0.1],label='N_p 5'")
    assert spec.kind == "exfast" and spec.settings == {"horizon": 5, "delta_max": [0.1] * 4} and spec.label == "N_p 5"
    rows = config.parse_waypoints("0,0,-580,0; 0,0,-625,10")
    assert rows == [[0.0, 0.0, -580.0, 0.0], [0.0, 0.0, -625.0, 10.0]]


GOOD_TOML = """
seed = 7

[scenario]
waypoints_mm_deg = [[0, 0, -580, 0], [0, 0, -625, 0], [50, 0, -625, 10]]
move_time = 0.3
dwell = 0.2

[plant]
payload_mass = 0.05
velocity_filter_hz = 200.0
[plant.robot_error]
actuator_inertia = 0.1

[[controllers]]
kind = "pd"
kp = 3000

[[controllers]]
kind = "exfast"
label = "Ex-Fast N_p=2"
horizon = 2
[controllers.model]
payload_mass = 0.05

[sweep]
samples = 3
[sweep.params]
"candidate.lambda_" = [100.0, 180.0]
"error.arm_inertia" = {uniform = [-0.1, 0.1]}
"""


def test_toml_config_good(tmp_path):
    p = tmp_path / "exp.toml"
    p.write_text(GOOD_TOML)
    cfg = config.load_toml(p)
    assert cfg.seed == 7
    assert cfg.scenario.preset == "custom" and cfg.scenario.move_time == 0.3
    assert len(cfg.scenario.waypoints()) == 3
    assert cfg.plant.options == {"payload_mass": 0.05, "velocity_filter_hz": 200.0}
    assert cfg.plant.robot_error == {"actuator_inertia": 0.1}
    assert [c.kind for c in cfg.controllers] == ["pd", "exfast"]
    assert cfg.controllers[0].settings == {"kp": 3000}
    assert cfg.controllers[1].display_label == "Ex-Fast N_p=2" and cfg.controllers[1].model == {"payload_mass": 0.05}
    for c in cfg.controllers:
        c.build()
    cfg.plant.build()
    assert cfg.scenario.build().duration == pytest.approx(2 * 0.5)
    assert cfg.sweep["samples"] == 3


def test_toml_config_drives_the_compare_command(tmp_path, capsys):
    p = tmp_path / "exp.toml"
    p.write_text(GOOD_TOML)
    out = tmp_path / "cmp"
    assert cli.main(["compare", "--config", str(p), "--duration", "0.3", "--out", str(out), "--no-progress", "--no-figures"]) == 0
    doc = json.loads((out / "compare.json").read_text())
    assert [r["label"] for r in doc["rows"]] == ["Standard PD", "Ex-Fast N_p=2"]
    assert doc["seed"] == 7 and doc["plant"]["options"]["payload_mass"] == 0.05
    assert "Ex-Fast N_p=2" in capsys.readouterr().out


@pytest.mark.parametrize(
    "text, message",
    [
        ("seed = 'x'", "seed"),
        ("bogus = 1", "unknown name 'bogus'"),
        ("[controller]\nkind = 'fuzzy'", "unknown kind"),
        ("[controller]\nkind = 'exfast'\nhorizonn = 3", "unknown name 'horizonn'"),
        ("[plant]\npayload = 0.1", "unknown name 'payload'"),
        ("[plant.robot]\nmass = 1", "unknown name 'mass'"),
        ("[scenario]\npreset = 'moon'", "unknown preset"),
        ("[scenario]\nwaypoints_mm_deg = [[0, 0, -580]]", "waypoints"),
        ("[scenario]\nmove_time = -1", "move_time"),
        ("[scenario]\nspeed = 2", "unknown name 'speed'"),
        ("[controller]\nkind='pd'\n[[controllers]]\nkind='pd'", "not both"),
        ("this is = not toml [", "not valid TOML"),
    ],
)
def test_toml_config_bad(tmp_path, text, message):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ValueError, match=re.escape(message)):
        config.load_toml(p)


def test_toml_config_missing_file(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        config.load_toml(tmp_path / "missing.toml")


def test_reproduce_writes_the_fair_table_in_quick_mode(reproduced):
    manifest = json.loads((reproduced / "manifest.json").read_text())
    assert manifest["fair"]["quick"] is True
    for name in manifest["fair"]["files"]:
        assert (reproduced / name).stat().st_size > 0
    fair_table = json.loads((reproduced / "fair_table.json").read_text())
    assert set(fair_table["verdict"]) == {"exfast_tuned", "exfast_ff_tuned"}
    assert "## Verdict" in (reproduced / "fair_table.md").read_text()
    assert set(fair_table["monte_carlo"]["summary"]["controllers"]) >= {"pd_tuned", "pd_ff_tuned", "exfast_tuned"}


def _css_rules(page: str) -> dict:
    """{selector: {property: value}} of the page's <style> block (one level, no @media)."""
    css = re.search(r"<style>(.*?)</style>", page, re.S).group(1)
    rules: dict = {}
    for selectors, body in re.findall(r"([^{}]+)\{([^{}]*)\}", css):
        decls = dict((k.strip(), v.strip()) for k, _, v in (d.partition(":") for d in body.split(";") if ":" in d))
        for sel in selectors.split(","):
            rules.setdefault(sel.strip(), {}).update(decls)
    return rules


def _px(value: str) -> float:
    m = re.fullmatch(r"([\d.]+)(px|em)?", value.strip())
    return 0.0 if m is None else float(m.group(1)) * (16.0 if m.group(2) == "em" else 1.0)


def test_report_fits_a_1300_px_window(reproduced):
    import base64
    import struct

    from veloce_rt import report

    page = (reproduced / "report.html").read_text()
    # The figures are wider than the window at their natural size (Fig. 4 at 150 dpi)...
    widths = [struct.unpack(">I", base64.b64decode(s[:64])[16:20])[0] for s in re.findall(r'src="data:image/png;base64,([^"]+)"', page)]
    assert max(widths) > report.PAGE_MAX_PX
    # ...so every image shrinks to the page, and nothing forces the page wider than the window.
    rules = _css_rules(page)
    assert rules["img"]["max-width"] == "100%" and rules["img"]["height"] == "auto"
    assert rules["figure img"]["max-width"] == "100%"
    body = rules["body"]
    padding = 2 * max((_px(p) for p in body["padding"].split()), default=0.0)
    assert _px(body["max-width"]) + padding <= report.PAGE_MAX_PX
    for sel, decls in rules.items():
        for prop in ("width", "min-width"):
            if prop in decls:
                assert _px(decls[prop]) <= report.PAGE_MAX_PX and not decls[prop].endswith("vw"), (sel, prop, decls[prop])
    assert rules["table"]["display"] == "block" and rules["table"]["overflow-x"] == "auto"  # wide tables scroll inside
    assert rules["pre"]["overflow-x"] == "auto"
    assert not re.search(r"<img[^>]*\swidth=", page) and not re.search(r'style="[^"]*width', page)
