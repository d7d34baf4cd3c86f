"""The horizon prediction matrices equal step-by-step simulation of the exact model."""

from mpc_walking.core.planning.lipm import LipmAxis, PredictionMatrices
import numpy as np


def test_prediction_equals_step_by_step_simulation():
    rng = np.random.default_rng(0)
    axis = LipmAxis(0.1, 0.24, 9.81)
    pred = PredictionMatrices.build(axis, 30)
    for _ in range(5):
        state = rng.normal(size=3)
        jerks = rng.normal(scale=5.0, size=30)
        simulated = []
        x = state.copy()
        for jerk in jerks:
            x = axis.step(x, jerk)
            simulated.append(x)
        simulated = np.array(simulated)
        np.testing.assert_allclose(pred.p_s @ state + pred.p_u @ jerks, simulated[:, 0],
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(pred.v_s @ state + pred.v_u @ jerks, simulated[:, 1],
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(pred.a_s @ state + pred.a_u @ jerks, simulated[:, 2],
                                   rtol=0, atol=1e-12)
        zmp = simulated[:, 0] - 0.24 / 9.81 * simulated[:, 2]
        np.testing.assert_allclose(pred.z_s @ state + pred.z_u @ jerks, zmp, rtol=0, atol=1e-12)


def test_discretisation_is_exact_against_continuous_evaluation():
    axis = LipmAxis(0.1, 0.24, 9.81)
    state = np.array([0.1, -0.3, 2.0])
    np.testing.assert_allclose(axis.step(state, 7.0), axis.evaluate(state, 7.0, 0.1),
                               rtol=0, atol=1e-15)
    # Ten small constant-jerk steps give the same result as one sample.
    x = state.copy()
    for _ in range(10):
        x = axis.evaluate(x, 7.0, 0.01)
    np.testing.assert_allclose(x, axis.step(state, 7.0), rtol=0, atol=1e-12)
