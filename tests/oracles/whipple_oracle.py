"""An independent numpy model of the crowned Whipple bicycle: a test oracle.

Nothing here goes through ``codegen/`` or sympy. The geometry is written
from Meijaard et al. (2007)'s upright description with rotation matrices
(the front frame turns about the steer axis through its ground point, not
from a steer-axis frame as in the codegen), a toroidal tyre touches the
ground at the lowest point of its torus, and the equations of motion are
Lagrange's,

    M(q) q'' + (dM/dt) q' - dT/dq + dV/dq = Q + A(q)^T lam,    A(q) q' = 0,

with T and V summed over the four bodies. Velocity maps, constraint
gradients and dV/dq are taken by complex step (exact to rounding: every
function here is analytic in q); dT/dq, (dM/dt) q' and (dA/dt) q' are
central differences of M and A (about 1e-9 relative).

Conventions are Meijaard's and the package's: x forward, y right, z down;
q = [x, y, z, yaw, roll, pitch, theta_R, steer, theta_F] (rear contact,
rear frame z-x-y angles, wheel and steer angles), inputs r = [T_roll,
T_steer, T_R]. Parameters are a dict with Meijaard's names plus rcR, rcF.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, minimize

DOWN = np.array([0.0, 0.0, 1.0])
STEP = 1e-30  # complex step


def rot(axis, angle):
    """Right-handed rotation by ``angle`` about coordinate ``axis`` (0, 1, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.zeros((3, 3), dtype=np.result_type(angle, float))
    R[axis, axis] = 1.0
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def in_plane_down(axle):
    """Unit vector of the wheel plane (normal ``axle``) pointing most downwards."""
    projected = DOWN - (DOWN @ axle) * axle
    return projected / np.sqrt(projected @ projected)


def tyre_contact(centre, axle, r, rc):
    """Lowest point of the torus: the tube circle's lowest point, then rc down."""
    return centre + (r - rc) * in_plane_down(axle) + rc * DOWN


def lowest_point_by_search(centre, axle, r, rc):
    """The torus point of largest z, found numerically over the surface.

    Surface: centre + rho(a) (r - rc + rc cos b) + rc sin b axle, with rho(a)
    the in-plane unit vector at angle a, and b where that radial distance is
    not negative (for rc > r the barrel: the arc through the equator, not
    the spindle torus' inner sheet); a plain check of ``tyre_contact``.
    """
    b_max = np.pi if rc <= r / 2 else np.arccos((rc - r) / rc)
    e1 = np.cross(axle, DOWN)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axle, e1)

    def point(ab):
        a, b = ab
        rho = np.cos(a) * e1 + np.sin(a) * e2
        return centre + rho * (r - rc + rc * np.cos(b)) + rc * np.sin(b) * axle

    def neg_height(ab):
        a, b = ab
        rho = np.cos(a) * e1 + np.sin(a) * e2
        drho = -np.sin(a) * e1 + np.cos(a) * e2
        z = point(ab)[2]
        grad = [drho[2] * (r - rc + rc * np.cos(b)),
                -rc * np.sin(b) * rho[2] + rc * np.cos(b) * axle[2]]
        return -z, -np.array(grad)

    grid = [(a, b) for a in np.linspace(-np.pi, np.pi, 25) for b in np.linspace(-b_max, b_max, 25)]
    start = min(grid, key=lambda ab: neg_height(ab)[0])
    best = minimize(neg_height, start, jac=True, method="L-BFGS-B",
                    bounds=[(None, None), (-b_max, b_max)], options={"gtol": 1e-15, "ftol": 1e-16})
    assert b_max == np.pi or abs(best.x[1]) < b_max, "lowest point on the rim of the barrel"
    return point(best.x)


class Bicycle:
    """Kinematics, energies and Lagrange's equations from one parameter dict."""

    def __init__(self, params: dict):
        self.p = {k: float(v) for k, v in params.items()}
        p = self.p
        lam = p["lam"]
        self.masses = np.array([p["mR"], p["mB"], p["mH"], p["mF"]])
        self.inertias = [
            np.diag([p["IRxx"], p["IRyy"], p["IRxx"]]),
            np.array([[p["IBxx"], 0, p["IBxz"]], [0, p["IByy"], 0], [p["IBxz"], 0, p["IBzz"]]]),
            np.array([[p["IHxx"], 0, p["IHxz"]], [0, p["IHyy"], 0], [p["IHxz"], 0, p["IHzz"]]]),
            np.diag([p["IFxx"], p["IFyy"], p["IFxx"]]),
        ]
        # Upright points relative to the rear wheel centre, rear-frame axes
        # (Meijaard's origin, the rear contact, is at (0, 0, rR) from it).
        up = np.array([0.0, 0.0, p["rR"]])
        self.rel_B = np.array([p["xB"], 0.0, p["zB"]]) + up
        self.rel_H = np.array([p["xH"], 0.0, p["zH"]]) + up
        self.rel_F = np.array([p["w"], 0.0, -p["rF"]]) + up
        self.rel_axis = np.array([p["w"] + p["c"], 0.0, 0.0]) + up  # steer axis at the ground
        self.lam = lam

    # -- geometry -----------------------------------------------------------
    def pose(self, q):
        """Positions and orientations of everything at coordinates ``q``."""
        p = self.p
        x, y, z, yaw, roll, pitch, thR, steer, thF = q
        R_rear = rot(2, yaw) @ rot(0, roll) @ rot(1, pitch)
        # The front frame turns by ``steer`` about the steer axis (tilted back lam).
        turn = rot(1, self.lam) @ rot(2, steer) @ rot(1, -self.lam)
        R_front = R_rear @ turn
        rear_axle = R_rear[:, 1]
        rear_contact = np.array([x, y, z])
        # Rear wheel centre: up from the contact by rc, then r - rc in the wheel plane.
        rear_centre = rear_contact - p["rcR"] * DOWN - (p["rR"] - p["rcR"]) * in_plane_down(rear_axle)
        axis_point = rear_centre + R_rear @ self.rel_axis

        def front_point(rel):
            return axis_point + R_front @ (rel - self.rel_axis)

        front_centre = front_point(self.rel_F)
        front_axle = R_front[:, 1]
        return {
            "positions": [rear_centre, rear_centre + R_rear @ self.rel_B,
                          front_point(self.rel_H), front_centre],
            "rotations": [R_rear @ rot(1, thR), R_rear, R_front, R_front @ rot(1, thF)],
            "rear_contact": rear_contact,
            "front_contact": tyre_contact(front_centre, front_axle, p["rF"], p["rcF"]),
            "rear_centre": rear_centre, "front_centre": front_centre,
            "rear_axle": rear_axle, "front_axle": front_axle,
            "heading": rot(2, yaw),
        }

    def potential(self, q):
        heights = np.array([pos[2] for pos in self.pose(q)["positions"]])
        return -self.p["g"] * self.masses @ heights

    def holonomic(self, q):
        pose = self.pose(q)
        return np.array([pose["rear_contact"][2], pose["front_contact"][2]])

    # -- derivatives --------------------------------------------------------
    @staticmethod
    def jacobian(f, q):
        """d f / d q by complex step; f maps q to an array."""
        q = np.asarray(q, dtype=float)
        cols = []
        for k in range(q.size):
            dq = q.astype(complex)
            dq[k] += 1j * STEP
            cols.append(np.imag(f(dq)) / STEP)
        return np.stack(cols, axis=-1)

    def _velocity_maps(self, q):
        """Per body: mass-centre velocity map J (3x9) and angular velocity map W (3x9)."""
        J = [self.jacobian(lambda qq, i=i: self.pose(qq)["positions"][i], q) for i in range(4)]
        dR = [self.jacobian(lambda qq, i=i: self.pose(qq)["rotations"][i], q) for i in range(4)]
        R = self.pose(q)["rotations"]
        W = []
        for i in range(4):
            # omega~ = R' R^T; its axial vector per coordinate rate.
            S = np.einsum("abk,cb->kac", dR[i], R[i])
            W.append(np.stack([S[:, 2, 1], S[:, 0, 2], S[:, 1, 0]]))
        return J, W, R

    def mass_matrix(self, q):
        J, W, R = self._velocity_maps(q)
        M = np.zeros((9, 9))
        for m, I, Ji, Wi, Ri in zip(self.masses, self.inertias, J, W, R):
            M += m * Ji.T @ Ji + Wi.T @ (Ri @ I @ Ri.T) @ Wi
        return M

    def constraint_matrix(self, q):
        """A(q): holonomic gradients, then tyre material-point velocities
        along the heading x and y (rear, front) per unit coordinate rate."""
        rows = [self.jacobian(self.holonomic, q)]
        J_c = {side: self.jacobian(lambda qq, s=side: self.pose(qq)[s + "_centre"], q)
               for side in ("rear", "front")}
        _, W, _ = self._velocity_maps(q)
        pose = self.pose(q)
        heading = pose["heading"]
        for side, wheel in (("rear", 0), ("front", 3)):
            arm = pose[side + "_contact"] - pose[side + "_centre"]
            v_point = J_c[side] + np.cross(W[wheel].T, arm).T  # 3x9
            rows.append(heading[:, :2].T @ v_point)
        return np.vstack(rows)

    # -- equations of motion --------------------------------------------------
    def equations(self, q, qd, r=(0.0, 0.0, 0.0), h=1e-5):
        """M, F = Q - (dM/dt) q' + dT/dq - dV/dq, A and (dA/dt) q'."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        M = self.mass_matrix(q)
        Mdot = (self.mass_matrix(q + h * qd) - self.mass_matrix(q - h * qd)) / (2 * h)
        # dT/dq_k = 1/2 q'^T dM/dq_k q': central differences per coordinate
        dT = np.array([qd @ ((self.mass_matrix(q + h * e) - self.mass_matrix(q - h * e)) / (2 * h)) @ qd
                       for e in np.eye(9)]) / 2
        dV = self.jacobian(self.potential, q)
        T_roll, T_steer, T_R = r
        Q = np.zeros(9)
        Q[4], Q[6], Q[7] = T_roll, T_R, T_steer
        F = Q - Mdot @ qd + dT - dV
        A = self.constraint_matrix(q)
        Adot_qd = (self.constraint_matrix(q + h * qd) - self.constraint_matrix(q - h * qd)) @ qd / (2 * h)
        return M, F, A, Adot_qd

    def accelerations(self, q, qd, r=(0.0, 0.0, 0.0), equations=None):
        """(q'', lam) from [[M, A^T], [A, 0]] [q''; -lam] = [F; -(dA/dt) q']
        (``equations``: the output of ``equations(q, qd, r)`` if at hand)."""
        M, F, A, c = self.equations(q, qd, r) if equations is None else equations
        n, m = M.shape[0], A.shape[0]
        K = np.block([[M, A.T], [A, np.zeros((m, m))]])
        sol = np.linalg.solve(K, np.concatenate([F, -c]))
        return sol[:n], -sol[n:]

    # -- upright statics -------------------------------------------------------
    def pitch_on_ground(self, roll, steer):
        """Pitch putting the front contact on the ground (rear contact at the origin)."""
        def front_height(pitch):
            return self.holonomic(np.array([0, 0, 0, 0, roll, pitch, 0, steer, 0.0]))[1]
        return brentq(front_height, -0.5, 0.5, xtol=1e-17, rtol=8.9e-16)

    def reduced_potential(self, roll, steer):
        """V on the constraint manifold, as a function of roll and steer alone."""
        pitch = self.pitch_on_ground(roll, steer)
        return self.potential(np.array([0, 0, 0, 0, roll, pitch, 0, steer, 0.0]))

    def gravity_stiffness(self, h=2e-3):
        """Hessian of the reduced potential at upright (= g K0 of Meijaard's
        form), by central differences extrapolated (Richardson) to h -> 0."""
        def hessian(step):
            V = lambda a, b: self.reduced_potential(a * step, b * step)
            V0 = V(0, 0)
            hrr = (V(1, 0) - 2 * V0 + V(-1, 0)) / step ** 2
            hss = (V(0, 1) - 2 * V0 + V(0, -1)) / step ** 2
            hrs = (V(1, 1) - V(1, -1) - V(-1, 1) + V(-1, -1)) / (4 * step ** 2)
            return np.array([[hrr, hrs], [hrs, hss]])
        return (4 * hessian(h / 2) - hessian(h)) / 3
