//! Serde for [`Rigid`] in the derived form of a struct with the fields of
//! [`RotationGroup::NAMED_MOTIONS`]: `{"rotation": .., "translation": ..}` for
//! SE(3), `{"rotation", "position", "velocity"}` for SE_2(3), as before the
//! groups were one type. Deserialized elements are unchecked.

use super::{Rigid, RotationGroup};
use nalgebra::SVector;
use serde::de::{self, Deserialize, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::ser::{Serialize, SerializeStruct, Serializer};
use std::marker::PhantomData;

impl<R, const N: usize, const K: usize, const D: usize, const M: usize> Serialize
    for Rigid<R, N, K, D, M>
where
    R: RotationGroup<N> + Serialize,
    SVector<R::Scalar, N>: Serialize,
{
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let names = super::motion_names::<R, N>(K);
        let mut s = serializer.serialize_struct(names.group, K + 1)?;
        s.serialize_field(names.fields[0], &self.rotation)?;
        for (name, c) in names.fields[1..].iter().zip(&self.columns) {
            s.serialize_field(name, c)?;
        }
        s.end()
    }
}

struct RigidVisitor<R, const N: usize, const K: usize, const D: usize, const M: usize>(
    PhantomData<R>,
);

/// The parts read so far: the rotation and the columns, by field index.
type Parts<R, const N: usize, const K: usize> = (
    Option<R>,
    [Option<SVector<<R as crate::LieGroup>::Scalar, N>>; K],
);

impl<'de, R, const N: usize, const K: usize, const D: usize, const M: usize> Visitor<'de>
    for RigidVisitor<R, N, K, D, M>
where
    R: RotationGroup<N> + Deserialize<'de>,
    SVector<R::Scalar, N>: Deserialize<'de>,
{
    type Value = Rigid<R, N, K, D, M>;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "struct {}", super::motion_names::<R, N>(K).group)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let missing = |i| de::Error::invalid_length(i, &self);
        let rotation = seq.next_element()?.ok_or_else(|| missing(0))?;
        let mut columns = [SVector::zeros(); K];
        for (k, c) in columns.iter_mut().enumerate() {
            *c = seq.next_element()?.ok_or_else(|| missing(k + 1))?;
        }
        Ok(Rigid::from_parts_unchecked(rotation, columns))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let fields = super::motion_names::<R, N>(K).fields;
        let mut parts: Parts<R, N, K> = (None, [None; K]);
        while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
            match fields.iter().position(|f| *f == key) {
                Some(0) if parts.0.is_some() => return Err(de::Error::duplicate_field(fields[0])),
                Some(0) => parts.0 = Some(map.next_value()?),
                Some(i) if parts.1[i - 1].is_some() => {
                    return Err(de::Error::duplicate_field(fields[i]));
                }
                Some(i) => parts.1[i - 1] = Some(map.next_value()?),
                None => {
                    map.next_value::<IgnoredAny>()?;
                }
            }
        }
        let rotation = parts.0.ok_or_else(|| de::Error::missing_field(fields[0]))?;
        let mut columns = [SVector::zeros(); K];
        for (k, c) in columns.iter_mut().enumerate() {
            *c = parts.1[k].ok_or_else(|| de::Error::missing_field(fields[k + 1]))?;
        }
        Ok(Rigid::from_parts_unchecked(rotation, columns))
    }
}

impl<'de, R, const N: usize, const K: usize, const D: usize, const M: usize> Deserialize<'de>
    for Rigid<R, N, K, D, M>
where
    R: RotationGroup<N> + Deserialize<'de>,
    SVector<R::Scalar, N>: Deserialize<'de>,
{
    fn deserialize<De: Deserializer<'de>>(deserializer: De) -> Result<Self, De::Error> {
        let names = super::motion_names::<R, N>(K);
        deserializer.deserialize_struct(names.group, names.fields, RigidVisitor(PhantomData))
    }
}
