//! What the random tests of both FMI versions share: a deterministic generator, the values
//! they set, the damaged copies of serialized states, the state format's checksum.

use crate::fsm::{Ty, Var};

/// xorshift64*: a small deterministic generator, so a failing sequence can be replayed.
pub struct Rng(pub u64);
impl Rng {
    /// The next number, uniform over u64.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// A number in 0..n (`n` > 0).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    /// A number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A value the model accepts for v (within a few percent of its start value, so that every
/// parameter rule still holds and every step stays stable), or one the setter refuses.
pub fn value_for(v: &Var, bad: bool, rng: &mut Rng) -> Option<f64> {
    let start = match v.start.as_deref() {
        Some("true") => 1.0,
        Some(s) => s.parse().unwrap_or(0.0),
        None => 0.0,
    };
    let x = rng.unit();
    match (&v.ty, bad) {
        (Ty::Real, false) if start == 0.0 => Some(0.01 * (x - 0.5)),
        (Ty::Real, false) => Some(start * (1.0 + 0.05 * (x - 0.5))),
        (Ty::Real, true) => {
            Some([f64::NAN, f64::INFINITY, f64::NEG_INFINITY][rng.below(3) as usize])
        }
        (Ty::Enumeration(items), true) => {
            let (lo, hi) = (items.iter().min().unwrap(), items.iter().max().unwrap());
            Some(if x < 0.5 { lo - 1 } else { hi + 1 } as f64)
        }
        // The rover's thesis coupling (1) is refused with unilateral contact (2), and the
        // sequences set each switch on its own: coupling keeps its start value (full), so that
        // every contact law it meets holds.
        (Ty::Enumeration(_), false) if v.name == "coupling" => Some(start),
        (Ty::Enumeration(items), false) => {
            Some(items[rng.below(items.len() as u64) as usize] as f64)
        }
        (Ty::Integer, true) => None,
        (Ty::Integer, false) => Some(rng.below(1000) as f64),
        (Ty::Boolean, false) => Some(rng.below(2) as f64),
        _ => None,
    }
}

/// A damaged copy of a serialized state: truncated, bits flipped, a run overwritten, bytes
/// appended, or random bytes.
pub fn mutate(good: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = good.to_vec();
    match rng.below(5) {
        0 => b.truncate(rng.below(good.len() as u64) as usize),
        1 => {
            for _ in 0..1 + rng.below(8) {
                let i = rng.below(b.len() as u64) as usize;
                b[i] ^= 1 << rng.below(8);
            }
        }
        2 => {
            let i = rng.below(b.len() as u64) as usize;
            let len = 1 + rng.below((b.len() - i) as u64) as usize;
            for x in &mut b[i..i + len] {
                *x = rng.next_u64() as u8;
            }
        }
        3 => {
            for _ in 0..1 + rng.below(16) {
                b.push(rng.next_u64() as u8);
            }
        }
        _ => {
            let len = rng.below(2 * good.len() as u64) as usize;
            b = (0..len).map(|_| rng.next_u64() as u8).collect();
        }
    }
    b
}

/// FNV-1a 64, as the state format's checksum (written again here from its definition).
pub fn fnv1a64(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Deserializes 100,000 damaged copies of the serialized state `good` (from the generator seeded
/// with `seed`; `before_each` runs before each case): every damaged one must be refused with
/// status `error` and hand out no state, the intact one accepted with `ok` (its state then
/// freed by `free`). Returns (refused, intact).
pub fn deserialize_mutations(
    good: &[u8],
    seed: u64,
    (ok, error): (i32, i32),
    mut before_each: impl FnMut(usize),
    mut deserialize: impl FnMut(&[u8]) -> (i32, *mut std::ffi::c_void),
    mut free: impl FnMut(*mut std::ffi::c_void),
) -> (usize, usize) {
    let mut rng = Rng(seed);
    let (mut refused, mut intact) = (0, 0);
    for n in 0..100_000 {
        before_each(n);
        let b = mutate(good, &mut rng);
        let (st, s) = deserialize(&b);
        if b == good {
            assert_eq!(st, ok, "case {n}: the intact buffer was refused");
            intact += 1;
            free(s);
        } else {
            assert_eq!(
                st,
                error,
                "case {n}: a damaged buffer ({} bytes) was accepted",
                b.len()
            );
            assert!(
                s.is_null(),
                "case {n}: a state was handed out for a refused buffer"
            );
            refused += 1;
        }
    }
    (refused, intact)
}

/// A test-only library with panic injection: `$var`, or `target/<dir>/release/libmars_rover.so`
/// of the workspace (tests/run_all.sh builds it with `features`).
pub fn panic_library(var: &str, dir: &str, features: &str) -> std::path::PathBuf {
    let lib = std::env::var(var)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| {
            crate::repository()
                .join("target")
                .join(dir)
                .join("release/libmars_rover.so")
        });
    assert!(
        lib.exists(),
        "{} is missing: build it with CARGO_TARGET_DIR=target/{dir} cargo build --release --lib --features {features}",
        lib.display()
    );
    lib
}
