//! The assembled linear system x' = A x + B0 u + B1 u' (docs/rover.md: wheels, equations of motion, inputs
//! between communication points).
//!
//! State x = [y, theta_x, theta_z, y', theta_x', theta_z', y_a]: the pin state y_a is always
//! present so every variant has one shape; when the axle is pinned its row is zero and it is
//! not used (the pin then follows y + b theta_z).
//! Input u = [z_rl, z_rr, z_fl, z_fr, F_y, M_x, M_z].

// What a step runs is #[inline]: the libraries inline unhinted functions only below a low
// threshold (fmu_build/src/tools.rs).

// Matrix assembly reads best with explicit indices, as the equations are written.
#![allow(clippy::needless_range_loop)]

use super::columns::axpy;
use super::params::{Coupling, FrontMount, Params};
use nalgebra::{SMatrix, SVector};

/// Number of states (the pin state included).
pub const NX: usize = 7;
/// Number of inputs.
pub const NU: usize = 7;

/// A state-sized square matrix.
pub type MatX = SMatrix<f64, NX, NX>;
/// State-by-input matrix.
pub type MatXU = SMatrix<f64, NX, NU>;
/// Number of Real outputs in [`Outputs::to_vector`] order.
pub const NY: usize = 18;
/// Output-by-state matrix.
pub type MatYX = SMatrix<f64, NY, NX>;
/// Output-by-input matrix.
pub type MatYU = SMatrix<f64, NY, NU>;
/// A vector of the Real outputs.
pub type VecY = SVector<f64, NY>;
/// A state vector.
pub type VecX = SVector<f64, NX>;
/// An input vector.
pub type VecU = SVector<f64, NU>;

/// Index of each input in u.
pub mod input {
    /// Ground under the rear-left wheel.
    pub const Z_RL: usize = 0;
    /// Ground under the rear-right wheel.
    pub const Z_RR: usize = 1;
    /// Ground under the front-left wheel.
    pub const Z_FL: usize = 2;
    /// Ground under the front-right wheel.
    pub const Z_FR: usize = 3;
    /// External vertical force.
    pub const F_Y: usize = 4;
    /// External roll moment.
    pub const M_X: usize = 5;
    /// External pitch moment.
    pub const M_Z: usize = 6;
}

/// Index of the pin state in x.
pub const YA: usize = 6;

/// The three supports of unilateral contact, as bits of a contact mask.
pub mod support {
    /// The rear-left wheel.
    pub const RL: u8 = 1;
    /// The rear-right wheel.
    pub const RR: u8 = 2;
    /// The front pair (one support: the pinned axle keeps its two loads equal).
    pub const F: u8 = 4;
    /// Every support on the ground: the linear (bilateral) system.
    pub const ALL: u8 = 7;
}

/// Everything derived from the state and the inputs at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    /// Displacements [y, theta_x, theta_z].
    pub q: [f64; 3],
    /// Rates [y', theta_x', theta_z'].
    pub qd: [f64; 3],
    /// Accelerations [y'', theta_x'', theta_z''].
    pub qdd: [f64; 3],
    /// Front axle pin displacement.
    pub y_a: f64,
    /// Dynamic wheel forces on the body [rl, rr, fl, fr], positive up.
    pub forces: [f64; 4],
    /// Total wheel loads [rl, rr, fl, fr]: static share plus dynamic force.
    pub loads: [f64; 4],
    /// Bilateral contact: whether any wheel load is below zero. Unilateral: whether any support
    /// is off the ground.
    pub lift_off: bool,
    /// Whether the rear-left wheel, the rear-right wheel and the front pair are on the ground
    /// (always true with bilateral contact).
    pub contact: [bool; 3],
}

impl Outputs {
    /// The Real outputs in the order y, y', y'', theta_x, theta_x', theta_x'', theta_z,
    /// theta_z', theta_z'', y_a, F_rl, F_rr, F_fl, F_fr, N_rl, N_rr, N_fl, N_fr.
    #[inline]
    pub fn to_vector(&self) -> VecY {
        let mut v = VecY::zeros();
        for i in 0..3 {
            v[3 * i] = self.q[i];
            v[3 * i + 1] = self.qd[i];
            v[3 * i + 2] = self.qdd[i];
        }
        v[9] = self.y_a;
        for i in 0..4 {
            v[10 + i] = self.forces[i];
            v[14 + i] = self.loads[i];
        }
        v
    }

    /// The outputs from a vector in [`Outputs::to_vector`] order.
    #[inline]
    pub fn from_vector(v: &VecY) -> Self {
        let mut o = Outputs::default();
        for i in 0..3 {
            o.q[i] = v[3 * i];
            o.qd[i] = v[3 * i + 1];
            o.qdd[i] = v[3 * i + 2];
        }
        o.y_a = v[9];
        for i in 0..4 {
            o.forces[i] = v[10 + i];
            o.loads[i] = v[14 + i];
        }
        o.lift_off = o.loads.iter().any(|&n| n < 0.0);
        o.contact = [true; 3];
        o
    }
}

/// The outputs as an affine map of the physical state, the inputs and their slopes:
/// y = cx x + du u + dd u' + y0.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputMap {
    /// Output-by-state.
    pub cx: MatYX,
    /// Output-by-input.
    pub du: MatYU,
    /// Output-by-input-slope.
    pub dd: MatYU,
    /// The constant part (the static wheel loads).
    pub y0: VecY,
}

/// The linear system of one parameter set.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    /// State matrix.
    pub a: MatX,
    /// Input matrix of u.
    pub b0: MatXU,
    /// Input matrix of u' (the dampers' path; nonzero only in the rate and pin rows).
    pub b1: MatXU,
    /// Input matrix of the shifted state xi = x - B1 u: B0 + A B1 (u' no longer appears).
    pub b: MatXU,
    /// Constant forcing: the weight share of each support off the ground (zero when every
    /// support is on it), so that x' = A x + B0 u + B1 u' + bias.
    pub bias: VecX,
    /// The supports on the ground in this system (bits [`support::RL`], [`support::RR`],
    /// [`support::F`]).
    pub mask: u8,
    /// The constant forcing as loads and an offset the exact map takes without a column of its
    /// own: bias = B input_bias + A state_offset (the weight shares are external loads on the
    /// body; the airborne compliant pin's constant rate is an offset of its position).
    pub input_bias: VecU,
    /// See [`System::input_bias`].
    pub state_offset: VecX,
    /// The output map.
    pub out: OutputMap,
    // The output-by-input map of the shifted state, cx B1 + du (y = cx xi + fu u + dd u' +
    // y0, as x = xi + B1 u), by columns.
    fu: [[f64; NY]; NU],
    // The shifted state's rate s' = A s + B u + bias by columns [A | B]: model exchange's
    // right-hand side.
    rhs: [[f64; NX]; NX + NU],
    /// How the physical initial state moves with the inputs set before it (the compliant
    /// pin's static balance).
    pub x0u: MatXU,
    p: Params,
}

impl System {
    /// Assembles the system for a parameter set (assumed validated), every support on the
    /// ground: the thesis's linear model.
    pub fn new(p: &Params) -> Self {
        Self::with_contact(p, support::ALL)
    }

    /// The system with only the supports in `mask` on the ground: a support off it is left out
    /// of the stiffness and damping and pushes with its weight share removed (its dynamic force
    /// is -W_s); the compliant mount's axle then moves so that the mount carries no load.
    // Out of line: called from several places, and large (the library stays small).
    #[inline(never)]
    pub fn with_contact(p: &Params, mask: u8) -> Self {
        let on = |bit: u8| mask & bit != 0;
        // Deflection rows d = G q - S z for the rear-left, rear-right wheels and the front pin.
        let g_rl = [1.0, p.l_2, -p.a];
        let g_rr = [1.0, -p.l_1, -p.a];
        let g_f = [1.0, 0.0, p.b];
        let mut s_rl = [0.0; NU];
        s_rl[input::Z_RL] = 1.0;
        let mut s_rr = [0.0; NU];
        s_rr[input::Z_RR] = 1.0;
        let mut s_f = [0.0; NU];
        s_f[input::Z_FL] = 0.5;
        s_f[input::Z_FR] = 0.5;

        // Each wheel group (rows, spring, damper, input selection) adds
        // G^T (-k (G q - S z) - c (G q' - S z')) to the generalised forces.
        let mut groups = Vec::with_capacity(3);
        if on(support::RL) {
            groups.push((g_rl, p.k_r, p.c_r, s_rl));
        }
        if on(support::RR) {
            groups.push((g_rr, p.k_r, p.c_r, s_rr));
        }
        if p.front_mount == FrontMount::Pinned && on(support::F) {
            groups.push((g_f, 2.0 * p.k_f, 2.0 * p.c_f, s_f));
        }
        let mut kq = SMatrix::<f64, 3, 3>::zeros();
        let mut cq = SMatrix::<f64, 3, 3>::zeros();
        let mut kz = SMatrix::<f64, 3, NU>::zeros();
        let mut cz = SMatrix::<f64, 3, NU>::zeros();
        for (g, k, c, s) in &groups {
            for i in 0..3 {
                for j in 0..3 {
                    kq[(i, j)] += k * g[i] * g[j];
                    cq[(i, j)] += c * g[i] * g[j];
                }
                for j in 0..NU {
                    kz[(i, j)] += k * g[i] * s[j];
                    cz[(i, j)] += c * g[i] * s[j];
                }
            }
        }
        if p.coupling == Coupling::Thesis {
            // The thesis superposed roll and pitch separately: no roll-pitch cross terms.
            for m in [&mut kq, &mut cq] {
                m[(1, 2)] = 0.0;
                m[(2, 1)] = 0.0;
            }
        }
        // The reactions of the supports on the ground, linearised at their static loads, act
        // at h below the c.g.: a tilt theta moves them by h theta, a destabilising moment
        // W_on h theta on roll and pitch. Every support down: the whole weight m_r g (the
        // thesis's w_r h, bit for bit); none: no moment, so a body in flight turns freely.
        let wh = p.supported_weight(mask) * p.h;
        kq[(1, 1)] -= wh;
        kq[(2, 2)] -= wh;

        // Generalised forces Q = Fq q + Fv q' + Fya y_a + Qz u + Qzd u'; then q'' = M^-1 Q.
        let mut fq = -kq;
        let mut fv = -cq;
        let mut fya = [0.0; 3];
        let mut qz = kz;
        let mut qzd = cz;
        qz[(0, input::F_Y)] = 1.0;
        qz[(1, input::M_X)] = 1.0;
        qz[(2, input::M_Z)] = 1.0;
        let mut a = MatX::zeros();
        let mut b0 = MatXU::zeros();
        let mut b1 = MatXU::zeros();
        // An off support's weight share, as a generalised force on (y, theta_x, theta_z).
        let stat = p.static_loads();
        let weights = [stat[0], stat[1], stat[2] + stat[3]];
        let mut q0 = [0.0; 3];
        for (bit, g, w) in [
            (support::RL, g_rl, weights[0]),
            (support::RR, g_rr, weights[1]),
            (support::F, g_f, weights[2]),
        ] {
            if !on(bit) {
                for i in 0..3 {
                    q0[i] -= w * g[i];
                }
            }
        }
        let mut bias = VecX::zeros();
        let mut input_bias = VecU::zeros();
        for i in 0..3 {
            input_bias[input::F_Y + i] = q0[i];
        }
        let mut state_offset = VecX::zeros();
        if p.front_mount == FrontMount::Compliant && !on(support::F) {
            // The pair in the air: the massless axle moves so that the mount carries nothing,
            // W_f - k_2 (y_F - y_a) - c_2 (y_F' - y_a') = 0 (c_2 > 0, checked by validation).
            for j in 0..3 {
                a[(YA, j)] = p.k_2 / p.c_2 * g_f[j];
                a[(YA, 3 + j)] = g_f[j];
            }
            a[(YA, YA)] = -p.k_2 / p.c_2;
            bias[YA] = -weights[2] / p.c_2;
            state_offset[YA] = weights[2] / p.k_2;
        } else if p.front_mount == FrontMount::Compliant {
            // Axle balance 2 k_f (y_a - zbar) + 2 c_f (y_a' - zbar') = k_2 (y_F - y_a) + c_2 (y_F' - y_a')
            // solved for y_a'; substituted into the mount force F_f = -k_2 (y_F - y_a) - c_2 (y_F' - y_a').
            // The factors are formed directly (not as k_2 - k_2 c_2 / D) so that a stiff mount
            // loses no digits to cancellation.
            let d = 2.0 * p.c_f + p.c_2;
            let (wf, wm) = (2.0 * p.c_f / d, p.c_2 / d);
            let f_q = -p.k_2 * wf; // per unit y_F
            let f_v = -p.c_2 * wf; // per unit y_F'
            let f_ya = (p.k_2 * 2.0 * p.c_f - p.c_2 * 2.0 * p.k_f) / d;
            let f_z = p.c_2 * 2.0 * p.k_f / d; // per unit zbar
            let f_zd = p.c_2 * wf; // per unit zbar'
            for i in 0..3 {
                for j in 0..3 {
                    fq[(i, j)] += f_q * g_f[i] * g_f[j];
                    fv[(i, j)] += f_v * g_f[i] * g_f[j];
                }
                fya[i] = f_ya * g_f[i];
                for j in 0..NU {
                    qz[(i, j)] += f_z * g_f[i] * s_f[j];
                    qzd[(i, j)] += f_zd * g_f[i] * s_f[j];
                }
            }
            for j in 0..3 {
                a[(YA, j)] = p.k_2 / d * g_f[j];
                a[(YA, 3 + j)] = wm * g_f[j];
            }
            a[(YA, YA)] = -(2.0 * p.k_f + p.k_2) / d;
            for j in 0..NU {
                b0[(YA, j)] = 2.0 * p.k_f / d * s_f[j];
                b1[(YA, j)] = wf * s_f[j];
            }
        }
        let inertia = [p.m_r, p.i_xx, p.i_zz];
        for i in 0..3 {
            a[(i, 3 + i)] = 1.0;
            for j in 0..3 {
                a[(3 + i, j)] = fq[(i, j)] / inertia[i];
                a[(3 + i, 3 + j)] = fv[(i, j)] / inertia[i];
            }
            a[(3 + i, YA)] = fya[i] / inertia[i];
            bias[3 + i] = q0[i] / inertia[i];
            for j in 0..NU {
                b0[(3 + i, j)] = qz[(i, j)] / inertia[i];
                b1[(3 + i, j)] = qzd[(i, j)] / inertia[i];
            }
        }
        let b = b0 + a * b1;
        let mut out = Self::output_map(p, &a, &b0, &b1, [g_rl, g_rr], g_f, s_f);
        if mask != support::ALL {
            Self::lift_off_rows(&mut out, &bias, mask, weights);
        }
        // (A pair in the air at the start hangs on the mount, whatever the ground does.)
        let mut x0u = MatXU::zeros();
        if p.front_mount == FrontMount::Compliant && on(support::F) {
            for j in 0..NU {
                x0u[(YA, j)] = 2.0 * p.k_f / (2.0 * p.k_f + p.k_2) * s_f[j];
            }
        }
        let f = out.cx * b1 + out.du;
        let mut rhs = [[0.0; NX]; NX + NU];
        for j in 0..NX {
            rhs[j][..NX].copy_from_slice(a.column(j).as_slice());
        }
        for j in 0..NU {
            rhs[NX + j][..NX].copy_from_slice(b.column(j).as_slice());
        }
        System {
            a,
            b0,
            b1,
            b,
            bias,
            mask,
            input_bias,
            state_offset,
            fu: f.data.0,
            rhs,
            out,
            x0u,
            p: p.clone(),
        }
    }

    /// Rows of the output map, from the wheel deflections (docs/rover.md, "Wheels").
    fn output_map(
        p: &Params,
        a: &MatX,
        b0: &MatXU,
        b1: &MatXU,
        g_rear: [[f64; 3]; 2],
        g_f: [f64; 3],
        s_f: [f64; NU],
    ) -> OutputMap {
        let mut m = OutputMap {
            cx: MatYX::zeros(),
            du: MatYU::zeros(),
            dd: MatYU::zeros(),
            y0: VecY::zeros(),
        };
        for i in 0..3 {
            m.cx[(3 * i, i)] = 1.0;
            m.cx[(3 * i + 1, 3 + i)] = 1.0;
            // Accelerations: the rate rows of x' = A x + B0 u + B1 u'.
            for j in 0..NX {
                m.cx[(3 * i + 2, j)] = a[(3 + i, j)];
            }
            for j in 0..NU {
                m.du[(3 * i + 2, j)] = b0[(3 + i, j)];
                m.dd[(3 * i + 2, j)] = b1[(3 + i, j)];
            }
        }
        // Rear wheels: F = -k (g q - z) - c (g q' - z').
        for (w, (g, z)) in [(0, (g_rear[0], input::Z_RL)), (1, (g_rear[1], input::Z_RR))] {
            for j in 0..3 {
                m.cx[(10 + w, j)] = -p.k_r * g[j];
                m.cx[(10 + w, 3 + j)] = -p.c_r * g[j];
            }
            m.du[(10 + w, z)] = p.k_r;
            m.dd[(10 + w, z)] = p.c_r;
        }
        // Front pair: each wheel carries half of -2 (k_f (y_a - zbar) + c_f (y_a' - zbar')), with
        // the pin y_a = g_f q when pinned, the pin state (and its rate row) when compliant.
        match p.front_mount {
            FrontMount::Pinned => {
                for j in 0..3 {
                    m.cx[(9, j)] = g_f[j];
                    m.cx[(12, j)] = -p.k_f * g_f[j];
                    m.cx[(12, 3 + j)] = -p.c_f * g_f[j];
                }
            }
            FrontMount::Compliant => {
                m.cx[(9, YA)] = 1.0;
                for j in 0..NX {
                    m.cx[(12, j)] = -p.c_f * a[(YA, j)];
                }
                m.cx[(12, YA)] -= p.k_f;
                for j in 0..NU {
                    m.du[(12, j)] = -p.c_f * b0[(YA, j)];
                    m.dd[(12, j)] = -p.c_f * b1[(YA, j)];
                }
            }
        }
        for j in 0..NU {
            m.du[(12, j)] += p.k_f * s_f[j];
            m.dd[(12, j)] += p.c_f * s_f[j];
        }
        let front = m.cx.row(12).into_owned();
        m.cx.set_row(13, &front);
        let (du, dd) = (m.du.row(12).into_owned(), m.dd.row(12).into_owned());
        m.du.set_row(13, &du);
        m.dd.set_row(13, &dd);
        // Loads: the static share plus the dynamic force.
        let stat = p.static_loads();
        for w in 0..4 {
            let (c, u, d) = (
                m.cx.row(10 + w).into_owned(),
                m.du.row(10 + w).into_owned(),
                m.dd.row(10 + w).into_owned(),
            );
            m.cx.set_row(14 + w, &c);
            m.du.set_row(14 + w, &u);
            m.dd.set_row(14 + w, &d);
            m.y0[14 + w] = stat[w];
        }
        m
    }

    /// The output rows of the supports off the ground: no load, a dynamic force of minus the
    /// weight share; the accelerations gain the constant forcing.
    fn lift_off_rows(out: &mut OutputMap, bias: &VecX, mask: u8, weights: [f64; 3]) {
        for i in 0..3 {
            out.y0[3 * i + 2] = bias[3 + i];
        }
        let rows: [(u8, &[usize], f64); 3] = [
            (support::RL, &[0], weights[0]),
            (support::RR, &[1], weights[1]),
            (support::F, &[2, 3], weights[2] / 2.0),
        ];
        for (bit, wheels, w) in rows {
            if mask & bit != 0 {
                continue;
            }
            for &k in wheels {
                for r in [10 + k, 14 + k] {
                    out.cx.row_mut(r).fill(0.0);
                    out.du.row_mut(r).fill(0.0);
                    out.dd.row_mut(r).fill(0.0);
                }
                out.y0[10 + k] = -w;
                out.y0[14 + k] = 0.0;
            }
        }
    }

    /// The parameters this system was assembled from.
    #[inline]
    pub fn params(&self) -> &Params {
        &self.p
    }

    /// The physical state x = xi + B1 u of a shifted state xi.
    #[inline]
    pub fn physical(&self, xi: &VecX, u: &VecU) -> VecX {
        xi + self.b1 * u
    }

    /// The shifted state xi = x - B1 u of a physical state x.
    #[inline]
    pub fn shifted(&self, x: &VecX, u: &VecU) -> VecX {
        x - self.b1 * u
    }

    /// The physical initial state: displacements and rates from the parameters; the compliant
    /// mount's pin at its static force balance with the current inputs.
    pub fn initial_state(&self, u: &VecU) -> VecX {
        let p = &self.p;
        let mut x = VecX::zeros();
        x[0] = p.y_0;
        x[1] = p.theta_x_0;
        x[2] = p.theta_z_0;
        x[3] = p.y_dot_0;
        x[4] = p.theta_x_dot_0;
        x[5] = p.theta_z_dot_0;
        if p.front_mount == FrontMount::Compliant {
            let y_f = p.y_0 + p.b * p.theta_z_0;
            let zbar = 0.5 * (u[input::Z_FL] + u[input::Z_FR]);
            x[YA] = (p.k_2 * y_f + 2.0 * p.k_f * zbar) / (2.0 * p.k_f + p.k_2);
        }
        x
    }

    /// All outputs from the shifted state xi, the inputs u and their slopes ud (`ramp`: some
    /// slope is nonzero; without one the slope term is skipped). The same values as
    /// [`System::outputs`] of the physical state, without forming it: column by column over
    /// the 18 rows (whole SSE2 pairs).
    #[inline]
    pub fn outputs_shifted(&self, xi: &VecX, u: &VecU, ud: &VecU, ramp: bool) -> Outputs {
        let m = &self.out;
        let mut y = m.y0.data.0[0];
        axpy(&mut y, &m.cx.data.0, &xi.data.0[0]);
        axpy(&mut y, &self.fu, &u.data.0[0]);
        if ramp {
            axpy(&mut y, &m.dd.data.0, &ud.data.0[0]);
        }
        Outputs::from_vector(&VecY::from_column_slice(&y))
    }

    /// The rate of the shifted state, s' = A s + (B0 + A B1) u + bias, into `out` (7 values):
    /// one column product over [A | B].
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn shifted_rate(&self, xi: &VecX, u: &VecU, out: &mut [f64]) {
        let (x, u) = (&xi.data.0[0], &u.data.0[0]);
        let mut acc = self.bias.data.0[0];
        for j in 0..NX {
            for i in 0..NX {
                acc[i] += self.rhs[j][i] * x[j];
            }
        }
        for j in 0..NU {
            for i in 0..NX {
                acc[i] += self.rhs[NX + j][i] * u[j];
            }
        }
        out[..NX].copy_from_slice(&acc);
    }

    /// All outputs from the physical state x, the inputs u and their slopes ud.
    #[inline]
    pub fn outputs(&self, x: &VecX, u: &VecU, ud: &VecU) -> Outputs {
        let m = &self.out;
        Outputs::from_vector(&(m.cx * x + m.du * u + m.dd * ud + m.y0))
    }

    /// The time derivatives of the Real outputs (inputs linear, so u'' = 0).
    pub fn output_rates(&self, x: &VecX, u: &VecU, ud: &VecU) -> VecY {
        let xd = self.a * x + self.b0 * u + self.b1 * ud;
        self.out.cx * xd + self.out.du * ud
    }

    /// d(outputs)/d(inputs) when the inputs change at a communication point (the state xi
    /// held, so the physical state moves by B1 du): cx B1 + du.
    pub fn feedthrough(&self) -> MatYU {
        self.out.cx * self.b1 + self.out.du
    }

    /// d(outputs)/d(inputs) at initialisation: the initial rates are fixed, only the compliant
    /// pin's static balance follows the inputs.
    pub fn initial_feedthrough(&self) -> MatYU {
        self.out.cx * self.x0u + self.out.du
    }
}
