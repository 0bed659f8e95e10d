//! The ModelStructure, measured, not declared: the model is probed through its own table
//! (start values, inputs, getters) in each of its structural variants, so its dependencies
//! cannot drift from the code. Both versions' descriptions and the dependency table
//! ([`super::dependencies`]) are written from these measurements.

use crate::fmi::dependencies::DependencyKind;
use crate::fmi::model::{Mode, Model};
use crate::variables::{Access, BaseType, Causality, Initial, Variability, Variable};

/// A ModelStructure unknown (its table index) with the knowns it depends on (table indices).
pub(crate) type Unknown = (usize, Vec<(usize, DependencyKind)>);

/// A value read as f64 (enumerations and Booleans as numbers).
fn read<M: Model>(m: &M, v: &Variable<M>) -> f64 {
    match v.access {
        Access::Real(g, _) => g(m),
        Access::Boolean(g, _) => g(m) as i32 as f64,
        Access::Enumeration(_, g, _) | Access::Integer(g, _) => g(m) as f64,
    }
}

fn write<M: Model>(m: &mut M, v: &Variable<M>, x: f64) {
    match v.access {
        Access::Real(_, Some(s)) => s(m, x),
        Access::Enumeration(_, _, Some(s)) | Access::Integer(_, Some(s)) => s(m, x as i32),
        Access::Boolean(_, Some(s)) => s(m, x != 0.0),
        _ => panic!("{} is not settable", v.name),
    }
}

fn by_name<M: Model>(name: &str) -> &'static Variable<M> {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// A perturbed value of a known: enumerations switch to another item; numbers move by a
/// relative and an absolute part (so a zero moves too, and lengths stay positive).
fn perturbed<M: Model>(v: &Variable<M>, x: f64, scale: f64) -> f64 {
    match v.access {
        Access::Enumeration(e, _, _) => e
            .items
            .iter()
            .map(|i| i.value as f64)
            .find(|&i| i != x)
            .unwrap_or(x),
        _ => x * (1.0 + 0.5 * scale) + 0.01 * scale,
    }
}

fn updated<M: Model>(mut m: M) -> M {
    m.update()
        .unwrap_or_else(|e| panic!("dependency probe refused: {e}"));
    m
}

fn probe_base<M: Model>(
    probe: &[(&'static str, f64)],
    tweak: impl Fn(&Variable<M>) -> Option<f64>,
) -> M {
    let mut m = M::new();
    for v in M::variables() {
        // Distinct non-zero inputs and initial values, so that no dependency hides behind a
        // zero (a damper behind a zero rate, say).
        let settable = matches!(v.causality, Causality::Input | Causality::Parameter);
        if settable && v.base_type() == BaseType::Real && read(&m, v) == 0.0 {
            write(&mut m, v, 1e-3 * (1.0 + 0.1 * v.vr as f64));
        }
    }
    for (name, x) in probe {
        write(&mut m, by_name::<M>(name), *x);
    }
    for v in M::variables() {
        if let Some(x) = tweak(v) {
            write(&mut m, v, x);
        }
    }
    m
}

struct Sensitivity {
    depends: bool,
    linear: bool,
    slope: f64,
}

/// How unknown `u` of `base` responds to known `k` (perturbed by `deltas`), after `prepare`.
fn sensitivity<M: Model>(
    base: &M,
    u: &Variable<M>,
    k: &Variable<M>,
    deltas: &[f64],
    prepare: &dyn Fn(M) -> M,
) -> Sensitivity {
    let x0 = read(base, k);
    let f0 = read(base, u);
    let mut values = vec![f0];
    let mut slopes = vec![];
    // An enumeration is tried at every other item; numbers at the given offsets.
    let trials: Vec<f64> = match k.access {
        Access::Enumeration(e, _, _) => e
            .items
            .iter()
            .map(|i| i.value as f64)
            .filter(|&v| v != x0)
            .collect(),
        _ => deltas.iter().map(|d| x0 + d).collect(),
    };
    for x in trials {
        let mut m = base.clone();
        write(&mut m, k, x);
        // A switch's other item may make a set the model refuses (coupling = thesis with
        // unilateral contact): nothing depends on it there.
        if matches!(k.access, Access::Enumeration(..)) && m.update().is_err() {
            continue;
        }
        let m = prepare(m);
        let f = read(&m, u);
        values.push(f);
        slopes.push((f - f0) / (x - x0));
    }
    let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let depends = values.iter().any(|v| (v - f0).abs() > 1e-10 * scale);
    let real = matches!(k.access, Access::Real(..)) && matches!(u.access, Access::Real(..));
    let s0 = slopes.first().copied().unwrap_or(0.0);
    let linear = real
        && slopes
            .iter()
            .all(|s| (s - s0).abs() <= 1e-7 * s0.abs().max(1e-300));
    Sensitivity {
        depends,
        linear,
        slope: s0,
    }
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The 1-based index of the state whose derivative is the variable `name`, if it is one.
pub(crate) fn derivative_of<M: Model>(name: &str) -> Option<usize> {
    let (state, _) = M::states().iter().find(|s| s.1 == name)?;
    Some(M::variables().iter().position(|v| v.name == *state)? + 1)
}

/// The table index of continuous state j.
pub(crate) fn state_index<M: Model>(j: usize) -> usize {
    let name = M::states()[j].0;
    M::variables()
        .iter()
        .position(|v| v.name == name)
        .expect("a state of the table")
}

/// How unknown `u` of `base` (in Continuous-Time Mode) responds to continuous state j.
fn state_sensitivity<M: Model>(base: &M, u: &Variable<M>, j: usize, deltas: &[f64]) -> Sensitivity {
    let mut x = vec![0.0; M::states().len()];
    base.continuous_states(&mut x);
    let x0 = x[j];
    let f0 = read(base, u);
    let mut values = vec![f0];
    let mut slopes = vec![];
    for d in deltas {
        let mut m = base.clone();
        x[j] = x0 + d * 1e-2;
        m.set_continuous_states(&x);
        let f = read(&updated(m), u);
        values.push(f);
        slopes.push((f - f0) / (x[j] - x0));
    }
    let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let depends = values.iter().any(|v| (v - f0).abs() > 1e-10 * scale);
    let s0 = slopes[0];
    let linear = slopes
        .iter()
        .all(|s| (s - s0).abs() <= 1e-7 * s0.abs().max(1e-300));
    Sensitivity {
        depends,
        linear,
        slope: s0,
    }
}

/// A known of the ModelStructure: an input, or (model exchange) a continuous state.
#[derive(Clone, Copy)]
enum Known {
    Input(usize),
    State(usize),
}

/// The Outputs' dependencies on the inputs and continuous states, with their kinds.
pub(crate) fn output_dependencies<M: Model>() -> Vec<Unknown> {
    let vars = M::variables();
    // An output that is a state is a known itself: it depends on nothing.
    let states: Vec<usize> = (0..M::states().len()).map(state_index::<M>).collect();
    let outputs: Vec<usize> = (0..vars.len())
        .filter(|&i| vars[i].causality == Causality::Output)
        .collect();
    let deps = unknown_dependencies::<M>(&outputs);
    deps.into_iter()
        .map(|(o, d)| (o, if states.contains(&o) { vec![] } else { d }))
        .collect()
}

/// The Derivatives' dependencies on the inputs and continuous states, with their kinds.
pub(crate) fn derivative_dependencies<M: Model>() -> Vec<Unknown> {
    let vars = M::variables();
    let derivatives: Vec<usize> = M::states()
        .iter()
        .map(|(_, d)| {
            vars.iter()
                .position(|v| v.name == *d)
                .expect("a derivative")
        })
        .collect();
    unknown_dependencies::<M>(&derivatives)
}

/// The table indices of the event indicators, in the order of the event-indicator vector.
pub(crate) fn event_indicator_indices<M: Model>() -> Vec<usize> {
    M::event_indicator_variables()
        .iter()
        .map(|name| {
            M::variables()
                .iter()
                .position(|v| v.name == *name)
                .expect("an event indicator of the table")
        })
        .collect()
}

/// The event indicators' dependencies on the inputs and continuous states, with their kinds.
pub(crate) fn event_indicator_dependencies<M: Model>() -> Vec<Unknown> {
    unknown_dependencies::<M>(&event_indicator_indices::<M>())
}

/// `m` initialised at time 0 and in Continuous-Time Mode, its values current.
fn continuous_time<M: Model>(mut m: M) -> M {
    m.set_mode(Mode::Event);
    m.exit_initialization(0.0)
        .unwrap_or_else(|e| panic!("dependency probe refused: {e}"));
    m.set_mode(Mode::ContinuousTime);
    updated(m)
}

/// Which of `unknowns` depend on the time itself (FMI 3.0's independent variable, a known
/// there), in Continuous-Time Mode with the states and inputs held.
pub(crate) fn time_dependent<M: Model>(unknowns: &[usize]) -> Vec<bool> {
    let vars = M::variables();
    let mut depends = vec![false; unknowns.len()];
    for probe in M::dependency_probes() {
        let base = continuous_time(probe_base::<M>(&probe, |_| None));
        for t in [0.25, 0.5, 1.0] {
            let mut m = base.clone();
            m.set_time(t);
            let m = updated(m);
            for (d, &u) in depends.iter_mut().zip(unknowns) {
                let (a, b) = (read(&base, &vars[u]), read(&m, &vars[u]));
                *d |= (a - b).abs() > 1e-10 * a.abs().max(b.abs());
            }
        }
    }
    depends
}

/// The dependencies of `unknowns` on the inputs and continuous states in Continuous-Time Mode
/// (where an input is a continuous signal with the states held, the same map as an input set at
/// a co-simulation communication point), with their kinds.
fn unknown_dependencies<M: Model>(unknowns: &[usize]) -> Vec<Unknown> {
    let vars = M::variables();
    let outputs = unknowns;
    let mut knowns: Vec<(usize, Known)> = (0..vars.len())
        .filter(|&i| vars[i].causality == Causality::Input)
        .map(|i| (i, Known::Input(i)))
        .collect();
    knowns.extend((0..M::states().len()).map(|j| (state_index::<M>(j), Known::State(j))));
    knowns.sort_by_key(|k| k.0);
    let inputs: Vec<usize> = knowns.iter().map(|k| k.0).collect();
    let init = continuous_time::<M>;
    let sens = |base: &M, o: usize, b: usize, deltas: &[f64]| match knowns[b].1 {
        Known::Input(k) => sensitivity(base, &vars[o], &vars[k], deltas, &updated),
        Known::State(j) => state_sensitivity(base, &vars[o], j, deltas),
    };
    let scaled = |var: Variability| {
        move |v: &Variable<M>| {
            (v.causality == Causality::Parameter
                && v.variability == var
                && v.base_type() == BaseType::Real)
                .then(|| perturbed(v, read(&M::new(), v), 1.0))
        }
    };
    let mut deps: Vec<Vec<Option<DependencyKind>>> = vec![vec![None; inputs.len()]; outputs.len()];
    let mut slopes: Vec<Vec<Option<f64>>> = vec![vec![None; inputs.len()]; outputs.len()];
    let deltas = [1.0, 2.0, -1.0];
    for probe in M::dependency_probes() {
        let base = init(probe_base::<M>(&probe, |_| None));
        let tuned = init(probe_base::<M>(&probe, scaled(Variability::Tunable)));
        let fixed = init(probe_base::<M>(&probe, scaled(Variability::Fixed)));
        for (a, &o) in outputs.iter().enumerate() {
            for b in 0..inputs.len() {
                let s = sens(&base, o, b, &deltas);
                if !s.depends {
                    continue;
                }
                let kind = if !s.linear {
                    DependencyKind::Dependent
                } else if !same(s.slope, sens(&tuned, o, b, &deltas).slope) {
                    DependencyKind::Tunable
                } else if !same(s.slope, sens(&fixed, o, b, &deltas).slope) {
                    DependencyKind::Fixed
                } else {
                    DependencyKind::Constant
                };
                // A slope that differs between structural variants depends on a fixed parameter.
                let kind = match slopes[a][b] {
                    Some(prev) if !same(prev, s.slope) => kind.max(DependencyKind::Fixed),
                    _ => kind,
                };
                slopes[a][b] = Some(s.slope);
                deps[a][b] = Some(deps[a][b].map_or(kind, |d| d.max(kind)));
            }
        }
    }
    outputs
        .iter()
        .zip(deps)
        .map(|(&o, d)| {
            (
                o,
                inputs
                    .iter()
                    .zip(d)
                    .filter_map(|(&k, d)| d.map(|d| (k, d)))
                    .collect(),
            )
        })
        .collect()
}

/// The InitialUnknowns' dependencies on the knowns of initialisation (inputs and parameters).
pub(crate) fn initial_dependencies<M: Model>() -> Vec<Unknown> {
    let vars = M::variables();
    // Calculated outputs, calculated parameters, and the states and state derivatives that are
    // calculated: not the other locals (the event indicators), which both versions leave out.
    let state_or_derivative =
        |name: &str| M::states().iter().any(|(s, d)| *s == name || *d == name);
    let unknowns: Vec<usize> = (0..vars.len())
        .filter(|&i| {
            let v = &vars[i];
            v.causality == Causality::CalculatedParameter
                || (v.initial == Initial::Calculated
                    && (v.causality == Causality::Output
                        || (v.causality == Causality::Local && state_or_derivative(v.name))))
        })
        .collect();
    let knowns: Vec<usize> = (0..vars.len())
        .filter(|&i| matches!(vars[i].causality, Causality::Input | Causality::Parameter))
        .collect();
    let mut deps: Vec<Vec<Option<DependencyKind>>> = vec![vec![None; knowns.len()]; unknowns.len()];
    let deltas = [0.5, 1.0];
    for probe in M::dependency_probes() {
        let base = updated(probe_base::<M>(&probe, |_| None));
        for (b, &k) in knowns.iter().enumerate() {
            // The same known against a base where every other Real known moved: a slope that
            // stays is a constant factor.
            let moved = updated(probe_base::<M>(&probe, |v| {
                let i = vars
                    .iter()
                    .position(|w| std::ptr::eq(w, v))
                    .expect("own table");
                (i != k && knowns.contains(&i) && v.base_type() == BaseType::Real)
                    .then(|| perturbed(v, read(&M::new(), v), 0.6))
            }));
            for (a, &u) in unknowns.iter().enumerate() {
                let s = sensitivity(&base, &vars[u], &vars[k], &deltas, &updated);
                if !s.depends {
                    continue;
                }
                let constant = s.linear && {
                    let t = sensitivity(&moved, &vars[u], &vars[k], &deltas, &updated);
                    t.linear && same(s.slope, t.slope)
                };
                let kind = if constant {
                    DependencyKind::Constant
                } else {
                    DependencyKind::Dependent
                };
                deps[a][b] = Some(deps[a][b].map_or(kind, |d| d.max(kind)));
            }
        }
    }
    unknowns
        .iter()
        .zip(deps)
        .map(|(&u, d)| {
            (
                u,
                knowns
                    .iter()
                    .zip(d)
                    .filter_map(|(&k, d)| d.map(|d| (k, d)))
                    .collect(),
            )
        })
        .collect()
}

/// Gives each derived Boolean the union of the dependencies of the variables it is derived
/// from, as "dependent".
pub(crate) fn derived<M: Model>(mut deps: Vec<Unknown>) -> Vec<Unknown> {
    let vars = M::variables();
    let lookup = deps.clone();
    for (u, d) in deps.iter_mut() {
        let like = vars[*u].depends_like;
        if like.is_empty() {
            continue;
        }
        let mut ks: Vec<usize> = lookup
            .iter()
            .filter(|(i, _)| like.contains(&vars[*i].name))
            .flat_map(|(_, d)| d.iter().map(|(k, _)| *k))
            .collect();
        ks.sort_unstable();
        ks.dedup();
        *d = ks
            .into_iter()
            .map(|k| (k, DependencyKind::Dependent))
            .collect();
    }
    deps
}
