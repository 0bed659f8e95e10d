//! The derivatives an importer asks for: input derivatives set and output derivatives read
//! (co-simulation), and the Jacobian products (fmi2GetDirectionalDerivative,
//! fmi3GetAdjointDerivative), from the model's exact partials or, for parameters, from
//! differences.

use super::{allowed, error, Api, CallResult, Instance, Kind, State};
use crate::fmi::model::Model;
use crate::num::Num;
use crate::variables::{Access, BaseType, Causality};

/// The known index of FMI 3.0's independent variable `time` in a Jacobian (not a table index).
const TIME: usize = usize::MAX;

impl<M: Model> Instance<M> {
    /// fmi2SetRealInputDerivatives (order 1 only).
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> CallResult {
        let function = "fmi2SetRealInputDerivatives";
        self.require_kind(function, Kind::CoSimulation)?;
        self.require(function, allowed::INPUT_DERIVATIVES)?;
        let vars = M::variables();
        let mut idx = Vec::with_capacity(vrs.len());
        for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(values) {
            let i = self.index(function, BaseType::Real, vr)?;
            if vars[i].causality != Causality::Input {
                return Err(error(format!(
                    "{function}: '{}' is not an input",
                    vars[i].name
                )));
            }
            if order != 1 {
                return Err(error(format!(
                    "{function}: order {order} for '{}': only order 1 is supported",
                    vars[i].name
                )));
            }
            self.now
                .model
                .input_derivative_exists(i)
                .map_err(|e| error(format!("{function}: {e}")))?;
            if !x.is_finite() {
                return Err(error(format!(
                    "{function}: derivative of {} = {} is not finite",
                    vars[i].name,
                    Num(x)
                )));
            }
            idx.push(i);
        }
        // Every argument was checked above, so the model accepts each one.
        for (i, &x) in idx.into_iter().zip(values) {
            self.now
                .model
                .set_input_derivative(i, x)
                .map_err(|e| error(format!("{function}: {e}")))?;
        }
        Ok(())
    }

    /// fmi2GetRealOutputDerivatives (order 1 only).
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> CallResult {
        let function = "fmi2GetRealOutputDerivatives";
        self.require_kind(function, Kind::CoSimulation)?;
        self.require(function, allowed::OUTPUT_DERIVATIVES)?;
        let vars = M::variables();
        let mut idx = Vec::with_capacity(vrs.len());
        for (&vr, &order) in vrs.iter().zip(orders) {
            let i = self.index(function, BaseType::Real, vr)?;
            if vars[i].causality != Causality::Output {
                return Err(error(format!(
                    "{function}: '{}' is not an output",
                    vars[i].name
                )));
            }
            if order != 1 {
                return Err(error(format!(
                    "{function}: order {order} for '{}': maxOutputDerivativeOrder is 1",
                    vars[i].name
                )));
            }
            idx.push(i);
        }
        self.prepare_read(function)?;
        let mut values = Vec::with_capacity(idx.len());
        for i in idx {
            values.push(
                self.now
                    .model
                    .output_derivative(i)
                    .map_err(|e| error(format!("{function}: {e}")))?,
            );
        }
        out[..values.len()].copy_from_slice(&values);
        Ok(())
    }

    /// fmi2GetDirectionalDerivative: unknowns are outputs, calculated parameters or (model
    /// exchange) state derivatives. Knowns are the inputs and (model exchange) the continuous
    /// states (exact, from the model's linear map), and in Initialization Mode also the
    /// Real parameters (their start values are knowns there): a Richardson-extrapolated central
    /// difference through the model, exact up to rounding where the dependence is linear (the
    /// initial values) and to about 1e-9 relative otherwise.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> CallResult {
        let function = "fmi2GetDirectionalDerivative";
        self.jacobian_product(function, unknowns, knowns, dv_known, dv_unknown, false)
    }

    /// fmi3GetAdjointDerivative: `sensitivity[j] = sum over i of seed[i] d(unknown i)/d(known j)`,
    /// with the unknowns and knowns of [`Instance::get_directional_derivative`].
    pub fn get_adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> CallResult {
        let function = "fmi3GetAdjointDerivative";
        self.jacobian_product(function, unknowns, knowns, seed, sensitivity, true)
    }

    /// The Jacobian of unknowns by knowns times the seed (directional: seed per known, result
    /// per unknown) or the seed times it (adjoint: seed per unknown, result per known).
    fn jacobian_product(
        &mut self,
        function: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
        adjoint: bool,
    ) -> CallResult {
        self.require(function, allowed::GET)?;
        let vars = M::variables();
        let mut ui = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            let i = self.index(function, BaseType::Real, vr)?;
            let derivative =
                self.kind == Kind::ModelExchange && self.states.iter().any(|s| s.1 == i);
            if !(derivative
                || matches!(
                    vars[i].causality,
                    Causality::Output | Causality::CalculatedParameter
                ))
            {
                return Err(error(format!(
                    "{function}: unknown '{}' is not an output, calculated parameter{}",
                    vars[i].name,
                    match self.kind {
                        Kind::ModelExchange => " or state derivative",
                        Kind::CoSimulation => " (state derivatives are unknowns in model exchange)",
                    }
                )));
            }
            ui.push(i);
        }
        let init = self.state == State::InitializationMode;
        let mut ki = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            // FMI 3.0's independent variable: a known of what depends on it (the terrain).
            if self.api() == Api::Fmi3 && vr == self.time_vr {
                ki.push(TIME);
                continue;
            }
            let i = self.index(function, BaseType::Real, vr)?;
            let state = self.kind == Kind::ModelExchange && self.states.iter().any(|s| s.0 == i);
            let ok = match vars[i].causality {
                Causality::Input => true,
                Causality::Parameter => init,
                _ => state,
            };
            if !ok {
                return Err(error(format!(
                    "{function}: known '{}' is not an input{}{}",
                    vars[i].name,
                    match self.kind {
                        Kind::ModelExchange => " or continuous state",
                        Kind::CoSimulation => "",
                    },
                    if init {
                        " or a parameter"
                    } else {
                        " (parameters are knowns in Initialization Mode only)"
                    }
                )));
            }
            ki.push(i);
        }
        // The seed runs along the knowns (directional) or the unknowns (adjoint).
        let seeded = if adjoint { &ui } else { &ki };
        for (&i, &dv) in seeded.iter().zip(seed) {
            if !dv.is_finite() {
                return Err(error(format!(
                    "{function}: {} for '{}' = {} is not finite",
                    match self.api() {
                        Api::Fmi2 => "dvKnown",
                        Api::Fmi3 => "seed",
                    },
                    if i == TIME { "time" } else { vars[i].name },
                    Num(dv)
                )));
            }
        }
        self.prepare_read(function)?;
        let mut result = vec![0.0; if adjoint { ki.len() } else { ui.len() }];
        for (r, &u) in ui.iter().enumerate() {
            for (c, &k) in ki.iter().enumerate() {
                let d = if k == TIME {
                    self.now.model.time_partial(u)
                } else if vars[k].causality == Causality::Parameter {
                    self.parameter_derivative(u, k)
                } else {
                    self.now.model.partial_derivative(u, k)
                };
                let d = d.map_err(|e| error(format!("{function}: {e}")))?;
                if adjoint {
                    result[c] += seed[r] * d;
                } else {
                    result[r] += d * seed[c];
                }
            }
        }
        out[..result.len()].copy_from_slice(&result);
        Ok(())
    }

    /// d(unknown)/d(parameter) in Initialization Mode by central differences on copies of the
    /// model, extrapolated (Richardson) from steps d and d/2.
    fn parameter_derivative(&self, u: usize, k: usize) -> Result<f64, String> {
        let vars = M::variables();
        let (Access::Real(get_k, Some(set_k)), Access::Real(get_u, _)) =
            (&vars[k].access, &vars[u].access)
        else {
            return Err(format!("'{}' is not a Real parameter", vars[k].name));
        };
        let x0 = get_k(&self.now.model);
        let value = |x: f64| -> Result<f64, String> {
            let mut m = self.now.model.clone();
            set_k(&mut m, x);
            m.update()?;
            Ok(get_u(&m))
        };
        let d = 1e-4 * x0.abs().max(1e-3);
        // Divided by the difference of the values actually set, so that a linear dependence
        // comes out exact.
        let central = |d: f64| -> Result<f64, String> {
            let (hi, lo) = (x0 + d, x0 - d);
            Ok((value(hi)? - value(lo)?) / (hi - lo))
        };
        let (a, b) = (central(d)?, central(d / 2.0)?);
        Ok((4.0 * b - a) / 3.0)
    }
}
