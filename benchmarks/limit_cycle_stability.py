"""Limit-cycle stability of evaluated gaits: the Floquet multipliers of the touchdown return map and
the cost of transport, from each run's level-ground eval episodes (`embody eval` writes them).

Prints, per run, one line per episode and one for all its episodes pooled (sections, dimension fitted, max
|multiplier|, stable, CoT), then the pooled multipliers. The method is in docs/stability.md.

    python benchmarks/limit_cycle_stability.py RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from embody.analysis.rundata import find_runs, load_npz
from embody.analysis.stability import ReturnMap, episode_cot, episode_sections, return_map, section_foot


def _line(what: str, found: ReturnMap, cot: float) -> str:
    verdict = ("yes" if found.stable else "no") if found.dimension else "—"
    numbers = f"{found.sections:>8} {found.dimension:>4} {found.max_multiplier:>10.3f} {verdict:>7} {cot:>7.3f}"
    return f"  {what:<8} {numbers}"


def _complex(z: complex) -> str:
    return f"{z.real:+.3f}" if abs(z.imag) < 5e-4 else f"{z.real:+.3f}{z.imag:+.3f}j"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path, help="run directories, or folders of runs")
    args = parser.parse_args()
    for run in find_runs(args.runs):
        files = run.eval_slopes().get(0, [])
        print(f"{run.path} ({run.name}): {len(files)} level-ground eval episodes")
        if not files:
            continue
        print(f"  {'episode':<8} {'sections':>8} {'dim':>4} {'max |mult|':>10} {'stable':>7} {'CoT':>7}")
        episodes = [load_npz(path) for path in files]
        foot = section_foot(*(e["foot_load"] for e in episodes))  # one foot for every episode, so they pool
        sections, cots = [], []
        for path, episode in zip(files, episodes, strict=True):
            sections.append(episode_sections(episode, run.episode_dt(episode), foot))
            cots.append(episode_cot(episode))
            print(_line(path.stem, return_map(sections[-1:]), cots[-1]))
        pooled = return_map(sections)
        print(_line("all", pooled, float(np.nanmean(cots)) if np.isfinite(cots).any() else float("nan")))
        print("  multipliers (all): " + (", ".join(map(_complex, pooled.multipliers)) or "none (too few sections)"))
        print(f"  sections at the {('right', 'left')[foot]} foot's touchdowns (the foot that strikes more)")


if __name__ == "__main__":
    main()
