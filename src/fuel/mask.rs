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

#[cfg(all(test, feature = "output"))]
mod tests {
    use super::*;
    use png::{BitDepth, ColorType};
    use std::path::PathBuf;

    /// A folder of its own for one test's pictures (removed first if a run left it).
    fn folder(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("kaen-mask-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Writes a w x h PNG of `color` and `depth` whose raw samples are `data`.
    fn write_png(
        path: &std::path::Path,
        w: u32,
        h: u32,
        color: ColorType,
        depth: BitDepth,
        data: &[u8],
    ) {
        let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
        let mut e = png::Encoder::new(f, w, h);
        e.set_color(color);
        e.set_depth(depth);
        let mut wr = e.write_header().unwrap();
        wr.write_image_data(data).unwrap();
    }

    /// `image_rows` of `file` for a scene at `scene` (its folder is where pictures are
    /// looked up first).
    fn rows_of(scene: &str, file: &str) -> Result<Vec<String>, SceneError> {
        let doc = Doc::parse(scene, "image = \"x\"\n").unwrap();
        image_rows(&doc, file, 0, "fuel[0].image")
    }

    /// Luma (3 R + 6 G + B) / 10, fuel below 128: each weight on its own, and both sides of
    /// the threshold.
    #[test]
    fn a_pixel_is_fuel_where_its_luma_is_below_one_half() {
        let one = |p: &[u8], ch: usize| row(p, ch).chars().next().unwrap();
        // R alone: 76; G alone: 153; B alone: 25.
        assert_eq!(one(&[255, 0, 0], 3), '#');
        assert_eq!(one(&[0, 255, 0], 3), '.');
        assert_eq!(one(&[0, 0, 255], 3), '#');
        // 3 R + 6 G + B = 1279 (luma 127) and 1280 (128).
        assert_eq!(one(&[120, 120, 199], 3), '#');
        assert_eq!(one(&[120, 120, 200], 3), '.');
        assert_eq!(one(&[0, 213, 1], 3), '#'); // 1279
        assert_eq!(one(&[0, 213, 2], 3), '.'); // 1280
        assert_eq!(one(&[1, 212, 4], 3), '#'); // 1279
        assert_eq!(one(&[2, 212, 2], 3), '.'); // 1280

        // Grey: the sample itself.
        assert_eq!(one(&[127], 1), '#');
        assert_eq!(one(&[128], 1), '.');
        // Alpha: opaque from 128; a transparent dark pixel is not fuel.
        assert_eq!(one(&[0, 128], 2), '#');
        assert_eq!(one(&[0, 127], 2), '.');
        assert_eq!(one(&[127, 255], 2), '#');
        assert_eq!(one(&[128, 255], 2), '.');
        assert_eq!(one(&[0, 0, 0, 128], 4), '#');
        assert_eq!(one(&[0, 0, 0, 127], 4), '.');
        assert_eq!(one(&[0, 213, 2, 255], 4), '.');
        assert_eq!(one(&[0, 213, 1, 255], 4), '#');
        // A row is its pixels in order.
        assert_eq!(row(&[0, 255, 255, 255, 0, 255], 2), "#.#");
        assert_eq!(row(&[0, 0, 0, 255, 255, 255, 9, 9, 9], 3), "#.#");
    }

    /// Each colour type (grey, grey and alpha, RGB, RGBA, a palette) at 8 bits, grey and RGBA
    /// at 16, each pixel in its row and column. (Not tried: 1, 2 and 4 bits, 16-bit grey and
    /// alpha or RGB, transparency chunks.)
    #[test]
    fn every_kind_of_png_gives_its_pixels_row_by_row() {
        let d = folder("kinds");
        // 3 x 2: fuel at (0, 0), (2, 0) and (1, 1).
        let fuel = [[true, false, true], [false, true, false]];
        let want = vec!["#.#".to_string(), ".#.".to_string()];
        // Per kind: a fuel pixel and another, as raw samples.
        let kinds: [(ColorType, BitDepth, &[u8], &[u8]); 6] = [
            (ColorType::Grayscale, BitDepth::Eight, &[20], &[200]),
            (
                ColorType::Grayscale,
                BitDepth::Sixteen,
                &[127, 255],
                &[128, 0],
            ),
            (
                ColorType::GrayscaleAlpha,
                BitDepth::Eight,
                &[0, 255],
                &[0, 100],
            ),
            (ColorType::Rgb, BitDepth::Eight, &[255, 0, 0], &[0, 255, 0]),
            (
                ColorType::Rgba,
                BitDepth::Eight,
                &[0, 0, 0, 255],
                &[0, 0, 0, 0],
            ),
            (
                ColorType::Rgba,
                BitDepth::Sixteen,
                &[0, 0, 0, 0, 0, 0, 255, 255],
                &[255; 8],
            ),
        ];
        for (n, (color, depth, yes, no)) in kinds.iter().enumerate() {
            let px = |f: bool| if f { *yes } else { *no };
            let data: Vec<u8> = fuel
                .iter()
                .flatten()
                .flat_map(|&f| px(f).to_vec())
                .collect();
            let path = d.join(format!("k{n}.png"));
            write_png(&path, 3, 2, *color, *depth, &data);
            let scene = d.join("scene.toml");
            let got = rows_of(scene.to_str().unwrap(), &format!("k{n}.png"));
            assert_eq!(got.unwrap(), want, "{color:?} {depth:?}");
        }
        // A palette of two colours, expanded to RGB.
        let path = d.join("palette.png");
        let f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        let mut e = png::Encoder::new(f, 3, 2);
        e.set_color(ColorType::Indexed);
        e.set_depth(BitDepth::Eight);
        e.set_palette(vec![250, 250, 250, 10, 10, 10]);
        let mut wr = e.write_header().unwrap();
        wr.write_image_data(&[1, 0, 1, 0, 1, 0]).unwrap();
        drop(wr);
        let got = rows_of(d.join("s.toml").to_str().unwrap(), "palette.png");
        assert_eq!(got.unwrap(), want);
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// Up to 4096 pixels each way is taken (a 16-bit RGBA row of 4096 among them); one
    /// more either way is refused with the size message.
    #[test]
    fn pictures_up_to_the_size_limit_are_taken() {
        let d = folder("size");
        let scene = d.join("s.toml");
        let scene = scene.to_str().unwrap();
        let max = MAX_CELLS_ACROSS;
        for (w, h, ok) in [
            (max, 2, true),
            (2, max, true),
            (max + 1, 1, false),
            (1, max + 1, false),
        ] {
            let data = vec![0u8; (w * h * 8) as usize];
            write_png(
                &d.join("p.png"),
                w,
                h,
                ColorType::Rgba,
                BitDepth::Sixteen,
                &data,
            );
            match rows_of(scene, "p.png") {
                Ok(rows) => {
                    assert!(ok, "{w}x{h} taken");
                    assert_eq!(rows.len(), h as usize);
                    assert!(rows.iter().all(|r| r.len() == w as usize));
                }
                Err(e) => {
                    assert!(!ok, "{w}x{h} refused: {e}");
                    assert!(
                        e.msg
                            .ends_with(&format!("{w}x{h} is larger than {max}x{max} cells")),
                        "{e}"
                    );
                }
            }
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// A missing picture names where it was looked for: beside the scene when the scene
    /// is in another folder, else only the working directory.
    #[test]
    fn a_missing_picture_says_where_it_was_looked_for() {
        let d = folder("missing");
        let scene = d.join("s.toml");
        let e = rows_of(scene.to_str().unwrap(), "none.png").unwrap_err();
        let beside = d.join("none.png");
        assert_eq!(
            e.msg,
            format!(
                "none.png: no such picture beside the scene ({}) or in the working directory",
                beside.display()
            )
        );
        let e = rows_of("s.toml", "kaen-no-such-picture.png").unwrap_err();
        assert_eq!(e.msg, "kaen-no-such-picture.png: no such picture");
        assert_eq!(e.key, "fuel[0].image");
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// A file cut short is told apart from one that is not a PNG at all.
    #[test]
    fn a_damaged_picture_is_named_for_what_is_wrong() {
        let d = folder("damaged");
        let path = d.join("p.png");
        write_png(&path, 4, 4, ColorType::Grayscale, BitDepth::Eight, &[9; 16]);
        let whole = std::fs::read(&path).unwrap();
        let scene = d.join("s.toml");
        let scene = scene.to_str().unwrap();
        std::fs::write(&path, &whole[..whole.len() - 20]).unwrap();
        let e = rows_of(scene, "p.png").unwrap_err();
        assert!(
            e.msg
                .ends_with("the file ends before the picture does (cut short?)"),
            "{e}"
        );
        std::fs::write(&path, b"GIF89a not a png at all").unwrap();
        let e = rows_of(scene, "p.png").unwrap_err();
        assert!(
            e.msg
                .ends_with("is not a PNG picture (its first bytes are not a PNG's)"),
            "{e}"
        );
        // A folder opens but cannot be read: not "cut short".
        std::fs::create_dir(d.join("dir.png")).unwrap();
        let e = rows_of(scene, "dir.png").unwrap_err();
        assert!(e.msg.contains("dir.png: cannot be read ("), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
