//! Body parameters: the macro sliders and measurement modifiers of one body,
//! their token weights, sampling, and the CSV table format.

use super::MakeHumanError;
use crate::app::csv_table::{TableError, parse_table};
use crate::io::number_text;
use std::path::Path;

/// The parameters of one body, as in the reference table's columns.
///
/// # Example
///
/// ```
/// use lie_shapes::app::makehuman::BodyParameters;
/// let p = BodyParameters::average();
/// assert_eq!(p.token_weight("averagemuscle"), Some(1.0));
/// assert_eq!(p.token_weight("female"), Some(0.5));
/// assert_eq!(p.token_weight("nonsense"), None);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct BodyParameters {
    /// 0 female .. 1 male.
    pub gender: f64,
    /// 0 (1 year) .. 0.5 (25 years) .. 1 (90 years).
    pub age: f64,
    /// The age in years (informative: `age` is what is used).
    pub years: f64,
    /// Muscle, 0..1.
    pub muscle: f64,
    /// Weight, 0..1.
    pub weight: f64,
    /// Height, 0..1.
    pub height: f64,
    /// Body proportions, 0 (uncommon) .. 1 (ideal).
    pub proportions: f64,
    /// Cup size, 0..1.
    pub cupsize: f64,
    /// Breast firmness, 0..1.
    pub firmness: f64,
    /// Race weights (normalized to sum 1 when used).
    pub african: f64,
    /// See `african`.
    pub asian: f64,
    /// See `african`.
    pub caucasian: f64,
    /// Measurement modifiers `measure-NAME`, each in `[-1, 1]`.
    pub measures: Vec<(String, f64)>,
}

/// The tent weights of the (min, average, max) anchors at 0, 0.5, 1.
fn tent(x: f64) -> [f64; 3] {
    let low = (1.0 - 2.0 * x).max(0.0);
    let high = (2.0 * x - 1.0).max(0.0);
    [low, 1.0 - low - high, high]
}

const TENTS: [(&str, [&str; 3]); 6] = [
    ("muscle", ["minmuscle", "averagemuscle", "maxmuscle"]),
    ("weight", ["minweight", "averageweight", "maxweight"]),
    ("cupsize", ["mincup", "averagecup", "maxcup"]),
    (
        "firmness",
        ["minfirmness", "averagefirmness", "maxfirmness"],
    ),
    ("height", ["minheight", "averageheight", "maxheight"]),
    (
        "proportions",
        [
            "uncommonproportions",
            "regularproportions",
            "idealproportions",
        ],
    ),
];

const FIXED_TOKENS: [&str; 10] = [
    "universal",
    "female",
    "male",
    "baby",
    "child",
    "young",
    "old",
    "african",
    "asian",
    "caucasian",
];

/// The macro columns of the CSV table, in order.
const COLUMNS: [&str; 12] = [
    "gender",
    "age",
    "years",
    "muscle",
    "weight",
    "height",
    "proportions",
    "cupsize",
    "firmness",
    "african",
    "asian",
    "caucasian",
];

impl BodyParameters {
    /// Every slider at its middle, races equal, no measurement modifiers.
    pub fn average() -> Self {
        BodyParameters {
            gender: 0.5,
            age: 0.5,
            years: 25.0,
            muscle: 0.5,
            weight: 0.5,
            height: 0.5,
            proportions: 0.5,
            cupsize: 0.5,
            firmness: 0.5,
            african: 1.0 / 3.0,
            asian: 1.0 / 3.0,
            caucasian: 1.0 / 3.0,
            measures: Vec::new(),
        }
    }

    fn tent_value(&self, variable: &str) -> f64 {
        match variable {
            "muscle" => self.muscle,
            "weight" => self.weight,
            "cupsize" => self.cupsize,
            "firmness" => self.firmness,
            "height" => self.height,
            _ => self.proportions,
        }
    }

    /// Whether some parameter weighs this target-name token.
    pub fn weighs(token: &str) -> bool {
        FIXED_TOKENS.contains(&token) || TENTS.iter().any(|(_, anchors)| anchors.contains(&token))
    }

    /// The weight of one target-name token, as the reference specifies:
    /// `universal` 1; `female` `1 - gender`, `male` `gender`; the age tokens
    /// piecewise linear in `age` (`baby` to 0.1875, `child`, `young` to 0.5,
    /// `old` from 0.5); the tent weights of the six (min, average, max)
    /// sliders; the race weights normalized to sum 1. `None` for a token no
    /// parameter weighs.
    pub fn token_weight(&self, token: &str) -> Option<f64> {
        let a = self.age;
        let races = self.african + self.asian + self.caucasian;
        Some(match token {
            "universal" => 1.0,
            "female" => 1.0 - self.gender,
            "male" => self.gender,
            "baby" if a < 0.5 => (1.0 - a / 0.1875).max(0.0),
            "young" if a < 0.5 => ((a - 0.1875) / (0.5 - 0.1875)).max(0.0),
            "child" if a < 0.5 => {
                ((a / 0.1875).min(1.0) - ((a - 0.1875) / (0.5 - 0.1875)).max(0.0)).max(0.0)
            }
            "old" if a < 0.5 => 0.0,
            "baby" | "child" => 0.0,
            "young" => 2.0 - 2.0 * a,
            "old" => 2.0 * a - 1.0,
            "african" => self.african / races,
            "asian" => self.asian / races,
            "caucasian" => self.caucasian / races,
            _ => {
                let (variable, anchors) =
                    TENTS.iter().find(|(_, anchors)| anchors.contains(&token))?;
                let k = anchors.iter().position(|t| *t == token)?;
                tent(self.tent_value(variable))[k]
            }
        })
    }

    /// Checks the ranges: sliders in `[0, 1]`, races `>= 0` with a positive
    /// sum, measurement modifiers in `[-1, 1]`, years finite and `>= 0`.
    pub(crate) fn check(&self, body: usize) -> Result<(), MakeHumanError> {
        let bad = |message: String| Err(MakeHumanError::BadParameter { body, message });
        let sliders = [
            ("gender", self.gender),
            ("age", self.age),
            ("muscle", self.muscle),
            ("weight", self.weight),
            ("height", self.height),
            ("proportions", self.proportions),
            ("cupsize", self.cupsize),
            ("firmness", self.firmness),
        ];
        for (name, value) in sliders {
            if !(0.0..=1.0).contains(&value) {
                return bad(format!("{name} = {} is outside [0, 1]", number_text(value)));
            }
        }
        if !(self.years.is_finite() && self.years >= 0.0) {
            return bad(format!(
                "years = {} must be finite and >= 0",
                number_text(self.years)
            ));
        }
        let races = [self.african, self.asian, self.caucasian];
        if races.iter().any(|r| !(r.is_finite() && *r >= 0.0)) || races.iter().sum::<f64>() <= 0.0 {
            let shown: Vec<String> = races.iter().map(|&r| number_text(r)).collect();
            return bad(format!(
                "race weights [{}] must be >= 0 with a positive sum",
                shown.join(", ")
            ));
        }
        for (name, value) in &self.measures {
            if !(-1.0..=1.0).contains(value) {
                return bad(format!(
                    "{name} = {} is outside [-1, 1]",
                    number_text(*value)
                ));
            }
        }
        Ok(())
    }
}

/// A deterministic stream of uniform numbers (SplitMix64), so that a seed
/// always gives the same population on every platform.
pub(super) struct Stream(u64);

impl Stream {
    /// The stream of a seed.
    pub(super) fn new(seed: u64) -> Stream {
        Stream(seed)
    }

    /// Uniform in `[0, 1)`.
    pub(super) fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal, by Box-Muller.
    fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform(); // in (0, 1]
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * self.uniform()).cos()
    }

    /// Unit exponential: Dirichlet(1, 1, 1) is three of these, normalized.
    fn exponential(&mut self) -> f64 {
        -(1.0 - self.uniform()).ln()
    }
}

fn years_to_age(years: f64) -> f64 {
    if years < 25.0 {
        (years - 1.0) / (2.0 * 24.0)
    } else {
        0.5 + (years - 25.0) / (2.0 * 65.0)
    }
}

/// Samples `n` adult bodies as the reference does: half women, half men,
/// ages 18-80, a Dirichlet(1, 1, 1) race mix, sliders normal about their
/// population means, clipped to `[0, 1]`, and every named measurement
/// modifier `N(0, 0.25)` clipped to `[-1, 1]`. Deterministic for a seed (with
/// this crate's own generator: the same distributions as the reference, not
/// numpy's numbers).
///
/// # Example
///
/// ```
/// let a = lie_shapes::app::makehuman::sample_parameters(5, 7, &["measure-waist-circ".to_string()]);
/// let b = lie_shapes::app::makehuman::sample_parameters(5, 7, &["measure-waist-circ".to_string()]);
/// assert_eq!(a, b);
/// assert!(a.iter().all(|p| (18.0..=80.0).contains(&p.years)));
/// ```
pub fn sample_parameters(n: usize, seed: u64, measure_names: &[String]) -> Vec<BodyParameters> {
    let mut s = Stream(seed ^ 0x5DEE_CE66_D1CE_4E5B);
    let clip = |x: f64| x.clamp(0.0, 1.0);
    (0..n)
        .map(|_| {
            let male = s.uniform() < 0.5;
            let years = 18.0 + 62.0 * s.uniform();
            let race = [s.exponential(), s.exponential(), s.exponential()];
            let total: f64 = race.iter().sum();
            let gender = clip((if male { 0.97 } else { 0.03 }) + 0.05 * s.normal());
            BodyParameters {
                gender,
                age: years_to_age(years),
                years,
                muscle: clip(0.5 + 0.15 * s.normal()),
                weight: clip(0.58 + 0.17 * s.normal()),
                height: clip((if male { 0.52 } else { 0.53 }) + 0.047 * s.normal()),
                proportions: clip(0.5 + 0.2 * s.normal()),
                cupsize: clip(0.5 + 0.15 * s.normal()),
                firmness: clip(0.5 + 0.15 * s.normal()),
                african: race[0] / total,
                asian: race[1] / total,
                caucasian: race[2] / total,
                measures: measure_names
                    .iter()
                    .map(|m| (m.clone(), (0.25 * s.normal()).clamp(-1.0, 1.0)))
                    .collect(),
            }
        })
        .collect()
}

/// Reads a parameter table (the reference's CSV: an optional `id` column,
/// the twelve macro columns, and `measure-*` columns).
///
/// # Errors
/// [`MakeHumanError::Io`], or [`MakeHumanError::Parse`] naming the line for a
/// missing column, a wrong field count or a malformed number.
pub fn read_parameters(path: &Path) -> Result<Vec<BodyParameters>, MakeHumanError> {
    let text = std::fs::read_to_string(path).map_err(|source| MakeHumanError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_parameters(&text, path)
}

/// Parses a parameter table; `path` only names the source in errors.
///
/// # Errors
/// As [`read_parameters`], less I/O.
///
/// # Example
///
/// ```
/// use lie_shapes::app::makehuman::{parse_parameters, BodyParameters};
/// let text = "gender,age,years,muscle,weight,height,proportions,cupsize,firmness,african,asian,caucasian\n0.5,0.5,25,0.5,0.5,0.5,0.5,0.5,0.5,1,1,1\n";
/// let table = parse_parameters(text, "p.csv".as_ref())?;
/// assert_eq!(table[0].african, 1.0);
/// let bad = parse_parameters("gender\n0.5\n", "p.csv".as_ref()).unwrap_err();
/// assert!(bad.to_string().contains("line 1"));
/// # Ok::<(), lie_shapes::app::makehuman::MakeHumanError>(())
/// ```
pub fn parse_parameters(text: &str, path: &Path) -> Result<Vec<BodyParameters>, MakeHumanError> {
    let error = |line: usize, message: String| MakeHumanError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let table_error = |e: TableError| error(e.line().unwrap_or(1), e.message("fields"));
    let mut rows = parse_table(text).map_err(table_error)?;
    let names = rows.header.clone();
    let position = |column: &str| names.iter().position(|n| *n == column);
    let mut macro_positions = [0usize; 12];
    for (k, column) in COLUMNS.iter().enumerate() {
        macro_positions[k] =
            position(column).ok_or_else(|| error(1, format!("missing column '{column}'")))?;
    }
    let measure_positions: Vec<(String, usize)> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.starts_with("measure-"))
        .map(|(i, n)| (n.to_string(), i))
        .collect();
    let mut table = Vec::new();
    for row in rows.by_ref() {
        let (line, fields) = row.map_err(table_error)?;
        let value = |i: usize| -> Result<f64, MakeHumanError> {
            let v: f64 = fields[i].parse().map_err(|_| {
                error(
                    line,
                    format!("'{}' ({}) is not a number", fields[i], names[i]),
                )
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(error(line, format!("{} is not finite", names[i])))
            }
        };
        let m: Vec<f64> = macro_positions
            .iter()
            .map(|&i| value(i))
            .collect::<Result<_, _>>()?;
        table.push(BodyParameters {
            gender: m[0],
            age: m[1],
            years: m[2],
            muscle: m[3],
            weight: m[4],
            height: m[5],
            proportions: m[6],
            cupsize: m[7],
            firmness: m[8],
            african: m[9],
            asian: m[10],
            caucasian: m[11],
            measures: measure_positions
                .iter()
                .map(|(n, i)| value(*i).map(|v| (n.clone(), v)))
                .collect::<Result<_, _>>()?,
        });
    }
    Ok(table)
}

/// Writes a parameter table in the reference's CSV form (6 decimals), through
/// a temporary file and a rename.
///
/// # Errors
/// [`MakeHumanError::BadParameter`] for a row out of range or non-finite
/// (it would not read back) or whose measurement columns differ from the
/// first row's; [`MakeHumanError::Io`].
///
/// # Example
///
/// ```
/// use lie_shapes::app::makehuman::{read_parameters, sample_parameters, write_parameters};
/// let table = sample_parameters(3, 1, &["measure-waist-circ".to_string()]);
/// let path = std::env::temp_dir().join("lie-shapes-doc-params.csv");
/// write_parameters(&path, &table)?;
/// let back = read_parameters(&path)?;
/// assert!((back[2].weight - table[2].weight).abs() < 1e-6);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::app::makehuman::MakeHumanError>(())
/// ```
pub fn write_parameters(path: &Path, table: &[BodyParameters]) -> Result<(), MakeHumanError> {
    use std::fmt::Write;
    let mut out = String::from("id,");
    out.push_str(&COLUMNS.join(","));
    if let Some(first) = table.first() {
        for (name, _) in &first.measures {
            out.push(',');
            out.push_str(name);
        }
    }
    out.push('\n');
    for (id, p) in table.iter().enumerate() {
        // What is written must read back: valid values, the first row's columns.
        p.check(id)?;
        let same_columns = table.first().is_some_and(|first| {
            first.measures.len() == p.measures.len()
                && first
                    .measures
                    .iter()
                    .zip(&p.measures)
                    .all(|(a, b)| a.0 == b.0)
        });
        if !same_columns {
            return Err(MakeHumanError::BadParameter {
                body: id,
                message: "its measurement columns differ from the first row's".into(),
            });
        }
        let values = [
            p.gender,
            p.age,
            p.years,
            p.muscle,
            p.weight,
            p.height,
            p.proportions,
            p.cupsize,
            p.firmness,
            p.african,
            p.asian,
            p.caucasian,
        ];
        let _ = write!(out, "{id}");
        for v in values.iter().chain(p.measures.iter().map(|(_, v)| v)) {
            // The shortest form that reads back exactly: bodies rebuilt from the
            // table are the bodies that were written.
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    crate::io::write_atomically(path, out.as_bytes()).map_err(|e| match e {
        crate::MeshError::Io { path, source } => MakeHumanError::Io { path, source },
        other => MakeHumanError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(other.to_string()),
        },
    })
}
