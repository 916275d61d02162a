//! The [`describe!`](crate::describe) macro: a parameter type's one description.

/// Describes the fields of a parameter struct once: implements
/// [`Described`](crate::parameters::Described) (kind, fields, template, slots) and checks at
/// compile time that every field of the struct is described.
///
/// ```ignore
/// describe! {
///     Sensor: "sensor", template = Sensor::paper();
///     resolution: real { unit: "mm", range: Range::non_negative(), doc: "quantisation step" },
///     noise_std: real { unit: "mm", range: Range::non_negative(), doc: "noise before quantisation" },
/// }
/// ```
///
/// Field kinds: `real { unit, range, doc }`, `seed { doc }`, `count { range, doc }`,
/// `choice(Type) { doc }`, `sequence { unit, doc }`, `flatten(Type)`,
/// `optional(Type) { doc }`, `nested(Type) { doc }`, `model(Type) { doc }`.
#[macro_export]
macro_rules! describe {
    (
        $ty:ident : $kind:literal, template = $template:expr;
        $( $field:ident : $what:ident $( ( $arg:ty ) )? $( { $($spec:tt)* } )? ),* $(,)?
    ) => {
        impl $crate::parameters::Described for $ty {
            const KIND: &'static str = $kind;
            const FIELDS: &'static [$crate::parameters::Field] = &[
                $( $crate::parameters::Field {
                    name: stringify!($field),
                    entry: $crate::describe!(@entry $what $( ($arg) )? $( { $($spec)* } )?),
                } ),*
            ];
            fn template() -> Self {
                $template
            }
            #[allow(unused_variables)]
            fn slot(&mut self, name: &str) -> Option<$crate::parameters::Slot<'_>> {
                $( $crate::describe!(@slot self, name, $field, $what $( ($arg) )?); )*
                None
            }
        }
        // every field of the struct is described (no `..`: a field left out fails to compile)
        const _: fn(&$ty) = |value: &$ty| {
            let $ty { $( $field: _ ),* } = value;
        };
    };

    (@entry real { unit: $unit:expr, range: $range:expr, doc: $doc:expr $(,)? }) => {
        $crate::parameters::Entry::Real { unit: $unit, range: $range, doc: $doc }
    };
    (@entry seed { doc: $doc:expr $(,)? }) => {
        $crate::parameters::Entry::Seed { doc: $doc }
    };
    (@entry count { range: $range:expr, doc: $doc:expr $(,)? }) => {
        $crate::parameters::Entry::Count { range: $range, doc: $doc }
    };
    (@entry choice ($t:ty) { doc: $doc:expr $(,)? }) => {
        $crate::parameters::Entry::Choice {
            names: <$t as $crate::parameters::Choice>::NAMES,
            doc: $doc,
        }
    };
    (@entry sequence { unit: $unit:expr, doc: $doc:expr $(,)? }) => {
        $crate::parameters::Entry::Sequence { unit: $unit, doc: $doc }
    };
    (@entry flatten ($t:ty)) => {
        $crate::parameters::Entry::Flatten(<$t as $crate::parameters::Described>::FIELDS)
    };
    (@entry optional ($t:ty) { doc: $doc:expr $(,)? }) => {
        $crate::parameters::Entry::Optional {
            kind: <$t as $crate::parameters::Described>::KIND,
            fields: <$t as $crate::parameters::Described>::FIELDS,
            doc: $doc,
        }
    };
    (@entry nested ($t:ty) { doc: $doc:expr $(,)? }) => {
        $crate::parameters::Entry::Nested {
            kind: <$t as $crate::parameters::Described>::KIND,
            fields: <$t as $crate::parameters::Described>::FIELDS,
            doc: $doc,
        }
    };
    (@entry model ($t:ty) { doc: $doc:expr $(,)? }) => {
        $crate::parameters::Entry::Model {
            kinds: <$t as $crate::parameters::Models>::KINDS,
            doc: $doc,
        }
    };

    (@slot $s:ident, $n:ident, $f:ident, real) => {
        if $n == stringify!($f) {
            return Some($crate::parameters::Slot::Real(&mut $s.$f));
        }
    };
    (@slot $s:ident, $n:ident, $f:ident, seed) => {
        if $n == stringify!($f) {
            return Some($crate::parameters::Slot::Seed(&mut $s.$f));
        }
    };
    (@slot $s:ident, $n:ident, $f:ident, count) => {
        if $n == stringify!($f) {
            return Some($crate::parameters::Slot::Count(&mut $s.$f));
        }
    };
    (@slot $s:ident, $n:ident, $f:ident, choice ($t:ty)) => {
        if $n == stringify!($f) {
            return Some($crate::parameters::Slot::Choice(&mut $s.$f));
        }
    };
    (@slot $s:ident, $n:ident, $f:ident, sequence) => {
        if $n == stringify!($f) {
            return Some($crate::parameters::Slot::Sequence(&mut $s.$f));
        }
    };
    (@slot $s:ident, $n:ident, $f:ident, flatten ($t:ty)) => {
        if <$t as $crate::parameters::Described>::FIELDS.iter().any(|x| {
            $crate::parameters::field_matches(x, $n)
        }) {
            return $crate::parameters::Described::slot(&mut $s.$f, $n);
        }
    };
    (@slot $s:ident, $n:ident, $f:ident, optional ($t:ty)) => {
        if $n == stringify!($f) {
            return Some($crate::parameters::Slot::Optional(&mut $s.$f));
        }
        if let Some(rest) = $n.strip_prefix(concat!(stringify!($f), ".")) {
            return $s.$f.as_mut().and_then(|c| $crate::parameters::Described::slot(c, rest));
        }
    };
    (@slot $s:ident, $n:ident, $f:ident, nested ($t:ty)) => {
        if $n == stringify!($f) {
            return Some($crate::parameters::Slot::Nested(&mut $s.$f));
        }
        if let Some(rest) = $n.strip_prefix(concat!(stringify!($f), ".")) {
            return $crate::parameters::Described::slot(&mut $s.$f, rest);
        }
    };
    (@slot $s:ident, $n:ident, $f:ident, model ($t:ty)) => {
        if $n == stringify!($f) {
            return Some($crate::parameters::Slot::Model(&mut $s.$f));
        }
        if let Some(rest) = $n.strip_prefix(concat!(stringify!($f), ".")) {
            return $crate::parameters::ModelSlot::model(&mut $s.$f)
                .and_then(|m| m.slot_dyn(rest));
        }
    };
}
