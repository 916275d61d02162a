//! [`Friction`] as one of several described models: its kinds for the parameter
//! descriptions ([`crate::parameters`]), each kind's template, and the model behind it.

use super::{Coulomb, ElastoPlastic, Friction, Gms, LuGre, StictionSpring};
use crate::error::{Error, Result};
use crate::parameters::{Described, DynDescribed, Field, ModelSlot, Models};

impl Models for Friction {
    const KINDS: &'static [(&'static str, &'static [Field])] = &[
        ("none", &[]),
        (LuGre::KIND, LuGre::FIELDS),
        (ElastoPlastic::KIND, ElastoPlastic::FIELDS),
        (Coulomb::KIND, Coulomb::FIELDS),
        (StictionSpring::KIND, StictionSpring::FIELDS),
        (Gms::KIND, Gms::FIELDS),
    ];
}

impl ModelSlot for Friction {
    fn model_kind(&self) -> &'static str {
        match self {
            Friction::None => "none",
            Friction::LuGre(_) => LuGre::KIND,
            Friction::ElastoPlastic(_) => ElastoPlastic::KIND,
            Friction::Coulomb(_) => Coulomb::KIND,
            Friction::StictionSpring(_) => StictionSpring::KIND,
            Friction::Gms(_) => Gms::KIND,
        }
    }

    fn kinds(&self) -> &'static [(&'static str, &'static [Field])] {
        Self::KINDS
    }

    fn set_kind(&mut self, kind: &str, field: &str) -> Result<()> {
        *self = match kind {
            "none" => Friction::None,
            LuGre::KIND => Friction::LuGre(LuGre::template()),
            ElastoPlastic::KIND => Friction::ElastoPlastic(ElastoPlastic::template()),
            Coulomb::KIND => Friction::Coulomb(Coulomb::template()),
            StictionSpring::KIND => Friction::StictionSpring(StictionSpring::template()),
            Gms::KIND => Friction::Gms(Gms::template()),
            other => return Err(unknown_kind(field, other, Self::KINDS)),
        };
        Ok(())
    }

    fn model(&mut self) -> Option<&mut dyn DynDescribed> {
        match self {
            Friction::None => None,
            Friction::LuGre(m) => Some(m),
            Friction::ElastoPlastic(m) => Some(m),
            Friction::Coulomb(m) => Some(m),
            Friction::StictionSpring(m) => Some(m),
            Friction::Gms(m) => Some(m),
        }
    }
}

/// The error for a kind that `kinds` does not hold; it names `field` and lists them.
pub(crate) fn unknown_kind(
    field: &str,
    kind: &str,
    kinds: &[(&'static str, &'static [Field])],
) -> Error {
    let names: Vec<String> = kinds.iter().map(|(k, _)| format!("'{k}'")).collect();
    Error::invalid_text(
        field,
        format!("{kind:?}"),
        format!("a kind of {field}: one of {}", names.join(", ")),
    )
}
