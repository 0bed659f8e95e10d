//! The FMI 3.0 run of the call_sequence target: call sequences decoded from the input, each
//! answer checked against the FMI 3.0 reference state machines (`Iface`, `Call3`, `Clock3`
//! of tests/common/fsm.rs, shared with tests/robustness3.rs) and the FMI 3.0 description.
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

use crate::call_sequence::{categories, fmu_state, judge, length, real, values, vr};
use crate::call_sequence::{live_accessors, sequence, Expect, StateSequence};
use crate::call_sequence::{STEPS, TIMES};
use crate::exchange::Array;
use crate::fmi3::{array_call, array_len, array_name, own_type};
use crate::fmi3::{Args, Component};
use crate::fsm::{Call3, Clock3, Description, Iface, Kind, Ty, Var, S};
use crate::host3::{record, ERROR, OK};
use crate::instance::{Instance, Integrator};
use crate::{Bytes, Fmu};
use mars_rover::fmi::boundary as b;
use mars_rover::fmi3::ffi as f;
use std::ffi::{c_char, c_void, CString};

/// The reference's view of the instance.
#[derive(Clone, Copy, Debug)]
struct Ref {
    s: S,
    clock: Clock3,
    stop: Option<f64>,
    /// A value was set that the model judges.
    judged: bool,
    /// The last step returned early at an event: the importer enters Event Mode next.
    pending_event: bool,
}

impl Ref {
    fn fresh() -> Ref {
        Ref {
            s: S::Instantiated,
            clock: Clock3::FRESH,
            stop: None,
            judged: false,
            pending_event: false,
        }
    }
}

/// A live instance and what the reference knows of it.
struct Live<M: Fmu> {
    c: Component<M>,
    iface: Iface,
    /// earlyReturnAllowed.
    early: bool,
    r: Ref,
    /// FMU states handed out, with the reference of the moment they were taken.
    states: Vec<(*mut c_void, Ref)>,
    /// Serialized states, with the reference of the state they hold.
    blobs: Vec<(Vec<u8>, Ref)>,
}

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

impl<M: Fmu> Live<M> {
    fn d() -> &'static Description {
        M::description3()
    }

    /// Checks an answer against the expectation and moves the reference on.
    fn check(&mut self, call: Call3, what: &str, expected: Expect, got: i32) {
        judge(&self.c, &self.r, what, expected, got);
        self.r.s = self.r.s.after3(self.iface, call, got);
        if self.r.s != S::Step {
            self.r.pending_event = false;
        }
    }

    /// Moves the reference's clock on after a call that answered fmi3OK.
    fn tick(&mut self, call: Call3, got: i32, to: f64) {
        if got == OK {
            self.r.clock = self.r.clock.after(call, to);
        }
    }

    /// fmi3OK if the state allows the call and its arguments are valid, else fmi3Error;
    /// either if the model judges it.
    fn expect(&self, call: Call3, valid: bool, judged: bool) -> Expect {
        Expect::of(
            self.r.s.allows3(self.iface, call) && valid,
            judged && self.r.judged,
        )
    }

    fn enter_init(&mut self, r: &mut Bytes) {
        let start = TIMES[r.below(TIMES.len())];
        let stop = match r.below(3) {
            0 => None,
            1 => Some(start + 0.5 + r.unit()),
            _ => Some(TIMES[r.below(TIMES.len())]),
        };
        let valid = start.is_finite() && stop.is_none_or(|s| s.is_finite() && s >= start);
        let e = self.expect(Call3::EnterInit, valid, false);
        // The tolerance is not used: any value.
        let (td, tol) = (r.u8(), r.f64());
        let got = unsafe {
            f::enter_initialization_mode::<M>(
                self.c.c,
                td,
                tol,
                start,
                stop.is_some() as u8,
                stop.unwrap_or(0.0),
            )
        };
        self.check(Call3::EnterInit, "fmi3EnterInitializationMode", e, got);
        self.tick(Call3::EnterInit, got, start);
        if got == OK {
            self.r.stop = stop;
        }
    }

    fn step(&mut self, r: &mut Bytes) {
        if self.r.pending_event {
            // The importer handles the event first (a step now is not drawn).
            return self.enter_event();
        }
        let h = match r.below(3) {
            0 => STEPS[r.below(STEPS.len())],
            1 => 1e-4 + 0.05 * r.unit(),
            _ => 0.01,
        };
        let t = self.r.clock.t;
        let cp = match r.below(8) {
            0 => t + 0.01,
            1 => t - 0.01,
            2 => f64::NAN,
            _ => t,
        };
        let null = r.below(32) == 0;
        let end = cp + h;
        let args = h.is_finite() && h > 0.0 && cp == t && !null;
        // A communication point off by less than the rounding of the step's end cannot be
        // told from the FMU's time.
        let blurred = h.is_finite() && h > 0.0 && (cp - t).abs() <= 1e-9 * h.max(t.abs());
        let (past, near) = match self.r.stop {
            Some(stop) => (end > stop, (end - stop).abs() <= 1e-9 * stop.abs().max(1.0)),
            None => (false, false),
        };
        let mut e = self.expect(Call3::DoStep, args && !past, true);
        if (args || blurred && !null)
            && (near || h > 1.0)
            && self.r.s.allows3(self.iface, Call3::DoStep)
        {
            e = Expect::OkOrError;
        }
        if blurred && !args && !null && self.r.s.allows3(self.iface, Call3::DoStep) {
            e = Expect::OkOrError;
        }
        let (got, ev, term, early, last) = self.c.do_step(cp, h, null);
        assert!(
            e == Expect::Is(got) || e == Expect::OkOrError && (got == OK || got == ERROR),
            "fmi3DoStep({cp}, {h}) in {:?}: {got}, expected {e:?}: {}",
            self.r,
            self.c.last_message()
        );
        let event_mode = self.iface == Iface::CoSimulation { event_mode: true };
        let to = last;
        if got == OK {
            assert_eq!(term, 0, "terminateSimulation");
            if early == 1 {
                assert!(self.early, "an early return not allowed");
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
        self.check(Call3::DoStep, "fmi3DoStep", e, got);
        self.tick(Call3::DoStep, got, to);
        if got == OK && early == 1 && event_mode {
            self.r.pending_event = true;
        }
    }

    fn enter_event(&mut self) {
        if self.iface == Iface::ModelExchange && self.r.s == S::Event {
            // Answered beyond the standard: not made.
            return;
        }
        let e = self.expect(Call3::EnterEvent, true, false);
        let got = self.c.enter_event();
        self.check(Call3::EnterEvent, "fmi3EnterEventMode", e, got);
        self.tick(Call3::EnterEvent, got, 0.0);
    }

    /// A value-reference list of up to 4, and its count of values (mostly the same).
    fn vrs(&self, r: &mut Bytes) -> (Vec<u32>, usize) {
        let n = r.below(5);
        let vrs: Vec<u32> = (0..n).map(|_| vr(r, Self::d())).collect();
        let nv = if r.below(16) == 0 { n + 1 } else { n };
        (vrs, nv)
    }

    fn get(&mut self, r: &mut Bytes) {
        let d = Self::d();
        let t = r.below(5);
        let (vrs, nv) = self.vrs(r);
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
            let v: Vec<f64> = out.iter().map(|&b| f64::from_bits(b)).collect();
            assert!(v.iter().all(|x| x.is_finite()), "fmi3GetFloat64: {v:?}");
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
        let d = Self::d();
        let s = self.r.s;
        let me = self.iface == Iface::ModelExchange;
        let t = r.below(5);
        let (vrs, nv) = self.vrs(r);
        let vars: Vec<Option<&Var>> = vrs.iter().map(|&x| var(d, x)).collect();
        if me && s == S::Event && vars.iter().flatten().any(|v| is_state::<M>(v)) {
            // A continuous state by fmi3SetFloat64 in Event Mode: refused by the FMU (they
            // are set with fmi3SetContinuousStates), allowed by the standard: not made.
            return;
        }
        let settable = vars.iter().all(|v| {
            v.is_some_and(|v| {
                own_type(&v.ty) == t && v.settable_in3(s, self.iface, is_state::<M>(v))
            })
        });
        let mut judged = false;
        let mut valid = true;
        let (c, n) = (self.c.c, vrs.len());
        let got = unsafe {
            match t {
                0 => {
                    let v: Vec<f64> = (0..nv)
                        .map(|k| {
                            let (x, j) = real(r, vars.get(k).copied().flatten());
                            valid &= x.is_finite();
                            judged |= j;
                            x
                        })
                        .collect();
                    f::set_float64::<M>(c, vrs.as_ptr(), n, v.as_ptr(), nv)
                }
                1 | 2 => {
                    let v: Vec<i64> = (0..nv)
                        .map(|k| {
                            let var = vars.get(k).copied().flatten();
                            let x = match (r.below(4), var.map(|v| &v.ty)) {
                                (0, _) | (_, None | Some(Ty::Integer)) => r.u32() as i32 as i64,
                                (1, _) if t == 2 => r.u32() as i64 * 3,
                                (_, Some(Ty::Enumeration(items))) => {
                                    items[r.below(items.len())] as i64
                                }
                                _ => r.u8() as i64,
                            };
                            if let Some(var) = var {
                                if let Ty::Enumeration(items) = &var.ty {
                                    valid &= i32::try_from(x).is_ok_and(|x| items.contains(&x));
                                }
                                judged |= var.start.as_deref() != Some(x.to_string().as_str());
                            }
                            x
                        })
                        .collect();
                    if t == 1 {
                        let v: Vec<i32> = v.iter().map(|&x| x as i32).collect();
                        f::set_int32::<M>(c, vrs.as_ptr(), n, v.as_ptr(), nv)
                    } else {
                        f::set_int64::<M>(c, vrs.as_ptr(), n, v.as_ptr(), nv)
                    }
                }
                3 => {
                    let v: Vec<u8> = (0..nv).map(|_| r.u8()).collect();
                    judged = true;
                    f::set_boolean::<M>(c, vrs.as_ptr(), n, v.as_ptr(), nv)
                }
                _ => {
                    let v = vec![0f32; nv];
                    f::set_float32::<M>(c, vrs.as_ptr(), n, v.as_ptr(), nv)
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
        let d = Self::d();
        let n = r.below(4);
        let vrs: Vec<u32> = (0..n).map(|_| vr(r, d)).collect();
        let valid = vrs
            .iter()
            .all(|&x| var(d, x).is_some_and(|v| v.ty == Ty::Real && ok(v)));
        (vrs, valid)
    }

    fn derivatives(&mut self, r: &mut Bytes) {
        let d = Self::d();
        let me = self.iface == Iface::ModelExchange;
        let init = self.r.s == S::Init;
        match r.below(4) {
            0 => {
                let (vrs, valid) = self.float_vrs(r, |v| v.causality == "output");
                let order: Vec<i32> = vrs.iter().map(|_| 1 + (r.below(8) == 0) as i32).collect();
                let valid = valid && order.iter().all(|&o| o == 1);
                let e = self.expect(Call3::GetOutputDerivatives, valid, true);
                let mut out = vec![0.0; vrs.len()];
                let got = unsafe {
                    f::get_output_derivatives::<M>(
                        self.c.c,
                        vrs.as_ptr(),
                        vrs.len(),
                        order.as_ptr(),
                        out.as_mut_ptr(),
                        out.len(),
                    )
                };
                self.check(
                    Call3::GetOutputDerivatives,
                    "fmi3GetOutputDerivatives",
                    e,
                    got,
                );
            }
            1 => {
                // Variable dependencies of a declared variable or any value reference, with
                // the count it has or another.
                let x = vr(r, d);
                let known = var(d, x).is_some();
                let mut n = 99usize;
                let got =
                    unsafe { f::get_number_of_variable_dependencies::<M>(self.c.c, x, &mut n) };
                let e = self.expect(Call3::Anywhere, known, false);
                self.check(
                    Call3::Anywhere,
                    "fmi3GetNumberOfVariableDependencies",
                    e,
                    got,
                );
                if got == OK {
                    let m = if r.below(8) == 0 { n + 1 } else { n };
                    let (mut e1, mut iv, mut ei, mut kinds) =
                        (vec![9usize; m], vec![0u32; m], vec![9usize; m], vec![-1; m]);
                    let got = unsafe {
                        f::get_variable_dependencies::<M>(
                            self.c.c,
                            x,
                            e1.as_mut_ptr(),
                            iv.as_mut_ptr(),
                            ei.as_mut_ptr(),
                            kinds.as_mut_ptr(),
                            m,
                        )
                    };
                    let e = self.expect(Call3::Anywhere, m == n, false);
                    self.check(Call3::Anywhere, "fmi3GetVariableDependencies", e, got);
                    if got == OK {
                        assert!(e1.iter().chain(&ei).all(|&x| x == 0), "scalars");
                        assert!(iv.iter().all(|&w| var(d, w).is_some()), "{iv:?}");
                        assert!(kinds.iter().all(|&k| (0..=5).contains(&k)), "{kinds:?}");
                    }
                }
            }
            _ => {
                // Directional or adjoint derivatives: in model exchange the state derivatives
                // are unknowns too, and the continuous states knowns; `time` is a known.
                let adjoint = r.below(2) == 0;
                let states = &crate::fmi3::slots::<M>().states;
                let (unknowns, u_ok) = self.float_vrs(r, |v| {
                    matches!(v.causality.as_str(), "output" | "calculatedParameter")
                        || (me && v.derivative.is_some())
                });
                let (knowns, k_ok) = self.float_vrs(r, |v| {
                    v.name == "time"
                        || v.causality == "input"
                        || (init && v.causality == "parameter")
                        || (me && states.contains(&v.vr))
                });
                let (nu, nk) = (unknowns.len(), knowns.len());
                let (mut ns, mut nr) = if adjoint { (nu, nk) } else { (nk, nu) };
                let counts_ok = r.below(16) != 0;
                if !counts_ok {
                    ns += 1;
                    nr += r.below(2);
                }
                let seed: Vec<f64> = (0..ns).map(|_| real(r, None).0).collect();
                let mut out = vec![0.0; nr];
                let valid = u_ok && k_ok && counts_ok && seed.iter().all(|x| x.is_finite());
                let e = self.expect(Call3::Jacobian, valid, true);
                let got = unsafe {
                    f::jacobian::<M>(
                        self.c.c,
                        adjoint,
                        unknowns.as_ptr(),
                        nu,
                        knowns.as_ptr(),
                        nk,
                        seed.as_ptr(),
                        ns,
                        out.as_mut_ptr(),
                        nr,
                    )
                };
                let what = if adjoint {
                    "fmi3GetAdjointDerivative"
                } else {
                    "fmi3GetDirectionalDerivative"
                };
                self.check(Call3::Jacobian, what, e, got);
            }
        }
    }

    fn logging(&mut self, r: &mut Bytes) {
        let (c, known) = categories(r);
        let p: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        let on = r.below(2) == 1;
        let got = unsafe { b::set_debug_logging::<M>(self.c.c, on, p.len(), p.as_ptr()) };
        let e = self.expect(Call3::Anywhere, known, false);
        self.check(Call3::Anywhere, "fmi3SetDebugLogging", e, got);
    }

    /// A function of what the FMU does not have: always refused.
    fn absent(&mut self, r: &mut Bytes) {
        let c = self.c.c;
        let x = [vr(r, Self::d())];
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
                    (
                        f::get_binary::<M>(c, x.as_ptr(), 1, sizes.as_mut_ptr(), v.as_mut_ptr(), 1),
                        "fmi3GetBinary",
                    )
                }
            }
        };
        self.check(Call3::Absent, what, Expect::Is(ERROR), got);
    }

    /// One call; false when the instance was freed.
    fn call(&mut self, r: &mut Bytes) -> bool {
        // Model exchange draws its own calls more often (ops 18 to 25).
        let op = r.below(match self.iface {
            Iface::CoSimulation { .. } => 20,
            Iface::ModelExchange => 26,
        });
        match op {
            0 => self.enter_init(r),
            1 => {
                let e = self.expect(Call3::ExitInit, true, true);
                let got = self.c.exit();
                self.check(Call3::ExitInit, "fmi3ExitInitializationMode", e, got);
                self.tick(Call3::ExitInit, got, 0.0);
            }
            2..=4 => self.step(r),
            5 => self.get(r),
            6 | 7 => self.set(r),
            8 => self.derivatives(r),
            9 | 10 => fmu_state(self, r),
            11 => {
                let e = self.expect(Call3::Terminate, true, false);
                let got = self.c.terminate();
                self.check(Call3::Terminate, "fmi3Terminate", e, got);
            }
            12 => {
                let got = self.c.reset();
                self.check(Call3::Reset, "fmi3Reset", Expect::Is(OK), got);
                self.r = Ref::fresh();
            }
            13 => self.logging(r),
            14 => self.absent(r),
            15 => return false,
            16 => self.enter_event(),
            17 => {
                let null = r.below(16) == 0;
                let e = self.expect(Call3::UpdateDiscrete, !null, true);
                let (got, flags, _) = self.c.update(null);
                self.check(Call3::UpdateDiscrete, "fmi3UpdateDiscreteStates", e, got);
                if got == OK {
                    assert_eq!(
                        &flags[..3],
                        &[0, 0, 0],
                        "one update settles the model, no stop, fixed nominals"
                    );
                    assert!(flags.iter().all(|&b| b <= 1), "{flags:?}");
                }
            }
            18 => {
                let e = self.expect(Call3::EnterStep, true, false);
                let got = self.c.enter_step();
                self.check(Call3::EnterStep, "fmi3EnterStepMode", e, got);
            }
            19 => {
                let e = self.expect(Call3::EnterContinuous, true, false);
                let got = self.c.enter_continuous();
                self.check(
                    Call3::EnterContinuous,
                    "fmi3EnterContinuousTimeMode",
                    e,
                    got,
                );
            }
            _ => self.exchange(r),
        }
        true
    }

    /// A model-exchange call.
    fn exchange(&mut self, r: &mut Bytes) {
        let nx = array_len::<M>(Array::States);
        let me_event = self.iface == Iface::ModelExchange && self.r.s == S::Event;
        match r.below(9) {
            0 => {
                let null = r.below(16) == 0;
                let e = self.expect(Call3::CompletedStep, !null, false);
                let (got, event, stop) = self.c.completed_step(null);
                self.check(Call3::CompletedStep, "fmi3CompletedIntegratorStep", e, got);
                self.tick(Call3::CompletedStep, got, 0.0);
                if got == OK {
                    assert_eq!((event, stop), (0, 0), "no step event, no stop");
                }
            }
            1 | 2 => {
                if me_event {
                    // Answered beyond the standard: not made.
                    return;
                }
                let clock = self.r.clock;
                let earliest = clock.earliest();
                let t = match r.below(8) {
                    0 => TIMES[r.below(TIMES.len())],
                    1 => r.f64(),
                    2 => earliest,
                    3 => clock.t - 0.01 * r.unit(),
                    4 => f64::NEG_INFINITY,
                    5 if earliest.is_finite() => earliest + r.unit() * (clock.t - earliest),
                    _ => clock.t + 0.05 * r.unit(),
                };
                let e = self.expect(Call3::SetTime, clock.settable(t), false);
                let got = self.c.set_time(t);
                self.check(Call3::SetTime, "fmi3SetTime", e, got);
                self.tick(Call3::SetTime, got, t);
            }
            3 => {
                let n = length(r, nx);
                let null = n > 0 && r.below(16) == 0;
                let (x, judged) = values(r, n);
                let finite = x.iter().all(|x| x.is_finite());
                let e = self.expect(Call3::SetStates, n == nx && !null && finite, false);
                let got = self.c.set_states((!null).then_some(&x), n);
                self.check(Call3::SetStates, "fmi3SetContinuousStates", e, got);
                if got == OK && judged {
                    self.r.judged = true;
                }
            }
            4 => {
                let allowed = self.r.s.allows3(self.iface, Call3::Counts);
                if !allowed {
                    // Answered beyond the standard: not made.
                    return;
                }
                let states = r.below(2) == 0;
                let null = r.below(16) == 0;
                let mut n = 99usize;
                let p = if null { std::ptr::null_mut() } else { &mut n };
                let got = unsafe { f::get_number_of::<M>(self.c.c, states, p) };
                let what = if states {
                    "fmi3GetNumberOfContinuousStates"
                } else {
                    "fmi3GetNumberOfEventIndicators"
                };
                self.check(
                    Call3::Counts,
                    what,
                    Expect::Is(if null { ERROR } else { OK }),
                    got,
                );
                if got == OK {
                    let a = if states {
                        Array::States
                    } else {
                        Array::Indicators
                    };
                    assert_eq!(n, array_len::<M>(a), "{what}");
                }
            }
            k => {
                let a = Array::ALL[k - 5];
                let n = length(r, array_len::<M>(a));
                let null = n > 0 && r.below(16) == 0;
                let mut out = vec![f64::NAN; n];
                // The nominals are fixed; the others are brought up to date by the model.
                let judged = a != Array::Nominals;
                let e = self.expect(array_call(a), n == array_len::<M>(a) && !null, judged);
                let got = self.c.read(a, (!null).then_some(&mut out), n);
                self.check(array_call(a), array_name(a), e, got);
                if got == OK && !self.r.judged {
                    assert!(
                        out.iter().all(|x| x.is_finite()),
                        "{}: {out:?}",
                        array_name(a)
                    );
                }
                if got == OK && a == Array::Nominals {
                    assert!(out.iter().all(|&x| x > 0.0), "nominals {out:?}");
                }
            }
        }
    }
}

impl<M: Fmu> StateSequence for Live<M> {
    type C = Component<M>;
    type R = Ref;
    live_accessors!();
    fn check_state(&mut self, what: &str, expected: i32, got: i32) {
        self.check(Call3::Anywhere, what, Expect::Is(expected), got);
    }
    /// A state of another interface, or an FMI 2.0 state of this one.
    fn foreign(&self, r: &mut Bytes) -> Vec<u8> {
        if r.below(2) == 0 {
            foreign::<M>(self.iface)
        } else {
            fmi2_state::<M>(self.c.kind())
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

/// The serialized state of a fresh FMI 2.0 instance of interface `kind`.
fn fmi2_state<M: Fmu>(kind: Kind) -> Vec<u8> {
    let c = crate::fmi2::Component::<M>::new("fmi2", kind);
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
fn instantiate<M: Fmu>(kind: Kind, r: &mut Bytes) -> Option<Live<M>> {
    let d = M::description3();
    let bad_utf8 = CString::new(vec![0xc3u8, 0x28]).unwrap();
    let names = [
        Some(CString::new(format!("i{}", r.u8())).unwrap()),
        Some(CString::new("").unwrap()),
        None,
        Some(bad_utf8.clone()),
    ];
    let name = &names[if r.below(4) == 0 { 1 + r.below(3) } else { 0 }];
    let mut wrong = d.guid.clone();
    wrong.pop();
    let tokens = [
        Some(CString::new(d.guid.as_str()).unwrap()),
        Some(CString::new(wrong).unwrap()),
        None,
        Some(bad_utf8),
        // The FMI 2.0 GUID: not this FMU's token.
        Some(CString::new(M::description().guid.as_str()).unwrap()),
    ];
    let token = &tokens[if r.below(4) == 0 { 1 + r.below(4) } else { 0 }];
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
    let valid = name
        .as_ref()
        .is_some_and(|n| n.to_str().is_ok_and(|s| !s.is_empty()))
        && token.as_ref().is_some_and(|g| g.to_str() == Ok(&d.guid))
        && (me || required == 0);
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
    match got {
        Ok(c) => {
            assert!(valid, "an instance for invalid arguments");
            Some(Live {
                c,
                iface,
                // (Model exchange takes no such argument.)
                early: early_return && !me,
                r: Ref::fresh(),
                states: vec![],
                blobs: vec![],
            })
        }
        Err(log) => {
            assert!(
                !valid,
                "no instance for valid arguments: {:?}",
                log.lock().unwrap()
            );
            let log = log.lock().unwrap();
            if logger {
                assert_eq!(log.len(), 1, "{log:?}");
                assert!(log[0].2.starts_with(&format!("{function}: ")), "{log:?}");
            } else {
                assert!(log.is_empty(), "{log:?}");
            }
            None
        }
    }
}

/// The FMI 3.0 run of an input.
pub fn run<M: Fmu>(kind: Kind, data: &[u8]) {
    sequence(data, Live::<M>::call, |r| match r.below(8) {
        0 | 1 => {
            null_instance::<M>(r);
            None
        }
        2 => {
            scheduled(r);
            None
        }
        _ => instantiate::<M>(kind, r),
    })
}
