"""The docs' generated tables equal what their committed artifacts give (mjland.campaigns.doc_tables)."""

from pathlib import Path

import pytest

from mjland.campaigns.doc_tables import ladder_table, main, markdown_tables, refresh, render, repo_root

ROOT = repo_root()
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_generated_table_matches_its_artifact(doc):
    _, changed = refresh(doc.read_text(), ROOT)
    assert not changed, f"{doc.name}: regenerate with python -m mjland.campaigns.doc_tables {doc.name}"


def test_the_docs_carry_generated_tables():
    assert sum("<!-- table: " in d.read_text() for d in DOCS) >= 3


def _sweep(folder: Path, rows: list[tuple[str, str, str, float]]) -> None:
    folder.mkdir()
    lines = ["scheme,condition,outcome,touchdown_speed_mps,rebounded"]
    lines += [f"{s},{c},{o},{v},False" for s, c, o, v in rows]
    (folder / "results.csv").write_text("\n".join(lines) + "\n")


def test_a_doctored_artifact_makes_its_table_differ(tmp_path):
    art = tmp_path / "losses.md"
    art.write_text("# t\n\nintro\n\n| a | b |\n|---|---|\n| x | 1 |\n\nmore\n\n| c |\n|---|\n| 2 |\n")
    doc = tmp_path / "doc.md"
    table = "| a | b |\n|---|---|\n| x | 1 |\n"
    doc.write_text("text\n<!-- table: copy losses.md -->\n" + table + "<!-- /table -->\nend\n")
    assert refresh(doc.read_text(), tmp_path)[1] == []
    art.write_text(art.read_text().replace("| x | 1 |", "| x | 7 |"))  # the artifact moved on
    new, changed = refresh(doc.read_text(), tmp_path)
    assert changed == ["copy losses.md"] and "| x | 7 |" in new
    assert new.endswith("<!-- /table -->\nend\n")
    assert render("copy losses.md 2", tmp_path) == "| c |\n|---|\n| 2 |\n"


def test_the_ladder_counts_soft_landings_per_cell(tmp_path):
    _sweep(tmp_path / "syn", [("etac", "calm", "touchdown", 0.03), ("etac", "calm", "crash", 1.0),
                              ("pi", "calm", "timeout", "")])  # fmt: skip
    _sweep(tmp_path / "vis", [("etac", "calm", "touchdown", 0.2), ("etac", "ss5", "touchdown", 0.05)])
    t = ladder_table([tmp_path / "syn", tmp_path / "vis"])
    assert t.splitlines()[0] == "| scheme | calm | ss5 |"
    assert "| etac | 1/2, 0/1 | -, 1/1 |" in t and "| pi | 0/1, - | -, - |" in t


def test_markdown_tables_splits_runs_of_rows():
    assert markdown_tables("| a |\n|---|\ntext\n| b |\n") == ["| a |\n|---|\n", "| b |\n"]


def test_out_writes_the_regenerated_copy_and_leaves_the_file(tmp_path, monkeypatch):
    art = tmp_path / "art"
    (art / "docs").mkdir(parents=True)
    (art / "docs" / "losses.md").write_text("| a |\n|---|\n| 7 |\n")
    src = tmp_path / "src"
    (src / "docs").mkdir(parents=True)
    doc = "x\n<!-- table: copy docs/losses.md -->\n| a |\n|---|\n| 1 |\n<!-- /table -->\n"
    (src / "docs" / "d.md").write_text(doc)
    monkeypatch.chdir(src)
    assert main(["--root", str(art), "--out", str(tmp_path / "q"), "docs/d.md"]) == 0
    assert (src / "docs" / "d.md").read_text() == doc
    assert (tmp_path / "q" / "docs" / "d.md").read_text() == doc.replace("| 1 |", "| 7 |")
    assert main(["--check", "--root", str(art), "docs/d.md"]) == 1


BENCH = {"physics_step_us": 50.0, "physics_step_us_min": 45.0, "physics_step_us_max": 55.0,
         "mujoco_only_step_us": 20.0, "rtf_synthetic": 40.0, "rtf_synthetic_min": 38.0,
         "rtf_synthetic_max": 41.0, "rtf_synthetic_runs": 5, "rtf_vision": 4.0, "rtf_synthetic_at_sea": 30.0,
         "rtf_vision_at_sea": 3.0, "env_steps_per_s_synthetic": 8000.0, "env_steps_per_s_vision": 400.0,
         "env_step_batches": 7, "vision_peak_memory_mb": 300.0, "vision_recording_mb": 6.2}  # fmt: skip


def test_the_bench_table_gives_figures_same_run_ratios_and_the_host(tmp_path):
    import json

    (tmp_path / "sim.json").write_text(json.dumps(BENCH))
    ctrl = {"etac_step_ms_median": 0.08, "ttac_step_ms_median": 0.1, "etc_step_ms_median": 0.04,
            "cvxpy_step_ms_median": 60.0, "speedup_vs_cvxpy": 600.0, "speedup_etac_vs_cvxpy": 750.0,
            "cvxpy_steps_timed": 200, "machine": "x86_64, python 3.11.7"}  # fmt: skip
    (tmp_path / "control.json").write_text(json.dumps(ctrl))
    t = render("bench sim.json control.json", tmp_path)
    lines = t.splitlines()
    assert lines[0] == "| figure | measured | ratio, side by side in the same run | target |"
    assert ("| 50.0 us (45.0-55.0); bare `mj_step` 20.0 us | 2.50x bare `mj_step` (batches interleaved "
            "with it) |") in t
    assert "| 40.0x (38.0-41.0) | - | >= 50x |" in t
    assert "| 30.0x | 0.75 of the calm landing's | >= 0.8 of the calm landing's |" in t  # 30 / 40
    assert "| 3.00x | 0.75 of the calm landing's | >= 0.7 of the calm landing's |" in t  # vision at sea 3 / 4
    # With the calm landing flown without a recording too, that is the at-sea landings' reference.
    (tmp_path / "sim.json").write_text(json.dumps({**BENCH, "rtf_vision_no_record": 5.0,
                                                   "rtf_vision_at_sea_landing_only": 2.0}))
    t2 = render("bench sim.json", tmp_path)
    assert ("| 3.00x (the landing's seconds alone: 2.00x, 0.40) | 0.60 of the calm landing's | "
            ">= 0.7 of the calm landing's |") in t2  # 3 / 5, 2 / 5
    assert "settling hover's simulated seconds counted" in t2 and "hover's wall time included" in t
    assert "rtf_vision_at_sea_camera" not in t  # a figure the artifact lacks is no row
    assert "| 8000 synthetic, 400 vision | vision 0.050 of synthetic | - |" in t
    assert "| ETAC 0.0800 ms, TTAC 0.100 ms, ETC 0.0400 ms | ETAC 0.80 of TTAC's |" in t
    assert "| 60.0 ms | TTAC 600x faster, ETAC 750x | >= 20x faster |" in t
    assert lines[-1] == "| host | sim.json: no host recorded; control.json: x86_64, python 3.11.7 | - | - |"
    (tmp_path / "empty.json").write_text("{}")
    with pytest.raises(ValueError, match="no figure"):
        render("bench empty.json", tmp_path)


def test_the_campaigns_table_counts_soft_landings_impacts_and_offsets(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "results.csv").write_text(
        "scheme,condition,outcome,touchdown_speed_mps,rebounded,touchdown_offset_m\n"
        "etac,x,touchdown,0.03,False,1.0\netac,x,touchdown,0.9,False,3.0\netac,x,timeout,,False,\n")
    t = render("campaigns a", tmp_path)
    assert t.splitlines()[2] == "| `a` | 1/3 (6-79%) | 1 | 2.00 / 2.80 | hard 1, timeout 1 |", t


def _artifact(tmp_path: Path, kind: str, doctored: bool) -> str:
    """Write a small artifact of ``kind`` (one figure changed when ``doctored``); its table's spec."""
    import json

    if kind == "copy":
        (tmp_path / "art.md").write_text(f"| a |\n|---|\n| {2 if doctored else 1} |\n")
        return "copy art.md"
    if kind == "ladder":
        (tmp_path / "syn").mkdir(exist_ok=True)
        speed = 0.3 if doctored else 0.03  # the landing turns hard
        (tmp_path / "syn" / "results.csv").write_text(
            f"scheme,condition,outcome,touchdown_speed_mps,rebounded\netac,calm,touchdown,{speed},False\n")
        return "ladder syn"
    if kind == "campaigns":
        (tmp_path / "c").mkdir(exist_ok=True)
        offset = 2.0 if doctored else 0.2  # the touchdown drifts off the pad
        (tmp_path / "c" / "results.csv").write_text(
            "scheme,condition,outcome,touchdown_speed_mps,rebounded,touchdown_offset_m\n"
            f"etac,calm,touchdown,0.03,False,{offset}\n")
        return "campaigns c"
    bench = {**BENCH, "rtf_synthetic_at_sea": 20.0} if doctored else BENCH
    (tmp_path / "b.json").write_text(json.dumps(bench))
    return "bench b.json"


@pytest.mark.parametrize("kind", ["copy", "ladder", "campaigns", "bench"])
def test_a_doctored_artifact_fails_the_drift_check(tmp_path, monkeypatch, kind):
    """Each kind: the committed table matches its artifact; change one figure and --check exits 1."""
    spec = _artifact(tmp_path, kind, doctored=False)
    doc = f"x\n<!-- table: {spec} -->\n{render(spec, tmp_path)}<!-- /table -->\n"
    (tmp_path / "doc.md").write_text(doc)
    monkeypatch.chdir(tmp_path)
    assert main(["--check", "--root", str(tmp_path), "doc.md"]) == 0
    _artifact(tmp_path, kind, doctored=True)
    assert main(["--check", "--root", str(tmp_path), "doc.md"]) == 1
    assert (tmp_path / "doc.md").read_text() == doc  # --check writes nothing
    assert main(["--root", str(tmp_path), "doc.md"]) == 0  # the refresh takes the new figure
    assert render(spec, tmp_path) in (tmp_path / "doc.md").read_text() != doc
    assert main(["--check", "--root", str(tmp_path), "doc.md"]) == 0


def test_a_quick_copy_s_bench_table_is_the_repository_s_when_its_root_has_no_json(tmp_path):
    """``mjland reproduce --quick`` reads every artifact under its own folder and rebuilds no bench."""
    spec = "bench docs/perf/bench_sim.json"
    assert render(spec, tmp_path) == render(spec, ROOT)
    (tmp_path / "docs" / "perf").mkdir(parents=True)
    import json

    (tmp_path / "docs" / "perf" / "bench_sim.json").write_text(json.dumps(BENCH))
    assert "| 50.0 us (45.0-55.0)" in render(spec, tmp_path)  # a root's own JSON wins


def test_the_bench_table_reads_the_vision_benchmark(tmp_path):
    import json

    run = {"flow_snr_db": 46.62, "flow_lag_ms": 2.6, "flow_ms": 1.25}
    inertial = {"standard": run, "disturbed": {**run, "flow_snr_db": 47.76, "flow_lag_ms": -1.4},
                "textures": {"noise": 46.62, "grid": 39.99, "cellular": 46.85}}  # fmt: skip
    image = {"standard": {**run, "flow_snr_db": 32.26, "flow_lag_ms": -18.4}}

    def row(name, snr, lag):
        return {"disturbance": name, "standard_snr_db": snr, "standard_lag_ms": lag}

    disturbances = [row("none", 46.6, 2.6), row("pixel noise (read 2 DN)", 45.2, 2.6),
                    row("latency 30 ms", 32.4, 45.4)]  # fmt: skip
    d = {"resolution": "160x120", "render_ms": 0.5, "estimators": {"inertial": inertial, "image": image},
         "disturbances": disturbances}  # fmt: skip
    (tmp_path / "v.json").write_text(json.dumps(d))
    t = render("bench v.json", tmp_path)
    assert "| 46.6 dB, lag 2.6 ms / 47.8 dB, lag -1.4 ms | - | >= 40 dB, lag <= 20 ms |" in t
    assert "| 40.0 dB (grid) to 46.9 dB (cellular) | - | >= 35 dB per family |" in t
    assert "| 32.3 dB, lag -18.4 ms | 14.4 dB below the inertial | - |" in t
    assert "| 1.25 ms; render 0.500 ms | render 0.40 of the estimator's | estimator <= 2 ms |" in t
    assert "| camera noise, lighting, drops: within 1.4 dB; 30 ms latency 32.4 dB / 45 ms |" in t
    assert t.splitlines()[-1] == "| host | v.json: no host recorded | - | - |"
