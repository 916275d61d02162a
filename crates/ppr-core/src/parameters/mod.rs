//! Parameter descriptions: each parameter type of the core (the plant, the sensor, every
//! friction model and controller) describes its fields once, with [`describe!`](crate::describe):
//! the public name, the unit, the allowed [`Range`], a one-line doc and the kind of slot
//! (a real, an integer seed or count, a named choice, a nested parameter object).
//!
//! Everything else reads that one description: the range checks of `validate`
//! ([`check_fields`]), the sweep paths of [`crate::monte_carlo::paths`] (every real, seed and
//! count field is sweepable), the bindings' conversion from and to Python objects, the units
//! table and the TOML keys of the Python package (`_core.parameter_description`).
//!
//! **One shape, flat.** A type may compose another (LuGre's `levels`, the elasto-plastic
//! model's `contact`, a compensator's `pid` or `base`); the description marks such a field
//! [`Entry::Flatten`], so its fields appear at the owner's level, as they do in Python
//! (`plant.friction.static_forward`, `controller.kp`). Objects that are objects in Python
//! too (`plant.sensor`, `plant.friction`, `plant.friction.variation`) are
//! [`Entry::Nested`], [`Entry::Model`] or [`Entry::Optional`].

mod describe;
mod range;
mod slot;

pub use range::Range;
pub use slot::{ChoiceSlot, DynDescribed, ModelSlot, OptionalSlot, Slot};
pub use slot::{check_fields, flat_fields, numeric_paths};

use crate::error::Result;

/// One field of a parameter type.
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// The public name (the Rust and the Python field name).
    pub name: &'static str,
    /// What the field holds.
    pub entry: Entry,
}

/// What a [`Field`] holds.
#[derive(Debug, Clone, Copy)]
pub enum Entry {
    /// A real number in `unit` ("1": dimensionless), accepted in `range`.
    Real {
        unit: &'static str,
        range: Range,
        doc: &'static str,
    },
    /// A 64-bit seed of a random stream (any value).
    Seed { doc: &'static str },
    /// A count (an integer) in `range`.
    Count { range: Range, doc: &'static str },
    /// One of `names`.
    Choice {
        names: &'static [&'static str],
        doc: &'static str,
    },
    /// A sequence of finite reals in `unit` (the open-loop voltages).
    Sequence {
        unit: &'static str,
        doc: &'static str,
    },
    /// The fields of another type, at this type's level (see the module notes).
    Flatten(&'static [Field]),
    /// A parameter object of kind `kind`, or none.
    Optional {
        kind: &'static str,
        fields: &'static [Field],
        doc: &'static str,
    },
    /// A parameter object of kind `kind`.
    Nested {
        kind: &'static str,
        fields: &'static [Field],
        doc: &'static str,
    },
    /// One of several parameter types (`kinds`: name and fields; a kind without fields is
    /// "none").
    Model {
        kinds: &'static [(&'static str, &'static [Field])],
        doc: &'static str,
    },
}

/// A parameter type with a description (implemented by [`describe!`](crate::describe)).
pub trait Described: Clone + 'static {
    /// The type's name in Python (`_kind`) and in files: `"lugre"`, `"plant"`, `"ppr"`.
    const KIND: &'static str;
    /// Its fields, in the order of the Python dataclass.
    const FIELDS: &'static [Field];
    /// A valid value to fill in (the bindings build from it, then set every field).
    fn template() -> Self;
    /// The slot of the field `name`, which may be dotted (`variation.seed`), and may be a
    /// field of a flattened part (`static_forward` of LuGre's `levels`).
    fn slot(&mut self, name: &str) -> Option<Slot<'_>>;
}

/// A named choice (an enum of rules): its names and their reading.
pub trait Choice: Copy + 'static {
    /// Every name, in a fixed order.
    const NAMES: &'static [&'static str];
    /// The choice named `name`; an error naming `field` lists [`Choice::NAMES`].
    fn from_name_in(name: &str, field: &str) -> Result<Self>;
    /// Its name.
    fn name(&self) -> &'static str;
}

/// A type that is one of several parameter types (an enum of models).
pub trait Models: 'static {
    /// Each kind's name and fields; a kind without fields (`"none"`) holds nothing.
    const KINDS: &'static [(&'static str, &'static [Field])];
}

/// Implements [`Choice`] for an enum from its variants and names, with `from_name` (the
/// error naming `field`) and `name`.
#[macro_export]
macro_rules! choice {
    ($ty:ident, $field:literal { $( $variant:ident = $name:literal ),+ $(,)? }) => {
        impl $crate::parameters::Choice for $ty {
            const NAMES: &'static [&'static str] = &[$($name),+];
            fn from_name_in(name: &str, field: &str) -> $crate::error::Result<Self> {
                match name {
                    $( $name => Ok($ty::$variant), )+
                    other => Err($crate::error::Error::invalid_text(
                        field,
                        format!("{other:?}"),
                        format!(
                            "one of {}",
                            <Self as $crate::parameters::Choice>::NAMES
                                .iter()
                                .map(|n| format!("'{n}'"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )),
                }
            }
            fn name(&self) -> &'static str {
                match self {
                    $( $ty::$variant => $name, )+
                }
            }
        }
        impl $ty {
            #[doc = concat!("The rule named `name` (an error names `", $field, "`).")]
            pub fn from_name(name: &str) -> $crate::error::Result<Self> {
                <Self as $crate::parameters::Choice>::from_name_in(name, $field)
            }
            /// The name [`Self::from_name`] reads.
            pub fn name(&self) -> &'static str {
                <Self as $crate::parameters::Choice>::name(self)
            }
        }
    };
}

/// Whether the described `field` holds `name` (itself, a dotted name inside it, or, for a
/// flattened part, one of that part's fields).
pub fn field_matches(field: &Field, name: &str) -> bool {
    match field.entry {
        Entry::Flatten(inner) => inner.iter().any(|f| field_matches(f, name)),
        _ => {
            name == field.name
                || name
                    .strip_prefix(field.name)
                    .is_some_and(|rest| rest.starts_with('.'))
        }
    }
}
