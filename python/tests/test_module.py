"""The Python module against the command line: the same numbers to the bit (docs/python.md).

Run by ctest (test `python_module`) from the worktree root, with PYTHONPATH naming the build's
module folder and LINCOV_MC_EXE the command-line program. JSON doubles are written by
nlohmann::json in the shortest form that reads back to the same double, so a number parsed
from the CLI's file equals the module's double exactly when the two computed the same bits.
"""

import json
import os
import shutil
import subprocess
import threading

import h5py
import numpy as np
import pytest

import lincov_mc

EXE = os.environ.get("LINCOV_MC_EXE", "build/app/lincov-mc")
TRANSLATIONAL = "scenarios/translational.toml"
EXAMPLE_A = "scenarios/example_a.toml"
MC_SAMPLES = 24  # a short run: bit-equality needs no statistics
MC_SEED = 7
RUN_KEYS = ("timing_s", "provenance", "threads")  # how a run was made, not what it computed


def cli(*args, expect=0):
    p = subprocess.run([EXE, *args], capture_output=True, text=True)
    assert p.returncode == expect, p.stderr
    return p


def read_json(path):
    with open(path) as f:
        return json.load(f)


def without(doc, keys=RUN_KEYS):
    """The document without how it was made (recursively)."""
    if isinstance(doc, dict):
        return {k: without(v, keys) for k, v in doc.items() if k not in keys}
    if isinstance(doc, list):
        return [without(v, keys) for v in doc]
    return doc


def same_bits(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.fixture(scope="module")
def tmp(tmp_path_factory):
    return tmp_path_factory.mktemp("lincov_mc")


@pytest.fixture(scope="module")
def translational():
    return lincov_mc.load(TRANSLATIONAL)


# --- scenarios and bad input ------------------------------------------------------------------


def test_load_describes_what_validate_prints(translational):
    assert translational.name == "translational"
    assert translational.system == "translational_3dof"
    assert [k for k, _ in translational.key_times][:2] == ["start", "transfer-"]
    assert lincov_mc.validate(TRANSLATIONAL) == cli("validate", TRANSLATIONAL).stdout


def test_bad_file_raises_input_error_with_file_line_and_key(tmp):
    bad = tmp / "bad.toml"
    text = open(TRANSLATIONAL).read()
    assert "range_noise_sigma3_m = 1.0" in text
    bad.write_text(text.replace("range_noise_sigma3_m = 1.0", "range_noise_sigma3_m = -1.0"))
    with pytest.raises(lincov_mc.InputError) as e:
        lincov_mc.load(str(bad))
    line = 1 + text[: text.index("range_noise_sigma3_m = 1.0")].count("\n")
    assert e.value.file == str(bad)
    assert e.value.line == line
    assert e.value.key == "sensors.range_camera.range_noise_sigma3_m"
    assert isinstance(e.value, ValueError)
    # The same one-line message as the command line's (exit 2).
    assert str(e.value) == cli("validate", str(bad), expect=2).stderr.strip()


def test_override_is_validated_by_the_same_reader():
    key = "sensors.range_camera.range_noise_sigma3_m"
    s = lincov_mc.load(TRANSLATIONAL, overrides={key: 2.0})
    assert s.overrides == {key: 2.0}
    assert "2" in s.describe()
    with pytest.raises(lincov_mc.InputError) as e:
        lincov_mc.load(TRANSLATIONAL, overrides={key: -2.0})
    assert e.value.key == key and e.value.line > 0
    with pytest.raises(lincov_mc.InputError) as e:
        lincov_mc.load(TRANSLATIONAL, overrides={"sensors.range_camera.no_such_key": 1.0})
    assert e.value.key == "sensors.range_camera.no_such_key"
    with pytest.raises(lincov_mc.InputError):
        lincov_mc.load(TRANSLATIONAL, overrides={key: "2"})


def test_overridden_lincov_equals_the_edited_file(tmp):
    key, old, new = "range_noise_sigma3_m", "range_noise_sigma3_m = 1.0", "range_noise_sigma3_m = 2.0"
    edited = tmp / "edited.toml"
    edited.write_text(open(TRANSLATIONAL).read().replace(old, new))
    a = lincov_mc.lincov(lincov_mc.load(TRANSLATIONAL, overrides={"sensors.range_camera." + key: 2.0}))
    b = lincov_mc.lincov(lincov_mc.load(str(edited)))
    assert same_bits(a.covariance("P_true", "arrival-"), b.covariance("P_true", "arrival-"))
    base = lincov_mc.lincov(lincov_mc.load(TRANSLATIONAL))
    assert not same_bits(a.covariance("P_true", "arrival-"), base.covariance("P_true", "arrival-"))


def test_bad_arguments_name_the_argument(translational):
    with pytest.raises(lincov_mc.InputError) as e:
        lincov_mc.lincov(translational, filter="kalman")
    assert e.value.key == "filter"
    with pytest.raises(lincov_mc.InputError):
        lincov_mc.lincov(translational, error_scale=-1.0)
    with pytest.raises(lincov_mc.InputError):
        lincov_mc.montecarlo(translational, 0)
    with pytest.raises(lincov_mc.InputError):
        lincov_mc.plan(translational)  # no [planning]
    with pytest.raises(lincov_mc.InputError) as e:
        lincov_mc.montecarlo(translational, 8, max_failures=-2)
    assert e.value.key == "max_failures"
    with pytest.raises(lincov_mc.InputError) as e:
        lincov_mc.montecarlo(translational, 8, store="all")
    assert e.value.key == "store"
    with pytest.raises(KeyError):
        lincov_mc.lincov(translational).covariance("D_true", "no-such-time")


# --- LinCov -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def lincov_pair(tmp, translational):
    out = tmp / "lc"
    cli("lincov", TRANSLATIONAL, "--out", str(out))
    return lincov_mc.lincov(translational), read_json(out / "lincov.json")


def test_lincov_document_equals_the_cli_file(lincov_pair):
    module, file = lincov_pair
    assert without(module.json()) == without(file)


def test_lincov_arrays_equal_the_cli_numbers_to_the_bit(lincov_pair):
    module, file = lincov_pair
    assert module.key_times == [k["name"] for k in file["key_times"]]
    assert same_bits(module.key_time_t_s, [k["t_s"] for k in file["key_times"]])
    for k in file["key_times"]:
        for m in ("D_true", "D_nav", "P_true", "P_hat"):
            assert same_bits(module.covariance(m, k["name"]), k[m]["cov"])
            assert same_bits(module.sigma(m, k["name"]), k[m]["sigma"])
            for block, b in k[m]["blocks"].items():
                assert same_bits(module.covariance(m, k["name"], block), b["cov"])
                assert same_bits(module.sigma(m, k["name"], block), b["sigma"])
            r = k["report_" + m]
            assert same_bits(module.covariance("report_" + m, k["name"]), r["cov"])
            for block, b in r["blocks"].items():
                assert same_bits(module.sigma("report_" + m, k["name"], block), b["sigma"])
    for i, m in enumerate(file["maneuvers"]):
        assert same_bits(module.dv(i, "applied", "covariance"), m["applied"]["cov"])
        assert same_bits(module.dv(i, "commanded", "reference"), m["commanded"]["reference"])
        assert same_bits(module.dv(i, "applied", "sigma"), m["applied"]["sigma"])
    g = file["grid"]
    assert same_bits(module.grid_t_s, g["t_s"])
    assert same_bits(module.grid_sigma("report_D_true"), g["sigma"]["report_D_true"])
    assert module.components("report") == g["components"]


# --- Monte Carlo ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def mc_cli(tmp):
    out = tmp / "mc_cli"
    cli("montecarlo", TRANSLATIONAL, "--samples", str(MC_SAMPLES), "--seed", str(MC_SEED),
        "--threads", "2", "--quiet", "--out", str(out))
    return out


def test_montecarlo_equals_the_cli_file_for_any_threads(mc_cli, translational):
    file = read_json(mc_cli / "montecarlo.json")
    run = lincov_mc.montecarlo(translational, MC_SAMPLES, seed=MC_SEED, threads=1)
    assert run.complete and run.completed_samples == MC_SAMPLES
    assert without(run.json()) == without(file)
    for k in file["key_times"]:
        assert same_bits(run.covariance("D_true", k["name"]), k["D_true"]["cov"])
        assert same_bits(run.mean("dx", k["name"]), k["D_true"]["mean"])
        for block, b in k["report_P_true"]["blocks"].items():
            assert same_bits(run.sigma("report_P_true", k["name"], block), b["sigma"])


def test_montecarlo_folder_and_store_equal_the_cli_s(mc_cli, tmp, translational):
    out = tmp / "mc_py"
    calls = []
    run = lincov_mc.montecarlo(translational, MC_SAMPLES, seed=MC_SEED, threads=2, out=str(out),
                               progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (MC_SAMPLES, MC_SAMPLES)
    assert os.path.exists(out / "manifest.json") and not os.path.exists(out / ".partial")
    assert without(read_json(out / "montecarlo.json")) == without(read_json(mc_cli / "montecarlo.json"))
    with run.store() as a, h5py.File(mc_cli / "store.h5", "r") as b:
        names = []
        a.visit(lambda n: names.append(n) if isinstance(a[n], h5py.Dataset) else None)
        assert "key/report_dx" in names
        for n in names:
            assert np.array_equal(a[n][()], b[n][()]), n
        assert lincov_mc.store_description(a)["key_names"][0] == "start"
    # The command line takes the module's folder as its own run.
    p = subprocess.run([EXE, "compare", TRANSLATIONAL, "--montecarlo", str(out), "--out",
                        str(tmp / "cmp_py_mc")], capture_output=True, text=True)
    assert p.returncode in (0, 1), p.stderr


def test_overridden_run_is_not_taken_for_the_file_s(tmp):
    key = "sensors.range_camera.range_noise_sigma3_m"
    out = tmp / "mc_override"
    lincov_mc.montecarlo(lincov_mc.load(TRANSLATIONAL, overrides={key: 2.0}), 8, seed=1, out=str(out))
    assert read_json(out / "manifest.json")["provenance"]["settings"]["overrides"] == {key: 2.0}
    p = subprocess.run([EXE, "compare", TRANSLATIONAL, "--montecarlo", str(out), "--out",
                        str(tmp / "cmp_override")], capture_output=True, text=True)
    assert p.returncode == 2 and "overrides" in p.stderr


def test_a_raising_progress_callback_stops_the_run(translational):
    calls = []

    def progress(done, total):
        calls.append(done)
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        lincov_mc.montecarlo(translational, 200, seed=1, threads=1, progress=progress)
    assert len(calls) == 1  # stopped after the first block


def test_runs_in_python_threads(translational):
    # The GIL is released during a run: two runs in two threads complete, with equal results.
    out = [None, None]

    def work(i):
        out[i] = lincov_mc.montecarlo(translational, 8, seed=3, threads=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert same_bits(out[0].covariance("D_true", "arrival-"), out[1].covariance("D_true", "arrival-"))


# --- compare and plan -------------------------------------------------------------------------


def test_compare_equals_the_cli_comparison(tmp, translational):
    out = tmp / "cmp"
    p = subprocess.run([EXE, "compare", TRANSLATIONAL, "--samples", str(MC_SAMPLES), "--seed",
                        str(MC_SEED), "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert p.returncode in (0, 1), p.stderr
    file = read_json(out / "comparison.json")
    c = lincov_mc.compare(translational, MC_SAMPLES, seed=MC_SEED)
    assert c.verdict == file["verdict"]
    assert without(c.json()) == without(file)
    assert len(c.rows) == len(file["rows"])
    for row, f in zip(c.rows, file["rows"]):
        assert (row["key_time"], row["matrix"], row["block"]) == (f["key_time"], f["matrix"], f["block"])
        assert same_bits([row["lincov_sigma"], row["mc_sigma"], row["ratio"]],
                         [f["lincov_sigma"], f["mc_sigma"], f["ratio"]])
    assert without(c.lincov.json()) == without(read_json(out / "lincov.json"))


def test_compare_rows_carry_the_validity_annotations(tmp, translational):
    out = tmp / "cmp_validity"
    p = subprocess.run([EXE, "compare", TRANSLATIONAL, "--samples", str(MC_SAMPLES), "--seed",
                        str(MC_SEED), "--validity", "--quiet", "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode in (0, 1), p.stderr
    file = read_json(out / "comparison.json")
    c = lincov_mc.compare(translational, MC_SAMPLES, seed=MC_SEED, validity=True)
    keys = ("validity_index", "validity_event", "predicted_ratio", "predicted_outside")
    assert any("predicted_ratio" in f for f in file["rows"])
    for row, f in zip(c.rows, file["rows"]):
        assert {k: row.get(k) for k in keys} == {k: f.get(k) for k in keys}


def test_plan_equals_the_cli_plan(tmp):
    out = tmp / "plan"
    cli("plan", EXAMPLE_A, "--out", str(out))
    file = read_json(out / "plan.json")
    p = lincov_mc.plan(lincov_mc.load(EXAMPLE_A))
    keys = RUN_KEYS + ("lincov_time_s",)
    assert without(p.json(), keys) == without(file, keys)
    assert p.options == [o["name"] for o in file["options"]]
    assert p.selected == file["selected"]
    for o in file["options"]:
        cov = p.lincov(o["name"]).covariance("report_D_true", file["arrival_key_time"], "rel.r")
        assert same_bits(cov, o["arrival_cov_lvlh_m2"])


def test_an_interrupted_folder_run_is_resumed_by_the_cli(mc_cli, tmp, translational):
    # Ctrl-C in a notebook is a KeyboardInterrupt: here raised by the callback after the first
    # block (16 of 24 samples), deterministically. The folder keeps its checkpoint, and the
    # command line's --resume finishes the run with the uninterrupted run's bits.
    out = tmp / "mc_interrupted"

    def interrupt(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        lincov_mc.montecarlo(translational, MC_SAMPLES, seed=MC_SEED, threads=2, out=str(out),
                             progress=interrupt)
    assert os.path.exists(out / ".partial" / "checkpoint.bin")
    assert not os.path.exists(out / "manifest.json")
    cli("montecarlo", TRANSLATIONAL, "--samples", str(MC_SAMPLES), "--seed", str(MC_SEED),
        "--threads", "2", "--quiet", "--resume", str(out))
    assert without(read_json(out / "montecarlo.json")) == without(read_json(mc_cli / "montecarlo.json"))
    with h5py.File(out / "store.h5", "r") as a, h5py.File(mc_cli / "store.h5", "r") as b:
        assert np.array_equal(a["key/dx"][()], b["key/dx"][()])
