//! The MakeHuman target reader (plain and gzipped) and the parameter-table
//! reader on arbitrary bytes: Ok or a typed error naming the file and line;
//! and a parameter table read writes and reads back to itself.

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_shapes::app::makehuman::{
    BodyParameters, MakeHumanError, Target, parse_parameters, read_parameters, write_parameters,
};
use std::io::Write;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = Target::from_bytes(data, Path::new("fuzz.target"));
    // As a gzip stream (mostly corrupt), and compressed, so that the text
    // parser is reached through the decoder too.
    let gz = Path::new("fuzz.target.gz");
    let _ = Target::from_bytes(data, gz);
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    if encoder.write_all(data).is_ok()
        && let Ok(compressed) = encoder.finish()
    {
        let plain = Target::from_bytes(data, Path::new("fuzz.target"));
        let through_gzip = Target::from_bytes(&compressed, gz);
        assert_eq!(
            plain.is_ok(),
            through_gzip.is_ok(),
            "gzip changed the verdict"
        );
    }
    let text = String::from_utf8_lossy(data);
    let header = "gender,age,years,muscle,weight,height,proportions,cupsize,firmness,african,asian,caucasian,measure-waist-circ\n";
    for table in [
        parse_parameters(&text, Path::new("fuzz.csv")),
        parse_parameters(&format!("{header}{text}"), Path::new("fuzz.csv")),
    ]
    .into_iter()
    .flatten()
    {
        round_trips(&table);
    }
});

/// The writer prints each value's shortest round-tripping decimal: what it
/// writes reads back as the table it was given. The reader takes any finite
/// numbers (the ranges are checked where bodies are built, naming the body);
/// the writer refuses a row out of range with that same typed error.
fn round_trips(table: &[BodyParameters]) {
    let path = std::env::temp_dir().join(format!("fuzz-parameters-{}.csv", std::process::id()));
    match write_parameters(&path, table) {
        Ok(()) => {}
        Err(MakeHumanError::BadParameter { .. }) => return,
        Err(e) => panic!("a table that was read does not write: {e}"),
    }
    let back = read_parameters(&path).expect("a written table reads back");
    let _ = std::fs::remove_file(&path);
    assert_eq!(back, table, "the parameter table's round trip changed it");
}
