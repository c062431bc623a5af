"""Every relative link, and every repository path quoted in README.md and docs/, points at something that exists.

A link is resolved from the page that holds it; a quoted path (in `code` or a code block) that starts with one of
the repository's top-level folders is resolved from the root, and may be a glob. Web links, anchors and what a
user's runs create (runs/, report/) are not checked. docs/notes/ holds dated investigations that name the files
of their day, so there only the links are checked, not the quoted paths.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
TOP = ("embody", "presets", "plugins", "benchmarks", "docs", "tests", "tools", ".ci")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
CODE = re.compile(r"```.*?```|`[^`\n]+`", re.S)
PATH = re.compile(rf"(?<![\w./-])((?:{'|'.join(re.escape(t) for t in TOP)})/[\w./*@+-]*)")


def _links(text: str) -> list[str]:
    return [m for m in LINK.findall(text) if not re.match(r"[a-z]+:|#", m)]


def _quoted_paths(text: str) -> list[str]:
    return [p.rstrip(".") for span in CODE.findall(text) for p in PATH.findall(span)]


def _exists(path: Path) -> bool:
    return path.exists() or (any(c in str(path) for c in "*?[") and any(ROOT.glob(str(path.relative_to(ROOT)))))


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_links_and_quoted_paths_exist(page: Path) -> None:
    text = page.read_text(encoding="utf-8")
    missing = [link for link in _links(text) if not _exists((page.parent / link.split("#")[0]).resolve())]
    if "notes" not in page.relative_to(ROOT).parts:
        missing += [f"`{p}`" for p in _quoted_paths(text) if not _exists(ROOT / p)]
    assert not missing, f"{page.relative_to(ROOT)}: {sorted(set(missing))}"


def test_the_checker_sees_links_and_paths() -> None:
    """The patterns find what the pages hold: a broken link or path could not slip past unseen."""
    text = "See [x](docs/a.md#b), ![i](img.png), [w](https://e.org); run `python benchmarks/b.py` or\n" + (
        "```bash\nembody run presets/p.yaml --out runs/x\n```"
    )
    assert _links(text) == ["docs/a.md#b", "img.png"]
    assert _quoted_paths(text) == ["benchmarks/b.py", "presets/p.yaml"]


HASH = re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b")
ISSUE = re.compile(r"\bissues? #?\d+", re.I)


@pytest.mark.parametrize(
    "page",
    [p for p in PAGES if not {"notes", "results"} & set(p.relative_to(ROOT).parts)],
    ids=lambda p: str(p.relative_to(ROOT)),
)
def test_pages_name_no_commit_and_no_issue(page: Path) -> None:
    """Commit hashes and issue numbers belong in docs/notes/ (the benchmarks' results pages record their commit)."""
    text = page.read_text(encoding="utf-8")
    assert HASH.findall(text) == [] and ISSUE.findall(text) == []


def test_the_readme_is_read_in_five_minutes() -> None:
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 200
    linked = set(_links("\n".join(lines)))
    for page in ("getting-started", "recipes", "plugins", "architecture", "agent", "physics", "results"):
        assert f"docs/{page}.md" in linked, page
    unlinked = [p.name for p in sorted((ROOT / "docs").glob("*.md")) if f"docs/{p.name}" not in linked]
    assert unlinked == [], f"docs pages the README does not link: {unlinked}"


def test_the_patterns_find_hashes_and_issues() -> None:
    assert HASH.findall("at commit 5259bc1 and 0f6c8f5; not 1000000 or decade") == ["5259bc1", "0f6c8f5"]
    assert ISSUE.findall("issue 30 and Issue #7") == ["issue 30", "Issue #7"]
