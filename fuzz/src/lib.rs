//! Fuzz targets of the FMU's C boundary (cargo fuzz, libFuzzer): FMU-state deserialization
//! ([`fmu_state`]), call sequences against the reference state machine ([`call_sequence`]),
//! and the string arguments ([`string_args`]).
//!
//! The crate links the FMU as a Rust library and calls the generic bodies of the exports
//! (`mars_rover::fmi2::ffi`, `mars_rover::fmi3::ffi`, `mars_rover::fmi::boundary`), which the
//! shared library's `extern "C"` functions forward to one for one; so one binary reaches both
//! models in both FMI versions. The first byte of every input picks the version, interface
//! and model ([`by_model`]): FMI 2.0 or FMI 3.0, co-simulation or model exchange, the rover or
//! the terrain. The component wrapper [`fmi2`] makes the FMI 2.0 calls of both interfaces
//! (those of model exchange in [`exchange`]), [`fmi3`] the FMI 3.0 ones; what the targets
//! do the same way in both versions goes through the traits of [`instance`].

pub mod call_sequence;
mod call_sequence3;
mod exchange;
mod fmi2;
mod fmi3;
pub mod fmu_state;
mod fmu_state3;
mod instance;
pub mod string_args;

use fmi_hosts::{fsm, host, host3};
use fsm::{Description, Kind};
use mars_rover::fmi2::Model;
use mars_rover::fmu::{rover::RoverFmu, terrain::TerrainFmu};
use std::sync::OnceLock;

/// A model as the fuzz targets see it: the FMI model plus its checked-in modelDescription.xml
/// files (FMI 2.0 and FMI 3.0), which the reference reads (as a master would) instead of the
/// FMU's own variable table.
pub trait Fmu: Model {
    /// The parsed FMI 2.0 description.
    fn description() -> &'static Description;
    /// The parsed FMI 3.0 description (its instantiation token as `guid`).
    fn description3() -> &'static Description;
    /// The FMI 3.0 description's text (for its log categories).
    fn xml3() -> &'static str;
}

impl Fmu for RoverFmu {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| {
            Description::parse(include_str!("../../modelDescription/modelDescription.xml"))
        })
    }
    fn description3() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| Description::parse3(Self::xml3()))
    }
    fn xml3() -> &'static str {
        include_str!("../../modelDescription/fmi3/modelDescription.xml")
    }
}

impl Fmu for TerrainFmu {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| {
            Description::parse(include_str!(
                "../../modelDescription/Terrain/modelDescription.xml"
            ))
        })
    }
    fn description3() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| Description::parse3(Self::xml3()))
    }
    fn xml3() -> &'static str {
        include_str!("../../modelDescription/fmi3/Terrain/modelDescription.xml")
    }
}

/// A fuzz target, generic over the model.
pub trait Harness {
    /// Runs one input (without its mode byte) on FMI 2.0 instances of interface `kind`.
    fn run<M: Fmu>(kind: Kind, data: &[u8]);
    /// Runs one input (without its mode byte) on FMI 3.0 instances of interface `kind` (in
    /// co-simulation the input chooses eventModeUsed and earlyReturnAllowed).
    fn run3<M: Fmu>(kind: Kind, data: &[u8]);
}

/// Runs a target on the FMI version, interface and model that the input's first byte selects:
/// bit 0 the model (clear for the rover, set for the terrain), bit 1 the interface (clear for
/// co-simulation, set for model exchange), bit 2 the version (clear for FMI 2.0, set for FMI
/// 3.0); the higher bits are ignored.
pub fn by_model<H: Harness>(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let kind = match mode & 2 {
        0 => Kind::CoSimulation,
        _ => Kind::ModelExchange,
    };
    match (mode & 4 != 0, mode & 1) {
        (false, 0) => H::run::<RoverFmu>(kind, rest),
        (false, _) => H::run::<TerrainFmu>(kind, rest),
        (true, 0) => H::run3::<RoverFmu>(kind, rest),
        (true, _) => H::run3::<TerrainFmu>(kind, rest),
    }
}

/// A value computed once per model (and type of value) for the whole process: what the
/// targets derive from a description, so that no input pays for it again.
pub fn per_model<M: 'static, T: Send + Sync + 'static>(make: impl FnOnce() -> T) -> &'static T {
    use std::any::{Any, TypeId};
    use std::sync::Mutex;
    type Entry = (TypeId, TypeId, &'static (dyn Any + Send + Sync));
    static CACHE: OnceLock<Mutex<Vec<Entry>>> = OnceLock::new();
    let key = (TypeId::of::<M>(), TypeId::of::<T>());
    let mut c = CACHE.get_or_init(Default::default).lock().unwrap();
    if let Some(e) = c.iter().find(|e| (e.0, e.1) == key) {
        return e.2.downcast_ref().unwrap();
    }
    let v: &'static T = Box::leak(Box::new(make()));
    c.push((key.0, key.1, v));
    v
}

/// Reads the fuzz input as a stream of choices; past its end every read gives zeros.
pub struct Bytes<'a>(pub &'a [u8]);

impl<'a> Bytes<'a> {
    /// Whether anything is left.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// One byte.
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }
    /// A little-endian u16.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    /// A little-endian u32.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    /// Any f64, bit for bit.
    pub fn f64(&mut self) -> f64 {
        let mut b = [0; 8];
        for x in &mut b {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }
    /// A number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.u16() as f64 / 65536.0
    }
    /// One of `n` choices.
    pub fn below(&mut self, n: usize) -> usize {
        self.u8() as usize % n
    }
    /// Up to `n` bytes.
    pub fn take(&mut self, n: usize) -> &'a [u8] {
        let (a, b) = self.0.split_at(n.min(self.0.len()));
        self.0 = b;
        a
    }
    /// Everything left.
    pub fn rest(&mut self) -> &'a [u8] {
        std::mem::take(&mut self.0)
    }
}

/// Bits of a list of floats, so that runs compare bit for bit (NaN included).
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}
