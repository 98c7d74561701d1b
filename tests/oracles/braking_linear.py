"""The braking model's state Jacobian by central differences of the native
state derivative (inputs r held at zero): the linearisation the mode tests use."""
import numpy as np


def state_jacobian(model, y, q_guess):
    """d y'/d y at the reduced state y (projections warm-started from q_guess)."""
    J = np.empty((y.size, y.size))
    zero = np.zeros(3)
    for k in range(y.size):
        h = 1e-7 * max(1.0, abs(y[k]))
        e = np.zeros(y.size)
        e[k] = h
        J[:, k] = (model.native.state_derivative(y + e, model.p, zero, q_guess)[0]
                   - model.native.state_derivative(y - e, model.p, zero, q_guess)[0]) / (2 * h)
    return J
