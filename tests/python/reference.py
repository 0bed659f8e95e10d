"""Independent numpy/scipy reference implementation of the rover ride model.

Written from the documented physics (docs/rover.md) and the interface (docs/variables.md) only; it
shares no code with the Rust model and is what the Python tests compare the Rust model against.

State and conventions (docs/rover.md, "Frame and signs"):
    q   = (y, theta_x, theta_z)      displacements from static equilibrium
    q'  = (y_dot, theta_x_dot, theta_z_dot)
    y_a = front axle pin displacement (an extra first-order state with front_mount = 'compliant')
    u   = (z_rl, z_rr, z_fl, z_fr, F_y, M_x, M_z)   inputs, in this order (INPUTS)

The first-order system is  x' = A x + B0 u + B1 u'  with x = (q, q'[, y_a]).

Two independent assemblies of the equations are kept:
  * ``_direct_rates``: evaluates the wheel deflections and forces (docs/rover.md, "Wheels") term by term
    for one state and input, and the equations of motion from them (the "physics" path);
  * ``second_order_matrices``: the mass, damping, stiffness and input matrices built from the
    wheels' deflection gradients (pinned mount), used to cross-check the first path and the
    Appendix A listing coefficients (``listing_coefficients``).
The state matrices used for simulation are read off ``_direct_rates`` column by column (it is
linear, so this is exact).

Ideal input steps (docs/rover.md, "Inputs between communication points").  Over a step of the inputs at t0 the displacements q stay
continuous, but the dampers transmit an impulse.  Integrating the equations of motion over
[t0-, t0+]:

  pinned front axle:
      M dq' = sum_w c_w P_w dz_w   =  C_w du      (the spring and gravity terms are bounded and
                                                    integrate to zero over the vanishing interval)
    with P_w the generalized-force vector of wheel w (rear right (1, -l_1, -a), rear left
    (1, l_2, -a), front pair (1, 0, b) carrying 2 c_f acting on zbar = (z_fl + z_fr)/2).

  compliant front mount (Appendix B, massless axle): the pin y_a may jump, the body's y_F = y + b
  theta_z may not.  Integrating the axle balance
      2 k_f (y_a - zbar) + 2 c_f (y_a' - zbar') = k_2 (y_F - y_a) + c_2 (y_F' - y_a')
  over the step (only the derivative terms survive):
      2 c_f (dy_a - dzbar) = c_2 (dy_F - dy_a) = -c_2 dy_a
      =>  dy_a = 2 c_f / (2 c_f + c_2) * dzbar
  and the impulse of F_f = -k_2 (y_F - y_a) - c_2 (y_F' - y_a') on the body is
      int F_f dt = -c_2 (dy_F - dy_a) = c_2 dy_a = [2 c_f c_2 / (2 c_f + c_2)] dzbar,
  the two dampers in series.  So M dq' = c_r (P_rr dz_rr + P_rl dz_rl)
                                        + P_f 2 c_f c_2 / (2 c_f + c_2) dzbar.
  External loads F_y, M_x, M_z cause no jump.  (In first-order form the jump is B1 du; the
  self-test checks both, and the limit of ever faster ramps.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.integrate
import scipy.linalg

# ---------------------------------------------------------------------------------------------
# Parameters (docs/rover.md, "Parameters"; SI values are exact conversions)
# ---------------------------------------------------------------------------------------------
FT = 0.3048
IN = 0.0254
LBF = 4.4482216152605
SLUG = LBF / FT  # kg (lbf s^2 / ft)

INPUTS = ("z_rl", "z_rr", "z_fl", "z_fr", "F_y", "M_x", "M_z")
I_ZRL, I_ZRR, I_ZFL, I_ZFR, I_FY, I_MX, I_MZ = range(7)

OUTPUTS = (
    "y", "y_dot", "y_ddot",
    "theta_x", "theta_x_dot", "theta_x_ddot",
    "theta_z", "theta_z_dot", "theta_z_ddot",
    "y_a",
    "F_rl", "F_rr", "F_fl", "F_fr",
    "N_rl", "N_rr", "N_fl", "N_fr",
)


def default_params(**overrides) -> dict:
    """The documented SI defaults, keyed by the FMU's variable names.

    k_2, c_2 (used only with front_mount='compliant') default to Appendix-B-like values chosen
    here (the interface leaves them to the project); pass them explicitly in tests.
    """
    # the thesis's values converted exactly to SI, written out independently (exact conversions of the thesis
    # values; test_reference.py checks them against the conversions)
    p = {
        "m_r": 22.18273246455367,       # 1.52 slug
        "I_xx": 5.057200947276123,      # 3.73 slug ft^2
        "I_zz": 9.043305715370439,      # 6.67 slug ft^2
        "a": 0.56515,                   # 22.25 in
        "b": 0.88265,                   # 34.75 in
        "l_1": 0.5334,                  # 21.0 in
        "l_2": 0.5842,                  # 23.0 in
        "h": 0.254,                     # 10.0 in
        "g": 9.825789473684212,         # w_r / m_r = 49 lbf / 1.52 slug
        "k_r": 4348.983075287496,       # 298 lbf/ft
        "k_f": 4348.983075287496,
        "c_r": 29.187805874412724,      # 2.0 lbf s/ft
        "c_f": 29.187805874412724,
        "k_2": 2.0e4,
        "c_2": 200.0,
        "coupling": "thesis",
        "front_mount": "pinned",
    }
    for key, val in overrides.items():
        if key not in p:
            raise KeyError(f"unknown parameter {key!r}")
        p[key] = val
    if p["coupling"] not in ("thesis", "full"):
        raise ValueError(f"coupling must be 'thesis' or 'full', not {p['coupling']!r}")
    if p["front_mount"] not in ("pinned", "compliant"):
        raise ValueError(f"front_mount must be 'pinned' or 'compliant', not {p['front_mount']!r}")
    return p


def _params(p) -> dict:
    if p is None:
        return default_params()
    return default_params(**p)


def n_states(p) -> int:
    return 7 if _params(p)["front_mount"] == "compliant" else 6


# ---------------------------------------------------------------------------------------------
# Physics path: wheel deflections and forces term by term (docs/rover.md, "Wheels")
# ---------------------------------------------------------------------------------------------
def _axle_rate(p, yF, yFd, ya, zbar, zbard):
    """y_a' from the massless-axle balance of Appendix B (docs/rover.md, "Front mount")."""
    k_f, c_f, k_2, c_2 = p["k_f"], p["c_f"], p["k_2"], p["c_2"]
    # 2 k_f (y_a - zbar) + 2 c_f (y_a' - zbar') = k_2 (y_F - y_a) + c_2 (y_F' - y_a')
    return (k_2 * (yF - ya) + c_2 * yFd - 2.0 * k_f * (ya - zbar) + 2.0 * c_f * zbard) / (
        2.0 * c_f + c_2
    )


def _direct_rates(p, x, u, ud):
    """Return (x', wheel forces dict) for state x, inputs u and input rates ud."""
    m, Ixx, Izz = p["m_r"], p["I_xx"], p["I_zz"]
    a, b, l1, l2, h, g = p["a"], p["b"], p["l_1"], p["l_2"], p["h"], p["g"]
    k_r, c_r, k_f, c_f = p["k_r"], p["c_r"], p["k_f"], p["c_f"]
    y, tx, tz, yd, txd, tzd = x[:6]
    z_rl, z_rr, z_fl, z_fr, F_y, M_x, M_z = u
    z_rld, z_rrd, z_fld, z_frd = ud[:4]
    zbar = 0.5 * (z_fl + z_fr)
    zbard = 0.5 * (z_fld + z_frd)

    # geometric deflections (complete geometry), used for the vertical equation and the outputs
    d_rr = y - l1 * tx - a * tz - z_rr
    d_rl = y + l2 * tx - a * tz - z_rl
    dd_rr = yd - l1 * txd - a * tzd - z_rrd
    dd_rl = yd + l2 * txd - a * tzd - z_rld
    F_rr = -(k_r * d_rr + c_r * dd_rr)
    F_rl = -(k_r * d_rl + c_r * dd_rl)

    if p["coupling"] == "thesis":
        # roll equation: drop the theta_z parts of the rear deflections
        F_rr_roll = -(k_r * (y - l1 * tx - z_rr) + c_r * (yd - l1 * txd - z_rrd))
        F_rl_roll = -(k_r * (y + l2 * tx - z_rl) + c_r * (yd + l2 * txd - z_rld))
        # pitch equation: drop the theta_x parts
        F_rr_pitch = -(k_r * (y - a * tz - z_rr) + c_r * (yd - a * tzd - z_rrd))
        F_rl_pitch = -(k_r * (y - a * tz - z_rl) + c_r * (yd - a * tzd - z_rld))
    else:
        F_rr_roll = F_rr_pitch = F_rr
        F_rl_roll = F_rl_pitch = F_rl

    yF = y + b * tz
    yFd = yd + b * tzd
    if p["front_mount"] == "pinned":
        d_f = yF - zbar
        dd_f = yFd - zbard
        F_f = -2.0 * (k_f * d_f + c_f * dd_f)
        ya = yF
        yad = None
    else:
        ya = x[6]
        yad = _axle_rate(p, yF, yFd, ya, zbar, zbard)
        F_f = -p["k_2"] * (yF - ya) - p["c_2"] * (yFd - yad)

    W = m * g
    ydd = (F_rr + F_rl + F_f + F_y) / m
    txdd = (-l1 * F_rr_roll + l2 * F_rl_roll + W * h * tx + M_x) / Ixx
    tzdd = (-a * (F_rr_pitch + F_rl_pitch) + b * F_f + W * h * tz + M_z) / Izz

    rates = [yd, txd, tzd, ydd, txdd, tzdd]
    if yad is not None:
        rates.append(yad)
    forces = {"F_rl": F_rl, "F_rr": F_rr, "F_fl": 0.5 * F_f, "F_fr": 0.5 * F_f, "y_a": ya}
    return np.array(rates, dtype=float), forces


# ---------------------------------------------------------------------------------------------
# Matrix path (pinned mount): second-order system from the wheels' deflection gradients
# ---------------------------------------------------------------------------------------------
def second_order_matrices(p=None):
    """M q'' + C q' + K q = Cw u' + Kw u  for the pinned front mount.

    Each wheel w has a generalized-force vector P_w (force F_w on the body gives generalized force
    P_w F_w) and, for equation row e, a deflection gradient G_w^e (d_w = G_w^e . q - z_w as seen by
    that equation).  With the full geometry G_w^e = P_w for all rows; with the thesis coupling the
    rear wheels' roll row drops the theta_z component and the pitch row the theta_x component.
    Row e of K is  sum_w k_w P_w[e] G_w^e  (likewise C with c_w); gravity adds -m g h on the roll and
    pitch diagonals; the inputs enter as  sum_w P_w (k_w z_w + c_w z_w') .
    """
    p = _params(p)
    if p["front_mount"] != "pinned":
        raise ValueError("second_order_matrices is for the pinned front mount")
    m, Ixx, Izz = p["m_r"], p["I_xx"], p["I_zz"]
    a, b, l1, l2, h, g = p["a"], p["b"], p["l_1"], p["l_2"], p["h"], p["g"]
    k_r, c_r, k_f, c_f = p["k_r"], p["c_r"], p["k_f"], p["c_f"]

    P = {
        "rr": np.array([1.0, -l1, -a]),
        "rl": np.array([1.0, l2, -a]),
        "f": np.array([1.0, 0.0, b]),
    }
    kw = {"rr": k_r, "rl": k_r, "f": 2.0 * k_f}
    cw = {"rr": c_r, "rl": c_r, "f": 2.0 * c_f}
    # ground displacement seen by each wheel (row of a 7-column input selector)
    S = {"rr": np.zeros(7), "rl": np.zeros(7), "f": np.zeros(7)}
    S["rr"][I_ZRR] = 1.0
    S["rl"][I_ZRL] = 1.0
    S["f"][I_ZFL] = 0.5
    S["f"][I_ZFR] = 0.5

    def G(w, e):
        gvec = P[w].copy()
        if p["coupling"] == "thesis" and w in ("rr", "rl"):
            if e == 1:
                gvec[2] = 0.0
            elif e == 2:
                gvec[1] = 0.0
        return gvec

    M = np.diag([m, Ixx, Izz])
    K = np.zeros((3, 3))
    C = np.zeros((3, 3))
    for e in range(3):
        for w in P:
            K[e] += kw[w] * P[w][e] * G(w, e)
            C[e] += cw[w] * P[w][e] * G(w, e)
    K[1, 1] -= m * g * h
    K[2, 2] -= m * g * h
    Kw = np.zeros((3, 7))
    Cw = np.zeros((3, 7))
    for w in P:
        Kw += kw[w] * np.outer(P[w], S[w])
        Cw += cw[w] * np.outer(P[w], S[w])
    Kw[0, I_FY] = 1.0
    Kw[1, I_MX] = 1.0
    Kw[2, I_MZ] = 1.0
    return M, C, K, Cw, Kw


def listing_coefficients(p=None) -> dict:
    """Coefficients A11..C32 of the Appendix A DYNAMO listing (thesis model, k_r=k_f, c_r=c_f).

        Y2DOT = A11*Y2 + A12*Y1 + B11*R2 + B12*R1 + C11*P2 + C12*P1    (y'')
        R2DOT = A21*Y2 + A22*Y1 + B21*R2 + B22*R1                       (theta_x'')
        P2DOT = A31*Y2 + A32*Y1 + C31*P2 + C32*P1                       (theta_z'')
    """
    p = _params(p)
    if p["k_r"] != p["k_f"] or p["c_r"] != p["c_f"]:
        raise ValueError("the listing assumes identical wheels (k_r = k_f, c_r = c_f)")
    K1, C1 = p["k_r"], p["c_r"]
    MR, IXX, IZZ = p["m_r"], p["I_xx"], p["I_zz"]
    A, B, L1, L2, H = p["a"], p["b"], p["l_1"], p["l_2"], p["h"]
    WR = p["m_r"] * p["g"]
    return {
        "A11": -4.0 * C1 / MR,
        "A12": -4.0 * K1 / MR,
        "B11": (L1 - L2) * C1 / MR,
        "B12": (L1 - L2) * K1 / MR,
        "C11": 2.0 * (A - B) * C1 / MR,
        "C12": 2.0 * (A - B) * K1 / MR,
        "A21": (L1 - L2) * C1 / IXX,
        "A22": (L1 - L2) * K1 / IXX,
        "B21": -(L1 * L1 + L2 * L2) * C1 / IXX,
        "B22": -((L1 * L1 + L2 * L2) * K1 / IXX) + (WR * H / IXX),
        "A31": (A - B) * 2.0 * C1 / IZZ,
        "A32": (A - B) * 2.0 * K1 / IZZ,
        "C31": -(A * A + B * B) * 2.0 * C1 / IZZ,
        "C32": -((A * A + B * B) * 2.0 * K1 / IZZ) + (WR * H / IZZ),
    }


# ---------------------------------------------------------------------------------------------
# First-order state matrices and step jumps
# ---------------------------------------------------------------------------------------------
def state_matrices(p=None):
    """(A, B0, B1) of x' = A x + B0 u + B1 u', read off the physics path column by column."""
    p = _params(p)
    n = n_states(p)
    zero_x, zero_u = np.zeros(n), np.zeros(7)
    A = np.empty((n, n))
    B0 = np.empty((n, 7))
    B1 = np.empty((n, 7))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        A[:, j] = _direct_rates(p, e, zero_u, zero_u)[0]
    for j in range(7):
        e = np.zeros(7)
        e[j] = 1.0
        B0[:, j] = _direct_rates(p, zero_x, e, zero_u)[0]
        B1[:, j] = _direct_rates(p, zero_x, zero_u, e)[0]
    return A, B0, B1


def step_jump_matrix(p=None):
    """J with  x(t0+) - x(t0-) = J (u(t0+) - u(t0-))  for an ideal input step (derived from the
    impulse balance, see the module docstring; independent of state_matrices)."""
    p = _params(p)
    n = n_states(p)
    a, b, l1, l2 = p["a"], p["b"], p["l_1"], p["l_2"]
    c_r, c_f = p["c_r"], p["c_f"]
    Minv = np.diag([1.0 / p["m_r"], 1.0 / p["I_xx"], 1.0 / p["I_zz"]])
    P_rr = np.array([1.0, -l1, -a])
    P_rl = np.array([1.0, l2, -a])
    P_f = np.array([1.0, 0.0, b])
    impulse = np.zeros((3, 7))  # generalized impulse per unit input step
    impulse[:, I_ZRR] = c_r * P_rr
    impulse[:, I_ZRL] = c_r * P_rl
    J = np.zeros((n, 7))
    if p["front_mount"] == "pinned":
        c_front = 2.0 * c_f  # acting on zbar
    else:
        c_2 = p["c_2"]
        c_front = 2.0 * c_f * c_2 / (2.0 * c_f + c_2)  # series dampers
        J[6, I_ZFL] = J[6, I_ZFR] = 0.5 * 2.0 * c_f / (2.0 * c_f + c_2)
    impulse[:, I_ZFL] = impulse[:, I_ZFR] = 0.5 * c_front * P_f
    J[3:6] = Minv @ impulse
    return J


def initial_state(p, q0=(0.0, 0.0, 0.0), qd0=(0.0, 0.0, 0.0), u0=None, ya0=None):
    """x(0): displacements q0, physical rates qd0 (docs/rover.md: whatever the inputs are);
    for the compliant mount y_a at the static force balance (k_2 y_F + 2 k_f zbar)/(2 k_f + k_2)."""
    p = _params(p)
    x = np.zeros(n_states(p))
    x[:3] = q0
    x[3:6] = qd0
    if p["front_mount"] == "compliant":
        if ya0 is None:
            u0 = np.zeros(7) if u0 is None else np.asarray(u0, float)
            zbar = 0.5 * (u0[I_ZFL] + u0[I_ZFR])
            yF = x[0] + p["b"] * x[2]
            ya0 = (p["k_2"] * yF + 2.0 * p["k_f"] * zbar) / (2.0 * p["k_f"] + p["k_2"])
        x[6] = ya0
    return x


# ---------------------------------------------------------------------------------------------
# Inputs: piecewise smooth, possibly with ideal steps at the piece boundaries
# ---------------------------------------------------------------------------------------------
@dataclass
class Piece:
    """On [t_start, next piece's t_start) the inputs are u(t) with derivative ud(t) (7-vectors).
    At t_start the inputs may step: du = u_k(t_start) - u_{k-1}(t_start)."""

    t_start: float
    u: object
    ud: object


def _zeros(_t):
    return np.zeros(7)


def smooth_input(u=None, ud=None):
    """Inputs u(t), u'(t) smooth over the whole run (callables returning 7-vectors)."""
    return [Piece(0.0, u or _zeros, ud or _zeros)]


def constant_input(u0):
    u0 = np.asarray(u0, float).copy()
    return [Piece(0.0, lambda t: u0, _zeros)]


def step_input(t0, before, after):
    """Inputs held at `before` (7-vector) until t0, then at `after` (an ideal step at t0)."""
    before = np.asarray(before, float).copy()
    after = np.asarray(after, float).copy()
    return [Piece(0.0, lambda t: before, _zeros), Piece(float(t0), lambda t: after, _zeros)]


def sampled_input(times, values, slopes=None):
    """A master's view of a signal: values[k] set at times[k] and held (zero-order hold), or with
    slopes[k] given as the input derivative (first-order hold: u = values[k] + slopes[k](t-t_k))."""
    pieces = []
    for k, t_k in enumerate(times):
        v = np.asarray(values[k], float).copy()
        if slopes is None:
            pieces.append(Piece(float(t_k), (lambda v: lambda t: v)(v), _zeros))
        else:
            s = np.asarray(slopes[k], float).copy()
            pieces.append(
                Piece(
                    float(t_k),
                    (lambda v, s, t_k: lambda t: v + s * (t - t_k))(v, s, float(t_k)),
                    (lambda s: lambda t: s)(s),
                )
            )
    return pieces


def input_vector(**named) -> np.ndarray:
    """7-vector from input names, e.g. input_vector(z_rl=0.01, F_y=3.0)."""
    u = np.zeros(7)
    for key, val in named.items():
        u[INPUTS.index(key)] = val
    return u


# ---------------------------------------------------------------------------------------------
# Simulation
# ---------------------------------------------------------------------------------------------
def communication_times(t_end: float, h: float) -> np.ndarray:
    """0, h, 2h, ... (k*h, not accumulated) and t_end (the last step shortened to land on it)."""
    n = int(math.floor(t_end / h + 1e-9))
    times = [k * h for k in range(n + 1)]
    if t_end - times[-1] > 1e-9 * h:
        times.append(t_end)
    else:
        times[-1] = t_end
    return np.array(times)


def integrate_linear(A, B0, B1, x0, pieces, t_eval, jump=None, method="DOP853", rtol=1e-12,
                     atol=1e-15):
    """Integrate x' = A x + B0 u(t) + B1 u'(t) with scipy's solve_ivp piece by piece.

    At each piece start after the first the state jumps by  jump @ du  (du the input step there).
    Returns (states at t_eval [len(t_eval) x n], u at t_eval, u' at t_eval); at a piece start the
    values after the step are returned.
    """
    t_eval = np.asarray(t_eval, float)
    n = A.shape[0]
    X = np.full((len(t_eval), n), np.nan)
    U = np.full((len(t_eval), 7), np.nan)
    UD = np.full((len(t_eval), 7), np.nan)
    t_end = float(t_eval.max())
    x = np.asarray(x0, float).copy()
    starts = [pc.t_start for pc in pieces]
    if starts[0] > t_eval.min() or any(s2 <= s1 for s1, s2 in zip(starts, starts[1:])):
        raise ValueError("pieces must start at or before the first output time and increase")
    for k, pc in enumerate(pieces):
        t0 = pc.t_start
        if t0 > t_end:
            break
        if k > 0 and jump is not None:
            du = np.asarray(pc.u(t0), float) - np.asarray(pieces[k - 1].u(t0), float)
            if np.any(du != 0.0):
                x = x + jump @ du
        t1 = pieces[k + 1].t_start if k + 1 < len(pieces) else t_end
        t1 = min(t1, t_end)
        last = (k + 1 == len(pieces)) or (pieces[k + 1].t_start > t_end)
        if last:
            sel = np.nonzero((t_eval >= t0) & (t_eval <= t1))[0]
        else:
            sel = np.nonzero((t_eval >= t0) & (t_eval < t1))[0]
        for i in sel:
            U[i] = pc.u(t_eval[i])
            UD[i] = pc.ud(t_eval[i])
        if t1 <= t0:
            X[sel] = x
            continue
        uf, udf = pc.u, pc.ud

        def fun(t, xx, uf=uf, udf=udf):
            return A @ xx + B0 @ uf(t) + B1 @ udf(t)

        kwargs = {}
        if method in ("Radau", "BDF"):
            kwargs["jac"] = A
        elif method == "LSODA":
            # scipy 1.17's LSODA takes the Jacobian only as a callable.
            kwargs["jac"] = lambda t, xx: A
        sol = scipy.integrate.solve_ivp(
            fun, (t0, t1), x, method=method, rtol=rtol, atol=atol, dense_output=True, **kwargs
        )
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed on [{t0}, {t1}]: {sol.message}")
        for i in sel:
            X[i] = x if t_eval[i] == t0 else sol.sol(t_eval[i])
        x = sol.y[:, -1].copy()
    return X, U, UD


def static_loads(p=None) -> dict:
    """Static wheel loads (docs/rover.md, "Outputs"): rear pair W b/(a+b), front pair W a/(a+b); the
    rear-right wheel takes l_2/(l_1+l_2) of the rear load, the rear-left l_1/(l_1+l_2)."""
    p = _params(p)
    W = p["m_r"] * p["g"]
    a, b, l1, l2 = p["a"], p["b"], p["l_1"], p["l_2"]
    rear = W * b / (a + b)
    front = W * a / (a + b)
    return {
        "N_rl": rear * l1 / (l1 + l2),
        "N_rr": rear * l2 / (l1 + l2),
        "N_fl": 0.5 * front,
        "N_fr": 0.5 * front,
    }


def outputs_from_state(p, X, U, UD) -> dict:
    """All interface outputs (dict of arrays) from states and inputs (docs/rover.md, "Outputs")."""
    p = _params(p)
    N0 = static_loads(p)
    cols = {name: np.empty(len(X)) for name in OUTPUTS}
    for i, (x, u, ud) in enumerate(zip(X, U, UD)):
        rates, forces = _direct_rates(p, x, u, ud)
        cols["y"][i], cols["theta_x"][i], cols["theta_z"][i] = x[0], x[1], x[2]
        cols["y_dot"][i], cols["theta_x_dot"][i], cols["theta_z_dot"][i] = x[3], x[4], x[5]
        cols["y_ddot"][i], cols["theta_x_ddot"][i], cols["theta_z_ddot"][i] = rates[3:6]
        for key in ("y_a", "F_rl", "F_rr", "F_fl", "F_fr"):
            cols[key][i] = forces[key]
        for w in ("rl", "rr", "fl", "fr"):
            cols["N_" + w][i] = N0["N_" + w] + forces["F_" + w]
    return cols


def simulate(p=None, t_eval=None, q0=(0.0, 0.0, 0.0), qd0=(0.0, 0.0, 0.0), inputs=None,
             ya0=None, method=None, rtol=1e-12, atol=1e-15) -> dict:
    """Simulate the model with solve_ivp.

    p       parameter dict (missing names take the defaults)
    t_eval  output times (>= 0, first is the start time 0 normally)
    q0, qd0 initial displacements (y, theta_x, theta_z) and physical rates
    inputs  list of Piece (see smooth_input, step_input, sampled_input); default all zero
    method  'DOP853' (default) or 'Radau' (chosen automatically for a stiff compliant mount)
    Returns a dict of arrays: 't', every name in OUTPUTS, plus 'u' and 'ud' (inputs at t_eval).
    """
    p = _params(p)
    if t_eval is None:
        t_eval = np.linspace(0.0, 2.0, 2001)
    t_eval = np.asarray(t_eval, float)
    pieces = inputs if inputs is not None else smooth_input()
    A, B0, B1 = state_matrices(p)
    J = step_jump_matrix(p)
    if method is None:
        ev = np.linalg.eigvals(A)
        method = "Radau" if np.max(np.abs(ev)) > 1e4 else "DOP853"
    x0 = initial_state(p, q0, qd0, pieces[0].u(pieces[0].t_start), ya0)
    X, U, UD = integrate_linear(A, B0, B1, x0, pieces, t_eval, jump=J, method=method, rtol=rtol,
                                atol=atol)
    out = outputs_from_state(p, X, U, UD)
    out["t"] = t_eval
    out["u"] = U
    out["ud"] = UD
    return out


# ---------------------------------------------------------------------------------------------
# Modal data
# ---------------------------------------------------------------------------------------------
def modal_data(p=None):
    """[(f_Hz, zeta), ...] for each complex eigenvalue pair of the state matrix, ascending f.
    f = |lambda| / (2 pi), zeta = -Re(lambda) / |lambda|; real poles (e.g. the compliant mount's
    axle pole, or overdamped modes) are not vibration modes and are left out."""
    A, _, _ = state_matrices(p)
    lam = np.linalg.eigvals(A)
    scale = max(1.0, float(np.max(np.abs(lam))))
    modes = []
    for lm in lam:
        if lm.imag > 1e-9 * scale:
            r = abs(lm)
            modes.append((r / (2.0 * math.pi), -lm.real / r))
    modes.sort()
    return modes
