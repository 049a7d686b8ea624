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
