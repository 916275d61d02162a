//! [`ControllerSpec`] as one of several described controllers: its kinds for the parameter
//! descriptions ([`crate::parameters`]), each kind's template, and the parameters behind it.
//! The open-loop controller's parameters are its voltage sequence.

use super::{
    AntiHuntPidParams, ControllerSpec, DitherPidParams, ImpulsiveParams, LuGreObserverPidParams,
    PidParams, PprParams, VariablePprParams,
};
use crate::error::Result;
use crate::friction::described::unknown_kind;
use crate::parameters::{Described, DynDescribed, Entry, Field, ModelSlot, Models, Slot};

/// The open-loop controller: a voltage sequence played one value per sample.
impl Described for Vec<f64> {
    const KIND: &'static str = "open_loop";
    const FIELDS: &'static [Field] = &[Field {
        name: "voltages",
        entry: Entry::Sequence {
            unit: "V",
            doc: "the voltages, one per sample, the last one held",
        },
    }];
    fn template() -> Self {
        vec![0.0]
    }
    fn slot(&mut self, name: &str) -> Option<Slot<'_>> {
        (name == "voltages").then_some(Slot::Sequence(self))
    }
}

impl Models for ControllerSpec {
    const KINDS: &'static [(&'static str, &'static [Field])] = &[
        (PidParams::KIND, PidParams::FIELDS),
        (PprParams::KIND, PprParams::FIELDS),
        (<Vec<f64>>::KIND, <Vec<f64>>::FIELDS),
        (VariablePprParams::KIND, VariablePprParams::FIELDS),
        (ImpulsiveParams::KIND, ImpulsiveParams::FIELDS),
        (AntiHuntPidParams::KIND, AntiHuntPidParams::FIELDS),
        (LuGreObserverPidParams::KIND, LuGreObserverPidParams::FIELDS),
        (DitherPidParams::KIND, DitherPidParams::FIELDS),
    ];
}

impl ModelSlot for ControllerSpec {
    fn model_kind(&self) -> &'static str {
        let mut copy = self.clone();
        copy.model().map(|m| m.kind()).unwrap_or("none")
    }

    fn kinds(&self) -> &'static [(&'static str, &'static [Field])] {
        Self::KINDS
    }

    fn set_kind(&mut self, kind: &str, field: &str) -> Result<()> {
        *self = match kind {
            PidParams::KIND => ControllerSpec::Pid(PidParams::template()),
            PprParams::KIND => ControllerSpec::Ppr(PprParams::template()),
            "open_loop" => ControllerSpec::OpenLoop(<Vec<f64>>::template()),
            VariablePprParams::KIND => ControllerSpec::VariablePpr(VariablePprParams::template()),
            ImpulsiveParams::KIND => ControllerSpec::Impulsive(ImpulsiveParams::template()),
            AntiHuntPidParams::KIND => ControllerSpec::AntiHuntPid(AntiHuntPidParams::template()),
            LuGreObserverPidParams::KIND => {
                ControllerSpec::LuGreObserverPid(LuGreObserverPidParams::template())
            }
            DitherPidParams::KIND => ControllerSpec::DitherPid(DitherPidParams::template()),
            other => return Err(unknown_kind(field, other, Self::KINDS)),
        };
        Ok(())
    }

    fn model(&mut self) -> Option<&mut dyn DynDescribed> {
        Some(match self {
            ControllerSpec::Pid(p) => p,
            ControllerSpec::Ppr(p) => p,
            ControllerSpec::OpenLoop(v) => v,
            ControllerSpec::VariablePpr(p) => p,
            ControllerSpec::Impulsive(p) => p,
            ControllerSpec::AntiHuntPid(p) => p,
            ControllerSpec::LuGreObserverPid(p) => p,
            ControllerSpec::DitherPid(p) => p,
        })
    }
}
