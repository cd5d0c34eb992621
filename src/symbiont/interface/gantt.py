"""The Gantt chart of a run: who held the arm for which subtask, when, and what went wrong.

Drawn from the run's ``Timeline`` (``symbiont.execution.timeline``), the data model a live
chart shares: one lane per resource with a bar per attempt, coloured by resource; attempts
that failed, were interrupted or were redone are hatched, one still running has a dashed
edge. Each bar carries its subtask's number (``8``, ``8.1``) inside where it fits; bars
too narrow for theirs are aggregated, a run of touching ones labelled by its first and last
(``33-36``) inside the run or, where that does not fit either, just above it, each label
placed only where it overlaps none before it in its lane (a 500-subtask job is drawn wider,
up to 40 inches). Above the lanes, the incidents lane marks each fault,
detection, decision and recovery, with a faint line down through the lanes; handovers of
the arm are short grey ticks between the lanes. A legend says all of it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

from symbiont.execution.run import RunSummary
from symbiont.execution.timeline import Timeline

HATCHED = ("failure", "interrupted", "redone")
MARKS = {  # kind: (marker, colour, label)
    "fault": ("X", "#d62728", "fault (simulated)"),
    "detection": ("v", "#ff7f0e", "detection (Monitor)"),
    "decision": ("o", "#1f77b4", "decision (human, script or system)"),
    "recovery": ("^", "#2ca02c", "recovery (plan revised)"),
}
_CHAR_PX = 7.5  # the width of a digit at fontsize 7 (DejaVu Sans: 0.64 em), in pixels at 120 dpi
_DPI = 120


@dataclass(frozen=True, slots=True)
class GanttDrawn:
    """What a chart shows: how many bars, labels and incident marks it drew, and how many
    bars a label names (alone, or in a run's ``first-last``)."""

    bars: int
    labels: int
    marks: int
    named: int


def draw_gantt(summary: RunSummary, path: Path | BinaryIO) -> GanttDrawn:
    """The run's chart, as a PNG to ``path`` (a file name, or a binary stream)."""
    if summary.timeline is None:
        raise ValueError("the run has no timeline")  # run_job always records one
    return draw_timeline(summary.timeline, path, _title(summary))


def _title(s: RunSummary) -> str:
    state = s.outcome.value + (f": {s.reason}" if s.reason else "")
    if len(state) > 110:
        state = state[:107] + "..."
    return (
        f"{s.job}: {state}\n{len(s.bars)} subtasks done in {s.makespan_s:.0f} s"
        f" (expected {s.expected_makespan_s:.0f} s), {s.handovers} handovers, seed {s.seed}"
    )


def draw_timeline(t: Timeline, path: Path | BinaryIO, title: str) -> GanttDrawn:
    """Any timeline (a finished run's, or one read from a log) as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    lanes = list(t.resources)
    end = max(t.end_s, max((a.end_s for a in t.attempts), default=0.0), 1.0)
    width_in = min(40.0, max(12.0, len(t.attempts) * 0.2))
    fig, ax = plt.subplots(figsize=(width_in, 2.2 + 0.9 * len(lanes)))
    colours = plt.get_cmap("tab10")
    px_per_s = (width_in * _DPI * 0.85) / end
    colour_of = {r: colours(i % 10) for i, r in enumerate(lanes)}
    for a in t.attempts:
        y = lanes.index(a.resource) if a.resource in lanes else 0
        hatched = a.outcome in HATCHED
        ax.broken_barh(
            [(a.start_s, max(a.end_s - a.start_s, end * 1e-4))],
            (y - 0.35, 0.7),
            facecolors=colour_of.get(a.resource, "grey"),
            edgecolor="black" if hatched else "white",
            linestyle="--" if a.outcome == "running" else "-",
            lw=0.4,
            hatch="////" if hatched else None,
            alpha=0.55 if hatched else 1.0,
        )
    labels = named = 0
    for lane in lanes:
        for label in _lane_labels([a for a in t.attempts if a.resource == lane], px_per_s):
            labels, named = labels + 1, named + label.covers
            at = lanes.index(lane) + (0.38 if label.above else 0.0)
            ax.text(
                label.x_s, at, label.text, ha="center", va="bottom" if label.above else "center",
                fontsize=6.5 if label.above else 7, clip_on=True,
                color="white" if not (label.above or label.hatched) else "black",
            )  # fmt: skip
    marks_y = len(lanes)
    for row, (kind, (marker, colour, _)) in enumerate(MARKS.items()):
        times = [m.time_s for m in t.marks if m.kind == kind]
        row_y = marks_y + 0.3 - 0.2 * row  # one row per kind: marks at one moment stay apart
        if times:
            ax.scatter(times, [row_y] * len(times), marker=marker, color=colour, s=30, zorder=3)
            for x in times:
                ax.axvline(x, color=colour, alpha=0.2, lw=0.8, zorder=0)
    detections = [m for m in t.marks if m.kind == "detection"]
    if len(detections) <= 12:  # few enough to say what each was
        for m in detections:
            ax.annotate(
                f"{m.label}: {m.text}", (m.time_s, marks_y + 0.1), xytext=(6, 0),
                textcoords="offset points", fontsize=7, va="center", color="#a04000",
            )  # fmt: skip
    for h in t.handovers:
        ys = [lanes.index(r) for r in (h.from_resource, h.to_resource) if r in lanes]
        if len(ys) == 2:
            ax.vlines(h.time_s, min(ys) + 0.35, max(ys) - 0.35, color="grey", lw=0.6)
    ax.set_yticks([*range(len(lanes)), marks_y], [*lanes, "incidents"])
    ax.set_ylim(-0.7, marks_y + 0.7)
    ax.set_xlim(-end * 0.005, end * 1.01)  # a mark at 0 s (a fault from the start) whole
    ax.set_xlabel("time (s)")
    ax.set_title(title, fontsize=9, loc="left")
    ax.grid(axis="x", alpha=0.3)
    handles: list[Any] = [Patch(facecolor=colour_of[r], label=r) for r in lanes]
    handles.append(
        Patch(
            facecolor="lightgrey",
            hatch="////",
            edgecolor="black",
            label="failed, interrupted or redone",
        )
    )
    handles += [
        Line2D([], [], marker=m, color=c, linestyle="", label=text) for m, c, text in MARKS.values()
    ]
    handles.append(Line2D([], [], color="grey", lw=0.8, label="handover of the arm"))
    ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.18 - 0.04 * (len(lanes) < 3)),
        ncol=min(len(handles), 8), fontsize=7, frameon=False,
    )  # fmt: skip
    fig.tight_layout()
    fig.savefig(path, dpi=_DPI, format="png")  # PNG whatever the name ends in
    plt.close(fig)
    return GanttDrawn(len(t.attempts), labels, len(t.marks), named)


@dataclass(frozen=True, slots=True)
class _Label:
    text: str
    x_s: float
    above: bool
    hatched: bool
    covers: int


def _lane_labels(attempts: list[Any], px_per_s: float) -> list[_Label]:
    """One lane's labels, left to right: inside a bar where the number fits; else one label
    for each run of touching bars too narrow for theirs (``first-last``), inside the run if it
    fits, above it if not, where it overlaps no label placed above before it."""
    attempts = sorted(attempts, key=lambda a: a.start_s)
    out: list[_Label] = []
    right = -1e9  # the right edge (px) of the last label placed above the bars

    def place(text: str, start_s: float, end_s: float, hatched: bool, covers: int) -> None:
        nonlocal right
        inside = _fits(text, end_s - start_s, px_per_s)
        x = (start_s + end_s) / 2
        half = (len(text) * _CHAR_PX + 2) / 2
        if not inside:  # one inside its bar or run overlaps nothing: a lane's bars do not
            if x * px_per_s - half < right + 3:
                return  # it would overlap the label above before it
            right = x * px_per_s + half
        out.append(_Label(text, x, not inside, hatched and inside, covers))

    run: list[Any] = []

    def flush() -> None:
        if run:
            first, last = run[0].label, run[-1].label
            text = first if len(run) == 1 else f"{first}-{last}"
            place(text, run[0].start_s, run[-1].end_s, False, len(run))
            run.clear()

    for a in attempts:
        if _fits(a.label, a.end_s - a.start_s, px_per_s):
            flush()
            place(a.label, a.start_s, a.end_s, a.outcome in HATCHED, 1)
            continue
        if run and (a.start_s - run[-1].end_s) * px_per_s > 2:  # not touching: a run ends
            flush()
        run.append(a)
    flush()
    return out


def _fits(label: str, seconds: float, px_per_s: float) -> bool:
    return seconds * px_per_s >= len(label) * _CHAR_PX + 2
