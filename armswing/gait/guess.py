"""Starting points: a physically sensible nominal gait and seeded perturbations of it."""

from __future__ import annotations

import math

import numpy as np

from armswing.model.geometry import leg_angles, max_reach
from armswing.model.impact import relabel_permutation


def nominal_guess(problem, speed: float) -> np.ndarray:
    """A plausible step at ``speed``: the decision vector of a nominal gait.

    Step length grows with speed (``0.25 + 0.3 V`` m, within the configured
    bounds); the hip sits half-way between the ankles, 4 % short of the reachable
    height; trunk slightly forward; swing arms opposite to the legs (held and
    bound: with the trunk). Velocities just before impact are the mean rates
    over the step; at mid-step the stance leg is under the hip and the swing foot
    4 cm above the ground, flat.
    """
    b, lim, layout = problem.biped, problem.config.limits, problem.layout
    p = b.params
    L_t, L_f = p.tibia.length, p.femur.length
    d = float(np.clip(0.25 + 0.3 * speed, lim.step_length_min, lim.step_length_max))
    T = d / speed
    reach = 0.96 * max_reach(L_t, L_f, max(lim.knee_min_impact, 0.2))
    hip = np.array([d / 2, math.sqrt(max(reach**2 - (d / 2) ** 2, 0.25))])
    trunk = -0.05
    arms = {"swing": [0.25, -0.25], "held": [trunk, trunk], "bound": []}[problem.mode]
    q_minus = b.inverse_geometry(d, hip, trunk, arms)
    q_full = np.concatenate([[0.0], q_minus])
    q_ini = q_full[relabel_permutation(problem.n)]
    dq_minus = (q_minus - q_ini) / T

    # mid-step: hip above the stance ankle, swing ankle under the hip, raised
    h_p = p.foot.height
    hip_mid = np.array([0.0, h_p + hip[1]])
    q1, q2 = (float(v) for v in leg_angles(np.array([0.0, h_p]), hip_mid, L_t, L_f))
    q5, q4 = (float(v) for v in leg_angles(np.array([0.0, h_p + 0.04]), hip_mid, L_t, L_f))
    q_mid = np.array([q1, q2, trunk, q4, q5, 0.0, *([trunk, trunk] if problem.n == 8 else [])])

    x = np.empty(layout.size)
    idx = layout.unpack(np.arange(layout.size))
    x[idx.d], x[idx.hip], x[idx.trunk] = d, hip, trunk
    x[idx.arms] = arms
    x[idx.dq_minus], x[idx.q_mid] = dq_minus, q_mid
    return x


def perturbation_scale(layout) -> np.ndarray:
    """Per-entry scale of the random perturbations (multiplied by ``solver.spread``).

    m for ``d`` and the hip, rad for the angles, rad/s for the rates.
    """
    scale = np.empty(layout.size)
    idx = layout.unpack(np.arange(layout.size))
    scale[idx.d], scale[idx.hip], scale[idx.trunk] = 1.0, 0.5, 1.0
    scale[idx.arms] = 3.0
    scale[idx.dq_minus], scale[idx.q_mid] = 10.0, 2.0
    return scale


def starting_points(problem, speed: float, starts: int, seed: int, spread: float) -> list:
    """``starts`` deterministic starting points: the nominal gait, then perturbations.

    A perturbed point is redrawn (same generator, so still deterministic) until the
    hip is within reach of both legs and the problem evaluates to finite numbers;
    after 20 draws the perturbation is halved.
    """
    rng = np.random.default_rng(seed)
    x0 = nominal_guess(problem, speed)
    lbx, ubx = problem.variable_bounds()
    scale = perturbation_scale(problem.layout)
    points = [x0]
    boundary = problem.boundary_function()
    while len(points) < starts:
        amp = spread
        for attempt in range(200):
            x = np.clip(x0 + amp * scale * rng.standard_normal(x0.size), lbx, ubx)
            if np.all(np.isfinite(np.array(boundary(x=x, V=speed)["g_impact"]))):
                break
            if attempt % 20 == 19:
                amp /= 2
        points.append(x)
    return points
