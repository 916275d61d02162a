//! [`Slot`]: where a described field lives in a value, and the generic walks over a
//! description: the flat fields of a type, the numeric (sweepable) paths of a value and the
//! range checks.

use super::{Choice, Described, Entry, Field};
use crate::error::Result;

/// A mutable view of one field of a parameter value.
pub enum Slot<'a> {
    Real(&'a mut f64),
    Seed(&'a mut u64),
    Count(&'a mut usize),
    Choice(&'a mut dyn ChoiceSlot),
    Sequence(&'a mut Vec<f64>),
    Optional(&'a mut dyn OptionalSlot),
    Nested(&'a mut dyn DynDescribed),
    Model(&'a mut dyn ModelSlot),
}

/// A described value behind a pointer (the object-safe face of [`Described`]).
pub trait DynDescribed {
    /// [`Described::KIND`].
    fn kind(&self) -> &'static str;
    /// [`Described::FIELDS`].
    fn fields(&self) -> &'static [Field];
    /// [`Described::slot`].
    fn slot_dyn(&mut self, name: &str) -> Option<Slot<'_>>;
}

impl<T: Described> DynDescribed for T {
    fn kind(&self) -> &'static str {
        T::KIND
    }
    fn fields(&self) -> &'static [Field] {
        T::FIELDS
    }
    fn slot_dyn(&mut self, name: &str) -> Option<Slot<'_>> {
        self.slot(name)
    }
}

/// A named choice behind a pointer.
pub trait ChoiceSlot {
    /// The current name.
    fn current(&self) -> &'static str;
    /// Sets the choice named `name`; an error names `field`.
    fn set(&mut self, name: &str, field: &str) -> Result<()>;
}

impl<T: Choice> ChoiceSlot for T {
    fn current(&self) -> &'static str {
        self.name()
    }
    fn set(&mut self, name: &str, field: &str) -> Result<()> {
        *self = T::from_name_in(name, field)?;
        Ok(())
    }
}

/// An optional parameter object behind a pointer.
pub trait OptionalSlot {
    /// The object, if present.
    fn present(&mut self) -> Option<&mut dyn DynDescribed>;
    /// Removes it.
    fn clear(&mut self);
    /// Makes it present (from its template when absent) and returns it.
    fn fill(&mut self) -> &mut dyn DynDescribed;
}

impl<T: Described> OptionalSlot for Option<T> {
    fn present(&mut self) -> Option<&mut dyn DynDescribed> {
        self.as_mut().map(|t| t as &mut dyn DynDescribed)
    }
    fn clear(&mut self) {
        *self = None;
    }
    fn fill(&mut self) -> &mut dyn DynDescribed {
        self.get_or_insert_with(T::template)
    }
}

/// One of several parameter types behind a pointer.
pub trait ModelSlot {
    /// The current kind (`"none"` for no model).
    fn model_kind(&self) -> &'static str;
    /// Every kind and its fields ([`Models::KINDS`]).
    fn kinds(&self) -> &'static [(&'static str, &'static [Field])];
    /// Replaces the value by the template of `kind`; an error names `field` and the kinds.
    fn set_kind(&mut self, kind: &str, field: &str) -> Result<()>;
    /// The model, unless the kind is "none".
    fn model(&mut self) -> Option<&mut dyn DynDescribed>;
}

/// Every real, seed and count field of `fields` with the optional, nested and model parts
/// expanded as they are in `value`: `(dotted name, field)`, in description order.
fn walk(
    value: &mut dyn DynDescribed,
    fields: &'static [Field],
    prefix: &str,
    out: &mut Vec<(String, &'static Field)>,
) {
    for field in fields {
        let name = format!("{prefix}{}", field.name);
        match field.entry {
            Entry::Real { .. } | Entry::Seed { .. } | Entry::Count { .. } => {
                out.push((name, field))
            }
            Entry::Choice { .. } | Entry::Sequence { .. } => {}
            Entry::Flatten(inner) => walk(value, inner, prefix, out),
            Entry::Optional { .. } | Entry::Nested { .. } | Entry::Model { .. } => {
                let child: Option<&mut dyn DynDescribed> = match value.slot_dyn(field.name) {
                    Some(Slot::Optional(o)) => o.present(),
                    Some(Slot::Nested(n)) => Some(n),
                    Some(Slot::Model(m)) => m.model(),
                    _ => None,
                };
                if let Some(child) = child {
                    let fields = child.fields();
                    walk(child, fields, &format!("{name}."), out);
                }
            }
        }
    }
}

/// The numeric (sweepable) paths of `value`: every real, seed and count field, dotted
/// (`friction.variation.seed`), through the parts that `value` has.
pub fn numeric_paths<T: Described>(value: &T) -> Vec<(String, &'static Field)> {
    let mut copy = value.clone();
    let mut out = Vec::new();
    walk(&mut copy, T::FIELDS, "", &mut out);
    out
}

/// The fields of `fields` with every [`Entry::Flatten`] expanded: a type's fields as Python
/// sees them.
pub fn flat_fields(fields: &'static [Field]) -> Vec<&'static Field> {
    let mut out = Vec::new();
    for field in fields {
        match field.entry {
            Entry::Flatten(inner) => out.extend(flat_fields(inner)),
            _ => out.push(field),
        }
    }
    out
}

/// Checks every real and count field of `value` itself (its flattened parts included, its
/// optional, nested and model parts not: those check themselves) against its range; the
/// error names `<owner>.<field>` (built only for a field out of range: a run checks its
/// parameters on every call).
pub fn check_fields<T: Described>(value: &T, owner: &str) -> Result<()> {
    let mut copy = value.clone();
    check_in(&mut copy, T::FIELDS, owner)
}

/// [`check_fields`] over `fields` (a type's own or a flattened part's) of `value`.
fn check_in(value: &mut dyn DynDescribed, fields: &'static [Field], owner: &str) -> Result<()> {
    for field in fields {
        if let Entry::Flatten(inner) = field.entry {
            check_in(value, inner, owner)?;
            continue;
        }
        let name = || format!("{owner}.{}", field.name);
        match (field.entry, value.slot_dyn(field.name)) {
            (Entry::Real { unit, range, .. }, Some(Slot::Real(x))) if !range.contains(*x) => {
                range.check(&name(), *x, unit)?
            }
            (Entry::Count { range, .. }, Some(Slot::Count(n))) if !range.contains(*n as f64) => {
                range.check_integer(&name(), *n as u64)?
            }
            _ => {}
        }
    }
    Ok(())
}
