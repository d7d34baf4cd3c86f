"""The walk planner's /diagnostics status."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from mpc_walking.core.planning.walk_plan import PlanStatus, WalkPlan
from mpc_walking.core.walk_types import VelocityCommand
import numpy as np
from std_msgs.msg import Header


@dataclass
class PlannerCounters:
    """Counts and timings the node accumulates between diagnostics."""

    cycles: int = 0
    commands_received: int = 0
    measurements_received: int = 0
    deadline_misses: int = 0
    fallback_plans: int = 0
    rejected_commands: int = 0
    clamped_commands: int = 0
    rejected_parameters: int = 0
    stale_measurements: int = 0
    cycle_times: list[float] = field(default_factory=list)
    all_cycle_times: list[float] = field(default_factory=list)
    window: int = 100

    def record_cycle(self, seconds: float) -> None:
        """
        Record one cycle's duration, keeping a sliding window for diagnostics.

        :param seconds: wall time of the cycle [s].
        """
        self.cycles += 1
        self.cycle_times.append(seconds)
        self.all_cycle_times.append(seconds)
        del self.cycle_times[:-self.window]


def _command(command: VelocityCommand) -> str:
    return f'{command.forward:.3f} {command.lateral:.3f} {command.yaw_rate:.3f}'


def _ms(values: Sequence[float], q: float) -> str:
    return f'{1e3 * float(np.percentile(values, q)):.3f}' if values else 'n/a'


def diagnostics_msg(stamp: Time, plan: WalkPlan, counters: PlannerCounters,
                    requested: VelocityCommand, achievable: VelocityCommand,
                    reference: VelocityCommand, command_stale: bool,
                    feedback: str) -> DiagnosticArray:
    """
    Return the planner's diagnostic status.

    :param stamp: the cycle's time.
    :param plan: the last plan.
    :param counters: accumulated counts and timings.
    :param requested: the last finite command as received [m/s, rad/s].
    :param achievable: that command clamped to the limits.
    :param reference: the rate-limited reference given to the MPC.
    :param command_stale: True when the command timed out.
    :param feedback: state feedback status ('off', 'ok' or why it fell back).
    :return: the diagnostic array.
    """
    level, message = DiagnosticStatus.OK, plan.mode.value
    if plan.status is not PlanStatus.OPTIMAL:
        level, message = DiagnosticStatus.WARN, f'QP {plan.solve_status.value}: previous plan'
    elif feedback not in ('off', 'ok'):
        level, message = DiagnosticStatus.WARN, f'state feedback: {feedback}'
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
    }
    status = DiagnosticStatus(level=level, name='walk_planner: MPC', message=message,
                              hardware_id='mpc_walking',
                              values=[KeyValue(key=k, value=v) for k, v in values.items()])
    return DiagnosticArray(header=Header(stamp=stamp), status=[status])
