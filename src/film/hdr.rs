//! Radiance RGBE images (`.hdr`, `.pic`) through the `image` crate's decoder:
//! new-RLE, old-RLE and flat scanlines, `EXPOSURE` undone, the `-Y H +X W`
//! and `+Y H +X W` (bottom row first) orientations. Errors name the file.

use crate::{Error, Result};
use image::codecs::hdr::HdrDecoder;
use image::error::{ImageError, ImageFormatHint, UnsupportedErrorKind};
use image::{DynamicImage, ImageDecoder};
use std::borrow::Cow;
use std::path::Path;

/// Read a Radiance HDR file: (w, h, rgb), rows top first.
pub fn read(path: &Path) -> Result<(usize, usize, Vec<f32>)> {
    let bytes = std::fs::read(path)
        .map_err(|e| Error::Runtime(format!("cannot read HDR {}: {e}", path.display())))?;
    decode(&bytes, &path.display().to_string())
}

/// Decode the bytes of a Radiance HDR file (`name` is shown in errors).
pub fn decode(bytes: &[u8], name: &str) -> Result<(usize, usize, Vec<f32>)> {
    let bad = |m: String| Error::Invalid(format!("cannot decode HDR {name}: {m}"));
    if !bytes.starts_with(b"#?") {
        return Err(bad("not a Radiance HDR file (no '#?' signature)".into()));
    }
    let (bytes, bottom_up) = orient(bytes).map_err(bad)?;
    // Strict mode checks the "#?RADIANCE" signature; other "#?" files ("#?RGBE") are read leniently.
    let strict = bytes.starts_with(b"#?RADIANCE");
    let decoder = HdrDecoder::with_strictness(&bytes[..], strict).map_err(|e| bad(describe(e)))?;
    let exposure = decoder.metadata().exposure.unwrap_or(1.0);
    if !(exposure.is_finite() && exposure > 0.0) {
        return Err(bad(format!("bad EXPOSURE {exposure}")));
    }
    let (w, h) = decoder.dimensions();
    let (w, h) = (w as usize, h as usize);
    if w == 0 || h == 0 {
        return Err(bad(format!("bad image size {w}x{h}")));
    }
    let mut rgb = DynamicImage::from_decoder(decoder)
        .map_err(|e| bad(describe(e)))?
        .into_rgb32f()
        .into_raw();
    if exposure != 1.0 {
        rgb.iter_mut().for_each(|x| *x /= exposure);
    }
    if bottom_up {
        rgb = rgb.chunks_exact(w * 3).rev().flatten().copied().collect();
    }
    Ok((w, h, rgb))
}

/// The bytes for the decoder, which reads `-Y H +X W` only: a `+Y` line is
/// rewritten as `-Y` and reported (true) so the rows can be flipped after.
fn orient(bytes: &[u8]) -> std::result::Result<(Cow<'_, [u8]>, bool), String> {
    // The header ends at its first empty line; the resolution line follows.
    let start = bytes
        .windows(2)
        .position(|w| w == b"\n\n")
        .ok_or("truncated header")?
        + 2;
    let stop = bytes[start..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |i| start + i);
    let line = String::from_utf8_lossy(&bytes[start..stop]);
    let fields: Vec<&str> = line.split_whitespace().collect();
    match fields.as_slice() {
        ["-Y", _, "+X", _] => Ok((Cow::Borrowed(bytes), false)),
        ["+Y", _, "+X", _] => {
            let sign = start + bytes[start..].iter().position(|&b| b == b'+').unwrap_or(0);
            let mut owned = bytes.to_vec();
            owned[sign] = b'-';
            Ok((Cow::Owned(owned), true))
        }
        _ => Err(format!(
            "unsupported resolution line '{}' (need -Y H +X W or +Y H +X W)",
            fields.join(" ")
        )),
    }
}

fn describe(e: ImageError) -> String {
    match &e {
        ImageError::Unsupported(u) => match u.kind() {
            UnsupportedErrorKind::Format(ImageFormatHint::Name(f)) => {
                format!("unsupported FORMAT {f} (only 32-bit_rle_rgbe)")
            }
            _ => e.to_string(),
        },
        ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "truncated pixel data".into()
        }
        _ => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::decode;

    const BODY: &[u8] =
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=2\n\n-Y 2 +X 1\n\x80\x40\x20\x81\0\0\0\0";

    #[test]
    fn flat_pixels_exposure_and_orientation() {
        let (w, h, px) = decode(BODY, "t").unwrap();
        assert_eq!((w, h), (1, 2));
        assert_eq!(px, [0.5, 0.25, 0.125, 0.0, 0.0, 0.0]);
        let mut up = BODY.to_vec();
        let at = up.windows(2).position(|w| w == b"-Y").unwrap();
        up[at] = b'+';
        let (_, _, px) = decode(&up, "t").unwrap();
        assert_eq!(px, [0.0, 0.0, 0.0, 0.5, 0.25, 0.125]);
    }

    #[test]
    fn errors_name_the_file() {
        let e = decode(&BODY[..BODY.len() - 3], "x.hdr").unwrap_err();
        assert!(e.to_string().contains("x.hdr"), "{e}");
        let e = decode(b"P6\n", "y.hdr").unwrap_err();
        assert!(e.to_string().contains("y.hdr"), "{e}");
    }
}
