"""
What the walking controller is doing, for behaviour trees, teleoperation and logs.

One small record, published (latched) on change: the gait phase, the support foot, how many
steps have landed, whether walking is enabled and whether a push is being recovered from.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum

from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import GaitMode


class WalkingPhase(enum.Enum):
    """The gait phase as the rest of a robot stack sees it."""

    STANDING = 'standing'
    STARTING = 'starting'
    """The first, weight-shifting step."""
    WALKING = 'walking'
    STOPPING = 'stopping'
    """Walking on a zero command: the robot stands at the next touchdown it can."""


@dataclass(frozen=True)
class WalkingState:
    """
    The walking state.

    :param phase: the gait phase.
    :param support_foot: 'left', 'right', or 'both' when standing.
    :param step_index: steps landed since start-up.
    :param enabled: False: walking is disabled, commands are ignored.
    :param recovering: True while re-planning after a push.
    """

    phase: WalkingPhase
    support_foot: str
    step_index: int
    enabled: bool
    recovering: bool

    @classmethod
    def of(cls, planner: WalkPlanner, enabled: bool, stopping: bool) -> WalkingState:
        """
        Return the planner's state.

        :param planner: the planner, after its cycle.
        :param enabled: whether walking is enabled.
        :param stopping: whether the command it walks on is zero.
        :return: the state.
        """
        mode = planner.state.mode
        if mode is GaitMode.STANDING:
            phase, support = WalkingPhase.STANDING, 'both'
        else:
            phase = WalkingPhase(mode.value)
            if phase is WalkingPhase.WALKING and stopping:
                phase = WalkingPhase.STOPPING
            support = planner.state.support.side.name.lower()
        return cls(phase, support, planner.state.steps_taken, enabled, planner.recovering)

    def text(self) -> str:
        """Return the state as a one-line YAML mapping (what ``walk/state`` carries)."""
        return (f'{{phase: {self.phase.value}, support_foot: {self.support_foot}, '
                f'step_index: {self.step_index}, enabled: {str(self.enabled).lower()}, '
                f'recovering: {str(self.recovering).lower()}}}')
