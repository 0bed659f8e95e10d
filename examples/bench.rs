//! Benchmarks of the MarsRover FMU: per-call time of the FMI calls a master makes, against the
//! limit of the bare arithmetic; heap allocations per call; memory per instance; the FMU's size.
//!
//! ```text
//! cargo run --release --example bench              # full run (about a minute)
//! cargo run --release --example bench -- --quick   # CI: a few seconds, no thresholds
//! cargo run --release --example bench -- --valgrind [--quick]
//!     # instructions (callgrind) and heap allocations (memcheck) per call of the shipped
//!     # library, each from two runs of K and 2K calls: (count(2K) - count(K)) / K
//! target/release/examples/bench --one fixed 10000 [--linked]
//!     # one scenario, K calls, on the so host (or the linked one): for valgrind by hand
//! ```
//!
//! Two hosts drive the same FMI calls:
//! - `so`: the built FMU's library target/fmu/MarsRover/binaries/linux64/MarsRover.so, loaded
//!   with libloading (hosts/src/host.rs): what a master runs. Its heap blocks come from its
//!   own copy of Rust's std, which calls libc malloc directly, so this binary's allocator does
//!   not see them: they are counted under valgrind (`--valgrind`).
//! - `linked`: the same exports (`export_fmi2!` in the crate) linked into this binary, called
//!   through the same C function pointers. Its allocations go through the counting global
//!   allocator below; the memory of an instance is measured here.
//!
//! The limits are the discrete update written as a bare loop over fixed-size arrays, with Phi,
//! G0, G1 from `Discretisation::new`, in the fastest plain form (columns padded to 8 rows): with
//! held inputs, x+ = Phi x + G0 u, for the held scenarios; with ramped inputs,
//! x+ = Phi x + G0 u + G1 u' and u+ = u + u' h, for the ramp.

// The bare loop is written with explicit indices, as the update is written.
#![allow(clippy::needless_range_loop)]

// The native hosts are shared with the tests; the bench uses part of them.
use fmi_hosts::{host, host3};
use mars_rover::fmi2::Model;
use mars_rover::fmu::rover::RoverFmu;
use mars_rover::model::{units, Discretisation, Params, Rover, Solver, System, VecU, NU, NX};
use std::alloc::{GlobalAlloc, Layout, System as SystemAlloc};
use std::ffi::{c_char, c_int, c_void, CString};
use std::hint::black_box;
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::time::Instant;

// ---------------------------------------------------------------------------------------------
// Counting allocator
// ---------------------------------------------------------------------------------------------

struct Counting;

static ALLOCS: AtomicU64 = AtomicU64::new(0);
static FREES: AtomicU64 = AtomicU64::new(0);
static REALLOCS: AtomicU64 = AtomicU64::new(0);
static ALLOC_BYTES: AtomicU64 = AtomicU64::new(0);
static FREE_BYTES: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Relaxed);
        ALLOC_BYTES.fetch_add(l.size() as u64, Relaxed);
        unsafe { SystemAlloc.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Relaxed);
        ALLOC_BYTES.fetch_add(l.size() as u64, Relaxed);
        unsafe { SystemAlloc.alloc_zeroed(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        FREES.fetch_add(1, Relaxed);
        FREE_BYTES.fetch_add(l.size() as u64, Relaxed);
        unsafe { SystemAlloc.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        REALLOCS.fetch_add(1, Relaxed);
        ALLOC_BYTES.fetch_add(new as u64, Relaxed);
        FREE_BYTES.fetch_add(l.size() as u64, Relaxed);
        unsafe { SystemAlloc.realloc(p, l, new) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[derive(Clone, Copy, Debug, Default)]
struct Heap {
    allocs: u64,
    frees: u64,
    reallocs: u64,
    alloc_bytes: u64,
    free_bytes: u64,
}

impl Heap {
    fn now() -> Heap {
        Heap {
            allocs: ALLOCS.load(Relaxed),
            frees: FREES.load(Relaxed),
            reallocs: REALLOCS.load(Relaxed),
            alloc_bytes: ALLOC_BYTES.load(Relaxed),
            free_bytes: FREE_BYTES.load(Relaxed),
        }
    }
    /// Bytes held now (allocated minus freed since the start of the process).
    fn live(&self) -> i64 {
        self.alloc_bytes as i64 - self.free_bytes as i64
    }
    fn since(&self, before: &Heap) -> Heap {
        Heap {
            allocs: self.allocs - before.allocs,
            frees: self.frees - before.frees,
            reallocs: self.reallocs - before.reallocs,
            alloc_bytes: self.alloc_bytes - before.alloc_bytes,
            free_bytes: self.free_bytes - before.free_bytes,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The FMI functions the bench calls, from the loaded library or linked in
// ---------------------------------------------------------------------------------------------

type C = *mut c_void;

#[derive(Clone, Copy)]
struct Api {
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const host::Callbacks,
        c_int,
        c_int,
    ) -> C,
    free_instance: unsafe extern "C" fn(C),
    setup_experiment: unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> c_int,
    enter_initialization_mode: unsafe extern "C" fn(C) -> c_int,
    exit_initialization_mode: unsafe extern "C" fn(C) -> c_int,
    get_real: unsafe extern "C" fn(C, *const u32, usize, *mut f64) -> c_int,
    set_real: unsafe extern "C" fn(C, *const u32, usize, *const f64) -> c_int,
    set_integer: unsafe extern "C" fn(C, *const u32, usize, *const c_int) -> c_int,
    set_real_input_derivatives:
        unsafe extern "C" fn(C, *const u32, usize, *const c_int, *const f64) -> c_int,
    do_step: unsafe extern "C" fn(C, f64, f64, c_int) -> c_int,
    get_fmu_state: unsafe extern "C" fn(C, *mut C) -> c_int,
    set_fmu_state: unsafe extern "C" fn(C, C) -> c_int,
    free_fmu_state: unsafe extern "C" fn(C, *mut C) -> c_int,
    serialized_fmu_state_size: unsafe extern "C" fn(C, C, *mut usize) -> c_int,
    serialize_fmu_state: unsafe extern "C" fn(C, C, *mut u8, usize) -> c_int,
    deserialize_fmu_state: unsafe extern "C" fn(C, *const u8, usize, *mut C) -> c_int,
    new_discrete_states: unsafe extern "C" fn(C, *mut host::EventInfo) -> c_int,
    enter_continuous_time_mode: unsafe extern "C" fn(C) -> c_int,
    set_time: unsafe extern "C" fn(C, f64) -> c_int,
    set_continuous_states: unsafe extern "C" fn(C, *const f64, usize) -> c_int,
    get_derivatives: unsafe extern "C" fn(C, *mut f64, usize) -> c_int,
}

impl Api {
    fn loaded(f: &host::Functions) -> Api {
        Api {
            instantiate: f.instantiate,
            free_instance: f.free_instance,
            setup_experiment: f.setup_experiment,
            enter_initialization_mode: f.enter_initialization_mode,
            exit_initialization_mode: f.exit_initialization_mode,
            get_real: f.get_real,
            set_real: f.set_real,
            set_integer: f.set_integer,
            set_real_input_derivatives: f.set_real_input_derivatives,
            do_step: f.do_step,
            get_fmu_state: f.get_fmu_state,
            set_fmu_state: f.set_fmu_state,
            free_fmu_state: f.free_fmu_state,
            serialized_fmu_state_size: f.serialized_fmu_state_size,
            serialize_fmu_state: f.serialize_fmu_state,
            deserialize_fmu_state: f.deserialize_fmu_state,
            new_discrete_states: f.new_discrete_states,
            enter_continuous_time_mode: f.enter_continuous_time_mode,
            set_time: f.set_time,
            set_continuous_states: f.set_continuous_states,
            get_derivatives: f.get_derivatives,
        }
    }
}

/// The crate's own exports (`export_fmi2!(fmu::rover::RoverFmu)` in lib.rs), linked into this binary.
mod linked {
    use super::{c_char, c_int, host, Api, C};

    #[allow(non_snake_case)]
    extern "C" {
        fn fmi2Instantiate(
            name: *const c_char,
            ty: c_int,
            guid: *const c_char,
            res: *const c_char,
            cb: *const host::Callbacks,
            visible: c_int,
            logging: c_int,
        ) -> C;
        fn fmi2FreeInstance(c: C);
        fn fmi2SetupExperiment(
            c: C,
            td: c_int,
            tol: f64,
            start: f64,
            sd: c_int,
            stop: f64,
        ) -> c_int;
        fn fmi2EnterInitializationMode(c: C) -> c_int;
        fn fmi2ExitInitializationMode(c: C) -> c_int;
        fn fmi2GetReal(c: C, vr: *const u32, n: usize, v: *mut f64) -> c_int;
        fn fmi2SetReal(c: C, vr: *const u32, n: usize, v: *const f64) -> c_int;
        fn fmi2SetInteger(c: C, vr: *const u32, n: usize, v: *const c_int) -> c_int;
        fn fmi2SetRealInputDerivatives(
            c: C,
            vr: *const u32,
            n: usize,
            order: *const c_int,
            v: *const f64,
        ) -> c_int;
        fn fmi2DoStep(c: C, t: f64, h: f64, np: c_int) -> c_int;
        fn fmi2GetFMUstate(c: C, s: *mut C) -> c_int;
        fn fmi2SetFMUstate(c: C, s: C) -> c_int;
        fn fmi2FreeFMUstate(c: C, s: *mut C) -> c_int;
        fn fmi2SerializedFMUstateSize(c: C, s: C, size: *mut usize) -> c_int;
        fn fmi2SerializeFMUstate(c: C, s: C, buf: *mut u8, size: usize) -> c_int;
        fn fmi2DeSerializeFMUstate(c: C, buf: *const u8, size: usize, s: *mut C) -> c_int;
        fn fmi2NewDiscreteStates(c: C, e: *mut host::EventInfo) -> c_int;
        fn fmi2EnterContinuousTimeMode(c: C) -> c_int;
        fn fmi2SetTime(c: C, t: f64) -> c_int;
        fn fmi2SetContinuousStates(c: C, x: *const f64, n: usize) -> c_int;
        fn fmi2GetDerivatives(c: C, dx: *mut f64, n: usize) -> c_int;
    }

    pub fn api() -> Api {
        Api {
            instantiate: fmi2Instantiate,
            free_instance: fmi2FreeInstance,
            setup_experiment: fmi2SetupExperiment,
            enter_initialization_mode: fmi2EnterInitializationMode,
            exit_initialization_mode: fmi2ExitInitializationMode,
            get_real: fmi2GetReal,
            set_real: fmi2SetReal,
            set_integer: fmi2SetInteger,
            set_real_input_derivatives: fmi2SetRealInputDerivatives,
            do_step: fmi2DoStep,
            get_fmu_state: fmi2GetFMUstate,
            set_fmu_state: fmi2SetFMUstate,
            free_fmu_state: fmi2FreeFMUstate,
            serialized_fmu_state_size: fmi2SerializedFMUstateSize,
            serialize_fmu_state: fmi2SerializeFMUstate,
            deserialize_fmu_state: fmi2DeSerializeFMUstate,
            new_discrete_states: fmi2NewDiscreteStates,
            enter_continuous_time_mode: fmi2EnterContinuousTimeMode,
            set_time: fmi2SetTime,
            set_continuous_states: fmi2SetContinuousStates,
            get_derivatives: fmi2GetDerivatives,
        }
    }
}

unsafe extern "C" fn quiet_logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: c_int,
    _cat: *const c_char,
    _msg: *const c_char,
) {
}

const INPUT_NAMES: [&str; 4] = ["z_rl", "z_rr", "z_fl", "z_fr"];
use fmi_hosts::host::REAL_OUTPUTS as OUTPUT_NAMES;
/// The thesis run: y = 0.041 ft, theta_x = 0.016 rad, theta_z = 0.0293 rad.
const THESIS_IC: [(&str, f64); 3] = [
    ("y_0", 0.041 * 0.3048),
    ("theta_x_0", 0.016),
    ("theta_z_0", 0.0293),
];
/// Wheel inputs held during the fixed-step runs (nonzero, so the state settles on a static
/// deflection, far from subnormal numbers).
const WHEELS: [f64; 4] = [0.010, 0.012, 0.008, 0.011];
/// Wheel input slopes of the ramp runs, m/s.
const SLOPES: [f64; 4] = [0.010, -0.005, 0.008, 0.002];
const H: f64 = 1e-3;

/// What an instance needs: the functions, names, value references.
struct Target {
    label: &'static str,
    api: Api,
    guid: CString,
    name: CString,
    res: CString,
    cb: Box<host::Callbacks>,
    vr_in: [u32; 4],
    vr_out: [u32; 18],
    vr_ic: [u32; 3],
    vr_solver: u32,
    vr_contact: u32,
    vr_g: u32,
}

impl Target {
    fn new(label: &'static str, api: Api, guid: &str, fmu: &host::Fmu) -> Target {
        let mut vr_in = [0; 4];
        for (v, n) in vr_in.iter_mut().zip(INPUT_NAMES) {
            *v = fmu.vr(n);
        }
        let mut vr_out = [0; 18];
        for (v, n) in vr_out.iter_mut().zip(OUTPUT_NAMES) {
            *v = fmu.vr(n);
        }
        let mut vr_ic = [0; 3];
        for (v, (n, _)) in vr_ic.iter_mut().zip(THESIS_IC) {
            *v = fmu.vr(n);
        }
        Target {
            label,
            // Keeps the compiler from inlining the linked functions through the pointers: both
            // hosts make the same indirect calls.
            api: black_box(api),
            guid: CString::new(guid).unwrap(),
            name: CString::new("bench").unwrap(),
            res: CString::new(fmu.resource_uri()).unwrap(),
            cb: Box::new(host::Callbacks {
                logger: Some(quiet_logger),
                allocate: None,
                free: None,
                step_finished: None,
                env: std::ptr::null_mut(),
            }),
            vr_in,
            vr_out,
            vr_ic,
            vr_solver: fmu.vr("solver"),
            vr_contact: fmu.vr("contact"),
            vr_g: fmu.vr("g"),
        }
    }

    /// An instance under unilateral contact ready to step at t = 0: at rest on the held wheel
    /// inputs (every wheel stays down), or on Mars for the switching scenario.
    fn ready_unilateral(&self, mars: bool) -> Inst<'_> {
        let c = self.instantiate();
        let a = &self.api;
        unsafe {
            ok((a.set_integer)(c, &self.vr_contact, 1, &2), "contact");
            if mars {
                ok((a.set_real)(c, &self.vr_g, 1, &units::G_MARS), "g");
            } else {
                ok(
                    (a.set_real)(c, self.vr_in.as_ptr(), 4, WHEELS.as_ptr()),
                    "wheels",
                );
            }
        }
        self.initialised(c)
    }

    /// An instance set up by the caller, initialised at t = 0, its state saved for restores.
    fn initialised(&self, c: C) -> Inst<'_> {
        let a = &self.api;
        unsafe {
            ok((a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), "setup");
            ok((a.enter_initialization_mode)(c), "enter");
            ok((a.exit_initialization_mode)(c), "exit");
        }
        let mut s0: C = std::ptr::null_mut();
        unsafe { ok((a.get_fmu_state)(c, &mut s0), "get state") };
        Inst {
            t: self,
            c,
            s0,
            time: 0.0,
        }
    }

    fn instantiate(&self) -> C {
        self.instantiate_as(1)
    }

    /// A model-exchange instance in Continuous-Time Mode at t = 0, thesis initial conditions.
    fn ready_me(&self) -> C {
        let c = self.instantiate_as(0);
        let a = &self.api;
        let ic = THESIS_IC.map(|(_, v)| v);
        let mut e = host::EventInfo::default();
        unsafe {
            ok((a.set_real)(c, self.vr_ic.as_ptr(), 3, ic.as_ptr()), "ic");
            ok((a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), "setup");
            ok((a.enter_initialization_mode)(c), "enter");
            ok((a.exit_initialization_mode)(c), "exit");
            ok((a.new_discrete_states)(c, &mut e), "event update");
            ok((a.enter_continuous_time_mode)(c), "continuous");
        }
        c
    }

    fn instantiate_as(&self, fmu_type: c_int) -> C {
        let c = unsafe {
            (self.api.instantiate)(
                self.name.as_ptr(),
                fmu_type,
                self.guid.as_ptr(),
                self.res.as_ptr(),
                &*self.cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "{}: fmi2Instantiate failed", self.label);
        c
    }

    /// An instance ready to step at t = 0 with the thesis initial conditions, the given
    /// solver and the held wheel inputs.
    fn ready(&self, solver: Solver) -> Inst<'_> {
        self.ready_with(solver, false)
    }

    /// As [`Target::ready`]; with `ramps` the four wheel inputs also get slopes
    /// (fmi2SetRealInputDerivatives before initialisation: they ramp for the whole run).
    fn ready_with(&self, solver: Solver, ramps: bool) -> Inst<'_> {
        let c = self.instantiate();
        let a = &self.api;
        let ic = THESIS_IC.map(|(_, v)| v);
        unsafe {
            ok((a.set_real)(c, self.vr_ic.as_ptr(), 3, ic.as_ptr()), "ic");
            let s = match solver {
                Solver::Exact => 1,
                Solver::Euler => 2,
            };
            ok((a.set_integer)(c, &self.vr_solver, 1, &s), "solver");
            ok(
                (a.set_real)(c, self.vr_in.as_ptr(), 4, WHEELS.as_ptr()),
                "wheels",
            );
            if ramps {
                let order = [1; 4];
                ok(
                    (a.set_real_input_derivatives)(
                        c,
                        self.vr_in.as_ptr(),
                        4,
                        order.as_ptr(),
                        SLOPES.as_ptr(),
                    ),
                    "slopes",
                );
            }
        }
        self.initialised(c)
    }
}

/// The FMI 3.0 FMU beside the FMI 2.0 one.
fn fmi3_fmu() -> host3::Fmu3 {
    host3::Fmu3::load(&host3::default_dir3("MarsRover")).unwrap_or_else(|e| {
        eprintln!(
            "cannot load the FMI 3.0 FMU ({e}); build it with `cargo run --release -p fmu_build`"
        );
        std::process::exit(2)
    })
}

/// An FMI 3.0 co-simulation instance set up as [`Target::ready`] sets up the FMI 2.0 one: the
/// thesis's initial condition, the held wheels, initialised at t = 0.
fn fmi3_ready(f: &host3::Fmu3) -> host3::Inst3<'_> {
    let i = f.cs("bench", false, false).expect("an FMI 3.0 instance");
    // No logging, as the FMI 2.0 instances of the bench (the host turns it on).
    let logging: unsafe extern "C" fn(*mut c_void, u8, usize, *const *const c_char) -> c_int =
        f.sym("fmi3SetDebugLogging");
    ok(
        unsafe { logging(i.c, 0, 0, std::ptr::null()) },
        "logging off",
    );
    let ic: Vec<(&str, f64)> = THESIS_IC.to_vec();
    ok(i.set(&ic), "ic");
    let wheels: Vec<(&str, f64)> = ["z_rl", "z_rr", "z_fl", "z_fr"]
        .into_iter()
        .zip(WHEELS)
        .collect();
    ok(i.set(&wheels), "wheels");
    ok(i.init(0.0), "init");
    i
}

type Fmi3DoStep =
    unsafe extern "C" fn(*mut c_void, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int;

fn fmi3_step_fn(f: &host3::Fmu3) -> Fmi3DoStep {
    f.sym("fmi3DoStep")
}

/// One fmi3DoStep of H from *t, as a master calls it.
#[inline(always)]
fn fmi3_step(step: Fmi3DoStep, c: *mut c_void, t: &mut f64) {
    let (mut ev, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    let s = unsafe { step(c, *t, H, 1, &mut ev, &mut term, &mut early, &mut last) };
    debug_assert_eq!(s, host::OK);
    black_box(s);
    *t = last;
}

fn ok(status: c_int, what: &str) {
    assert_eq!(status, host::OK, "{what}: status {status}");
}

/// A running instance and its state right after initialisation (restored before each repeat).
struct Inst<'a> {
    t: &'a Target,
    c: C,
    s0: C,
    time: f64,
}

impl Inst<'_> {
    fn restore(&mut self) {
        unsafe { ok((self.t.api.set_fmu_state)(self.c, self.s0), "restore") };
        self.time = 0.0;
    }

    #[inline(always)]
    fn step(&mut self, h: f64) {
        let s = unsafe { (self.t.api.do_step)(self.c, self.time, h, 1) };
        debug_assert_eq!(s, host::OK);
        black_box(s);
        self.time += h;
    }

    /// A master's cycle: four wheel inputs in, one step, all 18 Real outputs out.
    #[inline(always)]
    fn cycle(&mut self, wheels: &[f64; 4], out: &mut [f64; 18]) {
        let a = &self.t.api;
        unsafe {
            let s1 = (a.set_real)(self.c, self.t.vr_in.as_ptr(), 4, wheels.as_ptr());
            let s2 = (a.do_step)(self.c, self.time, H, 1);
            let s3 = (a.get_real)(self.c, self.t.vr_out.as_ptr(), 18, out.as_mut_ptr());
            black_box((s1, s2, s3));
        }
        self.time += H;
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        unsafe {
            (self.t.api.free_fmu_state)(self.c, &mut self.s0);
            (self.t.api.free_instance)(self.c);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The limit: the same discrete update over bare arrays
// ---------------------------------------------------------------------------------------------

/// The same update in C: a second baseline, from another compiler (the system's cc at -O3,
/// for the same generic x86-64 target as the Rust build), compiled at run time into a
/// temporary shared library and loaded with libloading.
const C_UPDATE: &str = r#"
void update(const double *phi_t, const double *g0_t, const double *g1_t, const double *x0,
            const double *u0, const double *ud, long n, double h, double *out) {
    double x[7], u[7];
    for (int i = 0; i < 7; i++) { x[i] = x0[i]; u[i] = u0[i]; }
    for (long k = 0; k < n; k++) {
        double gu[7] = {0}, px[7] = {0};
        for (int j = 0; j < 7; j++)
            for (int i = 0; i < 7; i++) gu[i] += g0_t[7 * j + i] * u[j] + g1_t[7 * j + i] * ud[j];
        for (int j = 0; j < 7; j++)
            for (int i = 0; i < 7; i++) px[i] += phi_t[7 * j + i] * x[j];
        for (int i = 0; i < 7; i++) x[i] = px[i] + gu[i];
        for (int j = 0; j < 7; j++) u[j] += ud[j] * h;
    }
    for (int i = 0; i < 7; i++) out[i] = x[i];
}
"#;

type CUpdate = unsafe extern "C" fn(
    *const f64,
    *const f64,
    *const f64,
    *const f64,
    *const f64,
    *const f64,
    i64,
    f64,
    *mut f64,
);

/// Compiles [`C_UPDATE`]; None (with the reason printed) where no C compiler is at hand.
fn c_reference() -> Option<(libloading::Library, CUpdate)> {
    let dir = std::env::temp_dir().join(format!("mars_rover_bench_c_{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let (src, lib) = (dir.join("update.c"), dir.join("libupdate.so"));
    std::fs::write(&src, C_UPDATE).ok()?;
    let out = Command::new("cc")
        .args(["-O3", "-shared", "-fPIC", "-o"])
        .arg(&lib)
        .arg(&src)
        .output();
    match out {
        Ok(o) if o.status.success() => {}
        Ok(o) => {
            println!(
                "(C reference not built: {})",
                String::from_utf8_lossy(&o.stderr).trim()
            );
            return None;
        }
        Err(e) => {
            println!("(C reference not built: cc: {e})");
            return None;
        }
    }
    let l = unsafe { libloading::Library::new(&lib) }.ok()?;
    let f: CUpdate = *unsafe { l.get::<CUpdate>(b"update") }.ok()?;
    let _ = std::fs::remove_dir_all(&dir);
    Some((l, f))
}

/// Rows of a padded column: 7 rounded up to whole SSE2 pairs.
const ROWS: usize = 8;

/// A column padded to 8 rows, 16-byte aligned (the layout the model stores its maps in).
#[derive(Clone, Copy)]
#[repr(C, align(16))]
struct Col([f64; ROWS]);

struct Bare {
    // Column-major (phi_t[j] is column j of Phi), so each column is an axpy over the 7 rows.
    phi_t: [[f64; NX]; NX],
    // The same columns padded to 8 rows (the padding 0), so each axpy is whole pairs.
    phi_p: [Col; NX],
    g0_p: [Col; NU],
    g1_p: [Col; NU],
    g0_t: [[f64; NX]; NU],
    g1_t: [[f64; NX]; NU],
    x0: [f64; NX],
    u0: [f64; NU],
    ud: [f64; NU],
}

impl Bare {
    fn new() -> Bare {
        let d = Discretisation::new(&System::new(&Params::default()), H);
        let (phi, g0, g1) = (d.phi(), d.gamma0(), d.gamma1());
        let mut b = Bare {
            phi_t: [[0.0; NX]; NX],
            g0_t: [[0.0; NX]; NU],
            g1_t: [[0.0; NX]; NU],
            phi_p: [Col([0.0; ROWS]); NX],
            g0_p: [Col([0.0; ROWS]); NU],
            g1_p: [Col([0.0; ROWS]); NU],
            x0: [0.0; NX],
            u0: [0.0; NU],
            ud: [0.0; NU],
        };
        for i in 0..NX {
            for j in 0..NX {
                b.phi_t[j][i] = phi[(i, j)];
            }
            for j in 0..NU {
                b.g0_t[j][i] = g0[(i, j)];
                b.g1_t[j][i] = g1[(i, j)];
            }
        }
        for j in 0..NX {
            b.phi_p[j].0[..NX].copy_from_slice(&b.phi_t[j]);
        }
        for j in 0..NU {
            b.g0_p[j].0[..NX].copy_from_slice(&b.g0_t[j]);
            b.g1_p[j].0[..NX].copy_from_slice(&b.g1_t[j]);
        }
        b.x0[..3].copy_from_slice(&THESIS_IC.map(|(_, v)| v));
        b.u0[..4].copy_from_slice(&WHEELS);
        b
    }

    /// n steps of x+ = Phi x + G0 u + G1 u', u+ = u + u' h (the inputs extrapolated as the
    /// FMU does, which also keeps G0 u from being hoisted out of the loop); returns x. The
    /// input part and Phi x are summed separately (as three matrix-vector products are), so
    /// only Phi x is on the step-to-step dependency chain.
    #[inline(never)]
    fn run_7(&self, n: usize) -> [f64; NX] {
        let mut x = self.x0;
        let mut u = self.u0;
        let ud = black_box(self.ud);
        for _ in 0..n {
            let mut gu = [0.0; NX];
            for j in 0..NU {
                for i in 0..NX {
                    gu[i] += self.g0_t[j][i] * u[j] + self.g1_t[j][i] * ud[j];
                }
            }
            let mut px = [0.0; NX];
            for j in 0..NX {
                for i in 0..NX {
                    px[i] += self.phi_t[j][i] * x[j];
                }
            }
            let mut next = [0.0; NX];
            for i in 0..NX {
                next[i] = px[i] + gu[i];
            }
            for j in 0..NU {
                u[j] += ud[j] * H;
            }
            x = black_box(next);
        }
        x
    }

    /// The limit with ramped inputs: the update of [`Bare::run_7`] over columns padded to 8
    /// rows (the fastest plain form).
    #[inline(never)]
    fn run(&self, n: usize) -> [f64; NX] {
        self.run_padded::<true>(n)
    }

    /// The limit with held inputs: x+ = Phi x + G0 u over padded columns.
    #[inline(never)]
    fn run_held(&self, n: usize) -> [f64; NX] {
        self.run_padded::<false>(n)
    }

    /// The update over padded columns, with ramped inputs (RAMP: + G1 u', u += u' h) or held
    /// ones, which pass through black_box each step so that G0 u is computed every step (an
    /// FMU's inputs may change between any two steps) rather than hoisted out of the loop. The
    /// state is carried in 8 rows through black_box, which keeps the padding row in use, as
    /// the model's finiteness test does.
    #[inline(always)]
    fn run_padded<const RAMP: bool>(&self, n: usize) -> [f64; NX] {
        let mut x = [0.0; ROWS];
        x[..NX].copy_from_slice(&self.x0);
        let mut u = self.u0;
        let ud = if RAMP { black_box(self.ud) } else { self.ud };
        for _ in 0..n {
            if !RAMP {
                u = black_box(u);
            }
            let mut next = [0.0; ROWS];
            let mut gu = [0.0; ROWS];
            for j in 0..NU {
                for i in 0..ROWS {
                    gu[i] += if RAMP {
                        self.g0_p[j].0[i] * u[j] + self.g1_p[j].0[i] * ud[j]
                    } else {
                        self.g0_p[j].0[i] * u[j]
                    };
                }
            }
            let mut px = [0.0; ROWS];
            for j in 0..NX {
                for i in 0..ROWS {
                    px[i] += self.phi_p[j].0[i] * x[j];
                }
            }
            for i in 0..ROWS {
                next[i] = px[i] + gu[i];
            }
            if RAMP {
                for j in 0..NU {
                    u[j] += ud[j] * H;
                }
            }
            x = black_box(next);
        }
        std::array::from_fn(|i| x[i])
    }

    /// The same in one accumulator, column by column (21 dependent multiply-adds per row).
    #[inline(never)]
    fn run_one_chain(&self, n: usize) -> [f64; NX] {
        let mut x = self.x0;
        let mut u = self.u0;
        let ud = black_box(self.ud);
        for _ in 0..n {
            let mut next = [0.0; NX];
            for j in 0..NX {
                for i in 0..NX {
                    next[i] += self.phi_t[j][i] * x[j];
                }
            }
            for j in 0..NU {
                for i in 0..NX {
                    next[i] += self.g0_t[j][i] * u[j] + self.g1_t[j][i] * ud[j];
                }
            }
            for j in 0..NU {
                u[j] += ud[j] * H;
            }
            x = black_box(next);
        }
        x
    }

    /// The same update written row by row (dot products): the form the equations are written in.
    #[inline(never)]
    fn run_rows(&self, n: usize) -> [f64; NX] {
        let mut x = self.x0;
        let mut u = self.u0;
        let ud = black_box(self.ud);
        for _ in 0..n {
            let mut next = [0.0; NX];
            for (i, o) in next.iter_mut().enumerate() {
                let mut s = 0.0;
                for j in 0..NX {
                    s += self.phi_t[j][i] * x[j];
                }
                for j in 0..NU {
                    s += self.g0_t[j][i] * u[j] + self.g1_t[j][i] * ud[j];
                }
                *o = s;
            }
            for j in 0..NU {
                u[j] += ud[j] * H;
            }
            x = black_box(next);
        }
        x
    }
}

// ---------------------------------------------------------------------------------------------
// Timing
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Copy)]
struct Stats {
    min: f64,
    median: f64,
    p90: f64,
    max: f64,
}

impl Stats {
    /// Min, median, p90 and max of per-call times (one per repeat).
    fn of(mut v: Vec<f64>) -> Stats {
        v.sort_by(f64::total_cmp);
        let r = v.len();
        let q = |p: f64| v[((p * r as f64).ceil() as usize).clamp(1, r) - 1];
        Stats {
            min: v[0],
            median: q(0.5),
            p90: q(0.9),
            max: v[r - 1],
        }
    }
}

/// Per-call times (ns) of r repeats of n calls: `reset` before each repeat (not timed), then
/// `op(k)` for k = 0..n.
fn time_it<S>(
    r: usize,
    n: usize,
    s: &mut S,
    mut reset: impl FnMut(&mut S),
    mut op: impl FnMut(&mut S, usize),
) -> Stats {
    // One untimed repeat warms caches and branch predictors.
    reset(s);
    for k in 0..n.min(1000) {
        op(s, k);
    }
    let mut per_call = Vec::with_capacity(r);
    for _ in 0..r {
        reset(s);
        let t0 = Instant::now();
        for k in 0..n {
            op(s, k);
        }
        per_call.push(t0.elapsed().as_nanos() as f64 / n as f64);
    }
    Stats::of(per_call)
}

/// Heap blocks and bytes per call of this binary's allocator (the linked host): n calls of op
/// after `reset`.
fn heap_per_call<S>(
    n: usize,
    s: &mut S,
    mut reset: impl FnMut(&mut S),
    mut op: impl FnMut(&mut S, usize),
) -> (f64, f64) {
    reset(s);
    // The first calls may fill caches (a discretisation, the state list): not the steady state.
    for k in 0..16 {
        op(s, k);
    }
    let before = Heap::now();
    for k in 16..16 + n {
        op(s, k);
    }
    let d = Heap::now().since(&before);
    (
        (d.allocs + d.reallocs) as f64 / n as f64,
        d.alloc_bytes as f64 / n as f64,
    )
}

struct Row {
    name: String,
    host: &'static str,
    stats: Stats,
    heap: Option<(f64, f64)>,
    note: String,
}

struct Config {
    r: usize,
    n_step: usize,
    n_exp: usize,
    n_inst: usize,
    n_state: usize,
}

fn fmt_ns(x: f64) -> String {
    if x >= 10_000.0 {
        format!("{:.1} us", x / 1000.0)
    } else if x >= 100.0 {
        format!("{x:.0} ns")
    } else {
        format!("{x:.1} ns")
    }
}

// ---------------------------------------------------------------------------------------------
// The scenarios
// ---------------------------------------------------------------------------------------------

/// Step sizes that never repeat: each is a new matrix exponential.
fn changing_h(k: usize) -> f64 {
    H * (1.0 + 1e-9 * (k as f64 + 1.0))
}

fn alternating_h(k: usize) -> f64 {
    if k.is_multiple_of(2) {
        H
    } else {
        0.5 * H
    }
}

/// Round robin over m step sizes (the cache keeps 4).
fn round_robin_h(k: usize, m: usize) -> f64 {
    H * (1.0 + (k % m) as f64 * 0.25)
}

fn wheel_table() -> Vec<[f64; 4]> {
    (0..1024)
        .map(|k| {
            let t = k as f64 * H;
            [0, 1, 2, 3].map(|w| 0.01 * (2.0 * std::f64::consts::PI * (1.0 + w as f64) * t).sin())
        })
        .collect()
}

/// Both: per-call times, and per-call heap use when the host's allocations are visible.
fn measure<S>(
    cfg: &Config,
    n: usize,
    counted: bool,
    s: &mut S,
    mut reset: impl FnMut(&mut S),
    mut op: impl FnMut(&mut S, usize),
) -> (Stats, Option<(f64, f64)>) {
    let stats = time_it(cfg.r, n, s, &mut reset, &mut op);
    let heap = counted.then(|| heap_per_call(n, s, &mut reset, &mut op));
    (stats, heap)
}

/// The headline ratios measured in pairs: each repeat runs the limit's loop and then the same
/// number of fmi2DoStep calls on the shipped library, so both see the same machine (a shared
/// machine's speed drifts between the blocks of the table). Returns the limit's and the
/// call's per-step times and the median of the per-repeat ratios with its min and max.
fn paired(
    cfg: &Config,
    bare: &Bare,
    limit: fn(&Bare, usize) -> [f64; NX],
    inst: &mut Inst,
) -> (Stats, Stats, Stats) {
    let n = cfg.n_step;
    black_box(limit(bare, n));
    inst.restore();
    for _ in 0..n.min(1000) {
        inst.step(H);
    }
    let (mut a, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..cfg.r {
        let t0 = Instant::now();
        black_box(limit(bare, n));
        let tl = t0.elapsed().as_nanos() as f64 / n as f64;
        inst.restore();
        let t0 = Instant::now();
        for _ in 0..n {
            inst.step(H);
        }
        let tf = t0.elapsed().as_nanos() as f64 / n as f64;
        a.push(tl);
        b.push(tf);
        r.push(tf / tl);
    }
    (Stats::of(a), Stats::of(b), Stats::of(r))
}

/// The two limits: each FMU figure is given as a ratio to the bare loop doing its arithmetic.
#[derive(Clone, Copy)]
struct Limits {
    held: f64,
    ramp: f64,
}

impl Limits {
    /// "1.23x held" or "1.23x ramp": a scenario with input slopes against the ramp limit,
    /// every other one against the held limit.
    fn ratio(&self, name: &str, median: f64) -> String {
        if name.contains("ramp") {
            format!("{:.2}x ramp limit", median / self.ramp)
        } else {
            format!("{:.2}x held limit", median / self.held)
        }
    }
}

fn fmu_rows(t: &Target, cfg: &Config, counted: bool, lim: Limits, rows: &mut Vec<Row>) {
    let mut push = |name: &str, (stats, heap): (Stats, Option<(f64, f64)>), note: String| {
        rows.push(Row {
            name: name.to_string(),
            host: t.label,
            stats,
            heap,
            note: if note.is_empty() {
                lim.ratio(name, stats.median)
            } else {
                note
            },
        })
    };
    let n = cfg.n_step;
    let restore = |i: &mut Inst| i.restore();

    // fmi2DoStep at a fixed step, exact solver.
    let mut i = t.ready(Solver::Exact);
    let m = measure(cfg, n, counted, &mut i, restore, |i, _| i.step(H));
    push("fmi2DoStep, fixed h = 1 ms (exact)", m, String::new());
    drop(i);

    // fmi3DoStep the same way, on the FMI 3.0 library (the same model and core): the same
    // thesis initial condition and held wheels, time restored before each repeat.
    let f3 = fmi3_fmu();
    let i3 = fmi3_ready(&f3);
    let step3 = fmi3_step_fn(&f3);
    let saved = i3.save();
    let mut t3 = 0.0;
    let m = time_it(
        cfg.r,
        n,
        &mut t3,
        |t| {
            assert_eq!(i3.restore(saved), host3::OK);
            *t = 0.0;
        },
        |t, _| fmi3_step(step3, i3.c, t),
    );
    push(
        "fmi3DoStep, fixed h = 1 ms (exact; MarsRover-fmi3)",
        (m, None),
        String::new(),
    );
    drop(i3);

    // The same with ramp inputs (slopes set): the G1 u' term and the input extrapolation.
    let mut r = t.ready_with(Solver::Exact, true);
    let m = measure(cfg, n, counted, &mut r, restore, |i, _| i.step(H));
    push("fmi2DoStep, fixed h, ramp inputs", m, String::new());
    drop(r);
    let mut i = t.ready(Solver::Exact);

    // A step size that changes every step: one matrix exponential each (sizes never repeat).
    let g = std::cell::Cell::new(0usize);
    let m = measure(cfg, cfg.n_exp, counted, &mut i, restore, |i, _| {
        g.set(g.get() + 1);
        i.step(changing_h(g.get()))
    });
    push("fmi2DoStep, h new every step", m, String::new());

    // Two alternating step sizes: both stay in the cache.
    let m = measure(cfg, n, counted, &mut i, restore, |i, k| {
        i.step(alternating_h(k))
    });
    push("fmi2DoStep, h alternating 1 / 0.5 ms", m, String::new());

    // Five step sizes round robin: one more than the cache's four slots.
    let m = measure(cfg, cfg.n_exp, counted, &mut i, restore, |i, k| {
        i.step(round_robin_h(k, 5))
    });
    push("fmi2DoStep, 5 sizes round robin", m, String::new());

    // A master cycle.
    let wheels = wheel_table();
    let mut out = [0.0; 18];
    let m = measure(cfg, n, counted, &mut i, restore, |i, k| {
        i.cycle(&wheels[k % 1024], &mut out)
    });
    black_box(out);
    push("SetReal(4) + DoStep + GetReal(18)", m, String::new());
    drop(i);

    // The euler solver at 1 ms steps (solver_step = 1 ms: one internal step per DoStep).
    let mut e = t.ready(Solver::Euler);
    let m = measure(cfg, n, counted, &mut e, restore, |i, _| i.step(H));
    push("fmi2DoStep, euler, h = 1 ms", m, String::new());
    drop(e);

    // instantiate + setup + enter/exit initialisation + free.
    let a = t.api;
    let m = measure(
        cfg,
        cfg.n_inst,
        counted,
        &mut (),
        |_| {},
        |_, _| unsafe {
            let c = t.instantiate();
            (a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0);
            (a.enter_initialization_mode)(c);
            black_box((a.exit_initialization_mode)(c));
            (a.free_instance)(c);
        },
    );
    push("instantiate+setup+init+free", m, "goal < 50 us".into());

    // FMU states. Two steps of different sizes first: the state carries two discretisations.
    let i = t.ready(Solver::Exact);
    let c = i.c;
    unsafe {
        ok((a.do_step)(c, 0.0, H, 1), "step");
        ok((a.do_step)(c, H, 0.5 * H, 1), "step");
    }
    let mut st: C = std::ptr::null_mut();
    unsafe { ok((a.get_fmu_state)(c, &mut st), "get") };
    let none = |_: &mut C| {};
    let m = measure(cfg, cfg.n_state, counted, &mut st, none, |st, _| unsafe {
        black_box((a.get_fmu_state)(c, st));
    });
    push("fmi2GetFMUstate (into a state)", m, String::new());
    let m = measure(cfg, cfg.n_state, counted, &mut st, none, |st, _| unsafe {
        black_box((a.set_fmu_state)(c, *st));
    });
    push("fmi2SetFMUstate", m, String::new());
    let m = measure(
        cfg,
        cfg.n_state,
        counted,
        &mut (),
        |_| {},
        |_, _| unsafe {
            let mut s: C = std::ptr::null_mut();
            (a.get_fmu_state)(c, &mut s);
            (a.free_fmu_state)(c, &mut s);
        },
    );
    push("GetFMUstate (new) + FreeFMUstate", m, String::new());

    let mut size = 0usize;
    unsafe { ok((a.serialized_fmu_state_size)(c, st, &mut size), "size") };
    let mut buf = vec![0u8; size];
    let m = measure(
        cfg,
        cfg.n_state,
        counted,
        &mut buf,
        |_| {},
        |buf, _| unsafe {
            let mut n = 0usize;
            (a.serialized_fmu_state_size)(c, st, &mut n);
            black_box((a.serialize_fmu_state)(c, st, buf.as_mut_ptr(), n));
        },
    );
    push(
        "SerializedFMUstateSize + Serialize",
        m,
        format!("{size} bytes"),
    );
    let mut st2: C = std::ptr::null_mut();
    unsafe {
        ok(
            (a.deserialize_fmu_state)(c, buf.as_ptr(), size, &mut st2),
            "deserialize",
        )
    };
    let m = measure(cfg, cfg.n_state, counted, &mut st2, none, |st2, _| unsafe {
        black_box((a.deserialize_fmu_state)(c, buf.as_ptr(), size, st2));
    });
    push("DeSerializeFMUstate (into a state)", m, String::new());
    unsafe {
        (a.free_fmu_state)(c, &mut st);
        (a.free_fmu_state)(c, &mut st2);
    }
    drop(i);
}

/// The model without the FMI layer, and the pieces of a step.
fn model_rows(cfg: &Config, lim: Limits, rows: &mut Vec<Row>) {
    let params = Params {
        y_0: THESIS_IC[0].1,
        theta_x_0: THESIS_IC[1].1,
        theta_z_0: THESIS_IC[2].1,
        ..Params::default()
    };
    let mut u = VecU::zeros();
    for (i, w) in WHEELS.iter().enumerate() {
        u[i] = *w;
    }
    let sys = System::new(&params);
    let d = Discretisation::new(&sys, H);
    let x0 = sys.shifted(&sys.initial_state(&u), &u);
    let ud = VecU::zeros();
    let mut push = |name: &str, (stats, heap): (Stats, Option<(f64, f64)>), note: &str| {
        rows.push(Row {
            name: name.into(),
            host: "model",
            stats,
            heap,
            note: if note.is_empty() {
                lim.ratio(name, stats.median)
            } else {
                note.into()
            },
        })
    };
    // Discretisation::apply (its columns padded to 8 rows) in a loop.
    let dd = black_box(ud);
    let m = measure(
        cfg,
        cfg.n_step,
        false,
        &mut (x0, u),
        |s| *s = (x0, u),
        |s, _| {
            let mut x = s.0;
            assert!(d.advance(&mut x, &s.1, &dd));
            s.0 = black_box(x);
            s.1 += dd * H;
        },
    );
    push("Discretisation::apply", m, "");

    // Rover::step: cache lookup, apply, finiteness checks, input extrapolation.
    let r0 = Rover::with_inputs(params.clone(), u).unwrap();
    let m = measure(
        cfg,
        cfg.n_step,
        true,
        &mut r0.clone(),
        |r| *r = r0.clone(),
        |r, _| {
            black_box(r.step(H)).ok();
        },
    );
    push("Rover::step, fixed h", m, "");

    // One matrix exponential (the 21 x 21 augmented matrix).
    let m = measure(
        cfg,
        cfg.n_exp,
        true,
        &mut 0usize,
        |_| {},
        |k, _| {
            *k += 1;
            black_box(Discretisation::new(&sys, changing_h(*k)));
        },
    );
    push(
        "Discretisation::new (one expm)",
        m,
        "21x21 matrix exponential",
    );

    // System::new (assembly) and Rover::new (assembly + modal data).
    let m = measure(
        cfg,
        cfg.n_inst,
        true,
        &mut (),
        |_| {},
        |_, _| {
            black_box(System::new(black_box(&params)));
        },
    );
    push("System::new", m, "");
    let m = measure(
        cfg,
        cfg.n_inst,
        true,
        &mut (),
        |_| {},
        |_, _| {
            black_box(Rover::with_inputs(black_box(params.clone()), u)).ok();
        },
    );
    push("Rover::with_inputs (System + Modal)", m, "");
}

/// How many matrix exponentials each step pattern costs (the cache's misses, Rover::exponentials).
fn exponential_counts(n: usize) -> Vec<(String, u64)> {
    let params = Params {
        y_0: THESIS_IC[0].1,
        ..Params::default()
    };
    let run = |f: &dyn Fn(usize) -> f64| {
        let mut r = Rover::new(params.clone()).unwrap();
        for k in 0..n {
            r.step(f(k)).unwrap();
        }
        r.exponentials()
    };
    vec![
        (format!("{n} steps, fixed h"), run(&|_| H)),
        (
            format!("{n} steps, h new every step"),
            run(&|k| changing_h(k)),
        ),
        (
            format!("{n} steps, 2 sizes alternating"),
            run(&alternating_h),
        ),
        (
            format!("{n} steps, 4 sizes round robin"),
            run(&|k| round_robin_h(k, 4)),
        ),
        (
            format!("{n} steps, 5 sizes round robin"),
            run(&|k| round_robin_h(k, 5)),
        ),
    ]
}

/// Memory of one instance of the linked host, from the counting allocator.
fn memory(t: &Target) -> Vec<(String, String)> {
    let a = t.api;
    let mut v = Vec::new();
    let base = Heap::now();
    let c = t.instantiate();
    let m1 = Heap::now();
    unsafe {
        ok((a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), "setup");
        ok((a.enter_initialization_mode)(c), "enter");
        ok((a.exit_initialization_mode)(c), "exit");
    }
    let m2 = Heap::now();
    unsafe { ok((a.do_step)(c, 0.0, H, 1), "step") };
    let m3 = Heap::now();
    let mut time = H;
    for k in 1..4 {
        let h = round_robin_h(k, 4);
        unsafe { ok((a.do_step)(c, time, h, 1), "step") };
        time += h;
    }
    let m4 = Heap::now();
    let mut s: C = std::ptr::null_mut();
    unsafe { ok((a.get_fmu_state)(c, &mut s), "get") };
    let m5 = Heap::now();
    let mut size = 0usize;
    unsafe { ok((a.serialized_fmu_state_size)(c, s, &mut size), "size") };
    unsafe {
        (a.free_fmu_state)(c, &mut s);
        (a.free_instance)(c);
    }
    let m6 = Heap::now();
    let kib = |b: i64| format!("{b} bytes ({:.1} KiB)", b as f64 / 1024.0);
    let live = |h: &Heap| h.live() - base.live();
    v.push(("after fmi2Instantiate".into(), kib(live(&m1))));
    v.push((
        "after setup + enter/exit initialisation".into(),
        format!(
            "{} in {} blocks",
            kib(live(&m2)),
            m2.since(&base).allocs - m2.since(&base).frees
        ),
    ));
    v.push(("after the first fmi2DoStep".into(), kib(live(&m3))));
    v.push(("with the cache full (4 step sizes)".into(), kib(live(&m4))));
    v.push((
        "an FMU state of that instance".into(),
        kib(m5.live() - m4.live()),
    ));
    v.push(("its serialized size".into(), format!("{size} bytes")));
    v.push(("left after fmi2FreeInstance".into(), kib(live(&m6))));
    v.push((
        "heap blocks during instantiate..init".into(),
        format!(
            "{} allocations",
            m2.since(&base).allocs + m2.since(&base).reallocs
        ),
    ));
    v.push((
        "size_of::<Handle<RoverFmu>>() (the boxed instance)".into(),
        kib(std::mem::size_of::<mars_rover::fmi2::ffi::Handle<RoverFmu>>() as i64),
    ));
    v.push((
        "size_of::<RoverFmu>() / Rover / System / Discretisation".into(),
        format!(
            "{} / {} / {} / {} bytes",
            std::mem::size_of::<RoverFmu>(),
            std::mem::size_of::<Rover>(),
            std::mem::size_of::<System>(),
            std::mem::size_of::<Discretisation>()
        ),
    ));
    v
}

fn file_size(p: &std::path::Path) -> String {
    match std::fs::metadata(p) {
        Ok(m) => format!("{} bytes ({:.1} KB)", m.len(), m.len() as f64 / 1000.0),
        Err(e) => format!("{}: {e}", p.display()),
    }
}

// ---------------------------------------------------------------------------------------------
// One scenario for valgrind: K calls after the setup
// ---------------------------------------------------------------------------------------------

/// The switching scenario's road: a 5 Hz, 1 cm sine under the rear-left wheel on Mars, set every
/// step: the wheel leaves the ground and lands again inside steps, every cycle.
fn switching_road(k: usize) -> Option<f64> {
    Some(0.01 * (2.0 * std::f64::consts::PI * 5.0 * k as f64 * H).sin())
}

/// Switches per step of the switching scenario, from the linked model over the same road, over
/// the steps that the difference of the runs of K and 2K calls counts (the run of K makes K + 2).
fn switches_per_step(k: usize) -> f64 {
    let p = Params {
        contact: mars_rover::model::Contact::Unilateral,
        g: units::G_MARS,
        ..Params::default()
    };
    let mut r = Rover::new(p).unwrap();
    let mut before = 0;
    for j in 0..2 * k + 2 {
        if j == k + 2 {
            before = r.switches();
        }
        if let Some(z) = switching_road(j) {
            r.set_input(0, z);
        }
        r.step(H).unwrap();
    }
    (r.switches() - before) as f64 / k as f64
}

const SCENARIOS: [(&str, &str); 20] = [
    ("bare_held", "bare update, held inputs (the held limit)"),
    ("bare", "bare update, ramp inputs (the ramp limit)"),
    ("rover", "Rover::step, fixed h (model, no FMI layer)"),
    ("fixed", "fmi2DoStep, fixed h = 1 ms (exact)"),
    (
        "fixed3",
        "fmi3DoStep, fixed h = 1 ms (exact; MarsRover-fmi3)",
    ),
    ("ramp", "fmi2DoStep, fixed h, ramp inputs"),
    ("changing", "fmi2DoStep, h new every step"),
    ("alternating", "fmi2DoStep, h alternating 1 / 0.5 ms"),
    ("roundrobin5", "fmi2DoStep, 5 sizes round robin"),
    ("euler", "fmi2DoStep, euler, h = 1 ms"),
    ("unilateral", "fmi2DoStep, unilateral contact, no switch"),
    (
        "unilateral_set",
        "fmi2DoStep + SetReal(z_rl), unilateral, no switch (10 um input steps)",
    ),
    (
        "switching",
        "fmi2DoStep, unilateral, Mars, wheel in and out of a hole",
    ),
    ("cycle", "SetReal(4) + DoStep + GetReal(18)"),
    (
        "bare_rhs",
        "bare right-hand side A x + B u, x += dt x' (the ME limit)",
    ),
    (
        "me_rhs",
        "model exchange: SetTime + SetContinuousStates + GetDerivatives, x += dt x'",
    ),
    ("lifecycle", "instantiate+setup+init+free"),
    ("getset", "GetFMUstate (into a state) + SetFMUstate"),
    ("serialize", "SerializedFMUstateSize + Serialize"),
    ("deserialize", "DeSerializeFMUstate (into a state)"),
];

fn one(t: &Target, name: &str, k: usize) {
    let a = t.api;
    match name {
        "bare" => {
            black_box(Bare::new().run(k));
        }
        "bare_held" => {
            black_box(Bare::new().run_held(k));
        }
        "rover" => {
            let mut u = VecU::zeros();
            u[0] = WHEELS[0];
            let mut r = Rover::with_inputs(Params::default(), u).unwrap();
            for _ in 0..k {
                black_box(r.step(H)).ok();
            }
        }
        "fixed3" => {
            let f = fmi3_fmu();
            let i = fmi3_ready(&f);
            let step = fmi3_step_fn(&f);
            let mut t = 0.0;
            for _ in 0..k + 2 {
                fmi3_step(step, i.c, &mut t);
            }
        }
        "fixed" | "ramp" | "changing" | "alternating" | "roundrobin5" | "euler" => {
            let solver = if name == "euler" {
                Solver::Euler
            } else {
                Solver::Exact
            };
            let mut i = t.ready_with(solver, name == "ramp");
            let f: fn(usize) -> f64 = match name {
                "changing" => changing_h,
                "alternating" => alternating_h,
                "roundrobin5" => |k| round_robin_h(k, 5),
                _ => |_| H,
            };
            // The first step of each size happens in both runs of a pair.
            i.step(f(0));
            i.step(f(1));
            if matches!(name, "fixed" | "ramp" | "euler") {
                // A constant, as a master's fixed step is (no call for h).
                for _ in 2..k + 2 {
                    i.step(H);
                }
            } else {
                for j in 2..k + 2 {
                    i.step(f(j));
                }
            }
        }
        "unilateral" | "unilateral_set" | "switching" => {
            let mut i = t.ready_unilateral(name == "switching");
            for j in 0..k + 2 {
                if name == "switching" {
                    if let Some(z) = switching_road(j) {
                        unsafe { ok((a.set_real)(i.c, &t.vr_in[0], 1, &z), "z_rl") };
                    }
                }
                if name == "unilateral_set" {
                    // A new value every step (so every step starts afresh), no switch.
                    let z = WHEELS[0] + 1e-5 * (j % 2) as f64;
                    unsafe { ok((a.set_real)(i.c, &t.vr_in[0], 1, &z), "z_rl") };
                }
                i.step(H);
            }
        }
        "bare_rhs" => {
            // The same arithmetic as the FMU's bilateral right-hand side, s' = A s + B u with
            // B = B0 + A B1, over plain column arrays; the sum x += dt x' keeps it on a chain.
            let sys = System::new(&Params::default());
            let (mut a_t, mut b_t) = ([[0.0; NX]; NX], [[0.0; NX]; NU]);
            for i in 0..NX {
                for j in 0..NX {
                    a_t[j][i] = sys.a[(i, j)];
                }
                for j in 0..NU {
                    b_t[j][i] = sys.b[(i, j)];
                }
            }
            let (a_t, b_t) = black_box((a_t, b_t));
            let mut u = [0.0; NU];
            u[..4].copy_from_slice(&WHEELS);
            let u = black_box(u);
            let mut x = [0.0; NX];
            x[..3].copy_from_slice(&THESIS_IC.map(|(_, v)| v));
            for _ in 0..k {
                let mut dx = [0.0; NX];
                for j in 0..NX {
                    for i in 0..NX {
                        dx[i] += a_t[j][i] * x[j];
                    }
                }
                for j in 0..NU {
                    for i in 0..NX {
                        dx[i] += b_t[j][i] * u[j];
                    }
                }
                for i in 0..NX {
                    x[i] += 1e-4 * dx[i];
                }
            }
            black_box(x);
        }
        "me_rhs" => {
            let c = t.ready_me();
            let mut x = [0.0; NX];
            let mut dx = [0.0; NX];
            x[..3].copy_from_slice(&THESIS_IC.map(|(_, v)| v));
            let mut time = 0.0;
            for _ in 0..k {
                unsafe {
                    let s1 = (a.set_time)(c, time);
                    let s2 = (a.set_continuous_states)(c, x.as_ptr(), NX);
                    let s3 = (a.get_derivatives)(c, dx.as_mut_ptr(), NX);
                    black_box((s1, s2, s3));
                }
                for i in 0..NX {
                    x[i] += 1e-4 * dx[i];
                }
                time += 1e-4;
            }
            black_box(x);
            unsafe { (a.free_instance)(c) };
        }
        "cycle" => {
            let wheels = wheel_table();
            let mut out = [0.0; 18];
            let mut i = t.ready(Solver::Exact);
            for j in 0..k {
                i.cycle(&wheels[j % 1024], &mut out);
            }
            black_box(out);
        }
        "lifecycle" => {
            for _ in 0..k {
                unsafe {
                    let c = t.instantiate();
                    (a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0);
                    (a.enter_initialization_mode)(c);
                    black_box((a.exit_initialization_mode)(c));
                    (a.free_instance)(c);
                }
            }
        }
        "getset" | "serialize" | "deserialize" => {
            let i = t.ready(Solver::Exact);
            unsafe {
                ok((a.do_step)(i.c, 0.0, H, 1), "step");
                ok((a.do_step)(i.c, H, 0.5 * H, 1), "step");
            }
            let mut st: C = std::ptr::null_mut();
            unsafe { ok((a.get_fmu_state)(i.c, &mut st), "get") };
            let mut size = 0usize;
            unsafe { ok((a.serialized_fmu_state_size)(i.c, st, &mut size), "size") };
            let mut buf = vec![0u8; size];
            unsafe {
                ok(
                    (a.serialize_fmu_state)(i.c, st, buf.as_mut_ptr(), size),
                    "ser",
                )
            };
            let mut st2: C = std::ptr::null_mut();
            for _ in 0..k {
                unsafe {
                    match name {
                        "getset" => {
                            black_box((a.get_fmu_state)(i.c, &mut st));
                            black_box((a.set_fmu_state)(i.c, st));
                        }
                        "serialize" => {
                            let mut n = 0usize;
                            (a.serialized_fmu_state_size)(i.c, st, &mut n);
                            black_box((a.serialize_fmu_state)(i.c, st, buf.as_mut_ptr(), n));
                        }
                        _ => {
                            black_box((a.deserialize_fmu_state)(i.c, buf.as_ptr(), size, &mut st2));
                        }
                    }
                }
            }
            unsafe {
                (a.free_fmu_state)(i.c, &mut st);
                (a.free_fmu_state)(i.c, &mut st2);
            }
        }
        other => panic!("unknown scenario {other}"),
    }
}

/// Runs this binary under a valgrind tool and returns its stderr.
fn valgrind(tool_args: &[&str], scenario: &str, k: usize) -> Result<String, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let out = Command::new("valgrind")
        .args(tool_args)
        .arg(&exe)
        .args(["--one", scenario, &k.to_string()])
        .output()
        .map_err(|e| format!("cannot run valgrind: {e}"))?;
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success() {
        return Err(format!(
            "valgrind {tool_args:?} {scenario} {k} failed:\n{err}"
        ));
    }
    Ok(err)
}

fn number_after(text: &str, key: &str) -> Option<u64> {
    let i = text.find(key)? + key.len();
    let digits: String = text[i..]
        .trim_start_matches([' ', ':'])
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == ',')
        .filter(|c| c.is_ascii_digit())
        .collect();
    digits.parse().ok()
}

fn valgrind_report(quick: bool) -> Result<(), String> {
    let out_file = std::env::temp_dir().join("marsrover_bench.callgrind.out");
    let cg_out = format!("--callgrind-out-file={}", out_file.display());
    println!("Per-call counts of the shipped library (so host) and the limit, from valgrind:");
    println!("(count(2K) - count(K)) / K, so the setup cancels.\n");
    println!(
        "| scenario | K | instructions (Ir) per call | heap allocations per call (memcheck) |"
    );
    println!("|---|---:|---:|---:|");
    for (name, what) in SCENARIOS {
        let k = match name {
            "changing" | "roundrobin5" => {
                if quick {
                    50
                } else {
                    200
                }
            }
            "lifecycle" | "deserialize" => {
                if quick {
                    100
                } else {
                    500
                }
            }
            _ => {
                if quick {
                    2000
                } else {
                    10000
                }
            }
        };
        let ir = |k: usize| -> Result<u64, String> {
            let e = valgrind(&["--tool=callgrind", &cg_out], name, k)?;
            number_after(&e, "Collected").ok_or_else(|| format!("no 'Collected' in:\n{e}"))
        };
        let allocs = |k: usize| -> Result<u64, String> {
            let e = valgrind(&["--tool=memcheck", "--leak-check=no"], name, k)?;
            number_after(&e, "total heap usage:").ok_or_else(|| format!("no heap usage in:\n{e}"))
        };
        let (i1, i2) = (ir(k)?, ir(2 * k)?);
        let (a1, a2) = (allocs(k)?, allocs(2 * k)?);
        println!(
            "| {what} | {k} | {:.1} | {:.2} |",
            (i2 as f64 - i1 as f64) / k as f64,
            (a2 as f64 - a1 as f64) / k as f64
        );
    }
    let _ = std::fs::remove_file(&out_file);
    let k = if quick { 2000 } else { 10000 };
    println!(
        "\nThe switching scenario makes {:.5} switches per step (the linked model over the same road, steps K + 2 to 2K + 2):",
        switches_per_step(k)
    );
    println!(
        "the cost of a switch is (switching - unilateral_set Ir) / switches per step (both set an input every step)."
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------------

const USAGE: &str = "\
Usage: bench [--quick] [--valgrind]
       bench --one SCENARIO K [--linked]

Benchmarks of the built MarsRover FMU (target/fmu/MarsRover, from
`cargo run --release -p fmu_build`): per-call times of the FMI calls a master makes against the
bare arithmetic, heap allocations per call, memory per instance, the FMU's size (BENCHMARKS.md).

Options:
  --quick          fewer repetitions and calls: a few seconds, no thresholds (CI)
  --valgrind       instruction counts (callgrind) and heap allocations (memcheck) per call
  --one SCENARIO K run one scenario K times on the loaded library (--linked: the linked copy),
                   for valgrind by hand
  -h, --help       print this help
";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        print!("{USAGE}");
        return;
    }
    let quick = args.iter().any(|a| a == "--quick");
    let dir = host::default_dir();
    let fmu = host::Fmu::load(&dir).unwrap_or_else(|e| {
        eprintln!("cannot load the FMU ({e}); build it with `cargo run --release -p fmu_build`");
        std::process::exit(2)
    });
    let so = Target::new("so", Api::loaded(&fmu.f), &fmu.guid, &fmu);
    if let Some(i) = args.iter().position(|a| a == "--one") {
        let name = args.get(i + 1).expect("--one SCENARIO K");
        let k: usize = args
            .get(i + 2)
            .and_then(|k| k.parse().ok())
            .expect("--one SCENARIO K");
        if args.iter().any(|a| a == "--linked") {
            let linked = Target::new("linked", linked::api(), RoverFmu::guid(), &fmu);
            one(&linked, name, k);
        } else {
            one(&so, name, k);
        }
        return;
    }
    if args.iter().any(|a| a == "--valgrind") {
        if let Err(e) = valgrind_report(quick) {
            eprintln!("{e}");
            std::process::exit(1);
        }
        return;
    }

    // The linked host computes its GUID once (a heap block that stays): before any counting.
    let linked = Target::new("linked", linked::api(), RoverFmu::guid(), &fmu);
    let cfg = if quick {
        Config {
            r: 9,
            n_step: 5_000,
            n_exp: 100,
            n_inst: 100,
            n_state: 1_000,
        }
    } else {
        Config {
            r: 41,
            n_step: 20_000,
            n_exp: 1_000,
            n_inst: 1_000,
            n_state: 5_000,
        }
    };
    println!(
        "MarsRover FMU benchmarks ({} mode): per-call time over {} repeats, min / median / p90 / max",
        if quick { "quick" } else { "full" },
        cfg.r
    );
    println!("FMU: {}", dir.display());
    println!(
        "steps per repeat: {} (fixed sizes), {} (new sizes); lifecycles per repeat: {}; state calls per repeat: {}\n",
        cfg.n_step, cfg.n_exp, cfg.n_inst, cfg.n_state
    );

    let bare = Bare::new();
    let one_loop = |f: fn(&Bare, usize) -> [f64; NX]| -> Stats {
        let v: Vec<f64> = (0..cfg.r)
            .map(|_| {
                let t0 = Instant::now();
                black_box(f(&bare, cfg.n_step));
                t0.elapsed().as_nanos() as f64 / cfg.n_step as f64
            })
            .collect();
        Stats::of(v)
    };
    black_box(bare.run(cfg.n_step));
    let bare_loop = one_loop(Bare::run);
    let bare_held = one_loop(Bare::run_held);
    let bare_7 = one_loop(Bare::run_7);
    let bare_chain = one_loop(Bare::run_one_chain);
    let bare_rows = one_loop(Bare::run_rows);
    // A call per step, as a master calls the FMU.
    let bare_call = time_it(
        cfg.r,
        cfg.n_step,
        &mut (),
        |_| {},
        |_, _| {
            black_box(bare.run(1));
        },
    );
    let limit = bare_loop.median;
    let lim = Limits {
        held: bare_held.median,
        ramp: limit,
    };
    let c_ref = c_reference().map(|(lib, f)| {
        let flat = |m: &[[f64; NX]]| m.iter().flatten().copied().collect::<Vec<f64>>();
        let (phi, g0, g1) = (flat(&bare.phi_t), flat(&bare.g0_t), flat(&bare.g1_t));
        let mut out = [0.0; NX];
        let v: Vec<f64> = (0..cfg.r)
            .map(|_| {
                let t0 = Instant::now();
                unsafe {
                    f(
                        phi.as_ptr(),
                        g0.as_ptr(),
                        g1.as_ptr(),
                        bare.x0.as_ptr(),
                        bare.u0.as_ptr(),
                        bare.ud.as_ptr(),
                        cfg.n_step as i64,
                        H,
                        out.as_mut_ptr(),
                    )
                };
                black_box(&out);
                t0.elapsed().as_nanos() as f64 / cfg.n_step as f64
            })
            .collect();
        // The same arithmetic gives the same state as the Rust loop, to rounding.
        let x = bare.run(cfg.n_step);
        let agree = x
            .iter()
            .zip(&out)
            .all(|(a, b)| (a - b).abs() <= 1e-12 * a.abs().max(1e-300) + 1e-300);
        drop(lib);
        (Stats::of(v), agree)
    });
    let mut rows = vec![
        Row {
            name: "bare update, held inputs (Phi x + G0 u), padded columns".into(),
            host: "limit",
            stats: bare_held,
            heap: None,
            note: "1.00x (the held limit)".into(),
        },
        Row {
            name: "bare update, ramp inputs (+ G1 u', u += u' h), padded columns".into(),
            host: "limit",
            stats: bare_loop,
            heap: None,
            note: "1.00x (the ramp limit)".into(),
        },
        Row {
            name: "bare update, ramp inputs, 7-row columns".into(),
            host: "limit",
            stats: bare_7,
            heap: None,
            note: format!("{:.2}x ramp limit", bare_7.median / limit),
        },
        Row {
            name: "bare update, one accumulator per row".into(),
            host: "limit",
            stats: bare_chain,
            heap: None,
            note: format!("{:.2}x ramp limit", bare_chain.median / limit),
        },
        Row {
            name: "bare update, row-wise dot products".into(),
            host: "limit",
            stats: bare_rows,
            heap: None,
            note: format!("{:.2}x ramp limit", bare_rows.median / limit),
        },
        Row {
            name: "bare update, a call per step".into(),
            host: "limit",
            stats: bare_call,
            heap: None,
            note: format!("{:.2}x ramp limit", bare_call.median / limit),
        },
    ];
    if let Some((stats, agree)) = c_ref {
        rows.push(Row {
            name: "the same update in C (cc -O3), one loop".into(),
            host: "limit",
            stats,
            heap: None,
            note: format!(
                "{:.2}x ramp limit{}",
                stats.median / limit,
                if agree {
                    ""
                } else {
                    " (state differs from the Rust loop!)"
                }
            ),
        });
    }
    model_rows(&cfg, lim, &mut rows);
    fmu_rows(&linked, &cfg, true, lim, &mut rows);
    fmu_rows(&so, &cfg, false, lim, &mut rows);

    println!(
        "| call | host | min | median | p90 | max | ratio / note | allocs/call | bytes/call |"
    );
    println!("|---|---|---:|---:|---:|---:|---|---:|---:|");
    for r in &rows {
        let (a, b) = match r.heap {
            Some((a, b)) => (format!("{a:.2}"), format!("{b:.0}")),
            None => ("-".into(), "-".into()),
        };
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {a} | {b} |",
            r.name,
            r.host,
            fmt_ns(r.stats.min),
            fmt_ns(r.stats.median),
            fmt_ns(r.stats.p90),
            fmt_ns(r.stats.max),
            r.note
        );
    }
    println!(
        "\nThe goal's ratio, measured in pairs (limit, then the same number of fmi2DoStep calls on"
    );
    println!("the shipped library, in every repeat): median ratio (min .. max) over the repeats.");
    for (what, f, ramps) in [
        (
            "fixed h, held inputs",
            Bare::run_held as fn(&Bare, usize) -> [f64; NX],
            false,
        ),
        (
            "fixed h, ramp inputs",
            Bare::run as fn(&Bare, usize) -> [f64; NX],
            true,
        ),
    ] {
        let mut i = so.ready_with(Solver::Exact, ramps);
        let (l, d, r) = paired(&cfg, &bare, f, &mut i);
        println!(
            "  {what}: limit {} / fmi2DoStep {} per step: {:.2}x ({:.2} .. {:.2})",
            fmt_ns(l.median),
            fmt_ns(d.median),
            r.median,
            r.min,
            r.max
        );
    }

    println!("\nallocs/call: this binary's counting allocator (linked host and model only; the so");
    println!("host's blocks are counted by `--valgrind`).\n");

    println!("Matrix exponentials (Rover::exponentials, the cache's misses):");
    for (what, n) in exponential_counts(if quick { 1000 } else { 10_000 }) {
        println!("  {what}: {n}");
    }

    println!("\nMemory of one instance (linked host, counting allocator, live bytes):");
    for (what, v) in memory(&linked) {
        println!("  {what}: {v}");
    }
    println!("\nFMU size:");
    println!(
        "  target/fmu/MarsRover.fmu: {}",
        file_size(&dir.with_extension("fmu"))
    );
    println!(
        "  binaries/linux64/MarsRover.so: {}",
        file_size(&dir.join("binaries/linux64/MarsRover.so"))
    );
}
