"""The human's decisions and the recovery they start (3.2.1, 3.3).

A problem the Monitor found (a condition that fails, an overrun, a failed subtask, the goal
not holding at the end of the plan) is a question to the human with the answers that can
act, each saying what it will do (``_choices``; a replan's preview is the replan that
happens if chosen). ``ignore`` carries on; ``reallocate`` interrupts the subtask and asks
the DTA for another resource; ``replan`` corrects the world model from the readings and
recovers (``symbiont.recovery``: a plan fix, else the latest still-valid point of the
plan, else a complete replan), allocates the new subtasks and asks for approval; either
ends in a ``PlanRevised``. Recoveries are bounded, in a row and per run (issue 15).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

from symbiont.allocation.learning import cut_short, observation_of
from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    ActualReading,
    AllocationApproved,
    AllocationOverridden,
    AllocationProposed,
    AllocationRequested,
    ApprovalRequested,
    Assignment,
    Choice,
    Discrepancy,
    GoalChecked,
    GoalCheckRequested,
    HumanDecision,
    HumanDecisionRequested,
    JobAborted,
    PlanRevised,
    ReallocateRequested,
    SensorCheck,
    SubtaskCompleted,
    SubtaskFailed,
    SubtaskInterrupted,
)
from symbiont.execution.convert import emt_data, spans_data, tree_data
from symbiont.execution.monitor_state import Incident, Running, parse_action
from symbiont.execution.monitor_world import WorldChecks
from symbiont.execution.questions import (
    ignore_choice,
    reallocate_choice,
    replan_choice,
)
from symbiont.planning.emt import build_emt
from symbiont.planning.steps import PlanStep, apply_lists
from symbiont.planning.task_tree import TaskTree, build_task_tree
from symbiont.planning.unify import Unifier
from symbiont.planning.world import WorldModel, satisfy
from symbiont.recovery.fixes import ConditionCheck
from symbiont.recovery.repair import Recovery, recover


class Decisions(WorldChecks):
    """The questions to the human and the recoveries of the answers (3.2.1, 3.3)."""

    def _choices(
        self, run: Running | None, check: str, condition: str, after: bool
    ) -> tuple[Choice, ...]:
        """The answers that can act on this problem, each with what it will do."""
        choices = []
        if check != "goal" or condition:
            replan = replan_choice(self._recovery(run, check, condition, after, preview=True))
            if replan is not None:
                choices.append(replan)
        if run is not None and self.who_else is not None:
            elements = tuple(str(s.name) for s in run.steps)
            move = reallocate_choice(check, self.who_else(elements, run.dispatch.resource))
            if move is not None:
                choices.append(move)
        choices.append(ignore_choice(check))
        return tuple(choices)

    def _ask(
        self,
        run: Running | None,
        incident: Incident,
        problem: str,
        condition: str,
        after: bool = False,
    ) -> str:
        """Ask the human about ``problem``; ``after``: found after the subtask ended; ``run``
        ``None``: at the end of the plan (the goal check)."""
        choices = self._choices(run, incident.check, condition, after)
        subtask = run.subtask if run is not None else (self.subtasks[-1] if self.subtasks else None)
        sid = subtask.id if subtask is not None else 0
        elapsed = self.clock.now() - run.start_s if run is not None else 0.0
        reply = self.bus.request(
            HumanDecisionRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=sid,
                resource=run.dispatch.resource if run is not None else "",
                problem=problem,
                condition=condition,
                options=tuple(c.decision for c in choices),
                label=self.numbering.label(sid),
                name=subtask.name if subtask is not None else "",
                check=incident.check,
                readings=incident.readings,
                elapsed_s=elapsed,
                expected_s=run.dispatch.expected_s if run is not None else 0.0,
                choices=choices,
            )
        )
        decision = reply.decision if isinstance(reply, HumanDecision) else "ignore"
        by = reply.decided_by if isinstance(reply, HumanDecision) else "system"
        if decision not in (*(c.decision for c in choices), "abort"):
            decision = choices[0].decision  # a scripted answer that cannot act: the first that can
        incident.decision, incident.decided_by = decision, by
        if decision == "abort":
            why = reply.reason if isinstance(reply, HumanDecision) and reply.reason else "no reason"
            incident.recovery = "aborted"
            self._abort(f"stopped by the {by}: {why}", run)
            return decision
        if decision == "ignore":
            if run is None:  # the end of the plan: nothing more will happen
                incident.recovery = "aborted"
                self._abort(
                    f"goal not reached, accepted by the {by}"
                    if by != "system"
                    else f"goal not reached: {problem}; no recovery can act",
                    run,
                )
            return decision
        started = time.perf_counter()
        if run is not None:
            run.stopped = True
            interrupted = SubtaskInterrupted(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                resource=run.dispatch.resource,
                reason=f"{decision}: {problem}",
            )
            self.bus.publish(interrupted)
            if incident.check == "time" and self.learn is not None:
                self.learn(cut_short(run.dispatch, self.clock.now() - run.start_s), interrupted)
        self.in_a_row += 1
        self.recoveries += 1
        bound = self.run_bound if self.run_bound is not None else 3
        if self.in_a_row > self.options.max_recoveries or self.recoveries > bound:
            incident.recovery = "gave up"
            if self.in_a_row > self.options.max_recoveries:
                why = (
                    f"gave up after {self.options.max_recoveries} recoveries in a row with"
                    " no subtask completing (a plan fix's own subtasks do not count)"
                )
            else:
                why = f"gave up after {bound} recoveries in this run (3 + 1 per 10 subtasks)"
            self._abort(
                f"{why}; the last problem: {problem}",
                run,
            )
            return decision
        if decision == "reallocate" and run is not None:
            self._reallocate(run, incident, started, reply)
        else:
            self._replan(run, incident, started, condition, after)
        return decision

    def _abort(self, reason: str, run: Running | None) -> None:
        if run is not None:
            run.stopped = True
        self.running = None
        self.bus.publish(
            JobAborted(
                time_s=self.clock.now(), sender=AUTOMATED_MONITOR, job=self.job.name, reason=reason
            )
        )

    def _reallocate(self, run: Running, incident: Incident, started: float, reply: object) -> None:
        to = getattr(reply, "to_resource", "")
        proposal = self.bus.request(
            ReallocateRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                to_resource=to,
            )
        )
        assert isinstance(proposal, AllocationProposed)
        first = self.first_step[run.subtask.id]
        index = self.subtasks.index(run.subtask)
        rest = self.subtasks[index:]
        steps = self.steps[first:]
        tree = TaskTree(self.job.name, tuple(rest))
        now_on = proposal.assignments[0].resource
        incident.recovery = (
            f"reallocated to {now_on}"
            if now_on != run.dispatch.resource
            else f"restarted on {now_on}: no other resource can do it"
        )
        incident.latency_s = time.perf_counter() - started
        self._revise("reallocate", tree, steps, proposal, incident)

    def _recovery(
        self, run: Running | None, check: str, condition: str, after: bool, preview: bool
    ) -> Recovery | None:
        """The recovery a replan makes (3.3) from the world model corrected by the readings;
        ``preview``: on a copy, to say what it would do (nothing is changed or sent)."""
        world = WorldModel(self.world) if preview else self.world
        quiet = world if preview else None  # the real world model's corrections are sent
        self._correct_world(quiet)
        if run is None:
            interrupted = len(self.steps)
        else:
            first = self.first_step[run.subtask.id]
            interrupted = first + len(run.steps) if after else first
            if after:  # the subtask was done; its other effects happened
                probe = WorldModel(world)
                for s in self._took_effect(run.steps, probe):
                    apply_lists(s.delete_list, [a for a in s.add_list if self._confirmed(a)], world)
                self._correct_world(quiet)
        key = (run.subtask.id if run else 0, interrupted, check, condition, frozenset(world))
        if self._previewed is not None and self._previewed[0] == key:
            return self._previewed[1]  # what the question said a replan would do, it does
        violated = parse_action(condition) if condition else None
        problem = replace(self.job.problem, state=tuple(world))
        kind = {
            "precondition": ConditionCheck.PRECONDITION,
            "continuing": ConditionCheck.CONTINUING,
            "add": ConditionCheck.ADD_LIST,
        }.get(check)
        result = recover(
            problem,
            tuple(world),
            self.steps,
            interrupted,
            violated if kind is not None else None,
            self.fixes,
            planner=self.options.planner,
            check=kind,
            step_names=self.numbering.step_names(self.subtasks),
        )
        self._previewed = (key, result) if preview else None
        return result

    def _replan(
        self,
        run: Running | None,
        incident: Incident,
        started: float,
        condition: str,
        after: bool,
    ) -> None:
        result = self._recovery(run, incident.check, condition, after, preview=False)
        assert result is not None
        incident.latency_s = time.perf_counter() - started
        kind = result.kind.name.lower()
        incident.recovery = f"{kind}: {result.reason}" if result.reason else kind
        if kind == "failed":
            self._abort(f"no recovery from {condition or 'the overrun'}: {result.reason}", run)
            return
        steps = list(result.actions)
        tree = build_task_tree(self.job.name, steps, self.job.groupings)
        start = self.subtasks.index(run.subtask) if run is not None else len(self.subtasks)
        last = self.subtasks[-1].id if self.subtasks else 0
        tree = self.numbering.revise(
            self.subtasks[start:], tree, run.subtask.id if run is not None else last
        )
        fixed, at = len(result.inserted), 0
        for sub in tree.subtasks:
            if at + len(sub.elements) <= fixed:
                self.fix_subtasks.add(sub.id)
            at += len(sub.elements)
        proposal = self.bus.request(
            AllocationRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                task_tree=tree_data(tree, self.numbering),
            )
        )
        assert isinstance(proposal, AllocationProposed)
        answer = self.bus.request(
            ApprovalRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                assignments=proposal.assignments,
                expected_makespan_s=proposal.expected_makespan_s,
            )
        )
        if isinstance(answer, AllocationApproved) and answer.overrides:
            proposal = self.bus.request(
                AllocationOverridden(
                    time_s=self.clock.now(), sender=AUTOMATED_MONITOR, overrides=answer.overrides
                )
            )
        if not isinstance(answer, AllocationApproved):
            self._abort("the human did not approve the revised plan", run)
            return
        assert isinstance(proposal, AllocationProposed)
        self._revise(kind, tree, steps, proposal, incident)

    def _revise(
        self,
        kind: str,
        tree: TaskTree,
        steps: Sequence[PlanStep],
        proposal: AllocationProposed | tuple[Assignment, ...],
        incident: Incident,
    ) -> None:
        assignments = proposal if isinstance(proposal, tuple) else proposal.assignments
        self._adopt(tree, steps)
        self.running = None
        emt = build_emt(steps)
        self.bus.publish(
            PlanRevised(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                kind=kind,
                plan=tuple(str(s.name) for s in steps),
                emt=emt_data(emt),
                task_tree=tree_data(tree, self.numbering),
                assignments=assignments,
                continuing_spans=spans_data(emt),
                reason=incident.recovery,
                latency_s=incident.latency_s,
            )
        )

    def failed(self, m: SubtaskFailed) -> None:
        """A resource gave the subtask up (a person at the page said Failed): a problem the
        human decides on, like a discrepancy (3.2.1). ``ignore`` tries it again as it is;
        ``reallocate`` gives it to another resource; ``replan`` reads the cell and recovers
        from the start of the subtask (3.3)."""
        run = self.running
        if run is None or run.stopped or m.subtask_id != run.subtask.id:
            return
        elapsed = self.clock.now() - run.start_s
        if self.learn is not None:
            self.learn(
                observation_of(
                    run.dispatch,
                    SubtaskCompleted(
                        time_s=self.clock.now(), sender=AUTOMATED_MONITOR,
                        subtask_id=m.subtask_id, resource=m.resource, actual_s=elapsed,
                        outcome="failure",
                    ),
                ),
                m,
            )  # fmt: skip
        incident = Incident(self.clock.now(), run.subtask.id, "failed", "", detail=m.reason)
        self.incidents.append(incident)
        problem = f"subtask {run.subtask.id} failed on {m.resource}" + (
            f": {m.reason}" if m.reason else ""
        )
        if self._ask(run, incident, problem, "") != "ignore":
            return
        # try again: the same subtask on the same resource, from where the cell is now
        self._correct_world()
        first = self.first_step[run.subtask.id]
        index = self.subtasks.index(run.subtask)
        tree = TaskTree(self.job.name, tuple(self.subtasks[index:]))
        d = run.dispatch
        again = Assignment(d.subtask_id, d.resource, d.expected_s, None, None, "tried again")
        incident.recovery = f"tried again on {d.resource}"
        self._revise("retry", tree, self.steps[first:], (again,), incident)

    def goal_check(self, request: GoalCheckRequested) -> GoalChecked:
        """The end of the plan is a check like any other: the goal must hold in the world
        model and, where the cell can be inspected, in the cell. If not, a Discrepancy, and
        the human decides (replan, or ignore: the run ends aborted)."""
        goal = self.job.problem.goal
        in_model = satisfy(self.world, goal, Unifier(self.job.problem.types), {}) is not None
        inspected = self.inspect(goal) if self.inspect is not None else None
        if in_model and inspected is not False:
            return self._checked(request, "holds")
        now = self.clock.now()
        last = self.subtasks[-1] if self.subtasks else None
        where = "in the world model" if not in_model else "in the cell (on inspection)"
        actual = () if inspected is None else (ActualReading("inspection", inspected),)
        self.bus.publish(
            Discrepancy(
                time_s=now,
                sender=AUTOMATED_MONITOR,
                subtask_id=last.id if last else 0,
                resource="",
                check="goal",
                condition=str(goal),
                expected=(),
                actual=actual,
            )
        )
        incident = Incident(now, last.id if last else 0, "goal", str(goal), detail=where)
        if inspected is not None:
            incident.readings = (SensorCheck("inspection", "1", str(int(inspected)), inspected),)
        self.incidents.append(incident)
        problem = f"at the end of the plan, the goal {goal} does not hold {where}"
        # with the goal in the model, the model cannot say what is wrong: no replan can act
        self._ask(None, incident, problem, "" if in_model else str(goal))
        return self._checked(request, "revised" if incident.decision == "replan" else "aborted")

    def _checked(self, request: GoalCheckRequested, verdict: str) -> GoalChecked:
        return GoalChecked(
            time_s=self.clock.now(),
            sender=AUTOMATED_MONITOR,
            correlation_id=request.correlation_id,
            verdict=verdict,
        )
