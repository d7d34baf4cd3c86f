"""The innovation gate takes a persistent bias out per support foot and bounds the rest."""

from types import SimpleNamespace

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.estimation.innovation_gate import innovation_gate, InnovationGate
from mpc_walking.core.estimation.state_feedback import (
    ImuMeasurement,
    JointMeasurement,
    StateFeedback,
)
from mpc_walking.core.geometry import rotate_planar
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import Footstep, Side, VelocityCommand
import numpy as np
import pytest

OMEGA = ROBOT_GAIT.omega
LEFT, RIGHT = Footstep(0.0, 0.05, 0.0, Side.LEFT), Footstep(0.0, -0.05, 0.0, Side.RIGHT)


def _capture(innovation):
    return float(np.hypot(*(innovation.position + innovation.velocity / OMEGA)))


def test_a_persistent_disagreement_is_taken_out_and_a_new_one_passes():
    gate = InnovationGate(bias_time=1.0, bound=0.0, omega=OMEGA)
    offset = np.array([0.015, -0.004])
    first = gate.admit(offset, np.zeros(2), 0.1, Side.LEFT, 0.0)
    np.testing.assert_allclose(first.position, 0.9 * offset)   # a new error passes
    for _ in range(100):
        last = gate.admit(offset, np.zeros(2), 0.1, Side.LEFT, 0.0)
    assert np.hypot(*last.position) < 1e-4 * np.hypot(*offset)
    # A push on top of the bias passes (nearly) whole.
    push = gate.admit(offset + np.array([0.03, 0.0]), np.zeros(2), 0.1, Side.LEFT, 0.0)
    np.testing.assert_allclose(push.position, [0.027, 0.0], atol=1e-4)


def test_the_bias_is_kept_per_support_foot_in_its_sole_frame():
    gate = InnovationGate(bias_time=0.5, bound=0.0, omega=OMEGA)
    in_sole = {Side.LEFT: np.array([0.0, 0.01]), Side.RIGHT: np.array([0.0, -0.01])}
    yaw = 0.0
    for _ in range(100):   # walking and turning: the lateral bias mirrors with the foot
        for side in Side:
            yaw += 0.05
            last = gate.admit(rotate_planar(yaw, in_sole[side]), np.zeros(2), 0.1, side, yaw)
    assert np.hypot(*last.position) < 1e-4
    np.testing.assert_allclose(gate.bias[Side.RIGHT][0], in_sole[Side.RIGHT], atol=1e-4)
    # One estimate for both feet would have averaged it to nothing and passed it all.
    single = InnovationGate(bias_time=0.5, bound=0.0, omega=OMEGA)
    for _ in range(100):
        for side in Side:
            last = single.admit(in_sole[side], np.zeros(2), 0.1, Side.LEFT, 0.0)
    assert np.hypot(*last.position) > 0.005


def test_the_bound_scales_the_innovation_and_keeps_its_direction():
    gate = InnovationGate(bias_time=0.0, bound=0.02, omega=OMEGA)
    position, velocity = np.array([0.01, 0.0]), np.array([0.0, 0.5])
    admitted = gate.admit(position, velocity, 0.1, Side.RIGHT, 0.3)
    assert admitted.bounded and gate.bounded == 1
    assert _capture(admitted) == pytest.approx(0.02)
    scale = admitted.position[0] / position[0]
    np.testing.assert_allclose(admitted.velocity, scale * velocity)
    small = gate.admit(0.1 * position, np.zeros(2), 0.1, Side.RIGHT, 0.3)
    assert not small.bounded
    np.testing.assert_allclose(small.position, 0.1 * position)


@pytest.mark.parametrize('bias_time, bound', [(-1.0, 0.0), (0.0, -0.01), (float('nan'), 0.0)])
def test_bad_settings_are_refused(bias_time, bound):
    with pytest.raises(ConfigError):
        InnovationGate(bias_time, bound, OMEGA)


def test_no_gate_when_both_are_off():
    assert innovation_gate(0.0, 0.0, OMEGA) is None
    assert isinstance(innovation_gate(1.0, 0.0, OMEGA), InnovationGate)


class _BiasedLegs:
    """Legs reporting the CoM a fixed offset from the plan's, in the support sole's frame."""

    def __init__(self, planner, offset):
        self.planner, self.offset = planner, offset

    def estimate(self, positions, velocities, orientation, angular_velocity):
        state = self.planner.state
        foot = state.planned_foot(state.support.side)
        com = rotate_planar(-foot.yaw, self.planner.com_state[0] - foot.position) + self.offset
        return SimpleNamespace(contact=None, support=state.support.side,
                               com=np.array([*com, 0.22]),
                               com_velocity=np.array([*rotate_planar(
                                   -foot.yaw, self.planner.com_state[1]), 0.0]),
                               other_sole=np.zeros(3), other_yaw=0.0)


def _drift(gate):
    """Return how far a biased measurement moves the plan's CoM over 4 s of standing [m]."""
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    feedback = StateFeedback(_BiasedLegs(planner, np.array([0.01, 0.0])), 0.3, 1.0, 0.3,
                             gate=gate)
    start = planner.com_state[0].copy()
    joints = JointMeasurement(0.0, {}, {})
    imu = ImuMeasurement(0.0, np.array([0.0, 0.0, 0.0, 1.0]))
    for _ in range(40):
        feedback.correct(planner, 0.0, joints, imu)
        planner.step(VelocityCommand())
    return float(np.hypot(*(planner.com_state[0] - start)))


def test_a_persistent_bias_does_not_integrate_into_the_plan():
    # Without the gate each cycle blends 30 % of the 1 cm the legs report, again and again.
    assert _drift(None) > 0.05
    # With it the plan takes at most gain x bias_time / dt of it in all (0.75 cm), no more.
    gated = _drift(InnovationGate(bias_time=0.25, bound=0.0, omega=OMEGA))
    assert 0.003 < gated < 0.0075
