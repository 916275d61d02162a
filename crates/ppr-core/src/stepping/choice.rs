//! Which stepper runs a run: the names ([`Stepper`]), the capability table (which stepper
//! runs which friction model) and the one dispatch that builds it ([`with_stepper`]).

use super::adaptive::AdaptiveStepper;
use super::exact::ExactStepper;
use super::gms::GmsStepper;
use super::gms::adaptive::AdaptiveGmsStepper;
use super::split::{self, SplitStepper};
use super::stiction_spring::StictionSpringStepper;
use super::{BristleStepper, CoulombStepper, PlantStepper};
use crate::dynamics::Motor;
use crate::error::{Error, Result};
use crate::friction::{Friction, NoFriction};
use crate::plant::Plant;
use crate::simulation::SimulationConfig;

/// Which plant stepper advances the plant over a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stepper {
    /// The default: chosen per run from the friction model ([`Stepper::resolve`]):
    /// [`Stepper::Adaptive`] for the bristle models (LuGre, elasto-plastic, uniform or
    /// modulated), GMS and no friction, [`Stepper::FixedStep`] for the others (Coulomb,
    /// stiction spring). On the paper preset (LuGre) that is the adaptive step, whose readings
    /// on the paper's six steps equal the fixed 1 us and 10 us steps' (`tests/test_adaptive.py`,
    /// `tests/test_simulation.py`); on GMS its final and peak errors on those steps are below
    /// the fixed 10 us step's (`stepping/gms/adaptive/tests.rs`).
    #[default]
    Auto,
    /// The fixed sub-step of `SimulationConfig::substep` (ROS2; stick/slip steppers for the
    /// Coulomb and stiction-spring models). Every friction model; the reference of the tests.
    FixedStep,
    /// The exact stepper ([`ExactStepper`]): matrix exponentials and located mode switches,
    /// exact to round-off; the sub-step is not used. Only for
    /// [`Friction::StictionSpring`] and [`Friction::None`].
    Exact,
    /// The split step ([`crate::stepping::split`]): explicit mechanics, exact current and
    /// bristle relaxations for a predicted speed, at the fixed sub-step. Only for uniform
    /// [`Friction::LuGre`] and [`Friction::None`], and only where its stability bounds hold
    /// ([`crate::split::check_stable`]).
    Split,
    /// Error-controlled step lengths ([`crate::stepping::adaptive`]: RODAS3, or ROS2 where the
    /// contact varies with position):
    /// `SimulationConfig::step_tolerance` sets the local error allowed per step; steps are
    /// between [`crate::stepping::adaptive::MIN_STEP`] and [`crate::simulation::MAX_SUBSTEP`] (at most the sample
    /// period), the sub-step only sets the work budget (that of the fixed step). Only for
    /// the bristle models ([`Friction::LuGre`], [`Friction::ElastoPlastic`], uniform or
    /// modulated), [`Friction::Gms`] ([`crate::stepping::gms::adaptive`]: its element
    /// transitions located inside the steps) and [`Friction::None`].
    Adaptive,
}

impl Stepper {
    /// `"auto"`, `"fixed"`, `"exact"`, `"split"` or `"adaptive"`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "auto" => Ok(Stepper::Auto),
            "fixed" => Ok(Stepper::FixedStep),
            "exact" => Ok(Stepper::Exact),
            "split" => Ok(Stepper::Split),
            "adaptive" => Ok(Stepper::Adaptive),
            other => Err(Error::invalid_text(
                "stepper",
                format!("{other:?}"),
                "\"auto\", \"fixed\", \"exact\", \"split\" or \"adaptive\"",
            )),
        }
    }

    /// The name [`Stepper::from_name`] reads.
    pub fn name(&self) -> &'static str {
        match self {
            Stepper::Auto => "auto",
            Stepper::FixedStep => "fixed",
            Stepper::Exact => "exact",
            Stepper::Split => "split",
            Stepper::Adaptive => "adaptive",
        }
    }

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
    /// error names `stepper`, the model it refuses and the models it runs.
    pub fn check(&self, friction: &Friction) -> Result<()> {
        let stepper = self.resolve(friction);
        match refusal(stepper, friction) {
            None => Ok(()),
            Some(why) => Err(Error::invalid_text(
                "stepper",
                format!("{:?}", stepper.name()),
                format!("\"fixed\" for {why}: {}", runs_only(stepper)),
            )),
        }
    }

    /// [`Stepper::check`], and the split step's stability bounds for `plant` at the
    /// sub-step `h` used (s).
    pub fn check_plant(&self, plant: &Plant, h: f64) -> Result<()> {
        self.check(&plant.friction)?;
        if self.resolve(&plant.friction) == Stepper::Split {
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

/// What to do with the plant stepper [`with_stepper`] builds: [`simulate`] runs its loop on
/// it, [`crate::axis::Axis`] keeps it.
pub trait WithStepper {
    /// What comes back.
    type Output;
    /// Takes the stepper, monomorphised.
    fn with<S: PlantStepper + Send + Sync + 'static>(self, stepper: S) -> Self::Output;
}

/// The one stepper dispatch: builds the plant stepper of `config.stepper` for `plant` (both
/// checked) and hands it to `then`.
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
        let contact = match plant.friction {
            Friction::StictionSpring(m) => Some(m),
            _ => None,
        };
        return Ok(then.with(ExactStepper::new(
            plant,
            contact,
            1.0 / config.sample_rate,
            n,
        )?));
    }
    if stepper == Stepper::Adaptive {
        let run = |f| AdaptiveStepper::for_run(motor, f, config, g);
        return Ok(match plant.friction {
            Friction::LuGre(m) => match m.modulation(g) {
                None => then.with(AdaptiveStepper::for_run(motor, m.prepared(), config, g)),
                Some(md) => then.with(AdaptiveStepper::for_run(
                    motor,
                    m.prepared_with(md),
                    config,
                    g,
                )),
            },
            Friction::ElastoPlastic(m) => match m.modulation(g) {
                None => then.with(AdaptiveStepper::for_run(motor, m.prepared(), config, g)),
                Some(md) => then.with(AdaptiveStepper::for_run(
                    motor,
                    m.prepared_with(md),
                    config,
                    g,
                )),
            },
            Friction::Gms(m) => then.with(AdaptiveGmsStepper::for_run(motor, m, config, g)),
            _ => then.with(run(NoFriction)),
        });
    }
    if stepper == Stepper::Split {
        return Ok(match plant.friction {
            Friction::LuGre(m) => then.with(SplitStepper::new(motor, m.prepared(), h)),
            _ => then.with(SplitStepper::new(motor, NoFriction, h)),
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
        Friction::Gms(m) => then.with(GmsStepper::new(motor, m, h)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::{Coulomb, ElastoPlastic, FrictionVariation, Gms, LuGre, StictionSpring};

    const STEPPERS: [Stepper; 5] = [
        Stepper::Auto,
        Stepper::FixedStep,
        Stepper::Exact,
        Stepper::Split,
        Stepper::Adaptive,
    ];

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
        for stepper in STEPPERS {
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

    #[test]
    fn auto_is_the_adaptive_stepper_where_that_runs_the_model_else_the_fixed_step() {
        for (name, friction) in models() {
            let expected = if documented(Stepper::Adaptive, name) {
                Stepper::Adaptive
            } else {
                Stepper::FixedStep
            };
            assert_eq!(Stepper::Auto.resolve(&friction), expected, "{name}");
            for stepper in &STEPPERS[1..] {
                assert_eq!(stepper.resolve(&friction), *stepper);
            }
        }
    }
}
