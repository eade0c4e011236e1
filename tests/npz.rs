//! `--dump-every K`: NPZ dumps of the state, read back byte by byte against the formats
//! (ZIP with stored entries and their CRC-32, NumPy's .npy v1.0 header) by a reader written
//! here, independent of the writer, and compared with the state they were taken from; where
//! Python with NumPy is present, `numpy.load` reads one too (otherwise the test says so).

mod common;
use common::*;
use kaen::num::{Real, I16F16};
use kaen::run::npz;
use std::collections::BTreeMap;
use std::process::Command;

/// CRC-32 (IEEE, reflected, bit by bit): not the writer's table-driven crate.
fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn u16le(b: &[u8], at: usize) -> usize {
    u16::from_le_bytes([b[at], b[at + 1]]) as usize
}
fn u32le(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

/// The entries of a ZIP of stored files, by the central directory, each checked against its
/// local header and CRC.
fn unzip(z: &[u8]) -> BTreeMap<String, Vec<u8>> {
    let eocd = z.len() - 22;
    assert_eq!(u32le(z, eocd), 0x0605_4b50, "end of central directory");
    let n = u16le(z, eocd + 10);
    let mut at = u32le(z, eocd + 16) as usize;
    assert_eq!(
        at + u32le(z, eocd + 12) as usize,
        eocd,
        "central directory size"
    );
    let mut out = BTreeMap::new();
    for _ in 0..n {
        assert_eq!(u32le(z, at), 0x0201_4b50);
        assert_eq!(u16le(z, at + 10), 0, "stored");
        let (crc, size) = (u32le(z, at + 16), u32le(z, at + 20) as usize);
        assert_eq!(u32le(z, at + 24) as usize, size);
        let name_len = u16le(z, at + 28);
        let extra = u16le(z, at + 30) + u16le(z, at + 32);
        let local = u32le(z, at + 42) as usize;
        let name = String::from_utf8(z[at + 46..at + 46 + name_len].to_vec()).unwrap();
        assert_eq!(u32le(z, local), 0x0403_4b50, "{name}: local header");
        assert_eq!(u32le(z, local + 14), crc);
        let start = local + 30 + u16le(z, local + 26) + u16le(z, local + 28);
        let data = z[start..start + size].to_vec();
        assert_eq!(crc32(&data), crc, "{name}: CRC-32");
        out.insert(name, data);
        at += 46 + name_len + extra;
    }
    out
}

/// A .npy file: its dtype descriptor, its length, and its data.
fn npy(b: &[u8]) -> (String, usize, Vec<u8>) {
    assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
    let hl = u16le(b, 8);
    assert_eq!((10 + hl) % 64, 0, "the header pads the data to 64 bytes");
    let header = std::str::from_utf8(&b[10..10 + hl]).unwrap();
    assert!(header.ends_with('\n') && header.contains("'fortran_order': False"));
    let field = |key: &str| {
        let rest = &header[header.find(key).unwrap() + key.len()..];
        rest.split(['\'', ',', ')'])
            .find(|s| !s.trim().is_empty())
            .unwrap()
            .trim()
            .to_string()
    };
    let descr = field("'descr': '");
    let len: usize = field("'shape': (").parse().unwrap();
    (descr, len, b[10 + hl..].to_vec())
}

fn f64s(data: &[u8]) -> Vec<f64> {
    data.chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn a_dump_is_an_npz_of_the_state() {
    let mut e = engine::<I16F16>(&experiment("campfire"));
    for _ in 0..25 {
        e.step();
    }
    let w = &e.world;
    let files = unzip(&npz::npz(&npz::arrays(w)));
    let get = |name: &str| npy(&files[&format!("{name}.npy")]);
    assert_eq!(files.len(), 18);
    let (d, n, step) = get("step");
    assert_eq!(
        (
            d.as_str(),
            n,
            u64::from_le_bytes(step[..8].try_into().unwrap())
        ),
        ("<u8", 1, 25)
    );
    let np = w.particles.len();
    assert!(np > 100 && w.vortices.len() > 3);
    for (name, v) in [
        ("p_x", &w.particles.x),
        ("p_y", &w.particles.y),
        ("p_temp", &w.particles.temp),
    ] {
        let (d, n, data) = get(name);
        assert_eq!((d.as_str(), n), ("<f8", np), "{name}");
        let want: Vec<f64> = v.iter().map(|x| x.to_f64()).collect();
        assert_eq!(f64s(&data), want, "{name}");
    }
    let (d, n, kinds) = get("p_kind");
    assert_eq!((d.as_str(), n), ("|u1", np));
    assert!(kinds
        .iter()
        .zip(&w.particles.kind)
        .all(|(&k, &want)| k == want as u8));
    let (d, n, ids) = get("p_id");
    assert_eq!((d.as_str(), n, ids.len()), ("<u8", np, 8 * np));
    let (d, n, signs) = get("v_sign");
    assert_eq!((d.as_str(), n), ("|i1", w.vortices.len()));
    assert!(signs
        .iter()
        .zip(&w.vortices.sign)
        .all(|(&s, &want)| s as i8 == want));
    let (_, _, r) = get("v_radius");
    assert_eq!(
        f64s(&r),
        w.vortices
            .radius
            .iter()
            .map(|x| x.to_f64())
            .collect::<Vec<_>>()
    );
}

#[test]
fn kaen_run_dump_every_writes_the_dumps_numpy_reads() {
    let d = std::env::temp_dir().join(format!("kaen-npz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let out = d.join("run");
    let bin = env!("CARGO_BIN_EXE_kaen");
    let o = Command::new(bin)
        .args([
            "run",
            "experiments/campfire.toml",
            "--steps",
            "12",
            "--dump-every",
            "5",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(out.join("dumps"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["state_00000005.npz", "state_00000010.npz"]);
    // Each holds as many particles as stats.csv counts at its step.
    let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    for (step, name) in [(5, &names[0]), (10, &names[1])] {
        let row: Vec<&str> = stats.lines().nth(step).unwrap().split(',').collect();
        let live: usize = row[5].parse::<usize>().unwrap() + row[6].parse::<usize>().unwrap();
        let files = unzip(&std::fs::read(out.join("dumps").join(name)).unwrap());
        assert_eq!(npy(&files["p_x.npy"]).1, live, "{name}");
    }
    let bad = Command::new(bin)
        .args([
            "run",
            "experiments/campfire.toml",
            "--dump-every",
            "0",
            "--out",
        ])
        .arg(d.join("bad"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--dump-every"));

    let has_numpy = Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if has_numpy {
        let script = "import numpy as np, sys\nd = np.load(sys.argv[1])\nassert int(d['step'][0]) == 10\nassert d['p_x'].dtype == np.float64 and d['p_kind'].dtype == np.uint8\nassert len(d['p_x']) == len(d['p_id']) == len(d['p_temp'])\nprint(len(d['p_x']))\n";
        let o = Command::new("python3")
            .args(["-c", script])
            .arg(out.join("dumps").join(&names[1]))
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "numpy.load: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        // And the example reader runs on the run.
        let ex = Command::new("python3")
            .arg("examples/analyse.py")
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            ex.status.success(),
            "examples/analyse.py: {}",
            String::from_utf8_lossy(&ex.stderr)
        );
    } else {
        kaen::skip::skipped("numpy.load of a dump (no Python with NumPy on this machine); the bytes were checked against the formats above");
    }
    let _ = std::fs::remove_dir_all(&d);
}
