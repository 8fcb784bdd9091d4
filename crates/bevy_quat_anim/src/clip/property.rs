//! Property tracks: a field of a component on an entity, found by names, animated like any
//! track. What the path names is resolved through Bevy's reflection, one piece of code for
//! the clip file's check and the binding's.

use bevy::color::{Color, LinearRgba};
use bevy::math::{Quat, Vec3};
use bevy::prelude::*;
use bevy::reflect::{TypeInfo, TypeRegistry};
use std::any::TypeId;

/// A field of a component on an entity under the root, by names: what a property track
/// animates (`CurveTarget::Property`). In code, [`property!`](crate::property) builds one
/// checked at compile time; in a clip file, `(entity: "lamp", component: "PointLight",
/// field: "intensity", …)`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PropertyPath {
    /// The entity's `Name`.
    pub entity: String,
    /// The component's short type path (`PointLight`), as reflection registers it.
    pub component: String,
    /// The field's path in the component: field names (or tuple indices) joined by `.`.
    pub field: String,
}

/// The value types a property track animates, and how many floats each is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PropertyKind {
    /// An `f32`.
    F32,
    /// A `Vec3`.
    Vec3,
    /// A `Quat` (x, y, z, w): blended by nlerp.
    Quat,
    /// A `Color`, written as linear RGBA.
    Color,
}

impl PropertyKind {
    /// The floats a value takes.
    #[must_use]
    pub fn width(self) -> usize {
        match self {
            Self::F32 => 1,
            Self::Vec3 => 3,
            Self::Quat | Self::Color => 4,
        }
    }

    /// Whether an additive layer's offset is defined for it (a sum): not for rotations.
    #[must_use]
    pub fn adds(self) -> bool {
        self != Self::Quat
    }

    fn of(type_id: TypeId) -> Option<Self> {
        [
            (TypeId::of::<f32>(), Self::F32),
            (TypeId::of::<Vec3>(), Self::Vec3),
            (TypeId::of::<Quat>(), Self::Quat),
            (TypeId::of::<Color>(), Self::Color),
        ]
        .into_iter()
        .find_map(|(id, kind)| (id == type_id).then_some(kind))
    }

    /// `value` (a reflected field of this kind) as floats, into `out`.
    pub(crate) fn read(self, value: &dyn PartialReflect, out: &mut [f32]) -> bool {
        let floats: [f32; 4] = match self {
            Self::F32 => value.try_downcast_ref::<f32>().map(|&v| [v, 0.0, 0.0, 0.0]),
            Self::Vec3 => value
                .try_downcast_ref::<Vec3>()
                .map(|v| v.extend(0.0).to_array()),
            Self::Quat => value.try_downcast_ref::<Quat>().map(|q| q.to_array()),
            Self::Color => value
                .try_downcast_ref::<Color>()
                .map(|c| c.to_linear().to_f32_array()),
        }
        .unwrap_or([f32::NAN; 4]);
        let n = self.width().min(out.len());
        out[..n].copy_from_slice(&floats[..n]);
        !floats[0].is_nan()
    }

    /// Writes `floats` into `value` (a reflected field of this kind): a rotation normalised
    /// (the blend's nlerp), a colour as linear RGBA.
    pub(crate) fn write(self, floats: &[f32], value: &mut dyn PartialReflect) -> bool {
        let at = |i: usize| floats.get(i).copied().unwrap_or(0.0);
        match self {
            Self::F32 => value.try_downcast_mut::<f32>().map(|v| *v = at(0)),
            Self::Vec3 => value
                .try_downcast_mut::<Vec3>()
                .map(|v| *v = Vec3::new(at(0), at(1), at(2))),
            Self::Quat => value.try_downcast_mut::<Quat>().map(|q| {
                let blended = Quat::from_xyzw(at(0), at(1), at(2), at(3));
                let length = blended.length();
                // A blend of opposite rotations has no direction: the field keeps its last.
                if length > 1e-6 && length.is_finite() {
                    *q = blended / length;
                }
            }),
            Self::Color => value
                .try_downcast_mut::<Color>()
                .map(|c| *c = Color::LinearRgba(LinearRgba::new(at(0), at(1), at(2), at(3)))),
        }
        .is_some()
    }
}

/// What a property path resolves to: the component's type and the field's kind.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ResolvedProperty {
    pub(crate) component: TypeId,
    pub(crate) kind: PropertyKind,
}

/// Resolves `component` and `field` through `registry`: a registered component (reflecting
/// `Component`) whose field path leads to an `f32`, `Vec3`, `Quat` or `Color`; else what is
/// wrong, in words.
pub(crate) fn resolve_property(
    registry: &TypeRegistry,
    component: &str,
    field: &str,
) -> Result<ResolvedProperty, String> {
    let registration = registry
        .get_with_short_type_path(component)
        .or_else(|| registry.get_with_type_path(component))
        .ok_or_else(|| {
            format!("unknown component {component:?} (not registered for reflection)")
        })?;
    if registration
        .data::<bevy::ecs::reflect::ReflectComponent>()
        .is_none()
    {
        return Err(format!("{component:?} does not reflect Component"));
    }
    let mut info: &TypeInfo = registration.type_info();
    let mut type_id = registration.type_id();
    let segments: Vec<&str> = field.split('.').collect();
    for (i, segment) in segments.iter().copied().enumerate() {
        let (id, next) = match info {
            TypeInfo::Struct(s) => s.field(segment).map(|f| (f.type_id(), f.type_info())),
            TypeInfo::TupleStruct(t) => segment
                .parse::<usize>()
                .ok()
                .and_then(|i| t.field_at(i))
                .map(|f| (f.type_id(), f.type_info())),
            _ => None,
        }
        .ok_or_else(|| format!("{component} has no field {field:?}"))?;
        type_id = id;
        match next.or_else(|| registry.get(id).map(|r| r.type_info())) {
            Some(next) => info = next,
            None if i + 1 == segments.len() => {}
            None => return Err(format!("{component}.{field}: its type is not reflected")),
        }
    }
    let kind = PropertyKind::of(type_id).ok_or_else(|| {
        let ty = registry
            .get(type_id)
            .map_or("type that is not reflected", |r| r.type_info().type_path());
        format!("{component}.{field} is a {ty}: properties animate f32, Vec3, Quat and Color")
    })?;
    Ok(ResolvedProperty {
        component: registration.type_id(),
        kind,
    })
}

/// The [`CurveTarget`](crate::CurveTarget) of a component's field on the entity called
/// `entity`, the field checked at compile time: `property!("lamp", PointLight, intensity)`,
/// or a nested field, `property!("sign", Transform, rotation)`.
#[macro_export]
macro_rules! property {
    ($entity:expr, $component:ty, $($field:ident).+) => {{
        // Fails to compile where the component has no such field.
        let _checked = |c: &$component| {
            let _ = &c.$($field).+;
        };
        $crate::CurveTarget::property::<$component>(
            $entity,
            [$(stringify!($field)),+].join("."),
        )
    }};
}
