//! `--dump-every K`: the particle and vortex state as NumPy's NPZ (a ZIP archive of `.npy`
//! arrays, stored uncompressed), which `numpy.load` reads. Written by hand: the two formats
//! are a few dozen bytes of header each (docs/outputs.md, "dumps/"), and no crate here
//! writes both without pulling in a compression stack.

use crate::num::Real;
use crate::state::World;

/// One array: its name (the key `numpy.load` gives it), dtype descriptor, and data.
pub struct Array {
    pub name: &'static str,
    descr: &'static str,
    len: usize,
    data: Vec<u8>,
}

impl Array {
    /// An array of fixed-width little-endian elements.
    fn of<const W: usize>(
        name: &'static str,
        descr: &'static str,
        items: impl ExactSizeIterator<Item = [u8; W]>,
    ) -> Array {
        let len = items.len();
        let data = items.flatten().collect();
        Array {
            name,
            descr,
            len,
            data,
        }
    }
    fn f64s<N: Real>(name: &'static str, v: &[N]) -> Array {
        Array::of(name, "<f8", v.iter().map(|x| x.to_f64().to_le_bytes()))
    }
    fn u64s(name: &'static str, v: &[u64]) -> Array {
        Array::of(name, "<u8", v.iter().map(|x| x.to_le_bytes()))
    }
    fn u32s(name: &'static str, v: &[u32]) -> Array {
        Array::of(name, "<u4", v.iter().map(|x| x.to_le_bytes()))
    }
    fn bytes(name: &'static str, descr: &'static str, data: Vec<u8>) -> Array {
        Array::of(name, descr, data.into_iter().map(|b| [b]))
    }

    /// The `.npy` file: magic, version 1.0, the header dict padded with spaces to a multiple
    /// of 64 bytes (ending in a newline), then the data, little-endian, C order.
    pub fn npy(&self) -> Vec<u8> {
        let dict = format!(
            "{{'descr': '{}', 'fortran_order': False, 'shape': ({},), }}",
            self.descr, self.len
        );
        let unpadded = 10 + dict.len() + 1;
        let pad = (64 - unpadded % 64) % 64;
        let header = format!("{dict}{}\n", " ".repeat(pad));
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        out.extend_from_slice(&self.data);
        out
    }
}

/// Every array of a dump: `step`, the particles (`p_*`) and the vortices (`v_*`), one
/// element per particle or vortex, in the state's order (ids ascending).
pub fn arrays<N: Real>(w: &World<N>) -> Vec<Array> {
    let (p, v) = (&w.particles, &w.vortices);
    vec![
        Array::u64s("step", &[w.step]),
        Array::u64s("p_id", &p.id),
        Array::bytes("p_kind", "|u1", p.kind.iter().map(|k| *k as u8).collect()),
        Array::f64s("p_x", &p.x),
        Array::f64s("p_y", &p.y),
        Array::f64s("p_vx", &p.vx),
        Array::f64s("p_vy", &p.vy),
        Array::f64s("p_temp", &p.temp),
        Array::u32s("p_age", &p.age),
        Array::u64s("v_id", &v.id),
        Array::f64s("v_x", &v.x),
        Array::f64s("v_y", &v.y),
        Array::f64s("v_radius", &v.radius),
        Array::f64s("v_v_r", &v.v_r),
        Array::f64s("v_v_max", &v.v_max),
        Array::bytes("v_sign", "|i1", v.sign.iter().map(|s| *s as u8).collect()),
        Array::bytes("v_phase", "|u1", v.phase.iter().map(|s| *s as u8).collect()),
        Array::u32s("v_age", &v.age),
    ]
}

/// A ZIP archive of `name.npy` entries, stored (method 0), with the CRC-32 of each.
pub fn npz(arrays: &[Array]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for a in arrays {
        let data = a.npy();
        let name = format!("{}.npy", a.name);
        let crc = crc32fast::hash(&data);
        let offset = out.len() as u32;
        // Version 2.0, no flags, stored, no time (1980-01-01), sizes known up front.
        let fixed = |sig: u32, central: bool| {
            let mut h = sig.to_le_bytes().to_vec();
            if central {
                h.extend_from_slice(&20u16.to_le_bytes()); // made by
            }
            for v in [20u16, 0, 0, 0, 0x21] {
                h.extend_from_slice(&v.to_le_bytes());
            }
            for v in [crc, data.len() as u32, data.len() as u32] {
                h.extend_from_slice(&v.to_le_bytes());
            }
            h.extend_from_slice(&(name.len() as u16).to_le_bytes());
            h.extend_from_slice(&0u16.to_le_bytes()); // extra field
            h
        };
        out.extend(fixed(0x0403_4b50, false));
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(&data);
        central.extend(fixed(0x0201_4b50, true));
        // Comment length, disk, internal and external attributes, offset of the local header.
        for v in [0u16, 0, 0] {
            central.extend_from_slice(&v.to_le_bytes());
        }
        central.extend_from_slice(&0u32.to_le_bytes());
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let (cd_offset, cd_len, n) = (out.len() as u32, central.len() as u32, arrays.len() as u16);
    out.extend(central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    for v in [0u16, 0, n, n] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&cd_len.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // comment
    out
}
