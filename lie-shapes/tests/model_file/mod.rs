//! The saved-model format seen from outside, for tests that corrupt model
//! files behind a valid checksum: the fields' offsets of a valid file, and
//! re-signing changed bytes (with `lie_shapes::model_file_checksum`).

#![allow(dead_code)]

/// `body` (a model file without its checksum) with its checksum appended.
pub fn signed(mut body: Vec<u8>) -> Vec<u8> {
    let checksum = lie_shapes::model_file_checksum(&body);
    body.extend(checksum.to_le_bytes());
    body
}

/// A file's bytes without the checksum.
pub fn unsigned(file: &[u8]) -> Vec<u8> {
    file[..file.len() - 8].to_vec()
}

/// Where the fields of a valid version-2 file start.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// The encoding byte.
    pub encoding: usize,
    /// The metric byte.
    pub metric: usize,
    /// The vertex count (after the metric's fields).
    pub vertex_count: usize,
    /// The triangle count.
    pub triangle_count: usize,
    /// The template's vertices.
    pub vertices: usize,
    /// The template's triangles.
    pub triangles: usize,
    /// The tangent dimension.
    pub dimension: usize,
    /// The component count.
    pub component_count: usize,
    /// The total variance.
    pub total: usize,
    /// The eigenvalues.
    pub eigenvalues: usize,
    /// The mean.
    pub mean: usize,
    /// The components.
    pub components: usize,
    /// The checksum.
    pub checksum: usize,
    /// The counts: vertices, triangles, dimension, components.
    pub counts: [usize; 4],
}

fn u64_at(bytes: &[u8], at: usize) -> usize {
    u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize
}

impl Layout {
    /// The layout of a valid version-2 file.
    pub fn of(file: &[u8]) -> Layout {
        let (encoding, metric) = (12, 13);
        let vertex_count = match file[metric] {
            2 => metric + 1 + 8 + 8 * u64_at(file, metric + 1),
            _ => metric + 1,
        };
        let triangle_count = vertex_count + 8;
        let (n, m) = (u64_at(file, vertex_count), u64_at(file, triangle_count));
        let vertices = triangle_count + 8;
        let triangles = vertices + 24 * n;
        let dimension = triangles + 12 * m;
        let component_count = dimension + 8;
        let (d, k) = (u64_at(file, dimension), u64_at(file, component_count));
        let total = component_count + 8;
        let eigenvalues = total + 8;
        let mean = eigenvalues + 8 * k;
        let mean_bytes = if file[encoding] == 0 { 96 * m } else { 8 * d };
        let components = mean + mean_bytes;
        let checksum = components + 8 * k * d;
        assert_eq!(checksum + 8, file.len(), "the layout covers the file");
        Layout {
            encoding,
            metric,
            vertex_count,
            triangle_count,
            vertices,
            triangles,
            dimension,
            component_count,
            total,
            eigenvalues,
            mean,
            components,
            checksum,
            counts: [n, m, d, k],
        }
    }
}

/// `file` with `bytes` written at `at`, re-signed.
pub fn patched(file: &[u8], at: usize, bytes: &[u8]) -> Vec<u8> {
    let mut body = unsigned(file);
    body[at..at + bytes.len()].copy_from_slice(bytes);
    signed(body)
}

/// `file` with `inserted` put in at `at` (and `removed` bytes taken out
/// there first), re-signed.
pub fn spliced(file: &[u8], at: usize, removed: usize, inserted: &[u8]) -> Vec<u8> {
    let mut body = unsigned(file);
    body.splice(at..at + removed, inserted.iter().copied());
    signed(body)
}

/// A diagonal metric's fields: kind 2, the weight count, the weights.
pub fn diagonal_metric(weights: &[f64]) -> Vec<u8> {
    let mut bytes = vec![2u8];
    bytes.extend((weights.len() as u64).to_le_bytes());
    for w in weights {
        bytes.extend(w.to_le_bytes());
    }
    bytes
}
