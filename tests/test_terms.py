"""Every reward and constraint term against values computed by hand on crafted states."""

from __future__ import annotations

import numpy as np
import pytest

from gcpo_cli.env import constraints as C
from gcpo_cli.env import rewards as R
from gcpo_cli.env.support import distance_to_support, zmp_cart_table

NOMINAL = np.array(
    [[[0.44, 0.25, -0.43], [0.44, -0.25, -0.43], [-0.44, 0.25, -0.43], [-0.44, -0.25, -0.43]]]
)
HALF = np.array([0.1, 0.08, 0.1])


def test_logistic_kernel():
    assert R.logistic_kernel(np.array([0.0]))[0] == pytest.approx(0.25)
    x = 0.7
    assert R.logistic_kernel(np.array([x]))[0] == pytest.approx(1 / (np.exp(x) + 2 + np.exp(-x)))
    assert R.logistic_kernel(np.array([-x]))[0] == pytest.approx(
        R.logistic_kernel(np.array([x]))[0]
    )


def test_reward_terms_by_hand():
    cmd = np.array([[0.5, 0.1, 0.2]])
    v = np.array([[0.8, -0.3, 0.0]])  # error (0.3, -0.4, 0): norm 0.5
    assert R.linear_velocity(v, cmd)[0] == pytest.approx(1 / (np.exp(0.5) + 2 + np.exp(-0.5)))
    w = np.array([[0.0, 0.0, 0.2]])
    assert R.angular_velocity(w, cmd)[0] == pytest.approx(0.25)
    tau = np.zeros((1, 12))
    tau[0, :3] = [1.0, 2.0, 3.0]
    assert R.torque(tau)[0] == pytest.approx(14.0)
    fv, fv_prev = np.zeros((1, 4, 3)), np.zeros((1, 4, 3))
    fv[0, 0] = [0.1, 0.2, 0.0]
    fv[0, 3] = [0.0, 0.0, 0.3]
    assert R.foot_acceleration(fv, fv_prev)[0] == pytest.approx(0.01 + 0.04 + 0.09)
    contact = np.array([[True, False, False, False]])
    assert R.foot_slip(fv, contact)[0] == pytest.approx(0.05)  # only the stance foot slips
    q, q_prev = np.ones((1, 12)), np.zeros((1, 12))
    assert R.smoothness(q, q_prev)[0] == pytest.approx(12.0)
    assert R.orientation(np.array([[0.1, -0.2, 2.5]]))[0] == pytest.approx(0.05)


def test_joint_speed_and_acceleration_terms():
    qd = np.zeros((1, 12))
    qd[0, 0], qd[0, 5] = 17.0, -16.0
    assert C.kappa_joint_speed(qd, 15.0)[0] == pytest.approx(4.0 + 1.0)
    assert C.rho_joint_speed(qd, 16.0)[0] == pytest.approx(1.0)
    assert C.eta_joint_speed(qd, 16.5)[0] and not C.eta_joint_speed(qd, 17.0)[0]
    qdd = np.zeros((1, 12))
    qdd[0, 11] = -310.0
    assert C.kappa_joint_acceleration(qdd, 300.0)[0] == pytest.approx(100.0)
    assert C.eta_joint_acceleration(qdd, 300.0)[0] and not C.eta_joint_acceleration(qdd, 400.0)[0]


def test_foot_outside_its_region():
    feet = NOMINAL.copy()
    feet[0, 2] += [0.0, 0.0, 0.15]  # LH foot 15 cm too high: outside a 10 cm box
    feet[0, 1] += [0.05, 0.0, 0.0]  # RF foot 5 cm forward: inside
    assert C.outside_region(feet, NOMINAL, HALF).tolist() == [[False, False, True, False]]
    assert C.kappa_foot_region(feet, NOMINAL, HALF)[0] == pytest.approx(0.15**2)
    assert C.rho_foot_region(feet, NOMINAL, HALF * 2)[0] == 0.0
    assert C.eta_foot_region(feet, NOMINAL, HALF)[0]
    assert not C.eta_foot_region(feet, NOMINAL, HALF * 2)[0]


def test_foot_clearance():
    height = np.array([[0.02, 0.0, 0.0, 0.08]])
    vel = np.zeros((1, 4, 3))
    vel[0, 0] = [1.0, 0.0, 0.0]  # swinging 6 cm below the desired 8 cm
    vel[0, 3] = [2.0, 0.0, 0.0]  # at the desired height: no cost
    assert C.rho_foot_clearance(height, vel, 0.08)[0] == pytest.approx(0.06**2)


def test_zmp_outside_a_known_polygon():
    feet_xy = np.array([[[0.4, 0.25], [0.4, -0.25], [-0.4, 0.25], [-0.4, -0.25]]])
    all_feet = np.array([[True, True, True, True]])
    three = np.array([[True, True, True, False]])  # triangle LF, RF, LH
    centre, corner = np.array([[0.0, 0.0]]), np.array([[-0.3, -0.2]])
    assert distance_to_support(centre, feet_xy, all_feet)[0] == 0.0
    assert distance_to_support(corner, feet_xy, all_feet)[0] == 0.0
    # the RH corner region is outside the triangle; its hypotenuse RF-LH is the line y = -0.625x,
    # so the distance of (-0.3, -0.2) is |0.625*(-0.3) + (-0.2)| / sqrt(1 + 0.625^2)
    expected = abs(0.625 * -0.3 - 0.2) / np.sqrt(1 + 0.625**2)
    assert distance_to_support(corner, feet_xy, three)[0] == pytest.approx(expected)
    diagonal = np.array([[True, False, False, True]])  # trot pair LF-RH: a segment
    assert distance_to_support(centre, feet_xy, diagonal)[0] == pytest.approx(0.0, abs=1e-12)
    one = np.array([[False, False, False, True]])
    assert distance_to_support(centre, feet_xy, one)[0] == pytest.approx(np.hypot(0.4, 0.25))
    assert np.isinf(distance_to_support(centre, feet_xy, np.zeros((1, 4), bool))[0])

    zmp = np.array([[0.6, 0.0]])
    com = np.array([[0.1, 0.0]])
    dist = distance_to_support(zmp, feet_xy, all_feet)
    assert dist[0] == pytest.approx(0.2)
    assert C.kappa_zmp(zmp, com, dist, margin=0.05)[0] == pytest.approx(0.25)
    assert C.kappa_zmp(zmp, com, dist, margin=0.3)[0] == 0.0
    assert C.eta_zmp(zmp, com, 0.4)[0] and not C.eta_zmp(zmp, com, 0.6)[0]


def test_cart_table_zmp():
    com = np.array([[0.0, 0.0, 0.5]])
    acc = np.array([[1.0, -2.0, 0.19]])
    # u = c_xy - c_z / (g + c''_z) c''_xy = -(0.5 / 10) (1, -2)
    np.testing.assert_allclose(zmp_cart_table(com, acc, np.array([9.81])), [[-0.05, 0.1]])


def test_two_feet_on_one_side_contact():
    left_pair = np.array([[True, False, True, False]])  # LF & LH
    right_pair = np.array([[False, True, False, True]])  # RF & RH
    trot = np.array([[True, False, False, True]])  # LF & RH: allowed
    three = np.array([[True, True, True, False]])  # >= 3 feet: allowed
    got = C.kappa_foot_contacts(np.concatenate([left_pair, right_pair, trot, three]))
    assert got.tolist() == [1.0, 1.0, 0.0, 0.0]
    counts = np.array([[False] * 4, [True, False, False, False], [True, True, False, False]])
    assert C.eta_foot_contacts(counts, 1).tolist() == [True, False, False]
    assert C.eta_foot_contacts(counts, 2).tolist() == [True, True, False]


def test_recovery_reward_on_return_to_feasible():
    bonus = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    prev = np.array([[0.5, 0.0, 0.3, 0.0, 1.0]])
    now = np.array([[0.0, 0.0, 0.1, 0.0, 0.0]])  # terms 0 and 4 recovered, term 2 still violated
    assert C.recovery_reward(now, prev, bonus)[0] == pytest.approx(17.0)


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _hull_distance_reference(p: np.ndarray, pts: np.ndarray) -> float:
    """Distance from p to the convex hull of pts, by the monotone chain and half-planes."""
    if len(pts) == 0:
        return np.inf
    pts = sorted(map(tuple, pts))
    if len(pts) == 1:
        return float(np.linalg.norm(p - pts[0]))

    def half(points):
        out = []
        for q in points:
            while (
                len(out) >= 2
                and _cross(np.subtract(out[-1], out[-2]), np.subtract(q, out[-2])) <= 0
            ):
                out.pop()
            out.append(q)
        return out

    hull = half(pts)[:-1] + half(pts[::-1])[:-1]
    edges = list(zip(hull, hull[1:] + hull[:1], strict=True))
    if len(hull) >= 3 and all(_cross(np.subtract(b, a), p - a) >= 0 for a, b in edges):
        return 0.0
    best = np.inf
    for a, b in edges if len(hull) >= 2 else []:
        a, b = np.asarray(a), np.asarray(b)
        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1)
        best = min(best, float(np.linalg.norm(p - (a + t * (b - a)))))
    return best


def test_support_distance_matches_a_reference_hull(rng):
    n = 400
    feet = rng.uniform(-0.5, 0.5, (n, 4, 2))
    contact = rng.random((n, 4)) < 0.7
    points = rng.uniform(-0.7, 0.7, (n, 2))
    got = distance_to_support(points, feet, contact)
    expected = [_hull_distance_reference(points[k], feet[k][contact[k]]) for k in range(n)]
    np.testing.assert_allclose(got, expected, atol=1e-9)
