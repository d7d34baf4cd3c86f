"""
The walking controller and the physics simulation in one process, without ROS.

The same core objects the two nodes run, on the same schedule: the planner cycle every
MPC sample (command filter, state feedback, MPC), the leg supervisor every servo period
(sampling, IK, balance feedback, servo compensation, limiter), the physics at 1 kHz. The
controller reads only what the simulator's sensors measure; the ground truth is logged
for evaluation. Faster than real time, deterministic: what the trials and tests use (the
ROS path is exercised by the ``mujoco_sim`` node and the demo).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Callable, Sequence

from mpc_walking.core.estimation.innovation_gate import innovation_gate
from mpc_walking.core.estimation.state_estimator import Contact, StateEstimate, StateEstimator
from mpc_walking.core.estimation.state_feedback import (
    ImuMeasurement,
    JointMeasurement,
    StateFeedback,
    StateFeedbackConfig,
)
from mpc_walking.core.geometry import yaw_rotation
from mpc_walking.core.legs.balance import TorsoAttitude
from mpc_walking.core.legs.leg_controller import (
    build_leg_supervisor,
    LEFT_LEG,
    LegControllerConfig,
    RIGHT_LEG,
)
from mpc_walking.core.planning.command_filter import CommandFilter, CommandLimits
from mpc_walking.core.planning.config import MpcConfig, ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.walk_plan import PlanStatus, WalkPlan
from mpc_walking.core.robot.leg_chain import LegSpec
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import Footstep, Side, VelocityCommand
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.schedule import Schedule
from mpc_walking.sim.simulator import SensorReading, Simulator
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
DEFAULT_URDF = Path(__file__).resolve().parents[2] / 'urdf' / 'op3_like.urdf'


@dataclass(frozen=True)
class Push:
    """
    A force on the torso (at its centre of mass, or through the robot's) for a while.

    :param time: when it starts [s].
    :param force: world force [N].
    :param duration: how long it acts [s].
    :param at_com: through the whole robot's CoM instead (no moment about it).
    """

    time: float
    force: FloatArray
    duration: float = 0.1
    at_com: bool = False

    @property
    def impulse(self) -> float:
        """Return the impulse's magnitude [N s]."""
        return float(np.linalg.norm(self.force)) * self.duration


_FEEDBACK = StateFeedbackConfig()


@dataclass(frozen=True)
class ControllerSetup:
    """
    The controller's configuration, as the nodes' parameters would give it.

    :param mpc: the MPC.
    :param limits: the command limits.
    :param legs: the servo-side controller.
    :param stance_width: the planner's stance at start-up [m].
    :param feedback_gain: blend gain of the measured CoM position into the MPC state, or
        None without state feedback [-].
    :param feedback_velocity_gain: the same for the CoM velocity [-].
    :param measurement_timeout: older measurements are not used [s].
    :param push_threshold: capture point error that starts a push recovery, or None [m].
    :param push_gain: the state feedback's blend gain when a push is detected [-].
    :param feedback_bias_time: time constant of the innovation's bias estimate, not blended
        in (0: none) [s].
    :param innovation_bound: the largest capture-point innovation blended in (0: no
        bound) [m].
    :param left_leg: the left leg's joints and sole frame in the URDF.
    :param right_leg: the right leg's.
    :param replan_period: how often a push is looked for between MPC samples (a re-plan at
        once when found), or None for only at the samples [s].
    """

    mpc: MpcConfig = field(default_factory=lambda: ROBOT_GAIT)
    limits: CommandLimits = field(default_factory=CommandLimits)
    legs: LegControllerConfig = field(
        default_factory=lambda: LegControllerConfig(joint_order=LEFT_LEG + RIGHT_LEG,
                                                    com_height=ROBOT_GAIT.com_height))
    stance_width: float = ROBOT_GAIT.foot_separation
    feedback_gain: float | None = _FEEDBACK.gain
    feedback_velocity_gain: float = _FEEDBACK.velocity_gain
    measurement_timeout: float = _FEEDBACK.timeout
    push_threshold: float | None = _FEEDBACK.push_threshold or None
    replan_period: float | None = None
    push_gain: float = _FEEDBACK.push_gain
    feedback_bias_time: float = _FEEDBACK.bias_time
    innovation_bound: float = _FEEDBACK.innovation_bound
    left_leg: LegSpec = LegSpec(LEFT_LEG, 'l_sole')
    right_leg: LegSpec = LegSpec(RIGHT_LEG, 'r_sole')


@dataclass
class WalkLog:
    """
    What a run recorded, one row per servo period (arrays after :meth:`finish`).

    :param time: [s].
    :param command: the scheduled command (forward, lateral, yaw rate).
    :param reference: the filtered reference the MPC got.
    :param true_com: ground-truth CoM, world [m].
    :param planned_com: the plan's CoM (sampled), world [m].
    :param planned_zmp: the plan's ZMP, world [m].
    :param cop: the measured centre of pressure, world [m] (NaN in the air).
    :param base_rpy: torso roll, pitch, yaw, ground truth [rad].
    :param soles: left and right sole positions, ground truth (2, 3) [m].
    :param contact_force: left and right vertical contact forces [N].
    :param joint_error: measured minus target joints [rad].
    :param limited: whether the limiter changed the command.
    :param states: the supervisor's state name.
    """

    time: list[float] = field(default_factory=list)
    command: list[tuple[float, float, float]] = field(default_factory=list)
    reference: list[tuple[float, float, float]] = field(default_factory=list)
    true_com: list[FloatArray] = field(default_factory=list)
    planned_com: list[FloatArray] = field(default_factory=list)
    planned_zmp: list[FloatArray] = field(default_factory=list)
    cop: list[FloatArray] = field(default_factory=list)
    base_rpy: list[FloatArray] = field(default_factory=list)
    soles: list[FloatArray] = field(default_factory=list)
    contact_force: list[FloatArray] = field(default_factory=list)
    joint_error: list[FloatArray] = field(default_factory=list)
    limited: list[bool] = field(default_factory=list)
    states: list[str] = field(default_factory=list)
    footsteps: list[tuple[float, Footstep]] = field(default_factory=list)
    modes: list[str] = field(default_factory=list)
    estimate_time: list[float] = field(default_factory=list)
    estimate_error: list[FloatArray] = field(default_factory=list)
    estimate_velocity_error: list[FloatArray] = field(default_factory=list)
    contact_agrees: list[bool] = field(default_factory=list)
    fell_at: float | None = None
    fallback_plans: int = 0
    feedback_faults: int = 0
    non_finite_commands: int = 0
    out_of_limit_commands: int = 0
    pushes_detected: int = 0
    replans_between_samples: int = 0


def rpy_of(xyzw: FloatArray) -> FloatArray:
    """Return roll, pitch, yaw (ZYX) of a quaternion (x, y, z, w) [rad]."""
    x, y, z, w = xyzw
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.array([roll, pitch, yaw])


class WalkingLoop:
    """
    Run the controller on the simulated robot.

    :param setup: the controller's configuration.
    :param sim_config: the simulated robot and world.
    :param urdf: the robot description (the controller's and the simulator's).
    """

    def __init__(self, setup: ControllerSetup | None = None,
                 sim_config: SimConfig | None = None, urdf: Path = DEFAULT_URDF) -> None:
        self.setup = setup or ControllerSetup()
        setup = self.setup
        self.sim = Simulator(urdf, sim_config, {'left': setup.left_leg.sole_frame,
                                                'right': setup.right_leg.sole_frame})
        model = RobotModel(str(urdf), setup.left_leg, setup.right_leg)
        self.model = model
        legs = self.setup.legs
        self.supervisor = build_leg_supervisor(model, legs)
        self.joint_order = legs.joint_order
        half = self.setup.stance_width / 2.0
        self.planner = WalkPlanner(self.setup.mpc, Footstep(0.0, half, 0.0, Side.LEFT),
                                   Footstep(0.0, -half, 0.0, Side.RIGHT))
        self.command_filter = CommandFilter(self.setup.limits)
        self.feedback = None
        setup = self.setup
        if setup.feedback_gain is not None:
            gate = innovation_gate(setup.feedback_bias_time, setup.innovation_bound,
                                   setup.mpc.omega)
            self.feedback = StateFeedback(StateEstimator(model), setup.feedback_gain,
                                          setup.measurement_timeout,
                                          setup.feedback_velocity_gain,
                                          setup.push_threshold, setup.push_gain, gate)
        self.sim.reset(dict(zip(self.joint_order, self.supervisor.standing)))
        self._sim_index = [self.sim.joint_names.index(n) for n in self.joint_order]

    def run(self, schedule: Schedule, stop_on_fall: bool = True,
            plans_until: float | None = None, pushes: Sequence[Push] = (),
            on_tick: Callable[[float, SensorReading], None] | None = None) -> WalkLog:
        """
        Run a command schedule and return the log.

        :param schedule: the commands.
        :param stop_on_fall: end the run at a fall.
        :param plans_until: the planner's plans stop reaching the legs from this time on (a
            planner that died), or None [s].
        :param pushes: forces on the torso during the run.
        :param on_tick: called every servo period with the time and the sensors (e.g. an
            odometry under test).
        :return: the log.
        """
        log = WalkLog()
        sim, supervisor = self.sim, self.supervisor
        servo_period = supervisor.config.period
        mpc_period = self.setup.mpc.sample_period
        per_plan = round(mpc_period / servo_period)
        per_check = (round(self.setup.replan_period / servo_period)
                     if self.setup.replan_period else 0)
        last_plan = 0.0
        steps = round(schedule.duration / servo_period)
        lower, upper = supervisor.limiter.lower, supervisor.limiter.upper
        reference = VelocityCommand(0.0, 0.0, 0.0)
        pending = sorted(pushes, key=lambda push: push.time)
        for k in range(steps):
            now = k * servo_period
            while pending and pending[0].time <= now + 1e-9:
                push = pending.pop(0)
                sim.push(push.force, push.duration, push.at_com)
            reading = sim.sensors()
            if on_tick is not None:
                on_tick(now, reading)
            if k % round(0.1 / servo_period) == 0:
                self.command_filter.receive(schedule.command_at(now), now)
            if k % per_plan == 0:
                reference = self.command_filter.update(now, mpc_period)
                if self.feedback is not None:
                    status = self.feedback.correct(self.planner, now, *self._measurements(
                        now, reading))
                    if status.is_fault:
                        log.feedback_faults += 1
                    elif self.feedback.estimate is not None:
                        self._record_estimate(log, now, self.feedback.estimate)
                self._deliver(log, self.planner.step(reference), now, plans_until)
                last_plan = now
            elif (per_check and k % per_check == 0 and self.feedback is not None
                  and self.feedback.check(self.planner, now, now - last_plan,
                                          *self._measurements(now, reading))):
                self._deliver(log, self.planner.step(reference), now, plans_until)
                last_plan = now
            measured = reading.positions[self._sim_index]
            attitude = TorsoAttitude.from_imu(reading.orientation, reading.angular_velocity)
            command = supervisor.tick(now, measured, attitude,
                                      reading.velocities[self._sim_index])
            if command is not None:
                if not np.all(np.isfinite(command.positions)):
                    log.non_finite_commands += 1
                elif np.any(command.positions < lower - 1e-9) or np.any(
                        command.positions > upper + 1e-9):
                    log.out_of_limit_commands += 1
                else:
                    sim.command(self.joint_order, command.positions)
            sim.step(servo_period)
            self._record(log, now, schedule, reference, measured, command)
            if sim.fallen():
                log.fell_at = now
                if stop_on_fall:
                    break
        if self.feedback is not None:
            log.pushes_detected = self.feedback.pushes
            log.replans_between_samples = self.feedback.replans
        return log

    @staticmethod
    def _measurements(now: float, reading: SensorReading
                      ) -> tuple[JointMeasurement, ImuMeasurement]:
        names = reading.joint_names
        return (JointMeasurement(now, dict(zip(names, reading.positions)),
                                 dict(zip(names, reading.velocities))),
                ImuMeasurement(now, reading.orientation, reading.angular_velocity))

    def _deliver(self, log: WalkLog, plan: WalkPlan, now: float,
                 plans_until: float | None) -> None:
        """Hand a plan to the legs (unless the planner is dead by then) and log it."""
        if plan.status is not PlanStatus.OPTIMAL:
            log.fallback_plans += 1
        if plans_until is None or now < plans_until:
            self.supervisor.receive(plan.trajectory)
        if plan.trajectory.steps:
            step = plan.trajectory.steps[0]
            # Kept as planned last before its touchdown (a re-plan may move it).
            if log.footsteps and abs(log.footsteps[-1][0] - step.touchdown) < 1e-6:
                log.footsteps[-1] = (step.touchdown, step.target)
            else:
                log.footsteps.append((step.touchdown, step.target))

    def _record_estimate(self, log: WalkLog, now: float, estimate: StateEstimate) -> None:
        # The truth in the same frame: the support sole's heading, from that sole.
        truth = self.sim.ground_truth()
        side = 'left' if estimate.support is Side.LEFT else 'right'
        heading = yaw_rotation(truth.sole_yaws[side])
        com = heading.T @ (truth.com - truth.soles[side])
        velocity = heading.T @ truth.com_velocity
        log.estimate_time.append(now)
        log.estimate_error.append(estimate.com - com)
        log.estimate_velocity_error.append(estimate.com_velocity - velocity)
        forces = {s: truth.feet[s].normal_force for s in ('left', 'right')}
        loaded = max(forces, key=lambda s: forces[s])
        if abs(forces['left'] - forces['right']) > 0.6 * sum(forces.values()):
            log.contact_agrees.append(side == loaded or estimate.contact is Contact.BOTH)

    def _record(self, log: WalkLog, now: float, schedule: Schedule, reference: VelocityCommand,
                measured: FloatArray, command: object) -> None:
        truth = self.sim.ground_truth()
        trajectory = self.supervisor.sampler.trajectory
        log.time.append(now)
        c = schedule.command_at(now)
        log.command.append((c.forward, c.lateral, c.yaw_rate))
        log.reference.append((reference.forward, reference.lateral, reference.yaw_rate))
        log.true_com.append(truth.com)
        if trajectory is not None:
            log.planned_com.append(trajectory.com(now)[0])
            log.planned_zmp.append(trajectory.zmp_at(now))
        else:
            log.planned_com.append(np.full(3, np.nan))
            log.planned_zmp.append(np.full(2, np.nan))
        log.cop.append(truth.cop)
        log.base_rpy.append(rpy_of(truth.base_orientation))
        log.soles.append(np.array([truth.soles['left'], truth.soles['right']]))
        log.contact_force.append(np.array([truth.feet['left'].normal_force,
                                           truth.feet['right'].normal_force]))
        positions = getattr(command, 'positions', None)
        log.joint_error.append(measured - positions if positions is not None
                               else np.zeros(len(measured)))
        log.limited.append(bool(getattr(command, 'limited', False)))
        log.states.append(self.supervisor.state.value)
        log.modes.append(self.planner.state.mode.value)
