//! The terrain: the ground displacement under each of the rover's four wheels for a vehicle
//! moving at a constant speed, with the rear wheels seeing the profile one wheelbase later.
//! A second model behind the same FMI layer (Terrain.fmu); its outputs feed MarsRover's
//! inputs: the displacements z_* its z_*, the exact ground rates zdot_* its zdot_* (or, as
//! output derivatives of z_*, the rover's input derivatives).
//!
//! Here the road and the glue implementing [`Model`]; the variable table is `table.rs`.

use crate::fmi::model::{EventUpdate, Mode, Model};
use crate::fmi::serial::{Reader, Writer};
use crate::model::Rule;
use crate::num::Num;
use crate::variables::Causality::Parameter;
use crate::variables::{ModelInfo, Variable};
use std::f64::consts::PI;
use std::sync::OnceLock;

mod table;
use table::{INFO, OUT0, RATE0, VARS};

/// The road profiles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// Level ground.
    Flat = 1,
    /// A step of `height` at `feature_start`.
    Step = 2,
    /// A half-sine bump of `height` and `length` starting at `feature_start`.
    Bump = 3,
    /// A sinusoid of amplitude `height` and wavelength `length` from `feature_start` on.
    Washboard = 4,
    /// A random road of ISO 8608 class `road_class` from `seed`.
    Random = 5,
}

/// Which track (left or right wheel path) carries the profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tracks {
    /// Both tracks see the same profile.
    Both = 1,
    /// Only the left track.
    Left = 2,
    /// Only the right track.
    Right = 3,
    /// Random road: the left and right tracks are independent realisations.
    Independent = 4,
}

/// The terrain's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainParams {
    /// Vehicle speed, m/s.
    pub speed: f64,
    /// Distance from the front to the rear axle, m.
    pub wheelbase: f64,
    /// Position of the front axle at the start time, m.
    pub x_start: f64,
    /// Profile kind.
    pub profile: Profile,
    /// Step height, bump height, washboard amplitude, m.
    pub height: f64,
    /// Bump length, washboard wavelength, m.
    pub length: f64,
    /// Where the step, bump or washboard begins, m.
    pub feature_start: f64,
    /// ISO 8608 class, 1 = A .. 8 = H.
    pub road_class: i32,
    /// Seed of the random road.
    pub seed: i32,
    /// Which tracks carry the profile.
    pub tracks: Tracks,
    /// Length after `x_start` over which the random road fades in from zero, m (0: none).
    pub fade_in_length: f64,
}

impl Default for TerrainParams {
    fn default() -> Self {
        let a = 22.25 * crate::model::units::IN;
        let b = 34.75 * crate::model::units::IN;
        TerrainParams {
            speed: 1.0,
            wheelbase: a + b,
            x_start: 0.0,
            profile: Profile::Bump,
            height: 0.02,
            length: 0.3,
            feature_start: 0.5,
            road_class: 3,
            seed: 1,
            tracks: Tracks::Both,
            fade_in_length: 3.0,
        }
    }
}

/// Spatial frequencies of the random road (ISO 8608's band 0.011 .. 2.83 cycles/m).
const N_WAVES: usize = 256;
const N_MIN: f64 = 0.011;
const N_MAX: f64 = 2.83;

/// A random road: a sum of cosines whose amplitudes follow the ISO 8608 displacement PSD
/// Gd(n) = Gd(n0) (n/n0)^-2, n0 = 0.1 cycles/m, with phases from the seed.
#[derive(Clone, Debug, PartialEq)]
struct RandomRoad {
    // (angular spatial frequency 2 pi n, amplitude, phase)
    waves: Vec<(f64, f64, f64)>,
}

impl RandomRoad {
    fn new(class: i32, seed: u64) -> Self {
        // Geometric mean Gd(n0) of class A is 16e-6 m^3; each class up multiplies by 4.
        let gd0 = 16e-6 * 4f64.powi(class - 1);
        let mut rng = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let ratio = (N_MAX / N_MIN).powf(1.0 / (N_WAVES - 1) as f64);
        let waves = (0..N_WAVES)
            .map(|i| {
                // Logarithmically spaced bands; amplitude from the PSD over the band width.
                let n = N_MIN * ratio.powi(i as i32);
                let dn = n * (ratio.sqrt() - 1.0 / ratio.sqrt());
                let gd = gd0 * (n / 0.1).powi(-2);
                rng ^= rng >> 12;
                rng ^= rng << 25;
                rng ^= rng >> 27;
                let u =
                    (rng.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
                (2.0 * PI * n, (2.0 * gd * dn).sqrt(), 2.0 * PI * u)
            })
            .collect();
        RandomRoad { waves }
    }

    /// The road at x and its first and second derivatives along x.
    fn at(&self, x: f64) -> [f64; 3] {
        let (mut z, mut dz, mut d2z) = (0.0, 0.0, 0.0);
        for &(k, a, p) in &self.waves {
            let (s, c) = (k * x + p).sin_cos();
            z += a * c;
            dz -= a * k * s;
            d2z -= a * k * k * c;
        }
        [z, dz, d2z]
    }
}

/// The fade-in window at distance s after the start over length l, its slope and its
/// curvature: 0 before, the smoothstep 3u^2 - 2u^3 (u = s/l) through the fade, 1 after. C1, so
/// the road starts level and its slope stays continuous; l = 0 is no fade.
fn fade_in(s: f64, l: f64) -> [f64; 3] {
    if l <= 0.0 || s >= l {
        [1.0, 0.0, 0.0]
    } else if s <= 0.0 {
        [0.0; 3]
    } else {
        let u = s / l;
        [
            u * u * (3.0 - 2.0 * u),
            6.0 * u * (1.0 - u) / l,
            6.0 * (1.0 - 2.0 * u) / (l * l),
        ]
    }
}

/// The terrain behind the FMI layer.
#[derive(Clone, Debug)]
pub struct TerrainFmu {
    p: TerrainParams,
    start_time: f64,
    time: f64,
    roads: Option<[RandomRoad; 2]>,
    // (class, seed) the roads were built for.
    roads_key: Option<(i32, i32)>,
    // Model exchange: the time of the last event; at a breakpoint (a step, a bump's or a
    // washboard's ends) reached later the outputs are the limits from the left until its event.
    epoch: f64,
    mode: Mode,
}

/// A validity rule: the parameter's name, how to read it, its rule.
pub type TerrainRule = (&'static str, fn(&TerrainParams) -> f64, Rule);

/// The terrain's validity rules, checked in this order; the documentation lists the same table.
pub static RULES: [TerrainRule; 7] = [
    ("speed", |p| p.speed, Rule::NonNegative),
    ("wheelbase", |p| p.wheelbase, Rule::Positive),
    ("x_start", |p| p.x_start, Rule::Finite),
    ("height", |p| p.height, Rule::Finite),
    ("length", |p| p.length, Rule::Positive),
    ("feature_start", |p| p.feature_start, Rule::Finite),
    ("fade_in_length", |p| p.fade_in_length, Rule::NonNegative),
];

impl TerrainFmu {
    fn validate(&self) -> Result<(), String> {
        for (name, get, rule) in &RULES {
            let v = get(&self.p);
            if !rule.admits(v) {
                let rule = if v.is_finite() { *rule } else { Rule::Finite };
                return Err(format!("parameter {name} = {} {rule}", Num(v)));
            }
        }
        Ok(())
    }

    /// The profile of a track at x: height and its first and second derivatives along x; at a
    /// breakpoint (a step, a kink) the values from the right (those that hold after it), or
    /// with `left` from the left.
    fn profile(&self, track: usize, x: f64, left: bool) -> [f64; 3] {
        let p = &self.p;
        let carries = match p.tracks {
            Tracks::Both | Tracks::Independent => true,
            Tracks::Left => track == 0,
            Tracks::Right => track == 1,
        };
        if !carries {
            return [0.0; 3];
        }
        let s = x - p.feature_start;
        // Past the feature's start: from the right at s = 0, from the left only beyond it.
        let started = if left { s > 0.0 } else { s >= 0.0 };
        let sine = |k: f64| {
            let (sn, cs) = (k * s).sin_cos();
            [p.height * sn, p.height * k * cs, -p.height * k * k * sn]
        };
        match p.profile {
            Profile::Flat => [0.0; 3],
            Profile::Step => [if started { p.height } else { 0.0 }, 0.0, 0.0],
            Profile::Bump => {
                let before_end = if left { s <= p.length } else { s < p.length };
                if started && before_end {
                    sine(PI / p.length)
                } else {
                    [0.0; 3]
                }
            }
            Profile::Washboard => {
                if started {
                    sine(2.0 * PI / p.length)
                } else {
                    [0.0; 3]
                }
            }
            Profile::Random => match &self.roads {
                Some(r) => {
                    let i = if p.tracks == Tracks::Independent {
                        track
                    } else {
                        0
                    };
                    // The road times the fade-in window, and the product's derivatives.
                    let [z, dz, d2z] = r[i].at(x);
                    let [w, dw, d2w] = fade_in(x - p.x_start, p.fade_in_length);
                    [w * z, dw * z + w * dz, d2w * z + 2.0 * dw * dz + w * d2z]
                }
                None => [0.0; 3],
            },
        }
    }

    /// Ground displacement, its time rate and its second time derivative under wheel i (rl,
    /// rr, fl, fr) at time t (the vehicle at constant speed: d/dt = speed d/dx); at a breakpoint
    /// the values after it, except in model exchange before its event.
    fn wheel(&self, i: usize, t: f64) -> [f64; 3] {
        let p = &self.p;
        let x_front = p.x_start + p.speed * (t - self.start_time);
        let x = if i < 2 {
            x_front - p.wheelbase
        } else {
            x_front
        };
        let left = self.mode != Mode::CoSimulation && t > self.epoch;
        let [z, dz, d2z] = self.profile(i % 2, x, left);
        [z, dz * p.speed, d2z * p.speed * p.speed]
    }

    /// Ground displacement and its time rate under [rl, rr, fl, fr] at time t.
    #[cfg(test)]
    fn wheels(&self, t: f64) -> [(f64, f64); 4] {
        std::array::from_fn(|i| {
            let [z, zdot, _] = self.wheel(i, t);
            (z, zdot)
        })
    }

    /// The times at which a wheel reaches a breakpoint of the profile (where a value or a slope
    /// jumps), ascending: model exchange's time events.
    fn breakpoints(&self) -> Vec<f64> {
        let p = &self.p;
        let at: &[f64] = match p.profile {
            Profile::Step | Profile::Washboard => &[0.0],
            Profile::Bump => &[0.0, p.length],
            Profile::Flat | Profile::Random => &[],
        };
        let mut times: Vec<f64> = Vec::new();
        if p.speed > 0.0 {
            for s in at {
                for behind in [0.0, p.wheelbase] {
                    let t = self.start_time + (p.feature_start + s + behind - p.x_start) / p.speed;
                    if t.is_finite() {
                        times.push(t);
                    }
                }
            }
        }
        times.sort_by(f64::total_cmp);
        times
    }

    fn z(&self, i: usize) -> f64 {
        self.wheel(i, self.time)[0]
    }

    fn zdot(&self, i: usize) -> f64 {
        self.wheel(i, self.time)[1]
    }

    fn prepare(&mut self) {
        if self.p.profile == Profile::Random {
            let s = self.p.seed as u64;
            self.roads = Some([
                RandomRoad::new(self.p.road_class, s),
                RandomRoad::new(self.p.road_class, s ^ 0x5bd1_e995),
            ]);
            self.roads_key = Some((self.p.road_class, self.p.seed));
        } else {
            self.roads = None;
            self.roads_key = None;
        }
    }
}

impl Model for TerrainFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn parameter_rules() -> Vec<(&'static str, String)> {
        RULES
            .iter()
            .map(|(name, _, rule)| (*name, format!("{name} {rule}")))
            .collect()
    }

    fn variables() -> &'static [Variable<Self>] {
        &VARS
    }

    fn guid() -> &'static str {
        static GUID: OnceLock<[u8; 38]> = OnceLock::new();
        crate::description::cached_guid::<Self>(&GUID, option_env!("TERRAIN_GUID"))
    }

    fn instantiation_token() -> &'static str {
        static TOKEN: OnceLock<[u8; 38]> = OnceLock::new();
        crate::description::fmi3::cached_token::<Self>(&TOKEN, option_env!("TERRAIN_TOKEN"))
    }

    fn dependencies() -> &'static crate::fmi::dependencies::Dependencies {
        crate::embedded_dependencies!("TERRAIN_DEPENDENCIES")
    }

    fn dependency_probes() -> Vec<Vec<(&'static str, f64)>> {
        // Each profile, with both axles on the feature, so that nothing hides behind a zero.
        (1..=5)
            .map(|p| {
                vec![
                    ("profile", p as f64),
                    ("feature_start", -0.15),
                    ("wheelbase", 0.1),
                    ("length", 0.5),
                ]
            })
            .collect()
    }

    fn new() -> Self {
        TerrainFmu {
            p: TerrainParams::default(),
            start_time: 0.0,
            time: 0.0,
            roads: None,
            roads_key: None,
            epoch: f64::NEG_INFINITY,
            mode: Mode::CoSimulation,
        }
    }

    fn update(&mut self) -> Result<(), String> {
        self.validate()?;
        // The random roads are rebuilt only when what they depend on changed.
        let key = (self.p.profile == Profile::Random).then_some((self.p.road_class, self.p.seed));
        if key != self.roads_key {
            self.prepare();
        }
        Ok(())
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), String> {
        self.validate()?;
        self.start_time = start_time;
        self.time = start_time;
        self.epoch = start_time;
        self.prepare();
        Ok(())
    }

    fn do_step(&mut self, current_time: f64, h: f64) -> Result<(), String> {
        // The layer's fast path leaves the step size to the model (Instance::do_step).
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(format!(
                "communicationStepSize = {h} must be finite and > 0"
            ));
        }
        self.time = current_time + h;
        Ok(())
    }

    fn input_derivative_exists(&self, _var: usize) -> Result<(), String> {
        Err("the terrain has no inputs".into())
    }

    fn set_input_derivative(&mut self, _var: usize, _value: f64) -> Result<(), String> {
        Err("the terrain has no inputs".into())
    }

    fn output_derivative_exists(&self, var: usize) -> Result<(), String> {
        if (OUT0..OUT0 + 5).contains(&var) || (RATE0..RATE0 + 4).contains(&var) {
            Ok(())
        } else {
            Err(format!("'{}' has no derivative", VARS[var].name))
        }
    }

    fn output_derivative(&mut self, var: usize) -> Result<f64, String> {
        match (var.checked_sub(OUT0), var.checked_sub(RATE0)) {
            (Some(i @ 0..=3), _) => Ok(self.zdot(i)),
            (Some(4), _) => Ok(self.p.speed),
            // The rates' derivatives: the ground's second derivative, exact (one-sided at a
            // kink or step of the profile).
            (_, Some(i @ 0..=3)) => Ok(self.wheel(i, self.time)[2]),
            _ => Err(format!("'{}' has no derivative", VARS[var].name)),
        }
    }

    /// The road is a function of time alone: its time partials are the outputs' derivatives.
    fn time_partial(&mut self, unknown: usize) -> Result<f64, String> {
        self.output_derivative(unknown)
    }

    fn partial_derivative(&mut self, _unknown: usize, _known: usize) -> Result<f64, String> {
        Err("the terrain has no inputs".into())
    }

    fn states() -> &'static [(&'static str, &'static str)] {
        &[]
    }

    fn event_indicator_count() -> usize {
        0
    }

    fn event_indicator_variables() -> &'static [&'static str] {
        &[]
    }

    fn set_mode(&mut self, mode: Mode) {
        self.mode = mode;
    }

    fn set_time(&mut self, t: f64) {
        self.time = t;
    }

    fn continuous_states(&self, _out: &mut [f64]) {}

    fn set_continuous_states(&mut self, _x: &[f64]) {}

    fn derivatives(&mut self, _out: &mut [f64]) -> Result<(), String> {
        Ok(())
    }

    fn event_indicators(&mut self, _out: &mut [f64]) -> Result<(), String> {
        Ok(())
    }

    fn nominals(&self, _out: &mut [f64]) {}

    fn event_update(&mut self) -> Result<EventUpdate, String> {
        // From here on the values after any breakpoint at this time hold.
        self.epoch = self.time;
        let next_time = self.breakpoints().into_iter().find(|&t| t > self.time);
        Ok(EventUpdate {
            states_changed: false,
            next_time,
        })
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut w = Writer(out);
        // The parameters in table order: the Reals, the times, then the Integers and switches.
        for v in params() {
            if let Some((get, _)) = v.access.real() {
                w.f64(get(self));
            }
        }
        w.f64(self.start_time);
        w.f64(self.time);
        w.f64(self.epoch);
        for v in params() {
            if let Some((get, _)) = v.access.integer() {
                w.i32(get(self));
            }
        }
    }

    fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader::new(bytes);
        let mut m = TerrainFmu::new();
        for v in params() {
            if let Some((_, Some(set))) = v.access.real() {
                set(&mut m, r.f64()?);
            }
        }
        let (start_time, time, epoch) = (r.f64()?, r.f64()?, r.f64()?);
        m.start_time = start_time;
        m.time = time;
        // The last event: none yet (-inf) or a finite time not after the present one.
        if !(epoch == f64::NEG_INFINITY || (epoch.is_finite() && epoch <= time)) {
            return Err(format!("invalid event time {} in the state", Num(epoch)));
        }
        m.epoch = epoch;
        for v in params() {
            if let Some((_, Some(set))) = v.access.integer() {
                let x = r.i32()?;
                if v.access.enumeration().is_some_and(|e| !e.contains(x)) {
                    return Err(format!("invalid {} = {x} in the state", v.name));
                }
                set(&mut m, x);
            }
        }
        r.finish()?;
        // An initialised terrain (its last event set, at the start time or later) holds valid
        // parameters; one not yet initialised holds what was set, valid or not, as the live
        // instance does (fmi2ExitInitializationMode checks them).
        if epoch != f64::NEG_INFINITY {
            m.validate()?;
        }
        if !(start_time.is_finite() && time.is_finite()) {
            return Err("non-finite time in the state".into());
        }
        m.prepare();
        Ok(m)
    }
}

/// The parameters, in table order (as the state stores them).
fn params() -> impl Iterator<Item = &'static Variable<TerrainFmu>> {
    VARS.iter().filter(|v| v.causality == Parameter)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rear_wheels_see_the_front_profile_one_wheelbase_later() {
        let mut t = TerrainFmu::new();
        t.exit_initialization(0.0).unwrap();
        let delay = t.p.wheelbase / t.p.speed;
        for k in 0..100 {
            // Instants off the bump's ends, where the slope jumps.
            let time = 0.5037 + 0.01 * k as f64;
            let front = t.wheels(time);
            let rear = t.wheels(time + delay);
            assert!(
                (front[2].0 - rear[0].0).abs() < 1e-12 && (front[3].1 - rear[1].1).abs() < 1e-9
            );
        }
    }

    #[test]
    fn random_road_has_the_iso_8608_variance_and_is_reproducible() {
        // Variance of the displacement: the PSD integrated over the bands the waves stand for
        // (from N_MIN / sqrt(r) to N_MAX sqrt(r), r the ratio of neighbouring frequencies),
        // Gd(n0) n0^2 (1/n_lo - 1/n_hi).
        let r = (N_MAX / N_MIN).powf(1.0 / (N_WAVES - 1) as f64).sqrt();
        for class in [1, 3, 5] {
            let road = RandomRoad::new(class, 7);
            let gd0 = 16e-6 * 4f64.powi(class - 1);
            let expected = gd0 * 0.01 * (r / N_MIN - 1.0 / (r * N_MAX));
            let var: f64 = road.waves.iter().map(|w| w.1 * w.1 / 2.0).sum();
            assert!(
                (var / expected - 1.0).abs() < 1e-3,
                "class {class}: {var} vs {expected}"
            );
            assert_eq!(road, RandomRoad::new(class, 7));
            assert_ne!(road, RandomRoad::new(class, 8));
        }
    }

    #[test]
    fn derivatives_are_the_time_rates_of_the_displacements() {
        for profile in [Profile::Bump, Profile::Washboard, Profile::Random] {
            let mut t = TerrainFmu::new();
            t.p.profile = profile;
            t.p.tracks = Tracks::Independent;
            t.exit_initialization(0.0).unwrap();
            for k in 0..50 {
                let time = 0.55 + 0.013 * k as f64;
                let (a, b) = (t.wheels(time - 1e-6), t.wheels(time + 1e-6));
                let w = t.wheels(time);
                for i in 0..4 {
                    let fd = (b[i].0 - a[i].0) / 2e-6;
                    assert!(
                        (fd - w[i].1).abs() < 1e-4 * (1.0 + w[i].1.abs()),
                        "profile {profile:?} wheel {i}: {fd} vs {}",
                        w[i].1
                    );
                }
            }
        }
    }

    #[test]
    fn second_derivatives_are_the_time_rates_of_the_ground_rates() {
        // Through the random road's fade (x_start 0, fade 3 m: the front wheels in it until
        // t = 3 s) and on every smooth profile, off the kinks of the bump.
        for profile in [Profile::Bump, Profile::Washboard, Profile::Random] {
            let mut t = TerrainFmu::new();
            t.p.profile = profile;
            t.p.tracks = Tracks::Independent;
            t.p.road_class = 6;
            t.exit_initialization(0.0).unwrap();
            let mut checked = 0;
            for k in 0..300 {
                let time = 0.0131 + 0.0113 * k as f64;
                let d = 1e-5;
                for i in 0..4 {
                    let (a, b) = (t.wheel(i, time - d), t.wheel(i, time + d));
                    let w = t.wheel(i, time);
                    let fd = (b[1] - a[1]) / (2.0 * d);
                    // Off the bump's ends, where the one-sided second derivative jumps.
                    if (a[2] == 0.0) != (b[2] == 0.0) {
                        continue;
                    }
                    assert!(
                        (fd - w[2]).abs() < 1e-5 * (1.0 + w[2].abs()),
                        "profile {profile:?} wheel {i} t {time}: {fd} vs {}",
                        w[2]
                    );
                    checked += (w[2] != 0.0) as usize;
                }
            }
            assert!(checked > 100, "{profile:?}: {checked}");
        }
    }

    /// A random-road terrain of the given class and seed, initialised at start time t0.
    fn random(class: i32, seed: i32, fade: f64, x_start: f64, t0: f64) -> TerrainFmu {
        let mut t = TerrainFmu::new();
        t.p.profile = Profile::Random;
        t.p.tracks = Tracks::Independent;
        t.p.road_class = class;
        t.p.seed = seed;
        t.p.fade_in_length = fade;
        t.p.x_start = x_start;
        t.exit_initialization(t0).unwrap();
        t
    }

    #[test]
    fn the_random_road_starts_at_zero_under_every_wheel() {
        // The case first: class D, seed 7 starts 4.7 cm up without the fade.
        let unfaded = random(4, 7, 0.0, 0.0, 0.0).wheels(0.0);
        assert!(unfaded[2].0.abs() > 0.01, "{unfaded:?}");
        let mut seeds = 0x2545_f491u64;
        for class in 1..=8 {
            for _ in 0..8 {
                seeds = seeds
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let seed = (seeds >> 33) as i32;
                let x_start = (seeds % 1000) as f64 * 0.37 - 150.0;
                let t0 = (seeds % 7) as f64 * 0.25;
                let t = random(class, seed, 3.0, x_start, t0);
                for (i, (z, zdot)) in t.wheels(t0).into_iter().enumerate() {
                    assert!(
                        z == 0.0 && zdot == 0.0,
                        "class {class} seed {seed} wheel {i}: z = {z}, zdot = {zdot}"
                    );
                }
            }
        }
    }

    #[test]
    fn through_the_fade_the_slopes_are_the_rates_of_the_displacements() {
        for (class, seed) in [(3, 1), (4, 7), (8, 12345)] {
            let t = random(class, seed, 3.0, 0.0, 0.0);
            let speed = t.p.speed;
            // Across the front wheels' fade (0 .. 3 m at 1 m/s) and past its end.
            let mut worst: f64 = 0.0;
            for k in 0..400 {
                let time = 0.0123 + 0.0097 * k as f64;
                let d = 1e-6;
                let (a, b, w) = (t.wheels(time - d), t.wheels(time + d), t.wheels(time));
                let scale = 1e-3 * 4f64.powi(class - 1).sqrt() * speed;
                for i in 2..4 {
                    let fd = (b[i].0 - a[i].0) / (2.0 * d);
                    let err = (fd - w[i].1).abs() / scale;
                    worst = worst.max(err);
                    assert!(
                        err < 1e-5,
                        "class {class} t {time} wheel {i}: {fd} vs {}",
                        w[i].1
                    );
                }
            }
            println!("class {class} seed {seed}: worst |fd - zdot| / scale = {worst:.2e}");
            assert!(worst > 0.0);
        }
    }

    #[test]
    fn beyond_the_fade_the_road_and_its_statistics_are_unchanged() {
        let (faded, plain) = (random(5, 7, 3.0, 2.0, 0.0), random(5, 7, 0.0, 2.0, 0.0));
        // Front wheels leave the fade at t = 3 s (1 m/s), the rear one wheelbase later.
        let t_rear = 3.0 + faded.p.wheelbase / faded.p.speed;
        for k in 0..2000 {
            let time = t_rear + 0.5 * k as f64;
            assert_eq!(faded.wheels(time), plain.wheels(time), "t = {time}");
        }
        // Before its end the fade changes the road.
        assert_ne!(faded.wheels(1.5), plain.wheels(1.5));
        // The variance along 20 km past the fade: that of the waves, sum a^2 / 2 (a long
        // average of a sum of cosines of distinct frequencies), within a few percent.
        let road = faded.roads.as_ref().unwrap();
        let want: f64 = road[0].waves.iter().map(|w| w.1 * w.1 / 2.0).sum();
        let n = 100_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for k in 0..n {
            let z = faded.profile(0, 5.0 + 0.2 * k as f64, false)[0];
            s1 += z;
            s2 += z * z;
        }
        let var = s2 / n as f64 - (s1 / n as f64).powi(2);
        println!("variance beyond the fade {var:.6e}, of the waves {want:.6e}");
        assert!((var / want - 1.0).abs() < 0.05, "variance {var} vs {want}");
    }
}
