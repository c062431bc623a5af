"""The report as a document: the Markdown it accumulates, its tables and figures, and its HTML rendering.

Each section module appends to one `Report`; `write_report` (the package's `__init__`) orders them.
"""

from __future__ import annotations

import html
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from embody.analysis import energy, human
from embody.analysis.rundata import Run, load_npz
from embody.rundir import RunDir

FINAL_EPISODES = 3  # episodes at each end of training for the recurrence rate and the metrics.csv energy


def table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def pm(values: Sequence[float], fmt: str = ".2f") -> str:
    mean, sd = energy.mean_sd([v for v in values if np.isfinite(v)])
    return "—" if np.isnan(mean) else f"{mean:{fmt}} ± {sd:{fmt}}"


def slug(name: str) -> str:
    """A recipe name made safe as part of a file name."""
    return re.sub(r"[^\w.-]", "_", name)


def speed_title(speed: float) -> str:
    return f"{human.gait_of_speed(speed)} {speed:g} m/s"


class Report:
    """Accumulates Markdown sections and figure files for one report directory."""

    def __init__(self, out_dir: Path, colours: dict[str, str]) -> None:
        self.out = out_dir
        self.colours = colours
        self.md: list[str] = []
        self.missing: list[str] = []

    def save(self, fig: Figure, name: str, caption: str) -> None:
        fig.savefig(self.out / name, dpi=100)
        self.md.append(f"![{caption}]({name})\n\n*{caption}*\n")

    def section(self, title: str, *paragraphs: str) -> None:
        self.md.append(f"## {title}\n")
        self.md.extend(p + "\n" for p in paragraphs)


def first_file(rep: Report, name: str, runs: list[Run], file: str, what: str) -> tuple[Run, dict] | None:
    """The first run of a group that has the RunDir file `file`, with its arrays; else a missing-data note."""
    for run in runs:
        path = getattr(RunDir(run.path), file)
        if path.is_file():
            return run, load_npz(path)
    rel = getattr(RunDir(Path(".")), file)
    rep.missing.append(f"{name}: no {rel}, no {what}")
    return None


ATTRIBUTION = "\n".join(
    [
        "## Data and citations\n",
        "Human reference curves (CC BY 4.0; provenance in `embody/data/PROVENANCE.md`):\n",
        f"- Walking (ankle only): {human.CITATIONS['walking']}",
        f"- Running (hip, knee, ankle): {human.CITATIONS['running']}",
        "- Paper values: the passive-biped model-based RL paper's Results (energy, gait periods).\n",
    ]
)


def inline(line: str) -> str:
    text = html.escape(line).replace("\\|", "&#124;")
    text = re.sub(r"!\[([^]]*)\]\(([^)]+)\)", r'<img alt="\1" src="\2">', text)
    text = re.sub(r"\[([^]]*)\]\(([^)]+)\)", r'<a href="\2">\1</a>', text)
    text = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", text)
    return re.sub(r"\*([^*]+)\*", r"<i>\1</i>", text)


def to_html(markdown: str) -> str:
    """A minimal rendering of the Markdown this module writes: headings, tables, images, links, lists."""
    out, in_table = [], False
    for line in markdown.splitlines():
        if line.startswith("|"):
            if not re.fullmatch(r"\|(-+\|)+", line):
                cells = "".join(f"<td>{c.strip()}</td>" for c in inline(line).split("|")[1:-1])
                out.append(("" if in_table else "<table border=1>") + f"<tr>{cells}</tr>")
                in_table = True
            continue
        if in_table:
            out.append("</table>")
            in_table = False
        if m := re.match(r"(#+) (.*)", line):
            out.append(f"<h{len(m.group(1))}>{html.escape(m.group(2))}</h{len(m.group(1))}>")
        elif line.startswith("- "):
            out.append(f"<li>{inline(line[2:])}</li>")
        elif line:
            out.append(f"<p>{inline(line)}</p>")
    return "<!doctype html><meta charset=utf-8><title>embody report</title>\n" + "\n".join(out) + "\n"
