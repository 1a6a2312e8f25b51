//! Writing results: files are written next to their destination and
//! renamed into place, so a failed write never destroys what was there.
//! A destination that is a symlink is written through: its target is
//! replaced, atomically, in the target's folder. Anything that is not a
//! regular file (a FIFO, a device, a folder) is refused, never replaced.

#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// Symlinks followed before giving up, as the kernel does (ELOOP).
const MAX_LINKS: usize = 40;

/// The file a write to `path` should replace: `path` itself, or the end of
/// its symlink chain. Errors when that is not a regular file (or missing).
pub fn write_target(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_owned();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&p) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(p),
            Err(e) => return Err(e),
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            Ok(m) if m.is_file() => return Ok(p),
            Ok(m) => {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!(
                        "{} is {}, not a regular file; refusing to replace it",
                        p.display(),
                        crate::confine::kind_of(&m)
                    ),
                ))
            }
        }
    }
    Err(std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("{}: more than {MAX_LINKS} levels of symbolic links", path.display()),
    ))
}

/// An output file named on the command line (`--csv`, `--plot`): refused
/// when parsed, before any work, where its target is not a regular file
/// that can be replaced (see [`write_target`]).
pub fn output_arg(s: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(s);
    write_target(&p).map_err(|e| e.to_string())?;
    Ok(p)
}

/// A write to `path`'s target ([`write_target`]), its folder, and its file
/// name: where files that become it are written first, so that renaming
/// them into place stays on one filesystem.
pub fn target_in_folder(path: &Path) -> std::io::Result<(PathBuf, PathBuf, String)> {
    let target = write_target(path)?;
    let dir = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_owned();
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    Ok((target, dir, name))
}

/// Writes `bytes` to `path` atomically (temporary file + rename), through
/// symlinks to their target, keeping an existing target's permissions.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    static SERIAL: AtomicU32 = AtomicU32::new(0);
    let (target, dir, name) = target_in_folder(path)?;
    let permissions = std::fs::metadata(&target).ok().map(|m| m.permissions());
    // create_new: never follows a symlink planted at the temporary name.
    let (tmp, mut f) = loop {
        let n = SERIAL.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.tmp-{}-{n}", std::process::id()));
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => break (tmp, f),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && n < 1000 => continue,
            Err(e) => return Err(e),
        }
    };
    let result = (|| {
        f.write_all(bytes)?;
        if let Some(p) = permissions {
            f.set_permissions(p)?;
        }
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, &target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[derive(Debug, thiserror::Error)]
pub enum WritePngError {
    #[error("cannot encode PNG")]
    Encode(#[source] image::ImageError),
    #[error("cannot write {}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Moves `written`, a finished file in the folder of `path`'s target
/// (see [`write_target`]), into its place: one rename, so a reader sees
/// the old file or the new one, and nothing that is not a regular file is
/// replaced.
pub fn rename_into_place(written: &Path, path: &Path) -> std::io::Result<()> {
    let target = write_target(path)?;
    std::fs::rename(written, target)
}

/// Encodes an RGBA image as PNG (8-bit, sRGB-encoded values).
pub fn encode_png(img: &image::RgbaImage) -> Result<Vec<u8>, WritePngError> {
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(WritePngError::Encode)?;
    Ok(bytes)
}

/// Encodes an RGBA image as PNG (8-bit, sRGB-encoded values) and writes it
/// atomically.
pub fn write_png(path: &Path, img: &image::RgbaImage) -> Result<(), WritePngError> {
    let bytes = encode_png(img)?;
    write_atomic(path, &bytes).map_err(|source| WritePngError::Write {
        path: path.to_owned(),
        source,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("projtex-out-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn atomic_write_replaces_and_failure_keeps_old() {
        let dir = dir("plain");
        let p = dir.join("a.bin");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        // A destination in a missing folder fails and leaves nothing behind.
        assert!(write_atomic(&dir.join("missing/x.bin"), b"x").is_err());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let e = write_atomic(&dir, b"x").unwrap_err().to_string();
        assert!(e.contains("a directory") && e.contains("refusing"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_failed_png_write_keeps_the_system_error_as_its_source() {
        let dir = dir("png");
        let e = write_png(&dir.join("missing/x.png"), &image::RgbaImage::new(2, 2)).unwrap_err();
        assert!(
            e.to_string().starts_with("cannot write ") && e.to_string().ends_with("x.png"),
            "{e}"
        );
        let io = std::error::Error::source(&e).and_then(|s| s.downcast_ref::<std::io::Error>());
        assert_eq!(io.map(std::io::Error::kind), Some(std::io::ErrorKind::NotFound));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[cfg(unix)]
    #[test]
    fn symlinks_are_written_through_and_special_files_refused() {
        use std::os::unix::fs::{symlink, PermissionsExt};
        let d = dir("links");
        std::fs::create_dir_all(d.join("real")).unwrap();
        let target = d.join("real/t.png");
        std::fs::write(&target, b"old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
        symlink("real/t.png", d.join("link.png")).unwrap();
        symlink("link.png", d.join("link2.png")).unwrap();
        write_atomic(&d.join("link2.png"), b"new").unwrap();
        assert!(std::fs::symlink_metadata(d.join("link.png"))
            .unwrap()
            .file_type()
            .is_symlink());
        assert!(std::fs::symlink_metadata(d.join("link2.png"))
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert_eq!(std::fs::metadata(&target).unwrap().permissions().mode() & 0o777, 0o640);
        // A dangling link creates its target.
        symlink("real/new.png", d.join("dangling.png")).unwrap();
        write_atomic(&d.join("dangling.png"), b"x").unwrap();
        assert_eq!(std::fs::read(d.join("real/new.png")).unwrap(), b"x");
        // Loops end with an error.
        symlink("loop_b", d.join("loop_a")).unwrap();
        symlink("loop_a", d.join("loop_b")).unwrap();
        assert!(write_atomic(&d.join("loop_a"), b"x").is_err());
        // A FIFO is never replaced (nor opened), also through a link; a
        // device takes the same path, and is not tried here because the
        // tests may run as root.
        let fifo = d.join("fifo");
        assert!(std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success());
        symlink("fifo", d.join("fifo.png")).unwrap();
        for p in [&fifo, &d.join("fifo.png")] {
            let e = write_atomic(p, b"x").unwrap_err().to_string();
            assert!(e.contains("a FIFO") && e.contains("refusing"), "{e}");
        }
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
        std::fs::remove_dir_all(&d).ok();
    }
}
