//! A Lie model's synthesis in one kernel pass (`FramedMesh`, from each
//! tangent straight to the triangles' matrices) against the staged path it
//! replaces (the elements `mu exp(x)` of `Synthesis::Blocks`, then
//! `DeformationTemplate::decode`): the same matrices bit for bit, and the
//! same error, naming the same list, when a list leaves the floating-point
//! range.

mod common;

use common::{grid, warps};
use lie_shapes::{Encoding, MeshSynthesis, ModelError, ModelStatistics, ShapeModel};
use lie_stats::{ComponentCount, Synthesis};
use nalgebra::Matrix3;

/// A model of warped grids of 1,058 triangles (five blocks of the kernel's
/// 256 and a tail) and 70 coefficient lists (two blocks of synthesis, one
/// of 64), of every length and up to 3 standard deviations.
fn model_and_lists() -> (ShapeModel, Vec<Vec<f64>>) {
    let template = grid(24);
    let model = common::fit_meshes(
        &template,
        &warps(&template, 12),
        Encoding::Lie,
        ComponentCount::All,
    )
    .expect("a model of the warps");
    let sd = model.standard_deviations();
    let k = sd.len();
    let lists = (0..70)
        .map(|i| {
            (0..(i % (k + 1)))
                .map(|j| sd[j] * 3.0 * (((i * 7 + j * 3) % 13) as f64 / 6.0 - 1.0))
                .collect()
        })
        .collect();
    (model, lists)
}

/// The staged path: the elements, then each decoded.
fn staged(model: &ShapeModel, lists: &[&[f64]]) -> Result<Vec<Vec<Matrix3<f64>>>, ModelError> {
    let ModelStatistics::Lie(pga) = model.statistics() else {
        panic!("a Lie model");
    };
    let mut out = Vec::new();
    pga.batch().synthesize(
        lists,
        Synthesis::Blocks(&mut |_, _, elements| {
            for g in elements {
                out.push(
                    model
                        .encoder()
                        .deformation()
                        .decode(&g)
                        .map_err(ModelError::Decode)?,
                );
            }
            Ok::<Vec<()>, ModelError>(Vec::new())
        }),
    )?;
    Ok(out)
}

fn bits(q: &[Matrix3<f64>]) -> Vec<u64> {
    q.iter()
        .flat_map(|m| m.iter().map(|v| v.to_bits()))
        .collect()
}

#[test]
fn lie_synthesis_in_one_pass_is_the_staged_synthesis_bit_for_bit() {
    let (model, lists) = model_and_lists();
    let slices: Vec<&[f64]> = lists.iter().map(|c| &c[..]).collect();
    let one_pass = model
        .batch()
        .synthesize(
            &slices,
            MeshSynthesis::WithMatrices(&|i, q, mesh| {
                assert_eq!(mesh.triangle_count(), q.len());
                Ok::<_, ModelError>((i, q.to_vec()))
            }),
        )
        .expect("every list synthesizes");
    let staged = staged(&model, &slices).expect("every list synthesizes");
    assert_eq!(one_pass.len(), staged.len());
    for ((i, q), s) in one_pass.iter().zip(&staged) {
        assert_eq!(bits(q), bits(s), "list {i}");
    }
}

#[test]
fn a_list_that_leaves_the_range_is_named_as_the_staged_synthesis_names_it() {
    let (model, mut lists) = model_and_lists();
    // A first coefficient of 1e300 standard deviations: the tangent is
    // finite, its exponential is not (e^(1e299) overflows).
    lists[66] = vec![model.standard_deviations()[0] * 1e300];
    let slices: Vec<&[f64]> = lists.iter().map(|c| &c[..]).collect();
    let one_pass = model
        .batch()
        .synthesize(&slices, MeshSynthesis::meshes())
        .unwrap_err();
    let staged = staged(&model, &slices).unwrap_err();
    assert!(
        matches!(one_pass, ModelError::LieStatistics(_)),
        "{one_pass}"
    );
    assert_eq!(one_pass.to_string(), staged.to_string());
    assert!(one_pass.to_string().contains("list 66"), "{one_pass}");
}
