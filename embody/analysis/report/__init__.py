"""The report: groups runs by recipe name, draws every figure of the paper's Results, and writes report.md/html.

Each section reads what the runs hold; what is absent (no eval/, no TensorBoard losses, no human curve for a
joint) is listed in the report rather than skipped in silence. The sections live by concept: training
(`training`), the gait (`gait`), what the gaits achieve (`performance`); `document` holds the page itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from embody.analysis import style
from embody.analysis.report.document import ATTRIBUTION, Report, table, to_html
from embody.analysis.report.gait import HumanRefs, gait_cycles, gait_labels, limit_cycle_stability
from embody.analysis.report.performance import energy_section, slope_section, snapshots
from embody.analysis.report.training import learning_curves, limit_cycle_section, world_model
from embody.analysis.rundata import Run, find_runs

__all__ = ["HumanRefs", "write_report"]


def write_report(run_dirs: Sequence[str | Path], out_dir: str | Path, human_reference: HumanRefs = None) -> Path:
    """Analyse the runs and write figures, report.md and report.html into `out_dir`; returns report.md's path.

    `human_reference` is a CSV path applied to every gait, or a mapping {'walking'|'running': path}; its joints
    replace the packaged ones for that gait.
    """
    runs = find_runs([Path(p) for p in run_dirs])
    groups: dict[str, list[Run]] = {}
    for run in sorted(runs, key=lambda r: (r.speed, r.body or "~", r.name, r.path.name)):
        groups.setdefault(run.name, []).append(run)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rep = Report(out, style.group_colours([(n, rs[0].body) for n, rs in groups.items()]))
    rep.md.append("# embody report\n")
    rep.md.append(
        table(
            ["group", "model", "v_d (m/s)", "runs"],
            [[n, rs[0].label, f"{rs[0].speed:g}", ", ".join(r.path.name for r in rs)] for n, rs in groups.items()],
        )
        + "\n"
    )
    # The order of the paper's Results (Figs. 3–8), then what the world model learned.
    learning_curves(rep, groups)
    limit_cycle_section(rep, groups)
    snapshots(rep, groups)
    gait_cycles(rep, groups, human_reference)
    gait_labels(rep, groups)
    energy_section(rep, groups)
    limit_cycle_stability(rep, groups)
    slope_section(rep, groups)
    world_model(rep, groups)
    rep.section("Missing data", "\n".join("- " + m for m in rep.missing) or "Nothing missing.")
    rep.md.append(ATTRIBUTION)
    text = "\n\n".join(chunk.strip() for chunk in rep.md) + "\n"
    (out / "report.md").write_text(text, encoding="utf-8")
    (out / "report.html").write_text(to_html(text), encoding="utf-8")
    return out / "report.md"
