//! The MakeHuman target reader and the parameter-table reader on arbitrary
//! text: Ok or a typed error naming the line.

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_shapes::makehuman::{Target, parse_parameters};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = Target::parse(&text, Path::new("fuzz.target"));
    let _ = parse_parameters(&text, Path::new("fuzz.csv"));
    let header = "gender,age,years,muscle,weight,height,proportions,cupsize,firmness,african,asian,caucasian,measure-waist-circ\n";
    let _ = parse_parameters(&format!("{header}{text}"), Path::new("fuzz.csv"));
});
