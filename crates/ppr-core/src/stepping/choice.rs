//! Which stepper runs a run: the capability table of the [`Stepper`] names (which stepper
//! runs which friction model; the names themselves are [`crate::config`]'s) and the one
//! dispatch that builds it ([`with_stepper`]). Every match on the friction model here names
//! every model: a model added to [`Friction`] does not compile until the table and each
//! dispatch say what becomes of it.

use super::adaptive::AdaptiveStepper;
use super::chain::Chain;
use super::exact::ExactStepper;
use super::gms::GmsStepper;
use super::gms::adaptive::AdaptiveGmsStepper;
use super::split::{self, SplitStepper};
use super::stiction_spring::StictionSpringStepper;
use super::{BristleStepper, CoulombStepper, PlantStepper};
use crate::config::{SimulationConfig, Stepper};
use crate::dynamics::Motor;
use crate::error::{Error, Result};
use crate::friction::{Friction, NoFriction};
use crate::parameters::ModelSlot;
use crate::plant::Plant;

impl Stepper {
    /// The stepper a run on `friction` uses: [`Stepper::Auto`] becomes
    /// [`Stepper::Adaptive`] where that runs the model, else [`Stepper::FixedStep`]; any
    /// other stepper is itself.
    pub fn resolve(&self, friction: &Friction) -> Stepper {
        match self {
            Stepper::Auto if refusal(Stepper::Adaptive, friction).is_none() => Stepper::Adaptive,
            Stepper::Auto => Stepper::FixedStep,
            other => *other,
        }
    }

    /// Checks that the stepper can run `friction` ([`Stepper::Auto`] runs every model): the
    /// error names `stepper`, the model it refuses, the steppers that run that model and the
    /// models it runs.
    pub fn check(&self, friction: &Friction) -> Result<()> {
        let stepper = self.resolve(friction);
        match refusal(stepper, friction) {
            None => Ok(()),
            Some(why) => Err(refused(stepper, why, friction)),
        }
    }

    /// [`Stepper::check`], the plant's options the stepper cannot run (the exact stepper
    /// refuses a motor torque ripple, [`refused_ripple`]) and the split step's stability
    /// bounds for `plant` at the sub-step `h` used (s).
    pub fn check_plant(&self, plant: &Plant, h: f64) -> Result<()> {
        self.check(&plant.friction)?;
        let stepper = self.resolve(&plant.friction);
        if stepper == Stepper::Exact && plant.ripple_amplitude != 0.0 {
            return Err(refused_ripple(plant));
        }
        // the adaptive steppers step the chain's lags, on every model they run
        let chained = stepper == Stepper::Adaptive;
        if !chained {
            if plant.amplifier_time_constant != 0.0 {
                return Err(refused_lag(
                    "plant.amplifier_time_constant",
                    plant.amplifier_time_constant,
                    stepper,
                    &plant.friction,
                ));
            }
            if plant.sensor.time_constant != 0.0 {
                return Err(refused_lag(
                    "plant.sensor.time_constant",
                    plant.sensor.time_constant,
                    stepper,
                    &plant.friction,
                ));
            }
        }
        if stepper == Stepper::Split {
            split::check_stable(plant, h)?;
        }
        Ok(())
    }
}

/// The capability table: `None` when `stepper` runs `friction`, else the model it refuses
/// (for the error). The fixed step runs every model.
fn refusal(stepper: Stepper, friction: &Friction) -> Option<&'static str> {
    use Friction as F;
    let uniform_lugre = |m: &crate::friction::LuGre| {
        if m.variation.is_some() {
            Some("LuGre friction with a position variation (plant.friction.variation)")
        } else if m.dwell.is_some() {
            Some("LuGre friction with dwell stiction (plant.friction.dwell)")
        } else {
            None
        }
    };
    match (stepper, friction) {
        (Stepper::Auto | Stepper::FixedStep, _) => None,
        (Stepper::Exact | Stepper::Split | Stepper::Adaptive, F::None) => None,
        (Stepper::Exact, F::StictionSpring(_)) => None,
        (Stepper::Split, F::LuGre(m)) => uniform_lugre(m),
        (Stepper::Adaptive, F::LuGre(_) | F::ElastoPlastic(_) | F::Gms(_)) => None,
        (Stepper::Exact, F::Gms(_)) => Some(
            "GMS friction: its slipping elements relax nonlinearly (friction lag), the plant \
             is not piecewise affine",
        ),
        (_, F::LuGre(_)) => Some("LuGre friction"),
        (_, F::ElastoPlastic(_)) => Some("elasto-plastic friction"),
        (_, F::Coulomb(_)) => Some("Coulomb friction (stick/slip switching)"),
        (Stepper::Split, F::StictionSpring(_)) => Some("stiction-spring friction (use \"exact\")"),
        (_, F::StictionSpring(_)) => Some("stiction-spring friction (or \"exact\")"),
        (_, F::Gms(_)) => Some("GMS friction"),
    }
}

/// What `stepper` runs, for the error of [`Stepper::check`].
fn runs_only(stepper: Stepper) -> &'static str {
    match stepper {
        Stepper::Exact => {
            "the exact stepper runs only StictionSpring friction or none (friction=None)"
        }
        Stepper::Split => {
            "the split stepper runs only uniform LuGre friction (no variation, no dwell) or \
             none (friction=None)"
        }
        Stepper::Adaptive => {
            "the adaptive stepper runs only the bristle models, LuGre and elasto-plastic \
             friction (with or without variation and dwell), GMS friction, or none \
             (friction=None)"
        }
        Stepper::Auto | Stepper::FixedStep => "it runs every model",
    }
}

/// The error of `stepper` refused on `friction` for `why` (the capability table's words):
/// the steppers that do run the model, by name, and what `stepper` runs.
#[cold]
fn refused(stepper: Stepper, why: &str, friction: &Friction) -> Error {
    let names: Vec<String> = Stepper::ALL
        .iter()
        .filter(|s| refusal(**s, friction).is_none())
        .map(|s| format!("{:?}", s.name()))
        .collect();
    let allowed = match names.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    };
    Error::invalid_text(
        "stepper",
        format!("{:?}", stepper.name()),
        format!("{allowed} for {why}: {}", runs_only(stepper)),
    )
}

/// The exact stepper's refusal of a motor torque ripple: its propagators are those of a
/// piecewise-affine plant, and the ripple's `A sin(2 pi theta / p + phi)` is not affine in
/// the angle. The error names the field and the steppers that run it.
#[cold]
fn refused_ripple(plant: &Plant) -> Error {
    Error::invalid(
        "plant.ripple_amplitude",
        plant.ripple_amplitude,
        "0 for stepper=\"exact\" (its modes are affine and the torque ripple \
         A sin(2 pi theta / p + phi) is not): use stepper=\"fixed\" or \"auto\" for a ripple",
    )
}

/// The refusal of a chain lag (`name` = `value` s) on a stepper other than the adaptive
/// stepper of the bristle models, the one that steps the chained state
/// ([`crate::stepping::chain`]).
#[cold]
fn refused_lag(name: &str, value: f64, stepper: Stepper, friction: &Friction) -> Error {
    Error::invalid(
        name,
        value,
        format!(
            "0 for stepper={:?} on friction {:?}: a lag of the amplifier or the sensor runs only on \
             stepper=\"adaptive\" (or \"auto\") with LuGre, elasto-plastic, GMS or no \
             friction",
            stepper.name(),
            friction.model_kind(),
        ),
    )
}

/// The error of a dispatch reached with a stepper the capability table refuses on
/// `friction` (the callers check first; this keeps every dispatch arm explicit).
#[cold]
fn unchecked(stepper: Stepper, friction: &Friction) -> Error {
    refused(
        stepper,
        refusal(stepper, friction).unwrap_or("this friction model"),
        friction,
    )
}

/// What to do with the plant stepper [`with_stepper`] builds: [`crate::simulate`] runs its
/// loop on it, [`crate::axis::Axis`] keeps it.
pub trait WithStepper {
    /// What comes back.
    type Output;
    /// Takes the stepper, monomorphised.
    fn with<S: PlantStepper + Send + Sync + 'static>(self, stepper: S) -> Self::Output;
}

/// The one stepper dispatch: builds the plant stepper of `config.stepper` for `plant` (both
/// checked by the caller) and hands it to `then`. A model the capability table refuses for
/// the stepper is the table's error ([`Stepper::check`]), never a run on another model.
pub fn with_stepper<W: WithStepper>(
    plant: &Plant,
    config: &SimulationConfig,
    then: W,
) -> Result<W::Output> {
    let motor = Motor::new(plant);
    let (n, h) = config.substeps();
    // One dispatch per run: uniform models (no variation, no dwell) run the plain
    // monomorphised loop, modulated ones their own.
    let g = plant.screw_ratio;
    let stepper = config.stepper.resolve(&plant.friction);
    if stepper == Stepper::Exact {
        if plant.ripple_amplitude != 0.0 {
            return Err(refused_ripple(plant));
        }
        let contact = match plant.friction {
            Friction::StictionSpring(m) => Some(m),
            Friction::None => None,
            Friction::LuGre(_)
            | Friction::ElastoPlastic(_)
            | Friction::Coulomb(_)
            | Friction::Gms(_) => return Err(unchecked(stepper, &plant.friction)),
        };
        return Ok(then.with(ExactStepper::new(
            plant,
            contact,
            1.0 / config.sample_rate,
            n,
        )?));
    }
    if stepper == Stepper::Adaptive {
        let chain = Chain::new(plant, &motor);
        return Ok(match plant.friction {
            Friction::LuGre(m) => match m.modulation(g) {
                None => then.with(
                    AdaptiveStepper::for_run(motor, m.prepared(), config, g).with_chain(chain),
                ),
                Some(md) => then.with(
                    AdaptiveStepper::for_run(motor, m.prepared_with(md), config, g)
                        .with_chain(chain),
                ),
            },
            Friction::ElastoPlastic(m) => match m.modulation(g) {
                None => then.with(
                    AdaptiveStepper::for_run(motor, m.prepared(), config, g).with_chain(chain),
                ),
                Some(md) => then.with(
                    AdaptiveStepper::for_run(motor, m.prepared_with(md), config, g)
                        .with_chain(chain),
                ),
            },
            Friction::Gms(m) => match m.modulation(g) {
                None => {
                    then.with(AdaptiveGmsStepper::for_run(motor, m, config, g).with_chain(chain))
                }
                Some(md) => then.with(
                    AdaptiveGmsStepper::for_run_with(motor, m, md, config, g).with_chain(chain),
                ),
            },
            Friction::None => {
                then.with(AdaptiveStepper::for_run(motor, NoFriction, config, g).with_chain(chain))
            }
            Friction::Coulomb(_) | Friction::StictionSpring(_) => {
                return Err(unchecked(stepper, &plant.friction));
            }
        });
    }
    if stepper == Stepper::Split {
        return Ok(match plant.friction {
            // uniform LuGre only (the split step has no position variation or dwell)
            Friction::LuGre(m) if refusal(stepper, &plant.friction).is_none() => {
                then.with(SplitStepper::new(motor, m.prepared(), h))
            }
            Friction::None => then.with(SplitStepper::new(motor, NoFriction, h)),
            Friction::LuGre(_)
            | Friction::ElastoPlastic(_)
            | Friction::Coulomb(_)
            | Friction::StictionSpring(_)
            | Friction::Gms(_) => return Err(unchecked(stepper, &plant.friction)),
        });
    }
    Ok(match plant.friction {
        Friction::None => then.with(BristleStepper::new(motor, NoFriction, h)),
        Friction::LuGre(m) => match m.modulation(g) {
            None => then.with(BristleStepper::new(motor, m.prepared(), h)),
            Some(md) => then.with(BristleStepper::new(motor, m.prepared_with(md), h)),
        },
        Friction::ElastoPlastic(m) => match m.modulation(g) {
            None => then.with(BristleStepper::new(motor, m.prepared(), h)),
            Some(md) => then.with(BristleStepper::new(motor, m.prepared_with(md), h)),
        },
        Friction::Coulomb(m) => match m.modulation(g) {
            None => then.with(CoulombStepper::new(motor, m.levels, h)),
            Some(md) => then.with(CoulombStepper::with_modulation(motor, m.levels, md, h)),
        },
        Friction::StictionSpring(m) => then.with(StictionSpringStepper::new(motor, m, h)),
        Friction::Gms(m) => match m.modulation(g) {
            None => then.with(GmsStepper::new(motor, m, h)),
            Some(md) => then.with(GmsStepper::with_modulation(motor, m, md, h)),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::{Coulomb, ElastoPlastic, FrictionVariation, Gms, LuGre, StictionSpring};

    fn models() -> Vec<(&'static str, Friction)> {
        let varied = LuGre {
            variation: Some(FrictionVariation {
                static_amplitude: 0.1,
                ..FrictionVariation::none()
            }),
            ..LuGre::paper()
        };
        vec![
            ("none", Friction::None),
            ("lugre", Friction::LuGre(LuGre::paper())),
            ("lugre_varied", Friction::LuGre(varied)),
            (
                "elastoplastic",
                Friction::ElastoPlastic(ElastoPlastic::paper()),
            ),
            ("coulomb", Friction::Coulomb(Coulomb::paper())),
            (
                "stiction_spring",
                Friction::StictionSpring(StictionSpring::paper()),
            ),
            ("gms", Friction::Gms(Gms::paper())),
        ]
    }

    /// The capability table as the documentation of each stepper states it.
    fn documented(stepper: Stepper, model: &str) -> bool {
        match stepper {
            Stepper::Auto | Stepper::FixedStep => true,
            Stepper::Exact => matches!(model, "none" | "stiction_spring"),
            Stepper::Split => matches!(model, "none" | "lugre"),
            Stepper::Adaptive => {
                matches!(
                    model,
                    "none" | "lugre" | "lugre_varied" | "elastoplastic" | "gms"
                )
            }
        }
    }

    #[test]
    fn the_table_accepts_what_each_stepper_runs_and_names_what_it_refuses() {
        for stepper in Stepper::ALL {
            for (name, friction) in models() {
                let checked = stepper.check(&friction);
                assert_eq!(
                    checked.is_ok(),
                    documented(stepper, name),
                    "{stepper:?} {name}"
                );
                if let Err(err) = checked {
                    assert_eq!(err.parameter(), "stepper");
                    let text = err.to_string();
                    assert!(text.contains(stepper.name()), "{text}");
                    assert!(text.contains("\"fixed\""), "{text}");
                }
            }
        }
    }

    /// Takes the stepper and says it got one.
    struct Built;

    impl WithStepper for Built {
        type Output = ();
        fn with<S: PlantStepper + Send + Sync + 'static>(self, _stepper: S) {}
    }

    #[test]
    fn the_dispatch_builds_what_the_table_admits_and_refuses_the_rest() {
        // the dispatch, asked without the callers' check, refuses with the table's error
        // rather than running a model it does not step (none falls back to no friction)
        for stepper in Stepper::ALL {
            for (name, friction) in models() {
                let plant = Plant {
                    friction,
                    ..Plant::paper()
                };
                let config = SimulationConfig {
                    stepper,
                    ..SimulationConfig::paper(1.0)
                };
                let built = with_stepper(&plant, &config, Built);
                match (stepper.check(&friction), built) {
                    (Ok(()), Ok(())) => {}
                    (Err(expected), Err(err)) => assert_eq!(err, expected, "{stepper:?} {name}"),
                    (checked, built) => {
                        panic!("{stepper:?} {name}: checked {checked:?}, built {built:?}")
                    }
                }
            }
        }
    }

    #[test]
    fn the_exact_stepper_refuses_a_torque_ripple_naming_the_field_and_the_stepper() {
        for friction in [
            Friction::None,
            Friction::StictionSpring(StictionSpring::paper()),
        ] {
            let plant = Plant {
                friction,
                ripple_amplitude: 0.01,
                ..Plant::paper()
            };
            let config = SimulationConfig {
                stepper: Stepper::Exact,
                ..SimulationConfig::paper(1.0)
            };
            let err = Stepper::Exact.check_plant(&plant, 1e-5).unwrap_err();
            assert_eq!(err.parameter(), "plant.ripple_amplitude");
            let text = err.to_string();
            assert!(
                text.contains("stepper=\"exact\"") && text.contains("0.01"),
                "{text}"
            );
            assert_eq!(with_stepper(&plant, &config, Built).unwrap_err(), err);
            // the other steppers that run the model take the ripple
            for stepper in [Stepper::Auto, Stepper::FixedStep] {
                stepper.check_plant(&plant, 1e-5).unwrap();
            }
            let flat = Plant {
                ripple_amplitude: 0.0,
                ..plant
            };
            Stepper::Exact.check_plant(&flat, 1e-5).unwrap();
        }
    }

    #[test]
    fn a_refusal_lists_the_steppers_that_run_the_model() {
        let lugre = Friction::LuGre(LuGre::paper());
        let text = Stepper::Exact.check(&lugre).unwrap_err().to_string();
        assert!(
            text.contains("\"auto\", \"fixed\", \"split\" or \"adaptive\" for LuGre friction"),
            "{text}"
        );
        let spring = Friction::StictionSpring(StictionSpring::paper());
        let text = Stepper::Split.check(&spring).unwrap_err().to_string();
        assert!(
            text.contains("\"auto\", \"fixed\" or \"exact\" for stiction-spring"),
            "{text}"
        );
    }

    #[test]
    fn auto_is_the_adaptive_stepper_where_that_runs_the_model_else_the_fixed_step() {
        for (name, friction) in models() {
            let expected = if documented(Stepper::Adaptive, name) {
                Stepper::Adaptive
            } else {
                Stepper::FixedStep
            };
            assert_eq!(Stepper::Auto.resolve(&friction), expected, "{name}");
            for stepper in &Stepper::ALL[1..] {
                assert_eq!(stepper.resolve(&friction), *stepper);
            }
        }
    }
}
