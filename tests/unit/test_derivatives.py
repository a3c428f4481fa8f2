"""SPH estimates of div v, curl v and grad P of smooth fields on a lattice (Phantom's test style:
compare with the analytic derivatives, and check second-order convergence with resolution)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import lattice_box, sim_from_particles

TWO_PI = 2.0 * np.pi


def _velocity(x):
    X, Y, Z = (TWO_PI * x[:, k] for k in range(3))
    v = np.stack([np.sin(X) * np.cos(Y), np.sin(Z), np.cos(X)], axis=1)
    div = TWO_PI * np.cos(X) * np.cos(Y)
    curl = np.stack(
        [-TWO_PI * np.cos(Z), TWO_PI * np.sin(X), TWO_PI * np.sin(X) * np.sin(Y)], axis=1
    )
    return v, div, curl


def _pressure(x, dim):
    X, Y = TWO_PI * x[:, 0], TWO_PI * x[:, 1]
    if dim == 2:
        P = 1.0 + 0.1 * np.sin(X) * np.cos(Y)
        grad = (
            0.1 * TWO_PI * np.stack([np.cos(X) * np.cos(Y), -np.sin(X) * np.sin(Y), 0 * X], axis=1)
        )
    else:
        Z = TWO_PI * x[:, 2]
        P = 1.0 + 0.1 * np.sin(X) * np.cos(Y) * np.cos(Z)
        grad = (
            0.1
            * TWO_PI
            * np.stack(
                [
                    np.cos(X) * np.cos(Y) * np.cos(Z),
                    -np.sin(X) * np.sin(Y) * np.cos(Z),
                    -np.sin(X) * np.cos(Y) * np.sin(Z),
                ],
                axis=1,
            )
        )
    return P, grad


def _velocity_errors(n, tmp_path):
    p, box = lattice_box(3, n, lattice="cubic")
    p.v[:], div, curl = _velocity(p.x)
    sim = sim_from_particles(p, box, tmp_path)
    sim.compute_density(curl=True)
    q = sim.particles
    _, div, curl = _velocity(q.x)
    e_div = np.max(np.abs(q.divv - div)) / TWO_PI
    e_curl = np.max(np.abs(q.curlv - curl)) / TWO_PI
    return e_div, e_curl


def test_div_and_curl_v(tmp_path):
    e16 = _velocity_errors(16, tmp_path)
    e32 = _velocity_errors(32, tmp_path)
    # O((k h)^2) errors: k h = 2 pi hfact / n = 0.47 at n = 16 (measured 0.061, 0.016)
    assert e16[0] < 0.07 and e16[1] < 0.07, e16
    assert e32[0] < 0.02 and e32[1] < 0.02, e32
    # second order: halving h cuts the error by ~4
    assert e32[0] < 0.3 * e16[0] and e32[1] < 0.3 * e16[1], (e16, e32)


def _grad_p_error(dim, n, tmp_path):
    p, box = lattice_box(dim, n, lattice="cubic")
    gamma = 5.0 / 3.0
    P, _ = _pressure(p.x, dim)
    p.u[:] = P / ((gamma - 1.0) * 1.0)  # rho = 1 on the lattice
    sim = sim_from_particles(p, box, tmp_path, hydro={"gamma": gamma})
    sim.compute_derivatives()
    q = sim.particles
    # the lattice density is uniform, so -grad P / rho with the measured rho
    _, grad = _pressure(q.x, dim)
    expect = -grad / q.rho[:, None]
    return np.max(np.abs(q.a - expect)) / (0.1 * TWO_PI)


@pytest.mark.parametrize("dim,n", [(2, 16), (3, 16)])
def test_grad_p(dim, n, tmp_path):
    e1 = _grad_p_error(dim, n, tmp_path)
    e2 = _grad_p_error(dim, 2 * n, tmp_path)
    assert e1 < 0.1, e1  # measured 0.064 (2D, n = 32) and 0.087 (3D, n = 16)
    assert e2 < 0.3 * e1, (e1, e2)
