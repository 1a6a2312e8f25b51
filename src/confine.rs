//! Reading files that a file someone sent names: the name is resolved
//! inside a root folder (symlinks followed, then checked), only regular files
//! are opened, opening never blocks, and no more is read than asked for.
//!
//! The check and the open are two steps, so a local user who can swap a
//! folder for a symlink between them could still redirect the read; what
//! this guards against is the file's own content naming something outside.

#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::fs::{File, Metadata};
use std::io::Read;
use std::path::{Component, Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ConfineError {
    #[error("is an absolute path; only paths relative to {root} are allowed")]
    Absolute { root: PathBuf },
    #[error("leads outside {root}")]
    Outside { root: PathBuf },
    #[error("is empty")]
    Empty,
    #[error("contains a NUL byte")]
    Nul,
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("is {0}, not a regular file")]
    NotRegular(&'static str),
    #[error("has {actual} bytes, fewer than the {wanted} the file declares")]
    Short { wanted: u64, actual: u64 },
}

/// The system's error reading a file, kept as the source of an error that
/// is compared (style and script errors are): two are equal when their
/// kind and text are.
#[derive(Clone, Debug)]
pub struct IoCause(pub std::sync::Arc<std::io::Error>);

impl IoCause {
    pub fn new(e: std::io::Error) -> Self {
        Self(std::sync::Arc::new(e))
    }
}

impl std::fmt::Display for IoCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for IoCause {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

impl PartialEq for IoCause {
    fn eq(&self, other: &Self) -> bool {
        self.0.kind() == other.0.kind() && self.0.to_string() == other.0.to_string()
    }
}

/// What kind of file a metadata describes, for error messages.
pub fn kind_of(meta: &Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a directory"
    } else if meta.is_symlink() {
        "a symbolic link"
    } else if meta.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// The checks reads and writes share: `relative` is a non-empty relative
/// path without NUL bytes. Returns `root` resolved.
fn relative_under(root: &Path, relative: &Path) -> Result<PathBuf, ConfineError> {
    if relative.as_os_str().is_empty() {
        return Err(ConfineError::Empty);
    }
    if relative.as_os_str().as_encoded_bytes().contains(&0) {
        return Err(ConfineError::Nul);
    }
    let root_real = canonical_root(root)?;
    if relative.has_root() || relative.components().any(|c| matches!(c, Component::Prefix(_))) {
        return Err(ConfineError::Absolute { root: root_real });
    }
    Ok(root_real)
}

/// Resolves `relative` inside `root`, following symlinks, and requires the
/// result to stay inside `root` (also resolved). The result must exist.
pub fn resolve_inside(root: &Path, relative: &Path) -> Result<PathBuf, ConfineError> {
    let root_real = relative_under(root, relative)?;
    let real = std::fs::canonicalize(root_real.join(relative))?;
    if !real.starts_with(&root_real) {
        return Err(ConfineError::Outside { root: root_real });
    }
    Ok(real)
}

/// Resolves a path that is to be written (it and folders below `root` need
/// not exist yet) inside `root`. `..` is refused outright; the part that
/// exists is resolved with symlinks followed (an existing final symlink
/// too: a write goes to its target), and the result must stay inside
/// `root`.
pub fn resolve_output_inside(root: &Path, relative: &Path) -> Result<PathBuf, ConfineError> {
    let root_real = relative_under(root, relative)?;
    if relative.components().any(|c| matches!(c, Component::ParentDir)) {
        return Err(ConfineError::Outside { root: root_real });
    }
    let mut existing = root_real.join(relative);
    let mut rest = Vec::new();
    // symlink_metadata: a dangling symlink exists, and is refused below
    // (canonicalize cannot resolve it) rather than written through.
    while std::fs::symlink_metadata(&existing).is_err() {
        match (existing.file_name(), existing.parent()) {
            (Some(name), Some(parent)) => {
                rest.push(name.to_owned());
                existing = parent.to_owned();
            }
            _ => return Err(ConfineError::Outside { root: root_real }),
        }
    }
    let mut real = std::fs::canonicalize(&existing).map_err(|e| match std::fs::metadata(&existing) {
        Err(_) if existing.is_symlink() => ConfineError::NotRegular("a dangling symbolic link"),
        _ => ConfineError::Io(e),
    })?;
    real.extend(rest.iter().rev());
    if !real.starts_with(&root_real) || real == root_real {
        return Err(ConfineError::Outside { root: root_real });
    }
    Ok(real)
}

/// `root` resolved; an empty path (the parent of a bare file name) is the
/// current folder.
fn canonical_root(root: &Path) -> std::io::Result<PathBuf> {
    std::fs::canonicalize(if root.as_os_str().is_empty() {
        Path::new(".")
    } else {
        root
    })
}

/// `path` relative to `dir` when it lies inside it (both resolved), for
/// writing a reference that [`resolve_inside`] reads back.
pub fn relative_inside(dir: &Path, path: &Path) -> Option<PathBuf> {
    let dir = canonical_root(dir).ok()?;
    let path = std::fs::canonicalize(path).ok()?;
    path.strip_prefix(&dir).ok().map(Path::to_owned)
}

/// Opens a regular file for reading without blocking: the name is checked
/// first (a device is never opened), and the open file again (the name may
/// have changed in between). `O_NONBLOCK` keeps a FIFO swapped in between
/// from blocking the open.
pub fn open_regular(path: &Path) -> Result<(File, u64), ConfineError> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(ConfineError::NotRegular(kind_of(&meta)));
    }
    let mut opts = std::fs::OpenOptions::new();
    opts.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        opts.custom_flags(libc::O_NONBLOCK);
    }
    let file = opts.open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(ConfineError::NotRegular(kind_of(&meta)));
    }
    Ok((file, meta.len()))
}

/// Reads exactly `wanted` bytes from the start of a regular file (it may be
/// longer); memory grows with what is actually read, not with `wanted`.
pub fn read_prefix(path: &Path, wanted: u64) -> Result<Vec<u8>, ConfineError> {
    let (file, len) = open_regular(path)?;
    if len < wanted {
        return Err(ConfineError::Short { wanted, actual: len });
    }
    let mut out = Vec::new();
    file.take(wanted).read_to_end(&mut out)?;
    if (out.len() as u64) < wanted {
        return Err(ConfineError::Short {
            wanted,
            actual: out.len() as u64,
        });
    }
    Ok(out)
}

/// Reads a whole regular file of at most `limit` bytes.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let (file, len) = open_regular(path)?;
    if len > limit {
        return Err(ReadError::TooLarge { len, limit });
    }
    let mut out = Vec::new();
    // One byte past the limit tells a file that grew since the check.
    file.take(limit.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(ConfineError::Io)?;
    if out.len() as u64 > limit {
        return Err(ReadError::TooLarge {
            len: out.len() as u64,
            limit,
        });
    }
    Ok(out)
}

#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error(transparent)]
    Confine(#[from] ConfineError),
    #[error("has {len} bytes, more than the limit of {limit}")]
    TooLarge { len: u64, limit: u64 },
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("projtex-confine-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("inner")).unwrap();
        d
    }

    #[test]
    fn relative_paths_stay_inside() {
        let d = temp("rel");
        std::fs::write(d.join("inner/a.bin"), b"abc").unwrap();
        std::fs::write(d.join("outside.bin"), b"x").unwrap();
        let root = d.join("inner");
        assert!(resolve_inside(&root, Path::new("a.bin")).is_ok());
        assert!(
            resolve_inside(&root, Path::new("./x/../a.bin")).is_err(),
            "x does not exist"
        );
        assert!(matches!(
            resolve_inside(&root, Path::new("../outside.bin")),
            Err(ConfineError::Outside { .. })
        ));
        assert!(matches!(
            resolve_inside(&root, Path::new("/etc/passwd")),
            Err(ConfineError::Absolute { .. })
        ));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink("../outside.bin", root.join("link.bin")).unwrap();
            assert!(matches!(
                resolve_inside(&root, Path::new("link.bin")),
                Err(ConfineError::Outside { .. })
            ));
            std::os::unix::fs::symlink("a.bin", root.join("ok.bin")).unwrap();
            assert!(resolve_inside(&root, Path::new("ok.bin")).is_ok());
        }
        assert_eq!(read_prefix(&root.join("a.bin"), 2).unwrap(), b"ab");
        assert!(matches!(
            read_prefix(&root.join("a.bin"), 4),
            Err(ConfineError::Short { wanted: 4, actual: 3 })
        ));
        assert!(matches!(
            read_bounded(&root.join("a.bin"), 2),
            Err(ReadError::TooLarge { .. })
        ));
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn outputs_stay_inside() {
        let d = temp("out");
        let root = d.join("inner");
        assert_eq!(
            resolve_output_inside(&root, Path::new("new.png")).unwrap(),
            std::fs::canonicalize(&root).unwrap().join("new.png")
        );
        assert!(resolve_output_inside(&root, Path::new("../new.png")).is_err());
        assert!(resolve_output_inside(&root, Path::new("/tmp/new.png")).is_err());
        assert!(resolve_output_inside(&root, Path::new(".")).is_err());
        assert!(resolve_output_inside(&root, Path::new("a/../b.png")).is_err());
        assert!(resolve_output_inside(&root, Path::new("new/deeper/x.png")).is_ok());
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink("..", root.join("up")).unwrap();
            std::os::unix::fs::symlink("../escape.png", root.join("link.png")).unwrap();
            assert!(resolve_output_inside(&root, Path::new("up/x.png")).is_err());
            assert!(resolve_output_inside(&root, Path::new("link.png")).is_err());
        }
        std::fs::remove_dir_all(&d).ok();
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_not_opened() {
        assert!(matches!(
            read_prefix(Path::new("/dev/zero"), 16),
            Err(ConfineError::NotRegular("a character device"))
        ));
        assert!(matches!(
            open_regular(Path::new("/")),
            Err(ConfineError::NotRegular("a directory"))
        ));
    }
}
