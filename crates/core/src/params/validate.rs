//! Validation: every number against its range in [`SPECS`], the run against the caps, and the
//! checks that involve more than one field (the sampled loop of docs/model.md §13).

use serde_json::Value;

use super::specs::SPECS;
use super::tree::{keys, slot_mut};
use super::typed::typed;
use super::types::{Event, Params, Scenario, SensorParams};
use crate::error::ParamError;

/// The most RK4 steps one run may take (memory and time stay bounded whatever the input).
pub const MAX_STEPS: u64 = 20_000_000;
/// The most samples one run may record.
pub const MAX_SAMPLES: u64 = 200_000;
/// How far `dt * rate_hz` may be from `1 / k_c` (relative) and still count as a whole number of
/// steps per control period.
const WHOLE_STEPS_TOLERANCE: f64 = 1e-9;

impl Params {
    /// The number of RK4 steps: `round(duration / dt)`.
    pub fn steps(&self) -> u64 {
        let n = libm::round(self.sim.duration / self.sim.dt);
        if n.is_finite() && n >= 1.0 {
            n as u64
        } else {
            1
        }
    }

    /// The number of recorded samples: every `record_every` steps, `t = 0` and the last step included.
    pub fn samples(&self) -> u64 {
        let n = self.steps();
        let every = u64::from(self.sim.record_every.max(1));
        n / every + 1 + u64::from(!n.is_multiple_of(every))
    }

    /// The steps per control period `k_c = 1 / (rate_hz dt)` of the sampled loop, `None` for the
    /// continuous loop. Only meaningful for validated parameters.
    pub fn steps_per_tick(&self) -> Option<u64> {
        let rate = self.controller.rate_hz?;
        let k = libm::round(1.0 / (rate * self.sim.dt));
        Some(if k >= 1.0 { k as u64 } else { 1 })
    }

    /// Checks every number against [`SPECS`], the run against [`MAX_STEPS`] and [`MAX_SAMPLES`],
    /// the sampled loop's options against each other, and the events (each change applied in
    /// turn must give valid parameters, [`Params::event_schedule`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        for spec in SPECS {
            let (values, n) = (spec.get)(self);
            for (i, &v) in values.iter().take(n).enumerate() {
                let Some(v) = v else { continue };
                let field = if n == 2 {
                    format!("{}[{}]", spec.path, i)
                } else {
                    spec.path.to_string()
                };
                if !v.is_finite() {
                    return Err(ParamError::NotFinite { field, value: v });
                }
                if !spec.range.contains(v) {
                    return Err(ParamError::OutOfRange {
                        field,
                        value: v,
                        range: spec.range,
                    });
                }
            }
        }
        let steps = libm::round(self.sim.duration / self.sim.dt);
        if steps.is_nan() || steps > MAX_STEPS as f64 {
            return Err(ParamError::TooManySteps {
                steps,
                max: MAX_STEPS,
            });
        }
        let samples = self.samples();
        if samples > MAX_SAMPLES {
            return Err(ParamError::TooManySamples {
                samples,
                max: MAX_SAMPLES,
            });
        }
        self.validate_sampling()?;
        self.event_schedule().map(|_| ())
    }

    /// docs/model.md §13: the control period is a whole number of steps; noise and delay need
    /// a sampled loop.
    fn validate_sampling(&self) -> Result<(), ParamError> {
        validate_sampling(
            self.controller.rate_hz,
            self.sim.dt,
            &self.sensor,
            self.controller.delay_ticks,
        )
    }
}

/// Typed, validated parameters from a complete JSON tree: whole-number fields checked first
/// (so that `1.5` or `-1` ticks name the field, the value and the range), then the types
/// (serde, with the dotted path of a mismatch, [`typed`]), then [`Params::validate`].
pub(crate) fn from_tree(mut tree: Value) -> Result<Params, ParamError> {
    for spec in SPECS.iter().filter(|s| s.integer) {
        let Some(keys) = keys(spec.path) else {
            continue;
        };
        let Some(node) = slot_mut(&mut tree, &keys) else {
            continue;
        };
        let Some(v) = node.as_f64() else { continue };
        if node.is_u64() {
            continue;
        }
        if !spec.range.contains(v) {
            return Err(ParamError::OutOfRange {
                field: spec.path.into(),
                value: v,
                range: spec.range,
            });
        }
        if v != libm::trunc(v) {
            return Err(ParamError::NotInteger {
                field: spec.path.into(),
                value: v,
                range: spec.range,
            });
        }
        // A whole number written as a float (`2.0`): take it as the integer it is.
        *node = Value::from(v as u64);
    }
    let params: Params = typed(&tree, &reference).map_err(|m| ParamError::WrongType {
        path: m.path,
        message: m.message,
    })?;
    params.validate()?;
    Ok(params)
}

/// A tree that fits [`Params`], to name a mismatch's field against ([`typed`]): a preset's,
/// with one event so that an event's fields are named too.
fn reference() -> Value {
    let mut p = Params::preset(Scenario::Paper1);
    p.events.push(Event {
        t: 0.0,
        path: String::new(),
        value: Value::Null,
    });
    serde_json::to_value(p).unwrap_or_default()
}

/// docs/model.md §13, for the planar and the URDF arm alike: the control period `1 / rate_hz`
/// is a whole number of steps of `dt` (s), within a relative [`WHOLE_STEPS_TOLERANCE`]; sensor
/// noise and a delay need a sampled loop (a `rate_hz`).
pub(crate) fn validate_sampling(
    rate_hz: Option<f64>,
    dt: f64,
    sensor: &SensorParams,
    delay_ticks: u32,
) -> Result<(), ParamError> {
    match rate_hz {
        Some(rate_hz) => {
            let steps = 1.0 / (rate_hz * dt);
            let whole = libm::round(steps);
            if whole < 1.0 || libm::fabs(steps - whole) > WHOLE_STEPS_TOLERANCE * steps {
                return Err(ParamError::RateNotWholeSteps { rate_hz, dt, steps });
            }
            Ok(())
        }
        None => {
            let needs = [
                ("sensor.position_noise", sensor.position_noise),
                ("sensor.velocity_noise", sensor.velocity_noise),
                ("sensor.force_noise", sensor.force_noise),
                ("controller.delay_ticks", f64::from(delay_ticks)),
            ];
            match needs.into_iter().find(|&(_, v)| v != 0.0) {
                Some((field, value)) => Err(ParamError::NeedsSampledLoop {
                    field: field.to_string(),
                    value,
                }),
                None => Ok(()),
            }
        }
    }
}
