#!/usr/bin/env python3
"""Issue 33: why the filament's point spacing converges at first order. A stand-alone model,
sharing no code with ibsweep: a seeded free filament (the scene's seed, tangent angles at the
link midpoints) relaxes in still fluid under the same discrete bending energy
Kb/2 Σ|X_{i+1} − 2X_i + X_{i−1}|²/ds³, by linearised backward Euler, moved either by a chain
of 2D regularized Stokeslets (Cortez 2001's blob, ε = 2/128) or by a local drag ζ per unit
length (end points carrying half a cell). Prints β at the mid-point and its change per halving
of ds, and the observed order. The last ladders add ibsweep's `bending_trapezoid` end terms
½|2X_0 − 5X_1 + 4X_2 − X_3|²/ds³ (the trapezoid rule over the whole length), written here
anew from that formula. Needs numpy.

usage: scripts/chain_order.py
"""
import numpy as np

L, KB, A = 0.1, 0.005, 0.05


def seed(n):
    ds = L / (n - 1)
    xi = (np.arange(1, n) - 0.5) / (n - 1) - 0.5
    phi = np.arctan(-np.pi * A * np.sin(np.pi * xi))
    x = np.zeros((n, 2))
    x[1:, 0] = np.cumsum(ds * np.cos(phi))
    x[1:, 1] = np.cumsum(ds * np.sin(phi))
    return x


def blob_mobility(x, eps, mu=1.0):
    n = len(x)
    d = x[:, None, :] - x[None, :, :]
    r = np.sqrt((d ** 2).sum(-1) + eps ** 2)
    a = -(np.log(r + eps) - eps * (r + 2 * eps) / ((r + eps) * r))
    b = (r + 2 * eps) / ((r + eps) ** 2 * r)
    m = np.zeros((2 * n, 2 * n))
    for p in range(2):
        for q in range(2):
            m[p::2, q::2] = (a * (p == q) + b * d[:, :, p] * d[:, :, q]) / (4 * np.pi * mu)
    return m


def cells(n):
    """The length each point stands for: ds, half of it at the two ends."""
    w = np.full(n, L / (n - 1))
    w[0] = w[-1] = 0.5 * w[0]
    return w


def local_mobility(n, zeta):
    return np.kron(np.diag(1.0 / (zeta * cells(n))), np.eye(2))


def beta(x):
    n = len(x)
    mid = x[(n - 1) // 2]
    a, b = x[0] - mid, x[-1] - mid
    return np.degrees(np.arctan2(abs(a[0] * b[1] - a[1] * b[0]), a @ b))


def with_local(m_blob, n, m):
    return m_blob + np.kron(np.diag(m / cells(n)), np.eye(2))


def relax_state(n, mobility, t_end, dt=1e-4, trapezoid=False):
    """Positions and bending forces (n × 2) at t_end."""
    ds = L / (n - 1)
    x = seed(n)
    d2 = np.zeros((n - 2, n))
    for i in range(n - 2):
        d2[i, i:i + 3] = [1.0, -2.0, 1.0]
    k1 = -KB / ds ** 3 * (d2.T @ d2)
    if trapezoid:
        # half-weight one-sided curvature at both end points
        e = np.zeros(n)
        e[:4] = [2.0, -5.0, 4.0, -1.0]
        for end in (e, e[::-1]):
            k1 -= 0.5 * KB / ds ** 3 * np.outer(end, end)
    step = np.linalg.inv(np.eye(2 * n) - dt * mobility(x) @ np.kron(k1, np.eye(2)))
    v = x.reshape(-1)
    for _ in range(int(round(t_end / dt))):
        v = step @ v
    x = v.reshape(n, 2)
    return x, k1 @ x


def relax(n, mobility, t_end, dt=1e-4, trapezoid=False):
    return beta(relax_state(n, mobility, t_end, dt, trapezoid)[0])


def ladder(label, mobility, t_end, trapezoid=False, ns=(21, 41, 81, 161)):
    b = [relax(n, mobility, t_end, trapezoid=trapezoid) for n in ns]
    d = [b[i] - b[i + 1] for i in range(len(b) - 1)]
    orders = [np.log2(abs(d[i] / d[i + 1])) for i in range(len(d) - 1)]
    print(f"{label}: β = " + ", ".join(f"{v:.5f}" for v in b) + " "
          f"(N = {', '.join(map(str, ns))}); changes " + ", ".join(f"{v:.5f}" for v in d)
          + "; observed order "
          + ", ".join(f"{v:.2f}" for v in orders))


if __name__ == "__main__":
    eps = 2.0 / 128.0
    ladder("regularized-Stokeslet chain, t = 0.05", lambda x: blob_mobility(x, eps), 0.05)
    ladder("local drag ζ = 2e4, t = 0.05", lambda x: local_mobility(len(x), 2e4), 0.05)
    for m in (1e-4, 1e-3):
        ladder(f"chain + local mobility {m:g}, t = 0.05",
               lambda x, m=m: with_local(blob_mobility(x, eps), len(x), m), 0.05)
    ends = [relax_state(n, lambda x: blob_mobility(x, eps), 0.05)[1][0, 1] for n in (21, 41, 81, 161)]
    print("chain: normal force on the end point at t = 0.05, N = 21, 41, 81, 161: "
          + ", ".join(f"{f:.3f}" for f in ends))
    long = (21, 41, 81, 161, 321, 641)
    ladder("chain, interior bending (thesis), t = 0.05", lambda x: blob_mobility(x, eps), 0.05,
           ns=long)
    ladder("chain, trapezoid end terms, t = 0.05", lambda x: blob_mobility(x, eps), 0.05,
           trapezoid=True, ns=long)
