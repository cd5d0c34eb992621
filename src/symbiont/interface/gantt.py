"""The Gantt chart of a run: who held the arm for which subtask, and when."""

from __future__ import annotations

from pathlib import Path

from symbiont.execution.run import RunSummary


def draw_gantt(summary: RunSummary, path: Path) -> None:
    """One lane per resource, one bar per subtask, coloured by resource, to a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lanes = list(summary.resources)
    colours = plt.get_cmap("tab10")
    fig, ax = plt.subplots(figsize=(12, 1.2 + 0.8 * len(lanes)))
    for i, resource in enumerate(lanes):
        spans = [(b.start_s, b.end_s - b.start_s) for b in summary.bars if b.resource == resource]
        ax.broken_barh(spans, (i - 0.35, 0.7), facecolors=colours(i), edgecolor="white", lw=0.3)
    ax.set_yticks(range(len(lanes)), lanes)
    ax.set_xlabel("time (s)")
    state = "completed" if summary.completed else "aborted"
    ax.set_title(
        f"{summary.job}: {len(summary.bars)} subtasks, {state} in {summary.makespan_s:.0f} s,"
        f" {summary.handovers} handovers (seed {summary.seed})"
    )
    ax.set_xlim(0, max(summary.makespan_s, 1.0))
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
