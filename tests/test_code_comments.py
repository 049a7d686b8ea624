"""The docs live in the repository: no pointer outside it, no issue numbers in mjland/, every package named.

docs/architecture.md is the page the code points to, by section name; these checks keep
the pointers valid and the page in step with the package tree.
"""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "mjland"
ARCHITECTURE = ROOT / "docs" / "architecture.md"
TEXT_SUFFIXES = {".py", ".md", ".toml", ".txt", ".xml", ".cfg"}

#: A pointer outside the repository (the pattern is built so this file does not match itself).
OUTSIDE = re.compile("DESIGN" + r"\.md|\.\./" + "shared", re.IGNORECASE)
#: An issue number: "issue 17", "issues 4 and 5", "Issue #26", "#24" (not a 6-digit colour).
ISSUE_NUMBER = re.compile(r"\bissues?\s*#?\d+|(?<![\w&#])#\d{2,5}\b", re.IGNORECASE)
#: A pointer by name: docs/architecture.md, "Name" [and "Other name"] (names may wrap lines).
POINTER = re.compile(r'architecture\.md,?[\s#]+("[^"]+"(?:\s+and\s+"[^"]+")*)')


def _text_files(*roots: Path):
    for root in roots:
        for path in sorted(root.rglob("*")):
            if path.suffix in TEXT_SUFFIXES and path.is_file() and "__pycache__" not in path.parts:
                yield path


def _repository_files():
    top = [p for p in ROOT.iterdir() if p.is_file() and p.suffix in TEXT_SUFFIXES]
    return [*top, *_text_files(PACKAGE, ROOT / "tests", ROOT / "docs", ROOT / "models")]


def _hits(pattern: re.Pattern, paths) -> list[str]:
    out = []
    for path in paths:
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if pattern.search(line):
                out.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    return out


def test_nothing_in_the_repository_points_outside_it():
    assert _hits(OUTSIDE, _repository_files()) == []


def test_no_issue_numbers_in_the_package():
    assert _hits(ISSUE_NUMBER, _text_files(PACKAGE)) == []


@pytest.mark.parametrize(
    "text, found",
    [
        ("the target of issue 17", True),
        ("(issues 4 and 5)", True),
        ("Issue #26, item 4", True),
        ("see #24 for why", True),
        ("colour '#1f77b4' and '#000000'", False),
        ("the issue's target scenario, and issues raised", False),
        ("## 3. Architecture, 10 # 20 steps", False),
    ],
)
def test_the_issue_number_pattern_finds_numbers_and_nothing_else(text, found):
    assert bool(ISSUE_NUMBER.search(text)) is found


def _top_level_names() -> list[str]:
    """``name/`` for each subpackage of mjland, ``name.py`` for each top-level module."""
    packages = [f"{p.name}/" for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()]
    modules = [p.name for p in PACKAGE.glob("*.py")]
    return sorted(packages + modules)


def test_the_architecture_page_names_every_top_level_package_and_module():
    text = ARCHITECTURE.read_text()
    names = _top_level_names()
    assert {"sim/", "episode.py", "interfaces.py", "cli/"} <= set(names)  # the listing works
    missing = [n for n in names if f"`{n}`" not in text]
    assert missing == [], f"docs/architecture.md does not name {missing} (its section 'Packages')"


def _headings() -> set[str]:
    return {m.group(1).strip() for m in re.finditer(r"^#{2,3} (.+)$", ARCHITECTURE.read_text(), re.MULTILINE)}


def _pointers() -> list[tuple[str, str]]:
    """(file, section name) of every ``docs/architecture.md, "Name"`` pointer in the repository."""
    out = []
    for path in _repository_files():
        if path == Path(__file__).resolve():  # (its own examples)
            continue
        for m in POINTER.finditer(path.read_text(errors="replace")):
            for name in re.findall(r'"([^"]+)"', m.group(1)):
                # A name wrapped over lines carries the next line's indent and comment mark.
                out.append((str(path.relative_to(ROOT)), " ".join(re.sub(r"\n\s*#?", " ", name).split())))
    return out


def test_every_pointer_into_the_architecture_page_names_one_of_its_sections():
    pointers = _pointers()
    assert len(pointers) >= 10  # the code does point there (the pattern works)
    headings = _headings()
    assert [(f, name) for f, name in pointers if name not in headings] == []


def test_the_tests_mirror_the_package():
    """tests/<name>/ holds the tests of mjland/<name>/; a top-level module's tests sit in tests/ itself."""
    root = Path(__file__).resolve().parent
    packages = {p.parent.name for p in (root.parent / "mjland").glob("*/__init__.py")}
    folders = {p.name for p in root.iterdir() if p.is_dir() and not p.name.startswith((".", "__"))}
    assert folders <= packages, sorted(folders - packages)
    # A package's tests live in its folder, not beside the top-level modules' tests.
    stray = [p.name for p in root.glob("test_*.py") if p.stem.removeprefix("test_").split("_")[0] in packages]
    assert stray == []
