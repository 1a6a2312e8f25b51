//! Decoding an image file someone sent (a style's transfer or texture
//! image), bounded before any pixel is decoded, with errors that keep what
//! the system or the decoder said as their source.

use std::path::Path;

use crate::confine::{open_regular, ConfineError, Opened, ReadError};

#[derive(Debug, thiserror::Error)]
pub enum ImageFileError {
    #[error("cannot read {what}")]
    Read {
        what: String,
        #[source]
        source: std::io::Error,
    },
    /// Not a file that is read: not a regular file, or too large.
    #[error("{what} {why}")]
    Refused { what: String, why: ReadError },
    #[error("cannot read {what}")]
    Decode {
        what: String,
        #[source]
        source: image::ImageError,
    },
    #[error(
        "{what} is {}×{} pixels; at most {}×{} is read, and not an empty one",
        size[0], size[1], max[0], max[1]
    )]
    Size {
        what: String,
        size: [u32; 2],
        max: [u32; 2],
    },
    #[error("{what} is {width} pixel(s) wide: need at least 2")]
    Narrow { what: String, width: u32 },
}

impl ImageFileError {
    /// The message followed by its sources, for errors that are kept as
    /// text (a style's key, the panel's status line).
    pub fn full_message(&self) -> String {
        let mut text = self.to_string();
        let mut source = std::error::Error::source(self);
        while let Some(s) = source {
            text.push_str(": ");
            text.push_str(&s.to_string());
            source = s.source();
        }
        text
    }
}

/// Decodes the image file at `path`: only a regular file of at most
/// `max_bytes`, whose dimensions (read from its header) are at most `max`
/// before any pixel is decoded, decoded with `max_alloc` as the decoder's
/// limit. Messages start with `what` (e.g. "transfer image PATH").
pub fn decode_bounded(
    path: &Path,
    what: &str,
    max_bytes: u64,
    max: [u32; 2],
    max_alloc: u64,
) -> Result<image::DynamicImage, ImageFileError> {
    let opened = open_regular(path).map_err(|e| refused(what, e.into()))?;
    decode_opened(opened, what, max_bytes, max, max_alloc)
}

fn refused(what: &str, e: ReadError) -> ImageFileError {
    match e {
        ReadError::Confine(ConfineError::Io(source)) => ImageFileError::Read {
            what: what.to_owned(),
            source,
        },
        why => ImageFileError::Refused {
            what: what.to_owned(),
            why,
        },
    }
}

/// [`decode_bounded`] for a file already opened (beneath a style's folder).
pub fn decode_opened(
    opened: Opened,
    what: &str,
    max_bytes: u64,
    max: [u32; 2],
    max_alloc: u64,
) -> Result<image::DynamicImage, ImageFileError> {
    let bytes = opened.read_bounded(max_bytes).map_err(|e| refused(what, e))?;
    let what = || what.to_owned();
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|source| ImageFileError::Read { what: what(), source })
    };
    let decode = |source| ImageFileError::Decode { what: what(), source };
    let (w, h) = reader()?.into_dimensions().map_err(decode)?;
    if w > max[0] || h > max[1] || w == 0 || h == 0 {
        return Err(ImageFileError::Size {
            what: what(),
            size: [w, h],
            max,
        });
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(max[0]);
    limits.max_image_height = Some(max[1]);
    limits.max_alloc = Some(max_alloc);
    let mut r = reader()?;
    r.limits(limits);
    r.decode().map_err(decode)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_file_keeps_the_system_error_as_its_source() {
        let path = std::env::temp_dir().join(format!("projtex-no-such-image-{}.png", std::process::id()));
        let e = decode_bounded(&path, "texture image x.png", 1 << 20, [64, 64], 1 << 20).unwrap_err();
        assert_eq!(e.to_string(), "cannot read texture image x.png");
        let io = std::error::Error::source(&e)
            .and_then(|s| s.downcast_ref::<std::io::Error>())
            .expect("the io::Error is the source");
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
        assert!(
            e.full_message().starts_with("cannot read texture image x.png: "),
            "{}",
            e.full_message()
        );
    }
}
