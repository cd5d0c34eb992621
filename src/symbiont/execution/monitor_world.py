"""The Automated Monitor's world model against the readings (3.2.3).

The world model follows the sensors wherever they see: ``_correct_world`` removes what the
believed readings contradict and adds the parameterless conditions they confirm (a frame no
state explains corrects nothing it cannot explain, ``monitoring.diagnosis``);
``_took_effect`` says which elements of a finished subtask can have happened (an action
does not happen in a world where it cannot); ``judge_unfinished`` says, from fresh
readings, whether a subtask dispatched before a crash was done (``symbiont resume``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    Dispatch,
    Reading,
    WorldModelUpdated,
)
from symbiont.execution.monitor_state import MonitorState
from symbiont.language.terms import Condition
from symbiont.planning.steps import PlanStep, apply_lists, deleted_by
from symbiont.planning.world import WorldModel


class WorldChecks(MonitorState):
    """The world model (3.2.3): corrected from the readings, judged against them."""

    def _confirmed(self, c: Condition) -> bool:
        """Not contradicted by the sensors believed (the plan decides what they cannot see)."""
        if not self._monitorable(c):
            return True
        return self._judge(c, self.sensors.read()) is not False

    def _correct_world(self, world: WorldModel | None = None) -> None:
        """Make the world model agree with the readings on every monitorable condition (3.2.3),
        and tell the other modules what changed; ``world``: correct that copy, telling no one."""
        target = self.world if world is None else world
        readings = self.sensors.read()
        removed, added = self._corrections(readings, self.set_aside, target)
        if removed or added:
            fault = self._diagnose(readings, target)
            if fault is not None:  # readings no state explains correct nothing they cannot
                # explain (setting sensors aside only ever takes corrections away)
                aside = self.set_aside | frozenset(fault.sensors)
                removed, added = self._corrections(readings, aside, target)
        if removed or added:
            apply_lists(removed, added, target)
            if world is not None:
                return
            self.bus.publish(
                WorldModelUpdated(
                    time_s=self.clock.now(),
                    sender=AUTOMATED_MONITOR,
                    added=tuple(str(c) for c in added),
                    deleted=tuple(str(c) for c in removed),
                )
            )

    def _corrections(
        self, readings: Mapping[str, Reading], aside: frozenset[str], world: WorldModel
    ) -> tuple[list[Condition], list[Condition]]:
        """What the readings, without the sensors ``aside``, contradict in ``world``, and the
        conditions without parameters they confirm that it lacks."""
        removed = [
            c for c in self.model.monitorable_of(world) if self._judge(c, readings, aside) is False
        ]
        added = [
            t.pattern
            for t in self.model.condition_types
            if not t.pattern.args
            and t.pattern not in world
            and self.model.monitorable(t.pattern)
            and self._judge(t.pattern, readings, aside)
        ]
        return removed, added

    def _took_effect(self, steps: Sequence[PlanStep], world: WorldModel) -> tuple[PlanStep, ...]:
        """The elements of a finished subtask that can have happened, their lists applied to
        ``world``: up to the first with a precondition the model says is false.
        An action does not happen in a world where it cannot (the simulated cell's rule):
        after an ignored precondition failure, a Place without a grasped part places
        nothing, and the model must not say it did."""
        done = []
        for s in steps:
            if any(not deleted_by(p, world) for p in s.preconditions):
                break
            apply_lists(s.delete_list, s.add_list, world)
            done.append(s)
        return tuple(done)

    def judge_unfinished(self, d: Dispatch) -> str:
        """The subtask ``d`` was dispatched and not reported done when the run stopped: was
        it done? From fresh readings (3.2.3): ``done`` when its ADD list evidently holds and
        what it deletes evidently no longer does (readings that fit the world before and
        after alike, the same pose, are no evidence), ``not done`` when it evidently does
        not and its preconditions evidently still do (so it can be dispatched again), else
        ``cannot tell`` (the human is asked)."""
        found = self._subtask(d.subtask_id)
        if found is None:
            return "cannot tell"
        _, steps = found
        expected = WorldModel(self.world)
        done = self._took_effect(steps, expected)
        added = [a for s in done for a in s.add_list if a in expected and self._monitorable(a)]
        gone = [c for c in self.world if c not in expected and self._monitorable(c)]
        readings = self.sensors.read()
        seen = [self._judge(a, readings) for a in added]
        if seen and all(v is True for v in seen):
            if any(self._judge(c, readings) is True for c in gone):
                return "cannot tell"
            return "done"
        before = [p for p in steps[0].preconditions if self._monitorable(p)] if steps else []
        if (
            any(v is False for v in seen)
            and before
            and all(self._judge(p, readings) is True for p in before)
        ):
            return "not done"
        return "cannot tell"
