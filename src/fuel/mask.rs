//! A fuel region's shape from a picture: dark pixels (luma below one half, and opaque) are
//! fuel. Looked up beside the scene file first, then from the working directory. The PNG's
//! header is checked against the size limit before any pixel buffer is allocated, and the
//! decoder's memory is bounded.

use super::region::MAX_CELLS_ACROSS;
use crate::input::{Doc, SceneError};

/// The mask rows of the PNG `file` (`key` at `at` in the scene, for messages).
#[cfg(feature = "output")]
pub fn image_rows(doc: &Doc, file: &str, at: usize, key: &str) -> Result<Vec<String>, SceneError> {
    let rel = std::path::Path::new(file);
    let beside = std::path::Path::new(doc.file).parent().map(|d| d.join(rel));
    let path = beside
        .filter(|p| p.exists())
        .unwrap_or_else(|| rel.to_path_buf());
    let fail = |m: String| doc.err_at(at, key, format!("{}: {m}", path.display()));
    if !path.exists() {
        let beside = std::path::Path::new(doc.file).parent().map(|d| d.join(rel));
        let msg = match beside.filter(|b| b.as_os_str() != rel.as_os_str()) {
            Some(b) => format!(
                "no such picture beside the scene ({}) or in the working directory",
                b.display()
            ),
            None => "no such picture".to_string(),
        };
        return Err(doc.err_at(at, key, format!("{file}: {msg}")));
    }
    let f = std::fs::File::open(&path).map_err(|e| fail(format!("cannot be read ({e})")))?;
    let max = MAX_CELLS_ACROSS as usize;
    // Room for the largest image kaen takes (4 channels of 16 bits), and no more.
    let limits = png::Limits {
        bytes: max * max * 8,
    };
    let mut dec = png::Decoder::new_with_limits(std::io::BufReader::new(f), limits);
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().map_err(|e| fail(png_words(&e)))?;
    let (w, h) = (reader.info().width as usize, reader.info().height as usize);
    if w > max || h > max {
        return Err(fail(format!("{w}x{h} is larger than {max}x{max} cells")));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| fail(format!("{w}x{h} is too large to decode")))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| fail(format!("its pixels cannot be read: {}", png_words(&e))))?;
    let ch = info.color_type.samples();
    Ok((0..h)
        .map(|y| row(&buf[y * w * ch..(y + 1) * w * ch], ch))
        .collect())
}

/// What is wrong with a PNG, in words (the decoder's own text in brackets).
#[cfg(feature = "output")]
fn png_words(e: &png::DecodingError) -> String {
    use png::DecodingError as E;
    match e {
        E::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "the file ends before the picture does (cut short?)".into()
        }
        E::IoError(io) => format!("cannot be read ({io})"),
        E::Format(f) => {
            let text = f.to_string();
            if text.to_lowercase().contains("signature") {
                "is not a PNG picture (its first bytes are not a PNG's)".into()
            } else {
                format!("is a damaged PNG ({text})")
            }
        }
        E::Parameter(p) => format!("cannot be decoded ({p})"),
        E::LimitsExceeded => {
            "would need more memory to decode than its size allows (a damaged or hostile file)"
                .into()
        }
    }
}

/// One row of pixels as mask characters.
#[cfg(feature = "output")]
fn row(px: &[u8], ch: usize) -> String {
    px.chunks(ch)
        .map(|p| {
            let luma = if ch >= 3 {
                (p[0] as u32 * 3 + p[1] as u32 * 6 + p[2] as u32) / 10
            } else {
                p[0] as u32
            };
            let opaque = ch == 2 && p[1] >= 128 || ch == 4 && p[3] >= 128 || ch == 1 || ch == 3;
            if opaque && luma < 128 {
                '#'
            } else {
                '.'
            }
        })
        .collect()
}

/// Without PNG support (a build without the `output` feature), an image mask is refused.
#[cfg(not(feature = "output"))]
pub fn image_rows(doc: &Doc, _file: &str, at: usize, key: &str) -> Result<Vec<String>, SceneError> {
    let _ = MAX_CELLS_ACROSS;
    Err(doc.err_at(at, key, "this build of kaen reads no pictures (built without the `output` feature): give the shape as `mask` rows"))
}
