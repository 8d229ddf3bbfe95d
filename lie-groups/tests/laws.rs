//! The group-law suite on every group of the crate, in f64 and f32.

use lie_groups::testing::LawSuite;
use lie_groups::{GA, GS, GT, Power, Product, Rigid, Rn, SE2, SE3, SE23, SO2, SO3, Sim3};

macro_rules! law_tests {
    ($($name:ident: $group:ty,)*) => {$(
        #[test]
        fn $name() {
            if let Err(violation) = LawSuite::<$group>::for_group().run() {
                panic!("{violation}");
            }
        }
    )*};
}

law_tests! {
    so3_f64: SO3<f64>,
    so3_f32: SO3<f32>,
    ga_f64: GA<f64>,
    ga_f32: GA<f32>,
    gs_f64: GS<f64>,
    gs_f32: GS<f32>,
    gt_f64: GT<f64>,
    gt_f32: GT<f32>,
    similarity_f64: Product<GA<f64>, GS<f64>, 3, 3>,
    nested_gt_so3_f64: Product<GT<f64>, SO3<f64>, 9, 9>,
    power_gt_f64: Power<GT<f64>>,
    power_so3_f32: Power<SO3<f32>>,
    power_gt_f32: Power<GT<f32>>,
    rn_f64: Rn<f64>,
    rn_f32: Rn<f32>,
    so2_f64: SO2<f64>,
    so2_f32: SO2<f32>,
    se2_f64: SE2<f64>,
    se2_f32: SE2<f32>,
    se3_f64: SE3<f64>,
    se3_f32: SE3<f32>,
    power_se3_f64: Power<SE3<f64>>,
    se23_f64: SE23<f64>,
    se23_f32: SE23<f32>,
    se33_f64: Rigid<SO3<f64>, 3, 3, 12, 6>,
    se33_f32: Rigid<SO3<f32>, 3, 3, 12, 6>,
    sim3_f64: Sim3<f64>,
    sim3_f32: Sim3<f32>,
}
