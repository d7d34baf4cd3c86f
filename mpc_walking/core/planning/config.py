"""
Frozen, validated configuration of the walking MPC.

Every field is in SI units. Construction validates every field and raises
:class:`~mpc_walking.core.errors.ConfigError` naming the field and its bound, so a planner
built from a config never meets a bad value in its loop.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
import math
from typing import Any

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.validation import (
    require_finite,
    require_integer_ratio,
    require_non_negative,
    require_positive,
)

SOLVER_METHODS = ('active_set', 'proxsuite')
"""The QP solvers the planner can use."""


@dataclass(frozen=True)
class SolverConfig:
    """
    Settings of the QP solver.

    :param eps_abs: absolute primal and dual residual tolerance.
    :param eps_rel: relative residual tolerance (0 keeps the absolute one alone).
    :param max_iter: maximum number of proxsuite outer iterations per QP.
    :param max_iter_in: maximum number of inner iterations per outer one (about 25-50 us
        each here); with max_iter it bounds the solve time of a hard QP.
    :param eps_primal_inf: primal infeasibility detection threshold; proxsuite's default
        wrongly flags some walking QPs as infeasible.
    :param warm_start_mu_in: proxsuite's initial inequality penalty on warm starts.
    :param warm_start_rho: proxsuite's initial primal proximal parameter on warm starts.
    :param preconditioner: compute proxsuite's Ruiz preconditioner for every QP; off by
        default, as it costs more than the solve on these QPs (see docs/timing.md).
    :param method: ``'active_set'``, the dual active-set solver hot-started from the last
        cycle's active set (proxsuite when it fails), or ``'proxsuite'`` alone.
    :param active_set_max_iter: the active-set solver's iteration limit, one row added
        or removed each (a cold start on the walking QP takes about 50) [-].
    """

    eps_abs: float = 1e-8
    eps_rel: float = 0.0
    max_iter: int = 60
    max_iter_in: int = 10
    eps_primal_inf: float = 1e-12
    warm_start_mu_in: float = 1e-3
    warm_start_rho: float = 1e-8
    preconditioner: bool = False
    method: str = 'active_set'
    active_set_max_iter: int = 300

    def __post_init__(self) -> None:
        if self.method not in SOLVER_METHODS:
            raise ConfigError('method', self.method, f'one of {SOLVER_METHODS}')
        require_positive('eps_abs', self.eps_abs)
        require_non_negative('eps_rel', self.eps_rel)
        require_positive('eps_primal_inf', self.eps_primal_inf)
        require_positive('warm_start_mu_in', self.warm_start_mu_in)
        require_positive('warm_start_rho', self.warm_start_rho)
        for name in ('max_iter', 'max_iter_in', 'active_set_max_iter'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(name, value, 'an integer >= 1')


@dataclass(frozen=True)
class MpcConfig:
    """
    Parameters of the walking MPC (paper defaults).

    :param sample_period: MPC sample time T [s].
    :param horizon_samples: number of predicted samples N.
    :param com_height: constant CoM height h above the ground [m].
    :param gravity: gravitational acceleration g [m/s^2].
    :param step_duration: duration of one step T_step [s].
    :param double_support_ratio: share of a step spent in double support f_ds [-].
    :param foot_length: support rectangle length l along the foot [m].
    :param foot_width: support rectangle width w across the foot [m].
    :param foot_separation: minimum lateral distance y_sep between footsteps [m].
    :param max_foot_speed_x: swing foot speed limit along the support foot v_x,max [m/s].
    :param max_foot_speed_y: swing foot speed limit across the support foot v_y,max [m/s].
    :param max_step_length: how far each footstep may land ahead of or behind the one
        before it, along that one (not in the paper, which has no step length limit; the
        legs' reach, as Herdt et al.'s footstep polygons) [m].
    :param max_step_width: how far apart sideways two successive footsteps may land, in
        the frame of the first (``foot_separation`` is the least) [m].
    :param jerk_weight: alpha, weight of the squared CoM jerk [1/(m/s^3)^2].
    :param velocity_weight: beta, weight of the squared CoM velocity error [1/(m/s)^2].
    :param zmp_weight: gamma, weight of the squared ZMP-to-foot-centre distance [1/m^2].
    :param mean_velocity_window: when > 0, track the CoM velocity averaged over this
        window [s] (Herdt et al. 2010) instead of the instantaneous velocity; a multiple of
        the sample period, at most the horizon.
    :param instant_velocity_weight: with a mean-velocity window, weight of the squared
        instantaneous CoM velocity error added to it [1/(m/s)^2]: the window's mean cannot
        see a speed that oscillates with the window's period, this term damps it (0: the
        mean alone).
    :param footstep_weight: weight of the squared error between each footstep's
        displacement from the previous one and the displacement the command asks for
        (``T_step v`` plus ``y_sep`` to the side of the stepping foot) [1/m^2]; tracks the
        mean velocity through the footsteps, blind to the lateral sway (0: off, the paper).
    :param recovery_footstep_weight: the footstep weight while recovering from a push
        (:meth:`WalkPlanner.begin_recovery`): low, so the footsteps go where the state
        needs them rather than where the command puts them [1/m^2].
    :param recovery_time: how long a recovery lasts after the last push detected (then to
        the end of the step it is in) [s].
    :param recovery_step_timings: a standing robot that must step to catch a push tries
        this many durations for that step (at most the samples in a step), from a whole
        step down one sample at a time, with each foot, and takes the one whose QP costs
        least (1: a whole step only, with the foot on the push's side) [-].
    :param solver: QP solver settings.
    """

    sample_period: float = 0.1
    horizon_samples: int = 30
    com_height: float = 0.24
    gravity: float = 9.81
    step_duration: float = 0.5
    double_support_ratio: float = 0.2
    foot_length: float = 0.06
    foot_width: float = 0.03
    foot_separation: float = 0.1
    max_foot_speed_x: float = 1.0
    max_foot_speed_y: float = 1.0
    max_step_length: float = math.inf
    max_step_width: float = math.inf
    jerk_weight: float = 1e-6
    velocity_weight: float = 1.0
    zmp_weight: float = 1e-6
    mean_velocity_window: float = 0.0
    instant_velocity_weight: float = 0.0
    footstep_weight: float = 0.0
    recovery_footstep_weight: float = 0.0
    recovery_time: float = 1.0
    recovery_step_timings: int = 4
    solver: SolverConfig = field(default_factory=SolverConfig)

    def __post_init__(self) -> None:
        for name in ('sample_period', 'com_height', 'gravity', 'step_duration',
                     'foot_length', 'foot_width', 'max_foot_speed_x', 'max_foot_speed_y'):
            require_positive(name, getattr(self, name))
        for name in ('foot_separation', 'velocity_weight', 'mean_velocity_window',
                     'instant_velocity_weight', 'footstep_weight',
                     'recovery_footstep_weight', 'recovery_time'):
            require_non_negative(name, getattr(self, name))
        for name in ('max_step_length', 'max_step_width'):
            value = getattr(self, name)
            if not value > 0.0:  # NaN too
                raise ConfigError(name, value, '> 0 (inf: no limit)')
        if self.max_step_width <= self.foot_separation:
            raise ConfigError('max_step_width', self.max_step_width,
                              f'> foot_separation ({self.foot_separation} m)')
        # Both must be strictly positive: alpha pins the jerks and gamma the footsteps,
        # otherwise the Hessian is singular and the footsteps are not unique.
        require_positive('jerk_weight', self.jerk_weight)
        require_positive('zmp_weight', self.zmp_weight)
        require_finite('double_support_ratio', self.double_support_ratio)
        if not 0.0 <= self.double_support_ratio < 1.0:
            raise ConfigError('double_support_ratio', self.double_support_ratio, 'in [0, 1)')
        samples_per_step = require_integer_ratio(
            'step_duration', self.step_duration, self.sample_period, 'sample_period')
        if not isinstance(self.horizon_samples, int) or self.horizon_samples < samples_per_step:
            raise ConfigError('horizon_samples', self.horizon_samples,
                              f'an integer >= samples per step ({samples_per_step})')
        if self.horizon_samples % samples_per_step:
            raise ConfigError('horizon_samples', self.horizon_samples,
                              f'a multiple of samples per step ({samples_per_step}) so that '
                              'the number of footsteps is constant')
        window = require_integer_ratio('mean_velocity_window', self.mean_velocity_window,
                                       self.sample_period, 'sample_period')
        if window > self.horizon_samples:
            raise ConfigError('mean_velocity_window', self.mean_velocity_window,
                              f'<= the horizon ({self.horizon_samples * self.sample_period} s)')
        if (not isinstance(self.recovery_step_timings, int)
                or not 1 <= self.recovery_step_timings <= 100):
            raise ConfigError('recovery_step_timings', self.recovery_step_timings,
                              'an integer in [1, 100]')
        if not isinstance(self.solver, SolverConfig):
            raise ConfigError('solver', self.solver, 'a SolverConfig')

    @property
    def samples_per_step(self) -> int:
        """Return the number of MPC samples in one step."""
        return round(self.step_duration / self.sample_period)

    @property
    def footstep_count(self) -> int:
        """Return the number of future footsteps N_f in the horizon (decision variables)."""
        return self.horizon_samples // self.samples_per_step

    @property
    def mean_velocity_samples(self) -> int:
        """Return the velocity averaging window in samples (0: instantaneous tracking)."""
        return round(self.mean_velocity_window / self.sample_period)

    @property
    def swing_duration(self) -> float:
        """Return the time a foot spends in the air per step, (1 - f_ds) T_step [s]."""
        return (1.0 - self.double_support_ratio) * self.step_duration

    @property
    def omega(self) -> float:
        """Return the LIPM natural frequency sqrt(g / h) [1/s]."""
        return math.sqrt(self.gravity / self.com_height)

    def with_changes(self, **changes: Any) -> MpcConfig:
        """
        Return a validated copy with some fields replaced.

        :param changes: field names and their new values.
        :return: the new configuration.
        :raises ConfigError: when a new value is out of range.
        """
        known = {f.name for f in fields(self)}
        for name in changes:
            if name not in known:
                raise ConfigError(name, changes[name], f'one of the fields {sorted(known)}')
        return replace(self, **changes)


ROBOT_GAIT = MpcConfig(com_height=0.22, double_support_ratio=0.1, foot_length=0.09,
                       foot_width=0.05, zmp_weight=10.0, footstep_weight=1000.0,
                       recovery_footstep_weight=2.0, max_step_length=0.2,
                       max_step_width=0.25)
"""
The gait the package ships (the nodes' defaults), for a kid-size robot on 5 rad/s servos.

It differs from the paper's settings (``MpcConfig()``) where a physical robot needs it:

- ``footstep_weight`` 1000: the footsteps' displacements track the command, so the mean
  velocity follows it in every direction (instantaneous tracking alone lets the lateral
  sway cancel a small sideways command, a mean over one gait cycle does not see a speed
  that oscillates with the cycle);
- ``com_height`` 0.22 m and ``double_support_ratio`` 0.1: a more bent knee and a longer
  swing keep the joint speeds of a 0.2 m/s walk within the 5 rad/s limit (the trailing
  leg is nearly straight at 0.24 m); the command limits keep them well under it
  (:class:`~mpc_walking.core.planning.command_filter.CommandLimits`);
- ``foot_length`` 0.09 m and ``foot_width`` 0.05 m: the real sole (0.127 x 0.078 m) less a
  margin; with the paper's 0.06 x 0.03 m a measured state that the real foot still
  holds already has its capture point outside the MPC's rectangle, and the re-plan
  diverges (footsteps metres away);
- ``max_step_length`` 0.2 m and ``max_step_width`` 0.25 m (the paper has no such limit):
  each footstep within the legs' reach of the one before (each foot 0.1 m from under its
  hip at this height); without them a pushed plan asked for 0.27 m wide steps the legs
  did not take, and a state past recovery was "solved" with footsteps metres away;
- ``zmp_weight`` 10: the ZMP stays near the sole centres (the paper's experiment 2) rather
  than on the rectangle's edges, which leaves the stabiliser room on the real foot;
- ``recovery_footstep_weight`` 2 while recovering from a push: at 10 the first step after a
  backward push landed short of the capture point (logged: 0.10 m back with the capture
  point 0.16 m back at its touchdown, the heel's CoP saturated, the next steps longer each);
  on a grid of pushes (``push_shares``) 2 recovers more than 10 on both robots, no case
  fewer (``docs/push_recovery.md``).
"""
