//! The `serde` feature: elements and tangents round-trip through JSON
//! exactly (serde_json writes the shortest decimal that reads back to the
//! same float, and reads it back exactly with `float_roundtrip`).

use lie_groups::testing::Sampled;
use lie_groups::{GA, GS, GT, LieGroup, Power, Rn, SO3};
use proptest::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

fn round_trip<V: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(value: &V) {
    let json = serde_json::to_string(value).unwrap();
    let back: V = serde_json::from_str(&json).unwrap();
    assert_eq!(&back, value, "through {json}");
}

fn element_and_tangent<G: LieGroup + Serialize + DeserializeOwned>(g: &G)
where
    G::Tangent: Serialize + DeserializeOwned,
{
    round_trip(g);
    round_trip(&g.log());
}

proptest! {
    #[test]
    fn so3_round_trips(r in SO3::<f64>::uniform(), s in SO3::<f32>::uniform()) {
        element_and_tangent(&r);
        element_and_tangent(&s);
    }

    #[test]
    fn ga_and_gs_round_trip(a in GA::<f64>::uniform(), b in GA::<f32>::uniform(), s in GS::<f64>::uniform()) {
        element_and_tangent(&a);
        element_and_tangent(&b);
        element_and_tangent(&s);
    }

    #[test]
    fn products_powers_and_vectors_round_trip(
        g in GT::<f64>::uniform(),
        h in GT::<f32>::uniform(),
        mesh in Power::<GT<f64>>::uniform(),
        v in Rn::<f64>::uniform(),
    ) {
        element_and_tangent(&g);
        element_and_tangent(&h);
        element_and_tangent(&mesh);
        element_and_tangent(&v);
    }
}

#[test]
fn hard_values_round_trip() {
    // Subnormal, huge and negative-zero coordinates keep their bits.
    for x in [1e-310f64, 5e-324, 1e300, -0.0, 0.1 + 0.2] {
        let g = GA::new_unchecked(x, 2.0);
        let json = serde_json::to_string(&g).unwrap();
        let back: GA = serde_json::from_str(&json).unwrap();
        assert_eq!(back.u().to_bits(), x.to_bits(), "through {json}");
    }
}

#[test]
fn deserialized_elements_are_unchecked_and_validate_reports_them() {
    // Like the `*_unchecked` constructors: a JSON element outside the group
    // reads, and `validate` names what is wrong.
    let bad: GA = serde_json::from_str(r#"{"u":0.0,"v":-1.0}"#).unwrap();
    assert!(bad.validate().is_err());
    let not_a_number = serde_json::from_str::<GS>(r#"{"scale":null}"#);
    assert!(not_a_number.is_err());
}

proptest! {
    #[test]
    fn rigid_groups_round_trip(
        a in lie_groups::SO2::<f64>::uniform(),
        b in lie_groups::SE2::<f32>::uniform(),
        c in lie_groups::SE3::<f64>::uniform(),
        d in lie_groups::Sim3::<f64>::uniform(),
        e in lie_groups::SE23::<f32>::uniform(),
    ) {
        element_and_tangent(&a);
        element_and_tangent(&b);
        element_and_tangent(&c);
        element_and_tangent(&d);
        element_and_tangent(&e);
    }
}

#[test]
fn rigid_motions_keep_their_field_names_and_debug_form() {
    // One generic type behind the aliases, but each keeps the fields (and
    // the `Debug` form) it had as a struct of its own.
    use lie_groups::{FixedLieGroup, SE2, SE3, SE23, SO2};
    use nalgebra::{Vector2, Vector3};
    let t = Vector3::new(1.0, 2.0, 3.0);
    let se3 = SE3::new_unchecked(SO3::identity(), t);
    let json = serde_json::to_string(&se3).unwrap();
    assert!(json.starts_with(r#"{"rotation":{"#), "{json}");
    assert!(json.ends_with(r#""translation":[1.0,2.0,3.0]}"#), "{json}");
    assert!(format!("{se3:?}").starts_with("SE3 { rotation: SO3 {"));
    let se23 = SE23::new_unchecked(SO3::identity(), t, -t);
    let json = serde_json::to_string(&se23).unwrap();
    assert!(
        json.ends_with(r#""position":[1.0,2.0,3.0],"velocity":[-1.0,-2.0,-3.0]}"#),
        "{json}"
    );
    let se2 = SE2::new_unchecked(SO2::identity(), Vector2::new(4.0, 5.0));
    let json = serde_json::to_string(&se2).unwrap();
    assert!(json.ends_with(r#""translation":[4.0,5.0]}"#), "{json}");
    assert!(serde_json::from_str::<SE3>(r#"{"rotation":{"matrix":[1,0,0,0,1,0,0,0,1]}}"#).is_err());
}
