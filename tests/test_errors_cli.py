"""`python -m solver errors` and `montecarlo` on the Table 1 preset: outputs, overrides, bad input (exit 2)."""
import json

import pytest

from solver.cli import main


def run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_errors_command_writes_the_contract(tmp_path, capsys):
    out = tmp_path / "e.json"
    code, text, _ = run(["errors", "cnh-28-43", "--seed", "7", "--json", str(out)], capsys)
    assert code == 0 and "hunting cycle 1204" in text
    d = json.loads(out.read_text())
    assert d["seed"] == 7 and d["hunting_cycles"] == 1204 and len(d["harmonics"]) == 4
    assert all(len(h) == 2 for h in d["harmonics"])
    assert len(d["composite"]) == 1204 * 10
    assert 5e-6 < d["rms"] < 40e-6
    assert len(d["profiles"]["pinion"]["deviation_m"]) == 28 and len(d["profiles"]["gear"]["deviation_m"]) == 43
    assert d["tolerance_m"] == [[8e-6, 20e-6], [8e-6, 20e-6]]
    chart = d["kchart"]["pinion"]  # Fig. 3 / Fig. 4 data: the band and tooth 0's expanded profile
    assert len(chart["roll_deg"]) == 200 and chart["phi_n"][-1] - chart["phi_n"][0] == pytest.approx(360.0)
    assert all(lo <= up for lo, up in zip(chart["lower_m"], chart["upper_m"]))
    # the same seed again: identical file content
    out2 = tmp_path / "e2.json"
    run(["errors", "cnh-28-43", "--seed", "7", "--json", str(out2)], capsys)
    assert out2.read_text() == out.read_text()


def test_grade_overrides_the_involute_tolerance(tmp_path, capsys):
    out = tmp_path / "g.json"
    code, _, _ = run(["errors", "cnh-28-43", "--grade", "6", "--edition", "1995", "--json", str(out)], capsys)
    d = json.loads(out.read_text())
    # grade 6: pinion d = 84 mm -> 11.1 -> 11 µm; gear d = 129 mm -> 12.6 -> 13 µm (1995 rounding, 1 µm above 10)
    assert code == 0 and d["tolerance_m"][0] == pytest.approx([11e-6, 20e-6])
    assert d["tolerance_m"][1] == pytest.approx([13e-6, 20e-6])


def test_preset_without_tolerance_needs_one_on_the_command_line(tmp_path, capsys):
    from solver.case_io import load_case

    preset = tmp_path / "no-tolerance.toml"  # Table 1 without its tolerances (relief kept)
    preset.write_text(load_case("cnh-28-43").replace(tolerance=None).to_toml())
    code, _, err = run(["errors", str(preset)], capsys)
    assert code == 2 and err.startswith("error: --grade")
    code, _, err = run(["errors", str(preset), "--grade", "5"], capsys)
    assert code == 2 and err.startswith("error: --relief-tolerance-um")  # the flanks have relief
    out = tmp_path / "k.json"
    code, _, _ = run(["errors", str(preset), "--grade", "5", "--relief-tolerance-um", "20", "--json", str(out)],
                     capsys)
    d = json.loads(out.read_text())
    assert code == 0 and sum(d["tolerance_m"], []) == pytest.approx([8e-6, 20e-6, 9e-6, 20e-6])


def test_count_reports_statistics(tmp_path, capsys):
    out = tmp_path / "s.json"
    code, text, _ = run(["errors", "cnh-28-43", "--count", "5", "--json", str(out)], capsys)
    st = json.loads(out.read_text())["statistics"]
    assert code == 0 and st["count"] == 5 and len(st["E"]["mean"]) == 4 and "over 5 seeds" in text


@pytest.mark.parametrize("argv, field", [
    (["errors", "cnh-28-43", "--involute-tolerance-um", "0"], "tolerance.involute_tolerance_m"),
    (["errors", "cnh-28-43", "--relief-tolerance-um", "-3"], "tolerance.relief_tolerance_m"),
    (["errors", "cnh-28-43", "--grade", "13"], "grade"),
    (["errors", "cnh-28-43", "--grade", "0", "--edition", "2013"], "grade"),
    (["errors", "cnh-28-43", "--grade", "5", "--edition", "2001"], "edition"),
    (["errors", "cnh-28-43", "--seed", "-1"], "--seed"),
    (["errors", "cnh-28-43", "--points", "1"], "profile.points"),
    (["montecarlo", "cnh-28-43", "--realizations", "0"], "--realizations"),
    (["montecarlo", "cnh-28-43", "--points", "0"], "--points"),
])
def test_bad_input_exits_2_naming_the_field(argv, field, capsys):
    code, _, err = run(argv, capsys)
    assert code == 2
    assert err.startswith(f"error: {field}"), err


def test_montecarlo_command(tmp_path, capsys):
    out = tmp_path / "mc.json"
    code, text, _ = run(["montecarlo", "cnh-28-43", "--realizations", "2", "--points", "6", "--from", "0.8",
                         "--to", "1.2", "--workers", "1", "--no-progress", "--json", str(out)], capsys)
    assert code == 0 and "mean" in text
    d = json.loads(out.read_text())
    assert d["realizations"] == 2 and d["seeds"] == [1, 2]  # the preset's seed is 1
    assert len(d["maxima"]) == 2 and d["max_of_maxima"] == max(d["maxima"])
    assert set(d["per_speed"]["envelope"]) == {"mean", "p5", "p50", "p95", "p_contact_loss", "p_backside_impact"}
    assert len(d["per_speed"]["forward"]["mean"]) == 6
    ref = d["reference_without_errors"]
    assert len(ref["forward"]) == 6 and ref["maximum"] == max(ref["forward"] + ref["backward"])


def test_montecarlo_on_a_dask_scheduler_matches_local(tmp_path, capsys):
    from distributed import LocalCluster

    args = ["montecarlo", "cnh-28-43", "--realizations", "2", "--points", "4", "--from", "0.9", "--to", "1.1",
            "--no-progress"]
    local, remote = tmp_path / "local.json", tmp_path / "dask.json"
    assert run(args + ["--workers", "1", "--json", str(local)], capsys)[0] == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster:
        assert run(args + ["--scheduler", cluster.scheduler_address, "--json", str(remote)], capsys)[0] == 0
    a, b = json.loads(local.read_text()), json.loads(remote.read_text())
    assert a["max_x"] == b["max_x"] and a["per_speed"] == b["per_speed"]
