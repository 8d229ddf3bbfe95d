//! The group-law suite on every group of the crate, in f64 and f32: once on
//! random cases mixed with all the group's hard places, and once on each
//! named sample set alone (near zero, near pi, each side of every branch
//! threshold, large), so that a failure names the set it came from.

use lie_groups::testing::{LawSuite, SampleSet, Sampled};
use lie_groups::{GA, GS, GT, Power, Product, Rigid, Rn, SE2, SE3, SE23, SO2, SO3, Sim3};

/// Every law at each tangent of each set the group has (deterministically,
/// no random cases), all sets checked and every failing one named; the sets
/// not listed must be empty for the group.
fn run_sample_sets<G: Sampled>(sets: &[SampleSet])
where
    G::Tangent: 'static,
    G::Point: 'static,
{
    let mut failures = Vec::new();
    for set in SampleSet::ALL {
        let tangents = G::sample_set(set);
        if !sets.contains(&set) {
            assert!(tangents.is_empty(), "{set:?} is not listed but has samples");
            continue;
        }
        assert!(!tangents.is_empty(), "{set:?} has no samples");
        if let Err(violation) = LawSuite::<G>::for_sample_set(set).with_cases(0).run() {
            failures.push(format!("sample set {set:?}: {violation}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

macro_rules! law_tests {
    ($($name:ident: $group:ty => [$($set:ident),*],)*) => {$(
        mod $name {
            use super::*;

            #[test]
            fn laws() {
                if let Err(violation) = LawSuite::<$group>::for_group().run() {
                    panic!("{violation}");
                }
            }

            #[test]
            fn sample_sets() {
                run_sample_sets::<$group>(&[$(SampleSet::$set),*]);
            }
        }
    )*};
}

law_tests! {
    so3_f64: SO3<f64> => [NearZero, NearPi, Thresholds],
    so3_f32: SO3<f32> => [NearZero, NearPi, Thresholds],
    ga_f64: GA<f64> => [NearZero, Thresholds],
    ga_f32: GA<f32> => [NearZero, Thresholds],
    gs_f64: GS<f64> => [NearZero, Large],
    gs_f32: GS<f32> => [NearZero, Large],
    gt_f64: GT<f64> => [NearZero, NearPi, Thresholds, Large],
    gt_f32: GT<f32> => [NearZero, NearPi, Thresholds, Large],
    similarity_f64: Product<GA<f64>, GS<f64>, 3, 3> => [NearZero, Thresholds, Large],
    nested_gt_so3_f64: Product<GT<f64>, SO3<f64>, 9, 9> => [NearZero, NearPi, Thresholds, Large],
    power_gt_f64: Power<GT<f64>> => [NearZero, NearPi, Thresholds, Large],
    power_so3_f32: Power<SO3<f32>> => [NearZero, NearPi, Thresholds],
    power_gt_f32: Power<GT<f32>> => [NearZero, NearPi, Thresholds, Large],
    rn_f64: Rn<f64> => [NearZero, Large],
    rn_f32: Rn<f32> => [NearZero, Large],
    so2_f64: SO2<f64> => [NearZero, NearPi, Thresholds],
    so2_f32: SO2<f32> => [NearZero, NearPi, Thresholds],
    se2_f64: SE2<f64> => [NearZero, NearPi, Thresholds],
    se2_f32: SE2<f32> => [NearZero, NearPi, Thresholds],
    se3_f64: SE3<f64> => [NearZero, NearPi, Thresholds],
    se3_f32: SE3<f32> => [NearZero, NearPi, Thresholds],
    power_se3_f64: Power<SE3<f64>> => [NearZero, NearPi, Thresholds],
    se23_f64: SE23<f64> => [NearZero, NearPi, Thresholds],
    se23_f32: SE23<f32> => [NearZero, NearPi, Thresholds],
    se33_f64: Rigid<SO3<f64>, 3, 3, 12, 6> => [NearZero, NearPi, Thresholds],
    se33_f32: Rigid<SO3<f32>, 3, 3, 12, 6> => [NearZero, NearPi, Thresholds],
    sim3_f64: Sim3<f64> => [NearZero, NearPi, Thresholds],
    sim3_f32: Sim3<f32> => [NearZero, NearPi, Thresholds],
}
