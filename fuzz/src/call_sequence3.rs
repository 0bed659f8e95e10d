//! The FMI 3.0 run of the call_sequence target: the driver of `call_sequence.rs` with FMI
//! 3.0's [`Version`], each answer checked against the FMI 3.0 reference state machines
//! (`Iface`, `Call3`, `Clock3` of tests/common/fsm.rs, shared with tests/robustness3.rs) and
//! the FMI 3.0 description.
//!
//! Every byte group is one call: fmi3InstantiateCoSimulation (eventModeUsed and
//! earlyReturnAllowed from the input, sometimes required intermediate variables) or
//! fmi3InstantiateModelExchange, with random names, tokens, resource paths, with or without a
//! logMessage callback; fmi3InstantiateScheduledExecution (never offered); fmi3FreeInstance;
//! fmi3EnterInitializationMode with random start and stop times, fmi3ExitInitializationMode;
//! fmi3DoStep with random sizes and communication points (early returns where allowed);
//! fmi3EnterEventMode, fmi3UpdateDiscreteStates, fmi3EnterStepMode,
//! fmi3EnterContinuousTimeMode; typed gets and sets (Float64, Int32, Int64, Boolean, Float32)
//! of random value references with random values, of the right and wrong types and counts;
//! directional and adjoint derivatives, output derivatives, variable dependencies; FMU
//! states (get, overwrite, set, free, serialize, deserialize of intact, damaged, other-interface
//! and FMI 2.0 buffers, foreign pointers); reset, terminate, logging categories, the functions
//! of what the FMU does not have; the model-exchange calls (fmi3SetTime with random times,
//! continuous states, derivatives, event indicators, nominals, counts, with wrong lengths);
//! calls with NULL instances and NULL arrays. Calls of either interface go to an instance of
//! either: the other's are refused.
//!
//! As in FMI 2.0 the reference predicts each answer exactly except where the model judges a
//! value (see `call_sequence.rs`). The calls the FMU answers beyond the standard (as
//! tests/robustness3.rs lists them: fmi3EnterEventMode and fmi3SetTime in model exchange's
//! Event Mode, the counts outside Instantiated and Event Mode, fmi3SetFloat64 of a continuous
//! state in model exchange's Event Mode) are not made. An fmi3Fatal, a crash or a leak is
//! always a failure.

use crate::call_sequence::{finite, identity, instantiated, integer, known, orders, reals};
use crate::call_sequence::{unknown, vr, vrs, Expect, Live, Op, Version};
use crate::exchange::Array;
use crate::fmi3::{array_call, array_name, own_type};
use crate::fmi3::{Args, Component};
use crate::fsm::{Call3, Clock3, Description, Iface, Kind, Ty, Var, S};
use crate::host3::{record, ERROR, OK};
use crate::instance::{Common, Instance};
use crate::{Bytes, Fmu};
use mars_rover::fmi::boundary as b;
use mars_rover::fmi3::ffi as f;
use std::ffi::{c_void, CString};

/// The type names of the getters and setters, by [`own_type`].
const TYPES: [&str; 5] = ["Float64", "Int32", "Int64", "Boolean", "Float32"];

/// The variable of a value reference (FMI 3.0's value references are unique).
fn var(d: &Description, vr: u32) -> Option<&Var> {
    d.vars.iter().find(|v| v.vr == vr)
}

/// Whether v is a continuous state of model exchange (in its description's terms).
fn is_state<M: Fmu>(v: &Var) -> bool {
    v.ty == Ty::Real && crate::fmi3::slots::<M>().states.contains(&v.vr)
}

/// The FMI 3.0 calls of its own.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Own3 {
    Get,
    Set,
    /// Output, directional and adjoint derivatives, variable dependencies.
    Derivatives,
    /// A function of what the FMU does not have.
    Absent,
    /// fmi3UpdateDiscreteStates.
    Update,
    /// fmi3EnterStepMode.
    EnterStep,
    /// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
    Counts,
}

/// The FMI 3.0 calls, by the byte that picks them (co-simulation picks from the first 20).
#[rustfmt::skip]
const OPS3: [Op<Own3>; 26] = {
    use Op::*;
    use Own3::*;
    [
        // 0-8
        Start, ExitInit, Step, Step, Step, Own(Get), Own(Set), Own(Set), Own(Derivatives),
        // 9-19
        FmuState, FmuState, Terminate, Reset, Logging, Own(Absent), Free, EnterEvent,
        Own(Update), Own(EnterStep), EnterContinuous,
        // 20-25: model exchange's own calls.
        Exchange, Exchange, Exchange, Exchange, Exchange, Exchange,
    ]
};

/// The FMI 3.0 model-exchange calls, by the byte that picks them.
#[rustfmt::skip]
const EXCHANGE3: [Op<Own3>; 9] = {
    use Op::*;
    [
        // 0-4
        CompletedStep, SetTime, SetTime, SetStates, Own(Own3::Counts),
        // 5-8
        Read(&[Array::States]), Read(&[Array::Indicators]), Read(&[Array::Derivatives]),
        Read(&[Array::Nominals]),
    ]
};

impl<M: Fmu> Version for Component<M> {
    type Clock = Clock3;
    type Own = Own3;
    const EXCHANGE: &'static [Op<Own3>] = &EXCHANGE3;
    const START: &'static str = "fmi3EnterInitializationMode";
    const STEP_OUTPUTS: bool = true;
    const BETWEEN: bool = true;

    fn ops(i: Iface) -> &'static [Op<Own3>] {
        match i {
            Iface::CoSimulation { .. } => &OPS3[..20],
            Iface::ModelExchange => &OPS3,
        }
    }

    fn open(kind: Kind, r: &mut Bytes) -> Option<Live<Self>> {
        match r.below(8) {
            0 | 1 => {
                null_instance::<M>(r);
                None
            }
            2 => {
                scheduled(r);
                None
            }
            _ => instantiate::<M>(kind, r),
        }
    }

    fn own(l: &mut Live<Self>, op: Own3, r: &mut Bytes) {
        match op {
            Own3::Get => l.get(r),
            Own3::Set => l.set(r),
            Own3::Derivatives => l.derivatives(r),
            Own3::Absent => l.absent(r),
            Own3::Update => {
                let null = r.below(16) == 0;
                let e = l.expect(Call3::UpdateDiscrete, !null, true);
                let (got, flags, _) = l.c.update(null);
                l.check(Call3::UpdateDiscrete, "fmi3UpdateDiscreteStates", e, got);
                if got == OK {
                    assert_eq!(
                        &flags[..3],
                        &[0, 0, 0],
                        "one update settles the model, no stop, fixed nominals"
                    );
                    assert!(flags.iter().all(|&b| b <= 1), "{flags:?}");
                }
            }
            Own3::EnterStep => l.plain(
                Call3::EnterStep,
                "fmi3EnterStepMode",
                false,
                Component::enter_step,
            ),
            Own3::Counts => l.counts(r),
        }
    }

    fn start(&self, r: &mut Bytes, start: f64, stop: Option<f64>) -> i32 {
        // The tolerance is not used: any value.
        let (td, tol) = (r.u8(), r.f64());
        let (has_stop, stop) = (stop.is_some() as u8, stop.unwrap_or(0.0));
        unsafe { f::enter_initialization_mode::<M>(self.c, td, tol, start, has_stop, stop) }
    }

    fn do_step(l: &Live<Self>, cp: f64, h: f64, null: bool) -> (i32, f64, bool) {
        let (got, ev, term, early, last) = l.c.do_step(cp, h, null);
        let (t, end) = (l.r.clock.t, cp + h);
        let event_mode = l.c.iface == Iface::CoSimulation { event_mode: true };
        if got == OK {
            assert_eq!(term, 0, "terminateSimulation");
            if early == 1 {
                assert!(l.early, "an early return not allowed");
                assert!(
                    last >= t.min(cp) && last < end,
                    "an early return at {last}, not in [{cp}, {end})"
                );
                assert_eq!(ev, event_mode as u8, "an early return at an event");
            } else {
                assert_eq!((early, ev), (0, 0), "fmi3DoStep({cp}, {h})");
                if cp == t {
                    assert_eq!(last, end, "lastSuccessfulTime");
                }
            }
        } else if !null {
            // A refused step leaves the time where it was.
            assert_eq!(
                last.to_bits(),
                t.to_bits(),
                "lastSuccessfulTime of a refused step"
            );
        }
        (got, last, got == OK && early == 1 && event_mode)
    }

    fn array_call(a: Array) -> (Call3, &'static str) {
        (array_call(a), array_name(a))
    }

    /// A state of another interface, or an FMI 2.0 state of this one.
    fn foreign(&self, r: &mut Bytes) -> Vec<u8> {
        if r.below(2) == 0 {
            foreign::<M>(self.iface)
        } else {
            crate::fmi2::Component::<M>::new("fmi2", self.kind()).saved()
        }
    }

    /// fmi3EnterEventMode and fmi3SetTime in model exchange's Event Mode.
    fn beyond_standard(i: Iface, s: S, c: Common) -> bool {
        let call = matches!(c, Common::EnterEvent | Common::SetTime);
        call && i == Iface::ModelExchange && s == S::Event
    }
}

impl<M: Fmu> Live<Component<M>> {
    /// A value-reference list of up to 4, and its count of values (mostly the same).
    fn typed_vrs(&self, r: &mut Bytes) -> (Vec<u32>, usize) {
        let vrs = vrs(r, M::description3(), 4);
        let n = vrs.len();
        let nv = if r.below(16) == 0 { n + 1 } else { n };
        (vrs, nv)
    }

    fn get(&mut self, r: &mut Bytes) {
        let d = M::description3();
        let t = r.below(5);
        let (vrs, nv) = self.typed_vrs(r);
        let null = r.below(16) == 0 && !vrs.is_empty();
        let typed = vrs
            .iter()
            .all(|&x| var(d, x).is_some_and(|v| own_type(&v.ty) == t));
        let valid = typed && nv == vrs.len() && !null;
        let e = self.expect(Call3::Get, valid, !vrs.is_empty());
        let mut out = vec![0u64; nv];
        let vp = if null { std::ptr::null() } else { vrs.as_ptr() };
        let (c, n, o) = (self.c.c, vrs.len(), out.as_mut_ptr());
        let got = unsafe {
            match t {
                0 => f::get_float64::<M>(c, vp, n, o.cast(), nv),
                1 => f::get_int32::<M>(c, vp, n, o.cast(), nv),
                2 => f::get_int64::<M>(c, vp, n, o.cast(), nv),
                3 => f::get_boolean::<M>(c, vp, n, o.cast(), nv),
                _ => f::get_float32::<M>(c, vp, n, o.cast(), nv),
            }
        };
        let what = format!("fmi3Get{}", TYPES[t]);
        self.check(Call3::Get, &what, e, got);
        if got == OK && t == 0 && !self.r.judged {
            let v = finite(&what, &out);
            for (x, &vr) in v.iter().zip(&vrs) {
                if var(d, vr).is_some_and(|v| v.name == "time") {
                    assert_eq!(*x, self.r.clock.t, "time");
                }
            }
        }
        if got == OK && t == 3 {
            // fmi3Boolean: every byte written is 0 or 1.
            let bytes = unsafe { std::slice::from_raw_parts(out.as_ptr() as *const u8, nv) };
            assert!(bytes.iter().all(|&x| x <= 1), "fmi3GetBoolean: {bytes:?}");
        }
    }

    fn set(&mut self, r: &mut Bytes) {
        let d = M::description3();
        let (s, iface) = (self.r.s, self.c.iface);
        let t = r.below(5);
        let (vrs, nv) = self.typed_vrs(r);
        let vars: Vec<Option<&Var>> = vrs.iter().map(|&x| var(d, x)).collect();
        let me = iface == Iface::ModelExchange;
        if me && s == S::Event && vars.iter().flatten().any(|v| is_state::<M>(v)) {
            // A continuous state by fmi3SetFloat64 in Event Mode: refused by the FMU (they
            // are set with fmi3SetContinuousStates), allowed by the standard: not made.
            return;
        }
        let settable = vars.iter().all(|v| {
            v.is_some_and(|v| own_type(&v.ty) == t && v.settable_in3(s, iface, is_state::<M>(v)))
        });
        // The variable of each value (None past the list's end).
        let of = |k: usize| vars.get(k).copied().flatten();
        let (mut judged, mut valid) = (false, true);
        let (c, vp, n) = (self.c.c, vrs.as_ptr(), vrs.len());
        let got = unsafe {
            match t {
                0 => {
                    let (v, finite, j) = reals(r, (0..nv).map(of));
                    (valid, judged) = (finite, j);
                    f::set_float64::<M>(c, vp, n, v.as_ptr(), nv)
                }
                1 | 2 => {
                    let v: Vec<i64> = (0..nv)
                        .map(|k| {
                            let (x, ok, j) = integer(r, of(k), t == 2);
                            valid &= ok;
                            judged |= j;
                            x
                        })
                        .collect();
                    if t == 1 {
                        let v: Vec<i32> = v.iter().map(|&x| x as i32).collect();
                        f::set_int32::<M>(c, vp, n, v.as_ptr(), nv)
                    } else {
                        f::set_int64::<M>(c, vp, n, v.as_ptr(), nv)
                    }
                }
                3 => {
                    let v: Vec<u8> = (0..nv).map(|_| r.u8()).collect();
                    judged = true;
                    f::set_boolean::<M>(c, vp, n, v.as_ptr(), nv)
                }
                _ => {
                    let v = vec![0f32; nv];
                    f::set_float32::<M>(c, vp, n, v.as_ptr(), nv)
                }
            }
        };
        let e = self.expect(Call3::Set, settable && valid && nv == n, false);
        let what = format!("fmi3Set{}", TYPES[t]);
        self.check(Call3::Set, &what, e, got);
        if got == OK && judged && !vrs.is_empty() {
            self.r.judged = true;
        }
    }

    /// A list of value references of Float64 variables passing `ok` (mostly), and whether
    /// every one does.
    fn float_vrs(&self, r: &mut Bytes, ok: impl Fn(&Var) -> bool) -> (Vec<u32>, bool) {
        let d = M::description3();
        let vrs = vrs(r, d, 3);
        let valid = vrs
            .iter()
            .all(|&x| var(d, x).is_some_and(|v| v.ty == Ty::Real && ok(v)));
        (vrs, valid)
    }

    fn derivatives(&mut self, r: &mut Bytes) {
        let me = self.c.iface == Iface::ModelExchange;
        let init = self.r.s == S::Init;
        let c = self.c.c;
        match r.below(4) {
            0 => {
                let (vrs, valid) = self.float_vrs(r, |v| v.causality == "output");
                let (order, first) = orders(r, vrs.len());
                let e = self.expect(Call3::GetOutputDerivatives, valid && first, true);
                let mut out = vec![0.0; vrs.len()];
                let (v, n, o) = (vrs.as_ptr(), vrs.len(), order.as_ptr());
                let (p, m) = (out.as_mut_ptr(), out.len());
                let got = unsafe { f::get_output_derivatives::<M>(c, v, n, o, p, m) };
                let what = "fmi3GetOutputDerivatives";
                self.check(Call3::GetOutputDerivatives, what, e, got);
            }
            1 => self.dependencies(r),
            _ => {
                // Directional or adjoint derivatives: in model exchange the state derivatives
                // are unknowns too, and the continuous states knowns; `time` is a known.
                let adjoint = r.below(2) == 0;
                let states = &crate::fmi3::slots::<M>().states;
                let (unknowns, u_ok) = self.float_vrs(r, |v| unknown(v, me));
                let (knowns, k_ok) = self.float_vrs(r, |v| {
                    v.name == "time" || known(v, init, me, states.contains(&v.vr))
                });
                let (nu, nk) = (unknowns.len(), knowns.len());
                let (mut ns, mut nr) = if adjoint { (nu, nk) } else { (nk, nu) };
                let counts_ok = r.below(16) != 0;
                if !counts_ok {
                    ns += 1;
                    nr += r.below(2);
                }
                let (seed, finite, _) = reals(r, (0..ns).map(|_| None));
                let mut out = vec![0.0; nr];
                let e = self.expect(Call3::Jacobian, u_ok && k_ok && counts_ok && finite, true);
                let (u, k) = (unknowns.as_ptr(), knowns.as_ptr());
                let (s, o) = (seed.as_ptr(), out.as_mut_ptr());
                let got = unsafe { f::jacobian::<M>(c, adjoint, u, nu, k, nk, s, ns, o, nr) };
                let what = if adjoint {
                    "fmi3GetAdjointDerivative"
                } else {
                    "fmi3GetDirectionalDerivative"
                };
                self.check(Call3::Jacobian, what, e, got);
            }
        }
    }

    /// Variable dependencies of a declared variable or any value reference, with the count
    /// it has or another.
    fn dependencies(&mut self, r: &mut Bytes) {
        let d = M::description3();
        let c = self.c.c;
        let x = vr(r, d);
        let known = var(d, x).is_some();
        let mut n = 99usize;
        let got = unsafe { f::get_number_of_variable_dependencies::<M>(c, x, &mut n) };
        let e = self.expect(Call3::Anywhere, known, false);
        let what = "fmi3GetNumberOfVariableDependencies";
        self.check(Call3::Anywhere, what, e, got);
        if got != OK {
            return;
        }
        let m = if r.below(8) == 0 { n + 1 } else { n };
        let (mut e1, mut iv, mut ei, mut kinds) =
            (vec![9usize; m], vec![0u32; m], vec![9usize; m], vec![-1; m]);
        let (pe, pv) = (e1.as_mut_ptr(), iv.as_mut_ptr());
        let (pi, pk) = (ei.as_mut_ptr(), kinds.as_mut_ptr());
        let got = unsafe { f::get_variable_dependencies::<M>(c, x, pe, pv, pi, pk, m) };
        let e = self.expect(Call3::Anywhere, m == n, false);
        self.check(Call3::Anywhere, "fmi3GetVariableDependencies", e, got);
        if got == OK {
            assert!(e1.iter().chain(&ei).all(|&x| x == 0), "scalars");
            assert!(iv.iter().all(|&w| var(d, w).is_some()), "{iv:?}");
            assert!(kinds.iter().all(|&k| (0..=5).contains(&k)), "{kinds:?}");
        }
    }

    /// A function of what the FMU does not have: always refused.
    fn absent(&mut self, r: &mut Bytes) {
        let c = self.c.c;
        let x = [vr(r, M::description3())];
        let (got, what) = unsafe {
            match r.below(6) {
                0 => (
                    f::configuration_mode::<M>(c, "fmi3EnterConfigurationMode"),
                    "fmi3EnterConfigurationMode",
                ),
                1 => (
                    f::configuration_mode::<M>(c, "fmi3ExitConfigurationMode"),
                    "fmi3ExitConfigurationMode",
                ),
                2 => (
                    f::evaluate_discrete_states::<M>(c),
                    "fmi3EvaluateDiscreteStates",
                ),
                3 => (
                    f::clock::<M>(c, "fmi3GetClock", x.as_ptr(), 1),
                    "fmi3GetClock",
                ),
                4 => (
                    f::clock_timing::<M>(c, "fmi3GetIntervalDecimal"),
                    "fmi3GetIntervalDecimal",
                ),
                _ => {
                    let mut sizes = [0usize; 1];
                    let mut v = [std::ptr::null::<u8>(); 1];
                    let (ps, pv) = (sizes.as_mut_ptr(), v.as_mut_ptr());
                    (
                        f::get_binary::<M>(c, x.as_ptr(), 1, ps, pv, 1),
                        "fmi3GetBinary",
                    )
                }
            }
        };
        self.check(Call3::Absent, what, Expect::Is(ERROR), got);
    }

    /// fmi3GetNumberOfContinuousStates or fmi3GetNumberOfEventIndicators, where the standard
    /// defines them.
    fn counts(&mut self, r: &mut Bytes) {
        if !self.allows(Call3::Counts) {
            // Answered beyond the standard: not made.
            return;
        }
        let states = r.below(2) == 0;
        let null = r.below(16) == 0;
        let mut n = 99usize;
        let p = if null { std::ptr::null_mut() } else { &mut n };
        let got = unsafe { f::get_number_of::<M>(self.c.c, states, p) };
        let (what, a) = if states {
            ("fmi3GetNumberOfContinuousStates", Array::States)
        } else {
            ("fmi3GetNumberOfEventIndicators", Array::Indicators)
        };
        let e = Expect::Is(if null { ERROR } else { OK });
        self.check(Call3::Counts, what, e, got);
        if got == OK {
            assert_eq!(n, crate::fmi3::array_len::<M>(a), "{what}");
        }
    }
}

/// The serialized state of another interface than `iface`: a co-simulation state for model
/// exchange, a model-exchange state for co-simulation with Event Mode, and for co-simulation
/// without it a co-simulation state saved in Event Mode.
fn foreign<M: Fmu>(iface: Iface) -> Vec<u8> {
    let other = match iface {
        Iface::ModelExchange => Iface::CoSimulation { event_mode: false },
        Iface::CoSimulation { event_mode: true } => Iface::ModelExchange,
        Iface::CoSimulation { event_mode: false } => Iface::CoSimulation { event_mode: true },
    };
    let c = Component::<M>::new("foreign", other);
    if iface == (Iface::CoSimulation { event_mode: false }) {
        assert_eq!(c.enter(0.0, None), OK);
        assert_eq!(c.exit(), OK);
    }
    c.saved()
}

/// Calls with a NULL instance: fmi3Error (nothing to log to), or nothing for the functions
/// without a status.
fn null_instance<M: Fmu>(r: &mut Bytes) {
    let c = std::ptr::null_mut();
    let (mut x, mut y) = (0u8, 0.0f64);
    let got = unsafe {
        match r.below(9) {
            0 => f::do_step::<M>(c, 0.0, 0.01, 0, &mut x, &mut x, &mut x, &mut y),
            1 => f::get_float64::<M>(c, std::ptr::null(), 0, std::ptr::null_mut(), 0),
            2 => b::reset::<M>(c),
            3 => b::set_fmu_state::<M>(c, std::ptr::null_mut()),
            4 => f::enter_initialization_mode::<M>(c, 0, 0.0, 0.0, 0, 0.0),
            5 => b::set_time::<M>(c, 0.0),
            6 => f::update_discrete_states::<M>(c, &mut x, &mut x, &mut x, &mut x, &mut x, &mut y),
            7 => f::enter_step_mode::<M>(c),
            _ => {
                b::free_instance::<M>(c);
                ERROR
            }
        }
    };
    assert_eq!(got, ERROR, "a call with a NULL instance");
}

/// fmi3InstantiateScheduledExecution: never offered; NULL with the reason logged.
fn scheduled(r: &mut Bytes) {
    let log: Box<crate::host3::Log> = Box::default();
    let name = CString::new(format!("s{}", r.u8())).unwrap();
    let logger = r.below(4) != 0;
    let c = unsafe {
        f::instantiate_scheduled_execution(
            name.as_ptr(),
            &*log as *const _ as *mut c_void,
            logger.then_some(record as b::Fmi3Logger),
        )
    };
    assert!(c.is_null());
    let log = log.lock().unwrap();
    if logger {
        assert_eq!(log.len(), 1, "{log:?}");
        assert!(
            log[0].0 == ERROR && log[0].2.starts_with("fmi3InstantiateScheduledExecution: "),
            "{log:?}"
        );
    } else {
        assert!(log.is_empty());
    }
}

/// An instantiation (of interface `kind`, with eventModeUsed and earlyReturnAllowed from the
/// input in co-simulation) with arguments from the input, checked against what they allow.
fn instantiate<M: Fmu>(kind: Kind, r: &mut Bytes) -> Option<Live<Component<M>>> {
    // The FMI 2.0 GUID is not this FMU's token.
    let fmi2_guid = M::description().guid.as_str();
    let (name, token, identity) = identity(r, &M::description3().guid, &[fmi2_guid]);
    let resources = [
        Some(c"/tmp/r/"),
        Some(c"file:///x/%zz"),
        Some(c"relative/path"),
        None,
        Some(c""),
        Some(c"//a/b"),
    ][r.below(6)];
    let flags = r.u8();
    let iface = match kind {
        Kind::ModelExchange => Iface::ModelExchange,
        Kind::CoSimulation => Iface::CoSimulation {
            event_mode: flags & 1 != 0,
        },
    };
    let early_return = flags & 2 != 0;
    let required = if flags & 0x1c == 0x1c {
        1 + r.below(3)
    } else {
        0
    };
    let logger = flags & 0x60 != 0x60;
    let logging = flags & 0x80 != 0;
    let me = iface == Iface::ModelExchange;
    let got = Component::<M>::instantiate(&Args {
        name: name.as_deref(),
        token: token.as_deref(),
        resources,
        iface,
        early_return,
        required,
        logger,
        logging,
    });
    let function = if me {
        "fmi3InstantiateModelExchange"
    } else {
        "fmi3InstantiateCoSimulation"
    };
    let valid = identity && (me || required == 0);
    // (Model exchange takes no earlyReturnAllowed.)
    instantiated(got, valid, logger, function).map(|c| Live::new(c, early_return && !me))
}
