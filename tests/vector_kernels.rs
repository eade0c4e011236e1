//! The AVX-512 kernels change no bit: every experiment, in each 32-bit format, hashes the
//! same with them on and off (the golden hashes are checked with whichever path the machine
//! takes; this file checks the other). The switch is process-wide, so this file holds one
//! test and runs it alone in its own binary.

mod common;
use common::*;
use kaen::num::{vector, Numeric};
use kaen::run::hash_only;

#[test]
fn vector_kernels_change_no_bit() {
    if !vector::avx512() {
        eprintln!("no AVX-512 on this machine: only the scalar path exists");
        return;
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let stem = p.file_stem()?.to_string_lossy().into_owned();
            (p.extension()? == "toml" && stem != "accuracy" && stem != "scaling").then_some(stem)
        })
        .collect();
    names.sort();
    assert!(names.len() >= 10, "{names:?}");
    for name in &names {
        for numeric in [Numeric::I16F16, Numeric::I24F8] {
            let mut sc = experiment_scene(name);
            sc.numeric = numeric;
            sc.steps = if name == "campfire_100k" { 15 } else { 90 };
            vector::set_enabled(true);
            let on = hash_only(&sc);
            vector::set_enabled(false);
            let off = hash_only(&sc);
            vector::set_enabled(true);
            match (on, off) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "{name} in {}", numeric.name()),
                // I24F8 refuses the scenes' dt (8 fractional bits): nothing to compare.
                (Err(_), Err(_)) if numeric == Numeric::I24F8 => {}
                (a, b) => panic!("{name} in {}: {a:?} {b:?}", numeric.name()),
            }
        }
    }
}
