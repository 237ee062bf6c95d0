#!/usr/bin/env python3
"""The Python peer of bench/startup.sh: one Cartesian DMP fitted to one demo and run again, in
plain NumPy, in one process (issue 18, item 2).

What it is: a straightforward NumPy implementation of the same model cdmp fits (Ude et al. 2014:
a position DMP and a unit-quaternion orientation DMP sharing one phase), not a library. The fit is
vectorized (one least-squares solve for the six forcing terms); the rollout steps Euler at the
demo's time step in a Python loop, as a per-step integrator must. It reads the demo's t, px..pz,
qw..qz columns (cdmp's trajectory CSV), estimates derivatives with np.gradient, and writes the
rollout as CSV (t,px,py,pz,qw,qx,qy,qz) to stdout.

  python3 bench/peer_dmp.py DEMO.csv [-N 50] [--repeat K] [--report]

--repeat K runs the fit and rollout K times in the same process; --report prints on stderr the
median in-process time of one fit and rollout (reading and writing the CSV excluded), wall and
CPU, in ms.
"""
import argparse
import statistics
import sys
import time

import numpy as np

ALPHA_Z, BETA_Z, ALPHA_X = 48.0, 12.0, 2.0  # cdmp's defaults (cdmp-formats(5))


def qmul(a, b):  # (w, x, y, z) Hamilton product, row by row for arrays of shape (..., 4)
    w1, x1, y1, z1 = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    w2, x2, y2, z2 = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack((w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2),
                    axis=-1)


def qconj(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def qlog(q):  # the paper's log (Eq. 8): the half angle times the axis, row by row
    v = q[..., 1:]
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = np.arccos(np.clip(q[..., :1], -1.0, 1.0))
    return np.where(n < 1e-12, 0.0, angle * v / np.maximum(n, 1e-300))


def qexp(r):  # the paper's exp (Eq. 10): a rotation by 2 |r| about r
    n = np.linalg.norm(r)
    if n < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate(([np.cos(n)], np.sin(n) * r / n))


def read_demo(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    header = lines[0].strip().split(",")
    cols = [header.index(c) for c in ("t", "px", "py", "pz", "qw", "qx", "qy", "qz")]
    data = np.loadtxt(lines[1:], delimiter=",", usecols=cols, ndmin=2)
    return data[:, 0], data[:, 1:4], data[:, 4:8]


def basis(n):
    c = np.exp(-ALPHA_X * np.linspace(0.0, 1.0, n))
    d = np.diff(c)
    h = 1.0 / np.concatenate((d, d[-1:])) ** 2
    return c, h


def features(x, c, h):  # psi_i(x) x / sum psi (Ude et al. 2014, Eq. 5), one row per phase
    psi = np.exp(-h * (np.atleast_1d(x)[:, None] - c) ** 2)
    return psi * np.atleast_1d(x)[:, None] / psi.sum(axis=1, keepdims=True)


def fit(t, p, q, n):
    tau = t[-1] - t[0]
    s = t - t[0]
    v = np.gradient(p, s, axis=0)
    a = np.gradient(v, s, axis=0)
    qs = q.copy()  # sign continuity: q and -q are the same rotation
    for k in range(1, len(qs)):
        if qs[k] @ qs[k - 1] < 0.0:
            qs[k] = -qs[k]
    # world-frame angular velocity from consecutive samples, 2 log(q_{k+1} conj(q_k)) / dt
    omega = 2.0 * qlog(qmul(qs[1:], qconj(qs[:-1]))) / np.diff(s)[:, None]
    omega = np.vstack((omega, omega[-1:]))
    domega = np.gradient(omega, s, axis=0)
    g, qg = p[-1], qs[-1]
    goal_error = 2.0 * qlog(qmul(qg, qconj(qs)))
    f_pos = tau**2 * a - ALPHA_Z * (BETA_Z * (g - p) - tau * v)
    f_rot = tau**2 * domega - ALPHA_Z * (BETA_Z * goal_error - tau * omega)
    c, h = basis(n)
    phi = features(np.exp(-ALPHA_X * s / tau), c, h)
    w, *_ = np.linalg.lstsq(phi, np.hstack((f_pos, f_rot)), rcond=None)
    return dict(tau=tau, p0=p[0], q0=qs[0], g=g, qg=qg, w=w, c=c, h=h, steps=len(s) - 1,
                dt=tau / (len(s) - 1))


def rollout(m):
    tau, dt, w, c, h = m["tau"], m["dt"], m["w"], m["c"], m["h"]
    y, z = m["p0"].copy(), np.zeros(3)
    q, eta = m["q0"].copy(), np.zeros(3)
    x = 1.0
    out = np.empty((m["steps"] + 1, 8))
    out[0] = np.concatenate(([0.0], y, q))
    for k in range(1, m["steps"] + 1):
        f = features(x, c, h)[0] @ w
        dz = (ALPHA_Z * (BETA_Z * (m["g"] - y) - z) + f[:3]) / tau
        deta = (ALPHA_Z * (BETA_Z * 2.0 * qlog(qmul(m["qg"], qconj(q))) - eta) + f[3:]) / tau
        y = y + z / tau * dt
        q = qmul(qexp(dt / (2.0 * tau) * eta), q)
        z, eta = z + dz * dt, eta + deta * dt
        x -= ALPHA_X * x / tau * dt
        out[k] = np.concatenate(([k * dt], y, q))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("demo")
    parser.add_argument("-N", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--report", action="store_true")
    args = parser.parse_args()
    t, p, q = read_demo(args.demo)
    times, cpu = [], []
    for _ in range(args.repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        out = rollout(fit(t, p, q, args.N))
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    np.savetxt(sys.stdout, out, delimiter=",", header="t,px,py,pz,qw,qx,qy,qz", comments="",
               fmt="%.17g")
    if args.report:
        print(f"{1e3 * statistics.median(times):.3f} {1e3 * statistics.median(cpu):.3f}",
              file=sys.stderr)


if __name__ == "__main__":
    main()
