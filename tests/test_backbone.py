"""The backbone (points along every module's arc), its frames and the tendon
routing, against module_tip_positions, a straight line at kappa = 0 and an arc's closed form
written here independently (numpy)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_states

import msrm_sym as ms

L = ms.RobotParams().length
R = ms.RobotParams().tendon_radius


@pytest.fixture(scope="module", params=["interpreted", "compiled"])
def model(request):
    return ms.SymbolicModel() if request.param == "interpreted" else ms.load()


def _arc(kappa: float, phi: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form constant-curvature arc (Webster & Jones): tip position and rotation
    Rz(phi) Ry(kappa length) Rz(-phi) in the arc's base frame (kappa != 0)."""
    theta = kappa * length
    c, s = np.cos(theta), np.sin(theta)
    pos = np.array([np.cos(phi) * (1 - c) / kappa, np.sin(phi) * (1 - c) / kappa, s / kappa])

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return pos, rz(phi) @ ry @ rz(-phi)


def test_backbone_at_s_1_is_the_module_tips(model):
    qs, _, _ = random_states(4, 20, seed=7, kappa_max=8.0)
    qs[0] = 0.0
    np.testing.assert_allclose(model.backbone(qs, 1.0), model.module_tip_positions(qs),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(model.backbone_frames(qs[3], 1.0)[-1],
                               model.tip_pose(qs[3])[:3, :3], atol=1e-15)


@pytest.mark.parametrize("chart", ["kappa_phi", "curvature_vector"])
def test_backbone_is_a_straight_line_at_zero_curvature(chart):
    model = ms.SymbolicModel(ms.RobotParams(), chart)
    q = np.array([0.0, 0.7, 0.0, -2.0]) if chart == "kappa_phi" else np.zeros(4)
    s = np.linspace(0, 1, 11)
    pts = model.backbone(q, s)
    assert pts.shape == (11, 2, 3)
    for i in range(2):
        want = np.column_stack([np.zeros(11), np.zeros(11), (i + s) * L])
        np.testing.assert_allclose(pts[:, i], want, rtol=0, atol=1e-16)
    # and arbitrarily close to it: no 0/0 at kappa = 1e-9
    near = model.backbone(np.array([1e-9, 0.0, 0.0, 0.0]), s)
    np.testing.assert_allclose(near, pts, atol=1e-10)


def test_backbone_follows_the_closed_form_arc():
    """Module 1 in its base frame, module 2 composed with module 1's tip frame; both charts
    (the curvature vector is (kappa cos phi, kappa sin phi))."""
    kappa1, phi1, kappa2, phi2 = 3.0, 0.4, -5.0, 2.5
    s = np.linspace(0.0, 1.0, 9)
    q_kp = np.array([kappa1, phi1, kappa2, phi2])
    q_cv = np.array([kappa1 * np.cos(phi1), kappa1 * np.sin(phi1),
                     kappa2 * np.cos(phi2), kappa2 * np.sin(phi2)])
    p1_tip, r1_tip = _arc(kappa1, phi1, L)
    want = np.empty((s.size, 2, 3))
    for k, sk in enumerate(s):
        if sk == 0:
            want[k, 0], want[k, 1] = 0.0, p1_tip
            continue
        want[k, 0] = _arc(kappa1, phi1, sk * L)[0]
        want[k, 1] = p1_tip + r1_tip @ _arc(kappa2, phi2, sk * L)[0]
    for chart, q in (("kappa_phi", q_kp), ("curvature_vector", q_cv)):
        got = ms.SymbolicModel(ms.RobotParams(), chart).backbone(q, s)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-15, err_msg=chart)
    # every point of module 1 is at distance 1/kappa from its centre of curvature
    centre = np.array([np.cos(phi1), np.sin(phi1), 0.0]) / kappa1
    np.testing.assert_allclose(np.linalg.norm(want[:, 0] - centre, axis=1), 1 / kappa1,
                               rtol=1e-13)


def test_tendon_routing_has_the_cable_lengths_of_eq_3(model):
    """The routing curve of every tendon, sampled finely, is as long as Eq. 3 says."""
    q = np.array([4.0, 0.9, -6.0, -2.2])
    s = np.linspace(0.0, 1.0, 4001)
    routes = model.tendon_routing(q, s)  # (K, n, 3 tendons, 3)
    lengths = np.linalg.norm(np.diff(routes, axis=0), axis=-1).sum(axis=0)
    np.testing.assert_allclose(lengths, model.cable_lengths(q), rtol=1e-7)
    # the routing holes sit at the tendon radius around the backbone
    offsets = routes - model.backbone(q, s)[:, :, None, :]
    np.testing.assert_allclose(np.linalg.norm(offsets, axis=-1), R, rtol=1e-12)


def test_backbone_rejects_a_bad_arc_length(model):
    with pytest.raises(ValueError, match=r"s \(normalised arc length\) must lie in \[0, 1\]"):
        model.backbone(np.zeros(4), [0.0, 1.5])
    with pytest.raises(ValueError, match="s must be a number or a non-empty 1-D array"):
        model.backbone(np.zeros(4), np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"q must have shape \(4,\)"):
        model.backbone(np.zeros(3), 0.5)
