"""Independent numerical check of the analytic Pareto fronts of crates/moo/src/problems/
(run by hand; not part of CI).

For each problem, the epsilon-constraint problem  min f2  s.t.  f1 <= level, g(x) <= 0  is
solved with scipy's SLSQP from many random starts at 40 levels across the front's f1 range,
and the best f2 found is compared with the analytic front (the same pieces as the Rust code,
written again here). A numerical f2 clearly below the analytic one would mean the analytic front
misses a part (as the literature's SRN segment does).

    pip install pymoo==0.6.2 scipy
    python3 crates/moo/benches/compare/problems_verify_fronts.py
"""
import numpy as np
from scipy.optimize import minimize

rng = np.random.default_rng(1)


def osy(x):
    f1 = -(25 * (x[0] - 2) ** 2 + (x[1] - 2) ** 2 + (x[2] - 1) ** 2 + (x[3] - 4) ** 2 + (x[4] - 1) ** 2)
    f2 = np.sum(x ** 2)
    g = [2 - x[0] - x[1], x[0] + x[1] - 6, x[1] - x[0] - 2, x[0] - 3 * x[1] - 2,
         (x[2] - 3) ** 2 + x[3] - 4, 4 - (x[4] - 3) ** 2 - x[5]]
    return f1, f2, np.array(g)


def osy_front(m=4000):
    # crossing D solved as in osy.rs
    A = lambda x1: 25 * (x1 - 2) ** 2 + ((x1 - 2) / 3 - 2) ** 2
    x3 = lambda x1: 1 + np.sqrt(max(A(x1) - 100, 0))
    d = lambda x1: x1 ** 2 + ((x1 - 2) / 3) ** 2 + 2 - (5 + x3(x1) ** 2)
    lo, hi = 4.0, 4.2
    for _ in range(100):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if d(mid) > 0 else (lo, mid)
    x1s, x3s = hi, x3(hi)
    t = np.linspace(0, 1, m)
    xs = []
    for tt in t:
        xs.append([1 - tt, 1 + tt, 1, 0, 1, 0])
        xs.append([0, 2, 1 + (x3s - 1) * tt, 0, 1, 0])
        x1 = x1s + (5 - x1s) * tt
        xs.append([x1, (x1 - 2) / 3, 1, 0, 1, 0])
        xs.append([5, 1, 1 + 4 * tt, 0, 1, 0])
        xs.append([5, 1, 1 + 4 * tt, 0, 5, 0])
    return np.array([osy(np.array(x))[:2] for x in xs]), x1s, x3s


def srn(x):
    f1 = 2 + (x[0] - 2) ** 2 + (x[1] - 1) ** 2
    f2 = 9 * x[0] - (x[1] - 1) ** 2
    return f1, f2, np.array([x[0] ** 2 + x[1] ** 2 - 225, x[0] - 3 * x[1] + 10])


def srn_front(m=4000):
    t = np.linspace(0, 1, m)
    xs = [[3 * (3.7 - 1.2 * tt) - 10, 3.7 - 1.2 * tt] for tt in t]
    top = np.sqrt(218.75)
    xs += [[-2.5, 2.5 + (top - 2.5) * tt] for tt in t]
    th0 = np.arctan2(top, -2.5)
    xs += [[15 * np.cos(th), 15 * np.sin(th)] for th in np.linspace(th0, 2.5, m)]
    return np.array([srn(np.array(x))[:2] for x in xs])


def bnh(x):
    return (4 * x[0] ** 2 + 4 * x[1] ** 2, (x[0] - 5) ** 2 + (x[1] - 5) ** 2,
            np.array([(x[0] - 5) ** 2 + x[1] ** 2 - 25, 7.7 - (x[0] - 8) ** 2 - (x[1] + 3) ** 2]))


def bnh_front(end, m=4000):
    t = np.linspace(0, 1, m)
    xs = [[end * tt, end * tt] for tt in t]
    if end == 3:
        xs += [[3 + 2 * tt, 3] for tt in t]
    return np.array([bnh(np.array(x))[:2] for x in xs])


def constr(x):
    return (x[0], (1 + x[1]) / x[0], np.array([6 - x[1] - 9 * x[0], 1 + x[1] - 9 * x[0]]))


def constr_front(m=4000):
    a = np.linspace(7 / 18, 2 / 3, m)
    b = np.linspace(2 / 3, 1, m)
    return np.r_[np.c_[a, 7 / a - 9], np.c_[b, 1 / b]]


def tnk(x):
    g1 = -(x[0] ** 2 + x[1] ** 2 - 1 - 0.1 * np.cos(16 * np.arctan2(x[0], x[1])))
    return x[0], x[1], np.array([g1, (x[0] - 0.5) ** 2 + (x[1] - 0.5) ** 2 - 0.5])


def tnk_front(m=200000):
    phi = np.linspace(0, np.pi / 2, m)
    r = np.sqrt(1 + 0.1 * np.cos(16 * phi))
    P = np.c_[r * np.sin(phi), r * np.cos(phi)]
    P = P[(P[:, 0] - 0.5) ** 2 + (P[:, 1] - 0.5) ** 2 <= 0.5]
    order = np.lexsort((P[:, 1], P[:, 0]))
    P = P[order]
    keep = P[:, 1] < np.minimum.accumulate(np.r_[np.inf, P[:-1, 1]])
    return P[keep]


def check(name, fun, lo, hi, front, starts=30, connected=True):
    front = front[np.lexsort((front[:, 1], front[:, 0]))]
    # keep the non-dominated staircase (the sweeps above may run past the front's end)
    front = front[front[:, 1] < np.minimum.accumulate(np.r_[np.inf, front[:-1, 1]])]
    levels = np.linspace(front[0, 0], front[-1, 0], 40)
    worst_gain, worst_abs = -np.inf, 0.0
    for level in levels:
        cons = [{"type": "ineq", "fun": lambda x: -fun(x)[2]},
                {"type": "ineq", "fun": lambda x, L=level: L - fun(x)[0]}]
        best = np.inf
        for _ in range(starts):
            x0 = rng.uniform(lo, hi)
            res = minimize(lambda x: fun(x)[1], x0, method="SLSQP", bounds=list(zip(lo, hi)),
                           constraints=cons, options={"maxiter": 500, "ftol": 1e-12})
            if res.success and np.all(fun(res.x)[2] <= 1e-9) and fun(res.x)[0] <= level + 1e-9:
                best = min(best, fun(res.x)[1])
        # The front's f2 at f1 = level: linear interpolation on a connected front, the
        # staircase (best f2 with f1 <= level) across the gaps of a disconnected one.
        if connected:
            analytic = np.interp(level, front[:, 0], front[:, 1])
        else:
            analytic = front[front[:, 0] <= level + 1e-12, 1].min()
        if np.isfinite(best):
            worst_gain = max(worst_gain, analytic - best)
            worst_abs = max(worst_abs, abs(analytic - best))
    print(f"{name:10s} max(analytic - numeric f2) = {worst_gain:.2e}   max |diff| = {worst_abs:.2e}")


F, x1s, x3s = osy_front()
print(f"OSY crossing D: x1* = {x1s:.10f}, x3* = {x3s:.10f}")
check("bnh", bnh, np.array([0, 0.]), np.array([5, 3.]), bnh_front(3))
check("bnh-paper", bnh, np.array([-15, -15.]), np.array([30, 30.]), bnh_front(5))
check("osy", osy, np.array([0, 0, 1, 0, 1, 0.]), np.array([10, 10, 5, 6, 5, 10.]), F, starts=60)
check("srn", srn, np.array([-20, -20.]), np.array([20, 20.]), srn_front())
check("constr", constr, np.array([0.1, 0]), np.array([1, 5.]), constr_front())
check("tnk", tnk, np.array([0, 0.]), np.array([np.pi, np.pi]), tnk_front(), connected=False)
