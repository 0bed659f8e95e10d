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

Unilateral wheel contact (wheels that push and never pull): the section at the end of this file;
`simulate_contact` drives it as a co-simulation master would, with solve_ivp event location at
every contact switch.

Defaults and variants.  The defaults are the FMU's: coupling 'full' and, in `simulate_contact`,
contact 'unilateral'.  `simulate` (and `state_matrices`, `outputs_from_state`) is the bilateral
linear model whatever the coupling.  The thesis's model is coupling 'thesis' with the bilateral
law: `thesis_params()` with `simulate`, or `simulate_contact(..., contact='bilateral')`;
coupling 'thesis' with unilateral contact is refused (ValueError), as the FMU refuses it.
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
        "coupling": "full",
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


def thesis_params(**overrides) -> dict:
    """The thesis's model: default_params with coupling 'thesis' (equations (15), the Appendix A
    listing); use it with the bilateral law (`simulate`, or `simulate_contact(...,
    contact='bilateral')`)."""
    return default_params(**dict({"coupling": "thesis"}, **overrides))


def check_valid(p=None):
    """Raise ValueError for a parameter set the model does not describe (model.md section 8):
    derived ratios that are not finite (overflow or underflow to zero, e.g. m_r = 1e-300), or an
    all-contact system with an eigenvalue of real part >= 0 (e.g. h = 20 m: the destabilising
    m_r g h above the roll or pitch stiffness)."""
    p = _params(p)
    m, Ixx, Izz, g, h = p["m_r"], p["I_xx"], p["I_zz"], p["g"], p["h"]
    ratios = {"k_r/m_r": (p["k_r"], m), "c_r/m_r": (p["c_r"], m), "k_f/m_r": (p["k_f"], m),
              "c_f/m_r": (p["c_f"], m), "m_r g h/I_xx": (m * g * h, Ixx),
              "m_r g h/I_zz": (m * g * h, Izz), "k_r/I_xx": (p["k_r"], Ixx),
              "k_f/I_zz": (p["k_f"], Izz), "m_r g/k_r": (m * g, p["k_r"])}
    # not finite (overflow, or a zero divisor), or zero from a numerator that is not (underflow)
    bad = [k for k, (num, den) in ratios.items()
           if den == 0.0 or not math.isfinite(num / den) or (num / den == 0.0 and num != 0.0)]
    if bad:
        raise ValueError(f"derived ratios not finite numbers: {', '.join(bad)}")
    A, _, _ = state_matrices(p)
    with np.errstate(over="ignore", invalid="ignore"):
        # (the squared entries: a mode's rate squared, as the accelerations' own rates need it)
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(A @ A))):
            raise ValueError("the state matrix overflows (springs and dampers over a mass or "
                             "inertia many orders of magnitude smaller)")
    lam = np.linalg.eigvals(A)
    worst = float(np.max(lam.real))
    # an undamped mode's real parts come out of rounding size, of either sign and depending on
    # the LAPACK kernel: within 1e-10 of the spectrum's scale counts as zero
    if not worst < -1e-10 * float(np.max(np.abs(lam))):
        raise ValueError(f"the all-contact system is not asymptotically stable (an eigenvalue "
                         f"with real part {worst:.3g} 1/s)")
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



def _accelerations(consts, angles, forces, moment_forces, loads, W):
    """The equations of motion: y'', theta_x'', theta_z'' from the wheel forces (the rear
    forces as they enter the roll and the pitch equation) and the external loads; W h theta is
    the destabilising moment of the reactions W of the supports on the ground, linearised at
    their static loads (m_r g with every support on the ground)."""
    m, Ixx, Izz, g, h, a, b, l1, l2 = consts
    tx, tz = angles
    F_rr, F_rl, F_f = forces
    F_rr_roll, F_rl_roll, F_rr_pitch, F_rl_pitch = moment_forces
    F_y, M_x, M_z = loads
    ydd = (F_rr + F_rl + F_f + F_y) / m
    txdd = (-l1 * F_rr_roll + l2 * F_rl_roll + W * h * tx + M_x) / Ixx
    tzdd = (-a * (F_rr_pitch + F_rl_pitch) + b * F_f + W * h * tz + M_z) / Izz
    return ydd, txdd, tzdd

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

    ydd, txdd, tzdd = _accelerations(
        (m, Ixx, Izz, g, h, a, b, l1, l2), (tx, tz), (F_rr, F_rl, F_f),
        (F_rr_roll, F_rl_roll, F_rr_pitch, F_rl_pitch), (F_y, M_x, M_z), m * g)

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


# ---------------------------------------------------------------------------------------------
# Unilateral wheel contact: wheels that push and never pull
# ---------------------------------------------------------------------------------------------
# Three supports: the rear-left wheel, the rear-right wheel and the front pair (one support: with
# the pinned axle its two loads stay equal; with the compliant mount it is the pair below the
# axle).  Support s has rate k_s, damping c_s and static load W_s; its compression from the free
# length is p_s = W_s/k_s - d_s (d_s the deflection of the bilateral model; for the compliant
# mount measured at the pin, d_f = y_a - zbar).  In contact its load is N_s = k_s p_s + c_s p_s'
# (= W_s + F_s, the bilateral load); off the ground N_s = 0, i.e. its dynamic force on the body is
# -W_s.  With the compliant mount and the pair off the ground the mount carries no load:
# W_f - k_2 (y_F - y_a) - c_2 (y_F' - y_a') = 0 sets y_a'.  The destabilising moments m_r g h theta
# of the bilateral model are the moment h theta of the supports' reactions linearised at their
# static loads: W_on h theta, W_on the sum of W_s over the supports on the ground (all on: m_r g;
# in flight none, so y'' = -g and the roll and pitch rates stay constant).  The law takes the full
# coupling: the thesis's dropped cross terms make the equations with a support off the ground
# gain energy, and that combination is refused.
#
# Switching: a support in contact leaves when min(p_s, N_s) reaches zero from above; a support
# off the ground touches down when min(p_s, k_s p_s + c_s p_s') becomes positive (p_s' from the
# free motion).  One event function per support, g_s = min(p_s, k_s p_s + c_s p_s') with p_s'
# from the present contact state, says both: in contact it is min(p_s, N_s), off the ground the
# touchdown test.  p_s' depends on the velocities (and, compliant, on the pin's own rule), never
# on the other supports' states; with the compliant mount the two load functions of the pair are
# positive multiples of each other (N_free = N_contact (2 c_f + c_2)/c_2), so the decision does
# not depend on the state it is evaluated in.
#
# Ideal input steps: at a communication point where support s's ground jumps by dz_s (front pair:
# the mean of its two inputs) the damper impulse is c_s min(dz_s, p_s after the jump) for
# dz_s > 0 and p_s after the jump > 0, nothing otherwise (the limit of a steep ramp: the damper
# pushes only from the moment of contact, a pulling ramp lifts the support at once).  With the
# compliant mount the pair's compression is read at the pin before the pin moves, and the
# effective jump passes the two dampers in series as in the bilateral model.  After the inputs,
# the slopes and the impulse, every support's state is decided afresh by the touchdown test
# (exactly zero counts as off).
#
# Simultaneous switches: supports whose switching functions are equal in exact arithmetic (a
# symmetric vehicle's) differ in their last bits, which depend on the BLAS kernel's summation
# order; solve_ivp would locate one of them and leave the others a hair past zero, to be decided
# at the next communication point.  So once a switch is located, every other support whose own
# switch follows within SIMULTANEOUS_S (extrapolating its rows p_s, L_s linearly in the new
# state) switches with it: the answer does not depend on the last bit of a dot product.
SIMULTANEOUS_S = 1e-10
SUPPORTS = ("rl", "rr", "f")
ALL_ON = (True, True, True)
ALL_OFF = (False, False, False)
CONTACT_FLAGS = ("contact_rl", "contact_rr", "contact_f")


def support_constants(p=None) -> dict:
    """{support: (k_s, c_s, W_s)}: rear wheels k_r, c_r and their static loads; the front pair as
    one support with 2 k_f, 2 c_f and the pair's static load."""
    p = _params(p)
    N0 = static_loads(p)
    return {
        "rl": (p["k_r"], p["c_r"], N0["N_rl"]),
        "rr": (p["k_r"], p["c_r"], N0["N_rr"]),
        "f": (2.0 * p["k_f"], 2.0 * p["c_f"], N0["N_fl"] + N0["N_fr"]),
    }


def _unilateral_rates(p, x, u, ud, on):
    """(x', info) for the contact state on = (rl, rr, f) (True: on the ground).

    The destabilising moments are W_on h theta, W_on the static loads of the supports on the
    ground (m_r g with all of them, none in flight).  A support off the ground needs the full
    coupling: with the thesis's dropped cross terms such a state is refused (ValueError).

    info: per support s the compression p_s, its rate pd_s (in this contact state) and the load
    function L_s = k_s p_s + c_s pd_s; the load N_s (L_s in contact, 0 off); the wheel forces
    F_rl, F_rr, F_fl, F_fr, the loads N_rl..N_fr and y_a."""
    m, Ixx, Izz = p["m_r"], p["I_xx"], p["I_zz"]
    a, b, l1, l2, h, g = p["a"], p["b"], p["l_1"], p["l_2"], p["h"], p["g"]
    k_r, c_r, k_f, c_f = p["k_r"], p["c_r"], p["k_f"], p["c_f"]
    sc = support_constants(p)
    W_rl, W_rr, W_f = sc["rl"][2], sc["rr"][2], sc["f"][2]
    on_rl, on_rr, on_f = on
    if all(on):
        W_on = m * g  # the thesis's m_r g h theta
    else:
        if p["coupling"] == "thesis":
            raise ValueError("a support off the ground needs coupling 'full' (the thesis's "
                             "coupling is refused with unilateral contact)")
        W_on = sum(W_s for W_s, on_s in ((W_rl, on_rl), (W_rr, on_rr), (W_f, on_f)) if on_s)
    y, tx, tz, yd, txd, tzd = x[:6]
    z_rl, z_rr, z_fl, z_fr, F_y, M_x, M_z = u
    z_rld, z_rrd, z_fld, z_frd = ud[:4]
    zbar = 0.5 * (z_fl + z_fr)
    zbard = 0.5 * (z_fld + z_frd)

    # rear wheels: complete deflections (vertical equation, compressions, outputs) and the
    # thesis's partial ones (roll equation without theta_z, pitch equation without theta_x)
    d_rr, dd_rr = y - l1 * tx - a * tz - z_rr, yd - l1 * txd - a * tzd - z_rrd
    d_rl, dd_rl = y + l2 * tx - a * tz - z_rl, yd + l2 * txd - a * tzd - z_rld
    if p["coupling"] == "thesis":
        roll_rr = (y - l1 * tx - z_rr, yd - l1 * txd - z_rrd)
        roll_rl = (y + l2 * tx - z_rl, yd + l2 * txd - z_rld)
        pitch_rr = (y - a * tz - z_rr, yd - a * tzd - z_rrd)
        pitch_rl = (y - a * tz - z_rl, yd - a * tzd - z_rld)
    else:
        roll_rr = pitch_rr = (d_rr, dd_rr)
        roll_rl = pitch_rl = (d_rl, dd_rl)

    def rear(on_s, W_s, d):
        return -(k_r * d[0] + c_r * d[1]) if on_s else -W_s

    F_rr, F_rl = rear(on_rr, W_rr, (d_rr, dd_rr)), rear(on_rl, W_rl, (d_rl, dd_rl))
    F_rr_roll, F_rl_roll = rear(on_rr, W_rr, roll_rr), rear(on_rl, W_rl, roll_rl)
    F_rr_pitch, F_rl_pitch = rear(on_rr, W_rr, pitch_rr), rear(on_rl, W_rl, pitch_rl)

    yF, yFd = y + b * tz, yd + b * tzd
    yad = None
    if p["front_mount"] == "pinned":
        ya = yF
        d_f, dd_f = yF - zbar, yFd - zbard
        F_f = -2.0 * (k_f * d_f + c_f * dd_f) if on_f else -W_f
    else:
        ya = x[6]
        if on_f:
            yad = _axle_rate(p, yF, yFd, ya, zbar, zbard)
            F_f = -p["k_2"] * (yF - ya) - p["c_2"] * (yFd - yad)
        else:
            if not p["c_2"] > 0.0:
                raise ValueError("unilateral contact with the compliant mount needs c_2 > 0 (the "
                                 "axle would be algebraic in the air)")
            # the mount carries no load: W_f - k_2 (y_F - y_a) - c_2 (y_F' - y_a') = 0
            yad = yFd - (W_f - p["k_2"] * (yF - ya)) / p["c_2"]
            F_f = -W_f
        d_f, dd_f = ya - zbar, yad - zbard

    ydd, txdd, tzdd = _accelerations(
        (m, Ixx, Izz, g, h, a, b, l1, l2), (tx, tz), (F_rr, F_rl, F_f),
        (F_rr_roll, F_rl_roll, F_rr_pitch, F_rl_pitch), (F_y, M_x, M_z), W_on)
    rates = [yd, txd, tzd, ydd, txdd, tzdd]
    if yad is not None:
        rates.append(yad)

    info = {"y_a": ya, "F_rl": F_rl, "F_rr": F_rr, "F_fl": 0.5 * F_f, "F_fr": 0.5 * F_f}
    for s, d, dd, F_s, on_s in (("rl", d_rl, dd_rl, F_rl, on_rl), ("rr", d_rr, dd_rr, F_rr, on_rr),
                                ("f", d_f, dd_f, F_f, on_f)):
        k_s, c_s, W_s = sc[s]
        comp, comp_d = W_s / k_s - d, -dd
        info["p_" + s] = comp
        info["pd_" + s] = comp_d
        info["L_" + s] = k_s * comp + c_s * comp_d
        # in contact the load is W_s + F_s (= k_s p_s + c_s p_s'); off the ground exactly zero
        info["N_" + s] = W_s + F_s if on_s else 0.0
    info["N_fl"] = info["N_fr"] = 0.5 * info["N_f"]
    return np.array(rates, dtype=float), info


def _switching_values(p, x, u, ud, on):
    """(g_rl, g_rr, g_f): g_s = min(p_s, k_s p_s + c_s p_s') in the contact state `on`."""
    _, info = _unilateral_rates(p, x, u, ud, on)
    return tuple(min(info["p_" + s], info["L_" + s]) for s in SUPPORTS)


def decide_contact(p, x, u, ud):
    """The contact state by the touchdown test (p_s' from the free motion; exactly zero is off)."""
    g = _switching_values(_params(p), x, u, ud, ALL_OFF)
    return tuple(bool(v > 0.0) for v in g)


def contact_outputs(p, x, u, ud, on, bilateral=False) -> dict:
    """Every interface output (scalars) for state x, inputs u, slopes ud, contact state `on`;
    with bilateral=True the linear model (all supports on, lift_off from the linear loads)."""
    p = _params(p)
    rates, info = _unilateral_rates(p, x, u, ud, ALL_ON if bilateral else on)
    out = {
        "y": x[0], "theta_x": x[1], "theta_z": x[2],
        "y_dot": x[3], "theta_x_dot": x[4], "theta_z_dot": x[5],
        "y_ddot": rates[3], "theta_x_ddot": rates[4], "theta_z_ddot": rates[5],
    }
    for key in ("y_a", "F_rl", "F_rr", "F_fl", "F_fr", "N_rl", "N_rr", "N_fl", "N_fr"):
        out[key] = info[key]
    if bilateral:
        for flag in CONTACT_FLAGS:
            out[flag] = True
        out["lift_off"] = any(info[n] < 0.0 for n in ("N_rl", "N_rr", "N_fl", "N_fr"))
    else:
        for flag, on_s in zip(CONTACT_FLAGS, on):
            out[flag] = bool(on_s)
        out["lift_off"] = not all(on)
    return out


def _affine_parts(fun, n):
    """(f0, Fx, Fu, Fud) with fun(x, u, ud) = f0 + Fx x + Fu u + Fud ud (fun is affine)."""
    zx, zu = np.zeros(n), np.zeros(7)
    f0 = np.asarray(fun(zx, zu, zu), float)
    Fx = np.column_stack([np.asarray(fun(e, zu, zu), float) - f0 for e in np.eye(n)])
    Fu = np.column_stack([np.asarray(fun(zx, e, zu), float) - f0 for e in np.eye(7)])
    Fud = np.column_stack([np.asarray(fun(zx, zu, e), float) - f0 for e in np.eye(7)])
    return f0, Fx, Fu, Fud


@dataclass
class ContactSystem:
    """x' = A x + B0 u + B1 u' + e and the switching rows (p_s, L_s per support, in SUPPORTS
    order) = G0 + Gx x + Gu u + Gud u' of one contact state (read off _unilateral_rates)."""

    on: tuple
    A: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    e: np.ndarray
    G0: np.ndarray
    Gx: np.ndarray
    Gu: np.ndarray
    Gud: np.ndarray


def contact_system(p, on) -> ContactSystem:
    p = _params(p)
    n = n_states(p)
    e, A, B0, B1 = _affine_parts(lambda x, u, ud: _unilateral_rates(p, x, u, ud, on)[0], n)

    def rows(x, u, ud):
        info = _unilateral_rates(p, x, u, ud, on)[1]
        return [info[k + s] for s in SUPPORTS for k in ("p_", "L_")]

    G0, Gx, Gu, Gud = _affine_parts(rows, n)
    return ContactSystem(tuple(on), A, B0, B1, e, G0, Gx, Gu, Gud)


def unilateral_impulse(p, x, u_before, u_after):
    """(x after the ideal input step u_before -> u_after, {support: (dz_s, effective jump)}).

    The damper of support s transmits c_s min(dz_s, p_s after the jump) for a pushing jump
    (dz_s > 0) onto a support compressed after it, nothing otherwise; the displacements stay."""
    p = _params(p)
    a, b, l1, l2 = p["a"], p["b"], p["l_1"], p["l_2"]
    du = np.asarray(u_after, float) - np.asarray(u_before, float)
    dz = {"rl": du[I_ZRL], "rr": du[I_ZRR], "f": 0.5 * (du[I_ZFL] + du[I_ZFR])}
    # compressions with the new ground and the state before the jump (compliant: at the pin
    # before it moves)
    zero = np.zeros(7)
    _, info = _unilateral_rates(p, x, np.asarray(u_after, float), zero, ALL_ON)
    gen = np.zeros(3)
    P = {"rr": np.array([1.0, -l1, -a]), "rl": np.array([1.0, l2, -a]),
         "f": np.array([1.0, 0.0, b])}
    sc = support_constants(p)
    x_new = np.array(x, float)
    used = {}
    for s in SUPPORTS:
        comp = info["p_" + s]
        eff = min(dz[s], comp) if (dz[s] > 0.0 and comp > 0.0) else 0.0
        used[s] = (float(dz[s]), float(eff))
        if eff == 0.0:
            continue
        c_s = sc[s][1]
        if s == "f" and p["front_mount"] == "compliant":
            c_2 = p["c_2"]
            # the pair's damper and the mount's in series; the pin moves by its share
            x_new[6] += c_s / (c_s + c_2) * eff
            c_s = c_s * c_2 / (c_s + c_2)
        gen += c_s * eff * P[s]
    x_new[3:6] += gen / np.array([p["m_r"], p["I_xx"], p["I_zz"]])
    return x_new, used


def unloaded_pin(p, x):
    """y_a where the compliant mount carries no load (its spring at its free length)."""
    p = _params(p)
    W_f = support_constants(p)["f"][2]
    return x[0] + p["b"] * x[2] - W_f / p["k_2"]


@dataclass
class Segment:
    """The motion over [t0, t1] inside communication step k in contact state `on`."""

    t0: float
    t1: float
    k: int
    on: tuple
    x0: np.ndarray
    sol: object


@dataclass
class ContactRun:
    """What a master sees of a run, and what happened inside the steps.

    before[name][k]: outputs at times[k] when the step ending there returns (the inputs of the
    previous step extrapolated, before the master sets those of times[k]); after[name][k]: once
    the inputs of times[k] are set (after the impulse and the contact decision).  Both hold the
    contact flags and lift_off as boolean arrays.  switches: (t, support, on) located inside the
    steps; decisions: (t_k, support, on) changes decided at communication points; impulses:
    (t_k, support, dz_s, effective jump) for every support whose ground jumped."""

    p: dict
    times: np.ndarray
    values: np.ndarray
    slopes: np.ndarray
    bilateral: bool
    initial_contact: tuple
    before: dict
    after: dict
    switches: list
    decisions: list
    impulses: list
    segments: list

    def history(self):
        """[(t, contact state from t on)], from the start through every change."""
        out = [(float(self.times[0]), self.initial_contact)]
        events = sorted([(t, s, on) for t, s, on in self.switches]
                        + [(t, s, on) for t, s, on in self.decisions], key=lambda e: e[0])
        state = list(self.initial_contact)
        for t, s, on in events:
            state[SUPPORTS.index(s)] = on
            out.append((float(t), tuple(state)))
        return out

    def contact_at(self, t):
        """The contact state at time t inside a step (for t at a switch: the state after it)."""
        state = self.initial_contact
        for t_c, on in self.history():
            if t_c <= t:
                state = on
        return state

    def outputs_at(self, ts) -> dict:
        """Outputs at times ts inside the steps (at a switch or communication time: the value at
        the end of the segment that ends there)."""
        ts = np.asarray(ts, float)
        rows = []
        for t in ts:
            seg = next((sg for sg in self.segments if sg.t0 < t <= sg.t1), None)
            if seg is None:
                seg = self.segments[0]
            x = seg.x0 if t == seg.t0 else seg.sol(t)
            k = seg.k
            u = self.values[k] + self.slopes[k] * (t - self.times[k])
            rows.append(contact_outputs(self.p, x, u, self.slopes[k], seg.on, self.bilateral))
        return {name: np.array([r[name] for r in rows]) for name in rows[0]} | {"t": ts}

    def describe(self) -> str:
        lines = [f"start: {dict(zip(SUPPORTS, self.initial_contact))}"]
        events = [(t, s, on, "inside a step") for t, s, on in self.switches]
        events += [(t, s, on, "at a communication point") for t, s, on in self.decisions]
        for t, s, on, where in sorted(events, key=lambda e: e[0]):
            lines.append(f"t = {t:.15f} s: {s} {'touches down' if on else 'leaves'} ({where})")
        return "\n".join(lines)


def _switches_soon(sysm, j, on_j, x, tau, u_k, s_k):
    """Whether support j, in state on_j of the contact system sysm at state x, tau into a step
    with inputs u_k + s_k tau, switches within SIMULTANEOUS_S: its rows p_j, L_j extrapolated
    linearly over that time (in contact: one of them reaches zero; off: both are positive)."""
    rows = slice(2 * j, 2 * j + 2)
    g1 = sysm.Gu[rows] @ s_k
    r = sysm.Gx[rows] @ x + sysm.G0[rows] + sysm.Gu[rows] @ u_k + sysm.Gud[rows] @ s_k + g1 * tau
    xdot = sysm.A @ x + sysm.B0 @ (u_k + s_k * tau) + sysm.B1 @ s_k + sysm.e
    ahead = r + SIMULTANEOUS_S * (sysm.Gx[rows] @ xdot + g1)
    return bool(np.min(ahead) <= 0.0) if on_j else bool(np.min(ahead) > 0.0)


def simulate_contact(p=None, times=None, values=None, slopes=None, q0=(0.0, 0.0, 0.0),
                     qd0=(0.0, 0.0, 0.0), contact="unilateral", method=None, rtol=1e-12,
                     atol=1e-15, max_step=np.inf) -> ContactRun:
    """A co-simulation master's run under the unilateral (or bilateral) contact law.

    times   communication points t_0 < t_1 < ... (the run starts at t_0)
    values  values[k]: the 7 inputs the master sets at times[k] (values[0] are the start values)
    slopes  slopes[k]: their derivatives set with them (first-order hold over the step; default
            zero: held); the inputs over [t_k, t_k+1] are values[k] + slopes[k] (t - t_k)
    Each step is integrated with solve_ivp, restarted at every contact switch it locates (event
    functions g_s, see above, with the supports that switch within SIMULTANEOUS_S of it); at each
    communication point the inputs' jump gives the damper impulse and the contact state is
    decided afresh.  coupling 'thesis' takes contact='bilateral' (the thesis's model); with the
    unilateral law it is refused (ValueError).
    """
    p = _params(p)
    if contact not in ("unilateral", "bilateral"):
        raise ValueError(f"contact must be 'unilateral' or 'bilateral', not {contact!r}")
    bilateral = contact == "bilateral"
    if not bilateral and p["coupling"] == "thesis":
        raise ValueError("coupling 'thesis' is refused with contact 'unilateral': the thesis's "
                         "dropped roll-pitch cross terms make the equations with a support off "
                         "the ground gain energy; set coupling='full', or contact='bilateral' "
                         "for the thesis's own model")
    compliant = p["front_mount"] == "compliant"
    if compliant and not bilateral and not p["c_2"] > 0.0:
        raise ValueError("unilateral contact with the compliant mount needs c_2 > 0")
    times = np.asarray(times, float)
    nt = len(times)
    values = np.asarray(values, float).reshape(nt, 7)
    slopes = np.zeros((nt, 7)) if slopes is None else np.asarray(slopes, float).reshape(nt, 7)
    if np.any(np.diff(times) <= 0.0):
        raise ValueError("communication times must increase")
    n = n_states(p)
    systems = {}

    def system(on):
        if on not in systems:
            systems[on] = contact_system(p, on)
        return systems[on]

    if method is None:
        ev = np.linalg.eigvals(system(ALL_ON).A)
        method = "Radau" if np.max(np.abs(ev)) > 1e4 else "DOP853"
    J = step_jump_matrix(p)

    # start: the touchdown test on the initial state (compliant: the pin unloaded); a pair on
    # the ground starts with its pin at the static force balance
    x = np.zeros(n)
    x[:3], x[3:6] = q0, qd0
    if bilateral:
        x = initial_state(p, q0, qd0, values[0])
        on = ALL_ON
    else:
        if compliant:
            x[6] = unloaded_pin(p, x)
        on = decide_contact(p, x, values[0], slopes[0])
        if compliant and on[2]:
            x[6] = initial_state(p, q0, qd0, values[0])[6]
    initial_contact = on

    def outputs(xx, u, ud, onn):
        return contact_outputs(p, xx, u, ud, onn, bilateral)

    first = outputs(x, values[0], slopes[0], on)
    before = {name: [val] for name, val in first.items()}
    after = {name: [val] for name, val in first.items()}
    switches, decisions, impulses, segments = [], [], [], []

    for k in range(nt - 1):
        t_k, t_next = float(times[k]), float(times[k + 1])
        u_k, s_k = values[k], slopes[k]
        t_cur = t_k
        stalls = 0
        while True:
            sysm = system(on)
            c0 = sysm.B0 @ u_k + sysm.B1 @ s_k + sysm.e
            c1 = sysm.B0 @ s_k
            g0 = sysm.G0 + sysm.Gu @ u_k + sysm.Gud @ s_k
            g1 = sysm.Gu @ s_k

            def rhs(t, xx, A=sysm.A, c0=c0, c1=c1):
                return A @ xx + c0 + c1 * (t - t_k)

            events = []
            if not bilateral:
                for i in range(3):
                    def ev(t, xx, i=i, Gx=sysm.Gx, g0=g0, g1=g1):
                        tau = t - t_k
                        r0 = Gx[2 * i] @ xx + g0[2 * i] + g1[2 * i] * tau
                        r1 = Gx[2 * i + 1] @ xx + g0[2 * i + 1] + g1[2 * i + 1] * tau
                        return min(r0, r1)

                    ev.terminal = True
                    ev.direction = -1.0 if on[i] else 1.0
                    events.append(ev)
            kwargs = {"jac": sysm.A} if method in ("Radau", "BDF") else {}
            sol = scipy.integrate.solve_ivp(rhs, (t_cur, t_next), x, method=method, rtol=rtol,
                                            atol=atol, dense_output=True, events=events or None,
                                            max_step=max_step, **kwargs)
            if not sol.success:
                raise RuntimeError(f"solve_ivp failed on [{t_cur}, {t_next}]: {sol.message}")
            t_stop = float(sol.t[-1])
            segments.append(Segment(t_cur, t_stop, k, on, x.copy(), sol.sol))
            x = sol.y[:, -1].copy()
            if sol.status != 1:
                break
            fired = [i for i in range(len(events)) if len(sol.t_events[i])]
            i = fired[0]
            t_e = float(sol.t_events[i][0])
            x = np.asarray(sol.y_events[i][0], float).copy()
            new = list(on)
            new[i] = not on[i]
            switched = [i]
            # the supports whose own switch follows within SIMULTANEOUS_S switch with it
            more = True
            while more:
                more = False
                for j in range(3):
                    if j not in switched and _switches_soon(system(tuple(new)), j, new[j], x,
                                                            t_e - t_k, u_k, s_k):
                        new[j] = not new[j]
                        switched.append(j)
                        more = True
            on = tuple(new)
            for j in sorted(switched):
                switches.append((t_e, SUPPORTS[j], on[j]))
            stalls = stalls + 1 if t_e <= t_cur else 0
            if stalls > 10:
                raise RuntimeError(f"contact switches without progress at t = {t_e}")
            t_cur = t_e
            if t_cur >= t_next:
                break

        # the step ends: what the master reads before it sets the next inputs
        u_end = u_k + s_k * (t_next - t_k)
        for name, val in outputs(x, u_end, s_k, on).items():
            before[name].append(val)
        # the master sets the inputs of t_next: impulse, then the contact state afresh
        u_new, s_new = values[k + 1], slopes[k + 1]
        if np.any(u_new != u_end):
            if bilateral:
                x = x + J @ (u_new - u_end)
            else:
                x, used = unilateral_impulse(p, x, u_end, u_new)
                for s, (dz, eff) in used.items():
                    if dz != 0.0:
                        impulses.append((t_next, s, dz, eff))
        if not bilateral:
            new = decide_contact(p, x, u_new, s_new)
            for s, old_s, new_s in zip(SUPPORTS, on, new):
                if old_s != new_s:
                    decisions.append((t_next, s, new_s))
            on = new
        for name, val in outputs(x, u_new, s_new, on).items():
            after[name].append(val)

    before = {name: np.array(v) for name, v in before.items()}
    after = {name: np.array(v) for name, v in after.items()}
    before["t"] = after["t"] = times
    return ContactRun(p, times, values, slopes, bilateral, initial_contact, before, after,
                      switches, decisions, impulses, segments)
