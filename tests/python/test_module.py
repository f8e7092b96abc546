"""The psos Python module (docs/python.md) against the psos command line over the same C++ core:
the same metrics, diagnostics, resolved config and time series, the same error messages, and
simulations in threads giving the results of one thread. Needs build/python on PYTHONPATH and
the psos executable ($PSOS_EXE); CTest's PythonModule sets both."""

import csv
import json
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import psos

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
STANDARD = os.path.join(ROOT, "configs", "standard_case.json")
EXE = os.environ.get("PSOS_EXE", os.path.join(ROOT, "build", "psos"))
NO_ISOMME = {"/output/isomme": False}


def command_line_run(out, *sets):
    args = [EXE, "simulate", STANDARD, "-o", str(out)]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)
    with open(out / "summary.json", encoding="utf-8") as fh:
        return json.load(fh)


def command_line_error(*args):
    """The message `psos ...` prints for bad input (exit code 2), without its prefix."""
    p = subprocess.run([EXE, *args], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    return p.stderr.strip().removeprefix("psos: error: ")


@pytest.fixture(scope="module")
def standard_cli(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "standard"
    return out, command_line_run(out, "/output/isomme=false")


@pytest.fixture(scope="module")
def standard():
    return psos.simulate(STANDARD, set=NO_ISOMME)


def test_standard_case_metrics_equal_the_command_lines_summary(standard_cli, standard):
    # One core, one input: every metric to the last bit (summary.json keeps 17 digits).
    summary = standard_cli[1]
    assert standard.metrics == summary["metrics"]
    assert set(standard.diagnostics) == set(summary["diagnostics"])
    for key in ("steps", "rhs_evaluations", "belt_residual_max_N", "settle_steps"):
        assert standard.diagnostics[key] == summary["diagnostics"][key], key


def test_resolved_config_equals_summary_config(standard_cli, standard):
    summary = standard_cli[1]
    assert standard.config == summary["config"]
    assert psos.load_config(STANDARD, set=NO_ISOMME) == summary["config"]


def test_load_config_applies_overrides_and_fills_defaults():
    config = psos.load_config(STANDARD, set={"/pulse/delta_v_mps": 16.0})
    assert config["pulse"]["delta_v_mps"] == 16.0
    with open(STANDARD, encoding="utf-8") as fh:
        raw = json.load(fh)
    assert "solver" not in raw or "max_steps" not in raw["solver"]
    assert config["solver"]["max_steps"] > 0  # a default the file leaves out


def test_timeseries_columns_and_lengths_are_those_of_timeseries_csv(standard_cli, standard):
    out = standard_cli[0]
    with open(out / "timeseries.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    ts = standard.timeseries
    assert list(ts) == header
    config = standard.config
    # Outputs every interval_s from 0 to end_time_s inclusive.
    n = round(config["solver"]["end_time_s"] / config["output"]["interval_s"]) + 1
    assert body.shape == (n, len(header))
    for i, name in enumerate(header):
        assert isinstance(ts[name], np.ndarray) and ts[name].shape == (n,), name
        # timeseries.csv keeps 10 significant digits.
        np.testing.assert_allclose(ts[name], body[:, i], rtol=1e-9, atol=1e-300, err_msg=name)
    np.testing.assert_allclose(np.diff(ts["t_s"]), config["output"]["interval_s"], rtol=1e-9)


def test_write_makes_the_command_lines_result_folder(standard_cli, standard, tmp_path):
    out = tmp_path / "run"
    standard.write(out)
    assert sorted(os.listdir(standard_cli[0])) == sorted(os.listdir(out))
    with open(out / "summary.json", encoding="utf-8") as fh:
        assert json.load(fh)["metrics"] == standard_cli[1]["metrics"]
    with open(out / "timeseries.csv", encoding="utf-8") as a, \
            open(standard_cli[0] / "timeseries.csv", encoding="utf-8") as b:
        assert a.read() == b.read()


def test_a_dict_config_simulates_as_its_file(standard):
    config = psos.load_config(STANDARD, set=NO_ISOMME)
    assert psos.simulate(config).metrics == standard.metrics
    faster = psos.simulate(config, set={"/pulse/delta_v_mps": 16.0})
    # A harder pulse loads the shoulder belt more.
    assert faster.metrics["shoulder_belt_force_peak_kN"] > \
        standard.metrics["shoulder_belt_force_peak_kN"]


def test_numpy_values_in_set_are_json_numbers():
    a = psos.simulate(STANDARD, set={"/pulse/delta_v_mps": np.int64(16), **NO_ISOMME})
    b = psos.simulate(STANDARD, set={"/pulse/delta_v_mps": 16.0, **NO_ISOMME})
    assert a.metrics == b.metrics
    assert a.config["pulse"]["delta_v_mps"] == 16


def test_a_misspelt_set_pointer_raises_input_error_naming_it():
    with pytest.raises(psos.InputError) as err:
        psos.simulate(STANDARD, set={"/pulse/delta_vv": 16.0})
    assert err.value.pointer == "/pulse/delta_vv"
    assert err.value.file == STANDARD
    assert str(err.value) == command_line_error("simulate", STANDARD, "-o", "/nonexistent/x",
                                                "--set", "/pulse/delta_vv=16.0")


def test_a_set_pointer_without_parent_raises_input_error_naming_it():
    with pytest.raises(psos.InputError) as err:
        psos.load_config(STANDARD, set={"/nope/x": 1})
    assert err.value.pointer == "/nope/x"
    assert "no such key" in str(err.value)


def test_a_bad_value_in_a_dict_names_its_pointer():
    config = psos.load_config(STANDARD)
    config["pulse"]["delta_v_mps"] = "fast"
    with pytest.raises(psos.InputError) as err:
        psos.check(config)
    assert err.value.pointer == "/pulse/delta_v_mps"
    assert err.value.file == "<dict>"
    assert "expected" in str(err.value)
    assert isinstance(err.value, ValueError)


def test_a_missing_file_raises_input_error_naming_it(tmp_path):
    missing = str(tmp_path / "missing.json")
    with pytest.raises(psos.InputError) as err:
        psos.simulate(missing)
    assert err.value.file == missing and err.value.pointer is None
    assert str(err.value) == command_line_error("check", missing)


def test_check_tells_configs_from_specs():
    assert psos.check(STANDARD) == "config"
    assert psos.check(os.path.join(ROOT, "configs", "optimize_small.json")) == "spec"


def test_simulation_error_carries_the_time():
    # 10 steps do not reach the end: the integrator stops and says when.
    with pytest.raises(psos.SimulationError) as err:
        psos.simulate(STANDARD, set={"/solver/max_steps": 10, **NO_ISOMME})
    assert err.value.time_s is not None and 0 <= err.value.time_s < 0.2
    assert f"t = {err.value.time_s:.6f} s" in str(err.value)
    assert isinstance(err.value.components, dict)


def test_a_failed_integration_names_the_worst_state_components():
    # The 95th with its D-ring at mid travel folding the shoulder belt over B2 in a rebound
    # (docs/model.md, Limits): CVODE fails at 0.18 s in the corrector and names the components
    # with the largest weighted local errors of the last accepted step.
    fold = {"/belt/upper_anchor": {"height_adjust_m": 0.0},
            "/solver/rtol": 2.32e-06, "/occupant/family": "hybrid3_95m",
            "/pulse/delta_v_mps": 9.943, "/pulse/duration_s": 0.0717, "/belt/friction/0": 0.188,
            "/belt/friction/1": 0.091, "/belt/friction/2": 0.189, "/belt/friction/3": 0.186,
            "/belt/slack_m": 0.0017, "/occupant/joints/neck/stiffness_Nm_per_rad": 149.1,
            "/occupant/joints/upper_spine/stop_min_deg": -10.9, **NO_ISOMME}
    with pytest.raises(psos.SimulationError) as err:
        psos.simulate(STANDARD, set=fold)
    message = str(err.value)
    assert 0.18 < err.value.time_s < 0.19, message
    assert len(err.value.components) == 3, message
    listed = message[message.index("largest weighted local errors: "):]
    for name, value in err.value.components.items():
        assert value > 0 and f"{name} ({value:g})" in listed, name


def test_a_failure_before_any_step_has_no_error_estimate_to_name():
    # A neck damping of 1e200 N m s/rad makes the first right-hand side non-finite: CVODE stops
    # at t = 0, before any step has an error estimate, and says so.
    with pytest.raises(psos.SimulationError) as err:
        psos.simulate(STANDARD, set={"/occupant/joints/neck/damping_Nms_per_rad": 1e200})
    assert err.value.time_s == 0.0
    assert err.value.components == {}
    assert "largest weighted local errors: none estimated" in str(err.value)


def test_metrics_lists_the_registry_of_psos_metrics_json():
    p = subprocess.run([EXE, "metrics", "--json"], check=True, capture_output=True, text=True)
    assert psos.metrics() == json.loads(p.stdout)
    assert {"name", "unit", "description", "cfc"} <= set(psos.metrics()[0])


def test_threads_give_the_results_of_one_thread():
    speeds = [10.0, 12.0, 14.0, 16.0]

    def run(v):
        return psos.simulate(STANDARD, set={"/pulse/delta_v_mps": v, **NO_ISOMME}).metrics

    serial = [run(v) for v in speeds]
    with ThreadPoolExecutor(max_workers=2) as pool:
        threaded = list(pool.map(run, speeds))
    assert threaded == serial
    assert len({m["shoulder_belt_force_peak_kN"] for m in serial}) == len(speeds)


def test_data_dir_is_the_shipped_configs_folder():
    assert os.path.samefile(psos.data_dir(), os.path.join(ROOT, "configs"))


def test_family_set_equals_the_command_lines_family_run(tmp_path, standard):
    family = {"/occupant/family": "hybrid3_95m"}
    big = psos.simulate(STANDARD, set={**family, **NO_ISOMME})
    cli = command_line_run(tmp_path / "95m", "/output/isomme=false",
                           '/occupant/family="hybrid3_95m"')
    assert big.metrics == cli["metrics"] and big.config == cli["config"]
    occupant = big.config["occupant"]
    assert occupant["composed_from"] == "hybrid3_95m"
    with open(os.path.join(psos.data_dir(), "occupants", "hybrid3_95m.json"),
              encoding="utf-8") as fh:
        assert occupant["anthropometry"] == json.load(fh)["anthropometry"]
    # The 95th-percentile male (101 kg) loads the shoulder belt more than the 50th (78 kg).
    assert big.metrics["shoulder_belt_force_peak_kN"] > \
        standard.metrics["shoulder_belt_force_peak_kN"]


def raw_standard():
    with open(STANDARD, encoding="utf-8") as fh:
        return json.load(fh)


def test_family_in_a_dict_config_equals_the_set_on_the_file():
    config = raw_standard()
    config["occupant"]["family"] = "hybrid3_05f"
    config.setdefault("output", {})["isomme"] = False
    small = psos.simulate(config)
    assert small.config["occupant"]["composed_from"] == "hybrid3_05f"
    assert small.metrics == \
        psos.simulate(STANDARD, set={"/occupant/family": "hybrid3_05f", **NO_ISOMME}).metrics


def test_set_reaches_the_family_data_of_a_dict_config():
    # As with a file, the data set is composed before the overrides, so set names its keys.
    heavier = {"/occupant/segments/pelvis/mass_kg": 14.0, **NO_ISOMME}
    from_dict = psos.simulate(raw_standard(), set=heavier)
    assert from_dict.config["occupant"]["segments"]["pelvis"]["mass_kg"] == 14.0
    assert from_dict.metrics == psos.simulate(STANDARD, set=heavier).metrics


def segment_mass_kg(result, tmp_path, name):
    result.write(tmp_path / name)
    with open(tmp_path / name / "geometry.json", encoding="utf-8") as fh:
        return sum(s["mass_kg"] for s in json.load(fh)["segments"])


def test_scale_in_set_and_dict_is_the_command_lines_mass_ratio(tmp_path, standard_cli, standard):
    scaled = psos.simulate(STANDARD, set={"/occupant/scale": 1.2, **NO_ISOMME})
    cli = command_line_run(tmp_path / "scaled", "/output/isomme=false", "/occupant/scale=1.2")
    assert scaled.metrics == cli["metrics"]
    config = psos.load_config(STANDARD, set=NO_ISOMME)
    config["occupant"]["scale"] = 1.2
    assert psos.simulate(config).metrics == scaled.metrics
    # /occupant/scale is a mass ratio (docs/config.md, section 4).
    ratio = segment_mass_kg(scaled, tmp_path, "s") / segment_mass_kg(standard, tmp_path, "u")
    assert ratio == pytest.approx(1.2, rel=1e-12)


def test_an_unknown_family_raises_input_error_naming_the_pointer():
    with pytest.raises(psos.InputError) as err:
        psos.simulate(STANDARD, set={"/occupant/family": "hybrid3_99m"})
    assert err.value.pointer == "/occupant/family" and err.value.file == STANDARD
    assert "hybrid3_05f, hybrid3_50m, hybrid3_95m" in str(err.value)
    assert str(err.value) == command_line_error("simulate", STANDARD, "-o", "/nonexistent/x",
                                                "--set", '/occupant/family="hybrid3_99m"')
