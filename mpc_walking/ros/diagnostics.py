"""
The nodes' /diagnostics statuses, with levels that mean something.

OK: doing its job with nothing to report. WARN: something recent a user should look at
(commands rejected or clamped, deadline misses, fallback plans, a second plan publisher, a
mistyped publisher on cmd_vel, plans ignored). ERROR: the node cannot do its job (the QP or
the deadline fails in most recent cycles; leg_ik holding a pose it cannot compute, or no
joint states). The status name and ``hardware_id`` carry the node's full name, so two
planners in two namespaces stay apart.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Mapping, Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from mpc_walking.core.estimation.state_feedback import FeedbackStatus
from mpc_walking.core.planning.walk_plan import PlanStatus, WalkPlan
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.ros.cdr_writer import CdrWriter
from std_msgs.msg import Header

HISTORY = 36_000
"""Cycle times kept for benches and soaks: one hour at 10 Hz."""


@dataclass
class PlannerCounters:
    """Counts and timings the node accumulates between diagnostics."""

    ticks: int = 0
    """Timer ticks run (a tick between two MPC samples only looks for a push)."""
    restands: int = 0
    """Times the plan started over standing because leg_ik refused it in mid-stride."""
    takeovers: int = 0
    """Times the plan went on from the trajectory leg_ik followed instead (refusing it)."""
    cycles: int = 0
    commands_received: int = 0
    measurements_received: int = 0
    deadline_misses: int = 0
    caught_up_samples: int = 0
    """MPC samples planned without publishing after a stall, to be where the legs are."""
    fallback_plans: int = 0
    rejected_commands: int = 0
    clamped_commands: int = 0
    rejected_parameters: int = 0
    stale_measurements: int = 0
    cycle_times: list[float] = field(default_factory=list)
    cycle_history: deque[float] = field(default_factory=lambda: deque(maxlen=HISTORY))
    """The last :data:`HISTORY` cycle times (benches, the soak): bounded, a node runs
    for days."""
    window: int = 100

    def record_cycle(self, seconds: float) -> None:
        """
        Record one cycle's duration, keeping a sliding window for diagnostics.

        :param seconds: wall time of the cycle [s].
        """
        self.cycles += 1
        self.cycle_times.append(seconds)
        self.cycle_history.append(seconds)
        del self.cycle_times[:-self.window]


class RecentEvents:
    """
    Turn cumulative counters into counts over a recent window.

    :param window: how many reports the window spans.
    """

    def __init__(self, window: int) -> None:
        self._history: deque[dict[str, int]] = deque(maxlen=window + 1)

    def update(self, counters: Mapping[str, int]) -> dict[str, int]:
        """
        Record this report's counters and return their increase over the window.

        :param counters: name -> cumulative count.
        :return: name -> count within the window.
        """
        self._history.append(dict(counters))
        oldest = self._history[0]
        return {name: value - oldest.get(name, 0) for name, value in counters.items()}


def level_and_message(errors: Sequence[str], warnings: Sequence[str],
                      ok: str) -> tuple[bytes, str]:
    """
    Return the worst level and a message naming every reason.

    :param errors: why the node cannot do its job.
    :param warnings: what a user should look at.
    :param ok: the message when there is neither.
    :return: level, message.
    """
    if errors:
        return DiagnosticStatus.ERROR, '; '.join([*errors, *warnings])
    if warnings:
        return DiagnosticStatus.WARN, '; '.join(warnings)
    return DiagnosticStatus.OK, ok


def status_array(stamp: Time, node_name: str, task: str, level: bytes, message: str,
                 values: Mapping[str, str]) -> DiagnosticArray:
    """
    Return a one-status diagnostic array.

    :param stamp: the time.
    :param node_name: the node's fully qualified name (status name and hardware_id).
    :param task: what the status is about.
    :param level: OK, WARN or ERROR.
    :param message: the summary.
    :param values: the key-value pairs.
    :return: the array.
    """
    status = DiagnosticStatus(level=level, name=f'{node_name}: {task}', message=message,
                              hardware_id=node_name,
                              values=[KeyValue(key=k, value=v) for k, v in values.items()])
    return DiagnosticArray(header=Header(stamp=stamp), status=[status])


def status_array_bytes(stamp: Time, node_name: str, task: str, level: bytes, message: str,
                       values: Mapping[str, str]) -> bytes:
    """
    Return :func:`status_array`'s message as CDR bytes: a tenth of its cost at publish.

    :param stamp: the time.
    :param node_name: the node's fully qualified name (status name and hardware_id).
    :param task: what the status is about.
    :param level: OK, WARN or ERROR.
    :param message: the summary.
    :param values: the key-value pairs.
    :return: the serialised diagnostic_msgs/DiagnosticArray.
    """
    writer = CdrWriter()
    writer.header(stamp, '')
    writer.uint32(1)
    writer.byte(level)
    writer.string(f'{node_name}: {task}')
    writer.string(message)
    writer.string(node_name)
    writer.uint32(len(values))
    for key, value in values.items():
        writer.string(key)
        writer.string(value)
    return writer.serialized()


def _command(command: VelocityCommand) -> str:
    return f'{command.forward:.3f} {command.lateral:.3f} {command.yaw_rate:.3f}'


def percentile(values: Sequence[float], q: float) -> float:
    """
    Return numpy's default (linear) percentile of a few values, 30 times faster for 100.

    :param values: the values (not empty).
    :param q: the percentile [0, 100].
    :return: the value.
    """
    ordered = sorted(values)
    position = q / 100.0 * (len(ordered) - 1)
    below = int(position)
    above = min(below + 1, len(ordered) - 1)
    return ordered[below] + (ordered[above] - ordered[below]) * (position - below)


def _ms(values: Sequence[float], q: float) -> str:
    return f'{1e3 * percentile(values, q):.3f}' if values else 'n/a'


def planner_problems(plan: WalkPlan, recent: Mapping[str, int], cycles: int,
                     feedback: str, graph: Sequence[str],
                     recovering: bool = False) -> tuple[list[str], list[str]]:
    """
    Return the planner's errors and warnings.

    :param plan: the last plan.
    :param recent: counter increases over the recent window.
    :param cycles: cycles in that window.
    :param feedback: state feedback status.
    :param graph: problems seen in the ROS graph (a second publisher, a wrong type).
    :param recovering: a push was detected: the footsteps recover from it.
    :return: errors, warnings.
    """
    errors, warnings = [], []
    if recent.get('pushes', 0) or recovering:
        warnings.append(f'push detected ({recent.get("pushes", 0)} cycles recently): '
                        'recovery steps')
    half = max(1, cycles // 2)
    if recent.get('fallback_plans', 0) >= half:
        errors.append(f'QP failing: {recent["fallback_plans"]} of {cycles} recent plans not '
                      "the QP's optimum (a reduced correction, softened, the previous one)")
    elif plan.status is not PlanStatus.OPTIMAL or recent.get('fallback_plans', 0):
        warnings.append(f'plan {plan.status.value} (QP {plan.solve_status.value}; '
                        f'{recent.get("fallback_plans", 0)} not optimal recently)')
    if recent.get('deadline_misses', 0) >= half:
        errors.append(f'cannot keep its rate: {recent["deadline_misses"]} deadline misses '
                      f'in {cycles} cycles')
    elif recent.get('deadline_misses', 0):
        warnings.append(f'{recent["deadline_misses"]} deadline misses recently')
    for name, what in (('rejected_commands', 'cmd_vel rejected (NaN or infinite)'),
                       ('clamped_commands', 'cmd_vel clamped to the limits')):
        if recent.get(name, 0):
            warnings.append(f'{recent[name]} {what} recently')
    if feedback == FeedbackStatus.NOT_FOLLOWING.value:
        errors.append(f'state feedback: {feedback} (for longer than a push recovery)')
    elif feedback not in ('off', 'ok'):
        warnings.append(f'state feedback: {feedback}')
    warnings.extend(graph)
    return errors, warnings


def planner_status(plan: WalkPlan, counters: PlannerCounters, requested: VelocityCommand,
                   achievable: VelocityCommand, reference: VelocityCommand, command_stale: bool,
                   feedback: str, problems: tuple[Sequence[str], Sequence[str]],
                   extra: Mapping[str, str] | None = None
                   ) -> tuple[bytes, str, dict[str, str]]:
    """
    Return the planner's diagnostic status: for :func:`status_array` (task ``MPC``).

    :param plan: the last plan.
    :param counters: accumulated counts and timings.
    :param requested: the last finite command as received [m/s, rad/s].
    :param achievable: that command clamped to the limits.
    :param reference: the rate-limited reference given to the MPC.
    :param command_stale: True when the command timed out.
    :param feedback: state feedback status ('off', 'ok' or why it fell back).
    :param problems: errors and warnings (:func:`planner_problems`).
    :param extra: more key-value pairs (push recovery).
    :return: level, message and the key-value pairs.
    """
    level, message = level_and_message(*problems, plan.mode.value)
    values = {
        'mode': plan.mode.value,
        'plan_status': plan.status.value,
        'solver_status': plan.solve_status.value,
        'solver_iterations': str(plan.iterations),
        'setup_time_ms': f'{plan.setup_time * 1e3:.3f}',
        'solve_time_ms': f'{plan.solve_time * 1e3:.3f}',
        'cycle_time_ms': _ms(counters.cycle_times[-1:], 50),
        'cycle_time_p99_ms': _ms(counters.cycle_times, 99),
        'cycles': str(counters.cycles),
        'deadline_misses': str(counters.deadline_misses),
        'fallback_plans': str(counters.fallback_plans),
        'restands': str(counters.restands),
        'takeovers': str(counters.takeovers),
        'caught_up_samples': str(counters.caught_up_samples),
        'commanded_velocity': _command(requested),
        'achievable_velocity': _command(achievable),
        'reference_velocity': _command(reference),
        'command_stale': str(command_stale).lower(),
        'commands_received': str(counters.commands_received),
        'rejected_commands': str(counters.rejected_commands),
        'clamped_commands': str(counters.clamped_commands),
        'rejected_parameters': str(counters.rejected_parameters),
        'state_feedback': feedback,
        'stale_measurements': str(counters.stale_measurements),
        **(extra or {}),
    }
    return level, message, values
