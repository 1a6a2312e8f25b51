//! Reading files that a file someone sent names: the name is resolved by
//! the kernel beneath a handle of the folder the person named (see
//! [`beneath`]; symlinks inside the folder resolve, leaving it is refused),
//! only regular files are opened, opening never blocks, and no more is read
//! than asked for. Writes a script asks for go the same way.

#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::fs::Metadata;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

mod beneath;
pub use beneath::{resolver, Folder, Opened, Resolver};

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
    #[error("is {0}, not a regular file; refusing to replace it")]
    NotReplaced(&'static str),
    #[error("has {actual} bytes, fewer than the {wanted} the file declares")]
    Short { wanted: u64, actual: u64 },
}

/// The most projtex reads of each kind of file a person names, checked
/// from the file's size before anything is read (docs/reliability.md says
/// why each is what it is). Models: `scene::gltf::MAX_FILE_BYTES`.
pub const STYLE_BYTES: u64 = 16 << 20;
pub const SCRIPT_BYTES: u64 = 64 << 20;
pub const CSV_BYTES: u64 = 256 << 20;

/// Reads a text file a person named (a style, a script, a CSV): a regular
/// file after following symlinks, opened without blocking, of at most
/// `limit` bytes, in UTF-8. An error reading it keeps the system's error
/// as [`TextError::Io`]; every other refusal is a message.
pub fn read_text(path: &Path, limit: u64) -> Result<String, TextError> {
    let bytes = read_bounded(path, limit).map_err(|e| match e {
        ReadError::Confine(ConfineError::Io(e)) => TextError::Io(e),
        other => TextError::Refused(other.to_string()),
    })?;
    String::from_utf8(bytes).map_err(|e| {
        TextError::Refused(format!(
            "is not UTF-8 text (byte {} is not)",
            e.utf8_error().valid_up_to()
        ))
    })
}

#[derive(Debug, thiserror::Error)]
pub enum TextError {
    #[error("cannot read")]
    Io(#[source] std::io::Error),
    #[error("{0}")]
    Refused(String),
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
/// path without NUL bytes (`root` is named in the error).
fn relative_checked(relative: &Path, root: &Path) -> Result<(), ConfineError> {
    if relative.as_os_str().is_empty() {
        return Err(ConfineError::Empty);
    }
    if relative.as_os_str().as_encoded_bytes().contains(&0) {
        return Err(ConfineError::Nul);
    }
    if relative.has_root() || relative.components().any(|c| matches!(c, Component::Prefix(_))) {
        return Err(ConfineError::Absolute { root: root.to_owned() });
    }
    Ok(())
}

/// Opens `relative` beneath `root` (see [`Folder::open_file`]).
pub fn open_inside(root: &Path, relative: &Path) -> Result<Opened, ConfineError> {
    Folder::open(root)?.open_file(relative)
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

/// Opens a regular file the person named for reading without blocking:
/// the name is checked first (a device is never opened), and the open file
/// again (the name may have changed in between). `O_NONBLOCK` keeps a FIFO
/// swapped in between from blocking the open.
pub fn open_regular(path: &Path) -> Result<Opened, ConfineError> {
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
    Ok(Opened {
        file,
        len: meta.len(),
        path: path.to_owned(),
    })
}

/// Reads a whole regular file the person named of at most `limit` bytes.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    open_regular(path)?.read_bounded(limit)
}

impl Opened {
    /// Reads exactly `wanted` bytes from the start (the file may be
    /// longer); memory grows with what is actually read, not with `wanted`.
    pub fn read_prefix(self, wanted: u64) -> Result<Vec<u8>, ConfineError> {
        if self.len < wanted {
            return Err(ConfineError::Short {
                wanted,
                actual: self.len,
            });
        }
        let mut out = Vec::new();
        self.file.take(wanted).read_to_end(&mut out)?;
        if (out.len() as u64) < wanted {
            return Err(ConfineError::Short {
                wanted,
                actual: out.len() as u64,
            });
        }
        Ok(out)
    }

    /// Reads the whole file if it has at most `limit` bytes.
    pub fn read_bounded(self, limit: u64) -> Result<Vec<u8>, ReadError> {
        if self.len > limit {
            return Err(ReadError::TooLarge { len: self.len, limit });
        }
        let mut out = Vec::new();
        // One byte past the limit tells a file that grew since the check.
        self.file
            .take(limit.saturating_add(1))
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
        std::fs::create_dir_all(d.join("inner/sub")).unwrap();
        d
    }

    const RESOLVERS: [Resolver; 2] = [Resolver::Openat2, Resolver::Walk];

    #[test]
    fn relative_paths_stay_inside() {
        let d = temp("rel");
        std::fs::write(d.join("inner/a.bin"), b"abc").unwrap();
        std::fs::write(d.join("outside.bin"), b"x").unwrap();
        let root = d.join("inner");
        std::os::unix::fs::symlink("../outside.bin", root.join("link.bin")).unwrap();
        std::os::unix::fs::symlink("a.bin", root.join("ok.bin")).unwrap();
        std::os::unix::fs::symlink("../a.bin", root.join("sub/up.bin")).unwrap();
        std::os::unix::fs::symlink("sub", root.join("subdir")).unwrap();
        std::os::unix::fs::symlink("/etc", root.join("etc")).unwrap();
        std::os::unix::fs::symlink("loop2", root.join("loop1")).unwrap();
        std::os::unix::fs::symlink("loop1", root.join("loop2")).unwrap();
        for r in RESOLVERS {
            let f = Folder::open_with(&root, r).unwrap();
            let read = |rel: &str| f.open_file(Path::new(rel)).and_then(|o| o.read_prefix(3));
            for ok in [
                "a.bin",
                "./a.bin",
                "ok.bin",
                "sub/up.bin",
                "subdir/up.bin",
                "sub/../a.bin",
            ] {
                assert_eq!(read(ok).unwrap(), b"abc", "{r:?} {ok}");
            }
            let opened = f.open_file(Path::new("ok.bin")).unwrap();
            assert_eq!(opened.path, std::fs::canonicalize(root.join("a.bin")).unwrap());
            for out in [
                "../outside.bin",
                "link.bin",
                "etc/hostname",
                "sub/../../outside.bin",
                "../inner/a.bin",
            ] {
                assert!(
                    matches!(read(out), Err(ConfineError::Outside { .. })),
                    "{r:?} {out}: {:?}",
                    read(out).err()
                );
            }
            assert!(
                matches!(read("/etc/passwd"), Err(ConfineError::Absolute { .. })),
                "{r:?}"
            );
            assert!(matches!(read(""), Err(ConfineError::Empty)));
            assert!(
                matches!(read("missing.bin"), Err(ConfineError::Io(e)) if e.kind() == std::io::ErrorKind::NotFound)
            );
            assert!(
                matches!(read("sub"), Err(ConfineError::NotRegular("a directory"))),
                "{r:?}"
            );
            assert!(matches!(read("loop1"), Err(ConfineError::Io(_))), "{r:?}");
            assert!(matches!(
                f.open_file(Path::new("a.bin")).unwrap().read_prefix(4),
                Err(ConfineError::Short { wanted: 4, actual: 3 })
            ));
            assert!(matches!(
                f.open_file(Path::new("a.bin")).unwrap().read_bounded(2),
                Err(ReadError::TooLarge { .. })
            ));
        }
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn fifos_are_refused_without_blocking() {
        let d = temp("fifo");
        let root = d.join("inner");
        rustix::fs::mknodat(
            rustix::fs::CWD,
            root.join("pipe"),
            rustix::fs::FileType::Fifo,
            rustix::fs::Mode::from_raw_mode(0o600),
            0,
        )
        .unwrap();
        for r in RESOLVERS {
            let f = Folder::open_with(&root, r).unwrap();
            assert!(matches!(
                f.open_file(Path::new("pipe")),
                Err(ConfineError::NotRegular("a FIFO"))
            ));
            assert!(matches!(
                f.write_atomic(Path::new("pipe"), b"x"),
                Err(ConfineError::NotReplaced("a FIFO"))
            ));
        }
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn outputs_stay_inside() {
        use std::os::unix::fs::{symlink, PermissionsExt};
        let d = temp("out");
        let root = d.join("inner");
        symlink("..", root.join("up")).unwrap();
        symlink("../escape.png", root.join("link.png")).unwrap();
        symlink("sub/t.png", root.join("inside.png")).unwrap();
        symlink("sub/new.png", root.join("dangling.png")).unwrap();
        std::fs::write(root.join("sub/t.png"), b"old").unwrap();
        std::fs::set_permissions(root.join("sub/t.png"), std::fs::Permissions::from_mode(0o640)).unwrap();
        for r in RESOLVERS {
            let f = Folder::open_with(&root, r).unwrap();
            let real = std::fs::canonicalize(&root).unwrap();
            assert_eq!(
                f.write_atomic(Path::new("new.png"), b"n").unwrap(),
                real.join("new.png")
            );
            assert_eq!(std::fs::read(root.join("new.png")).unwrap(), b"n");
            for bad in ["../new.png", "a/../b.png", "up/x.png", "link.png", "."] {
                assert!(
                    matches!(f.write_atomic(Path::new(bad), b"x"), Err(ConfineError::Outside { .. })),
                    "{r:?} {bad}"
                );
            }
            assert!(matches!(
                f.write_atomic(Path::new("/tmp/new.png"), b"x"),
                Err(ConfineError::Absolute { .. })
            ));
            assert!(matches!(
                f.write_atomic(Path::new("sub"), b"x"),
                Err(ConfineError::NotReplaced("a directory"))
            ));
            // A missing folder is not created.
            assert!(f.write_atomic(Path::new("missing/x.png"), b"x").is_err());
            // A link inside is written through and stays a link; the
            // target keeps its permissions.
            f.write_atomic(Path::new("inside.png"), b"new").unwrap();
            assert!(std::fs::symlink_metadata(root.join("inside.png")).unwrap().is_symlink());
            assert_eq!(std::fs::read(root.join("sub/t.png")).unwrap(), b"new");
            assert_eq!(
                std::fs::metadata(root.join("sub/t.png")).unwrap().permissions().mode() & 0o777,
                0o640
            );
            f.write_atomic(Path::new("dangling.png"), b"d").unwrap();
            assert_eq!(std::fs::read(root.join("sub/new.png")).unwrap(), b"d");
            std::fs::remove_file(root.join("sub/new.png")).unwrap();
        }
        assert!(!d.join("escape.png").exists() && !d.join("x.png").exists());
        // Nothing but what was asked for is left (no temporary files).
        let mut names: Vec<_> = std::fs::read_dir(&root)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["dangling.png", "inside.png", "link.png", "new.png", "sub", "up"]
        );
        std::fs::remove_dir_all(&d).ok();
    }

    /// The swap race against both resolvers (the loader's run is in
    /// tests/inputs/confine_race.rs): a sub-folder exchanged with a symlink
    /// out while files are opened and written beneath the folder.
    #[test]
    fn swapping_a_folder_for_a_symlink_out_never_escapes() {
        use std::sync::atomic::{AtomicBool, Ordering};
        let d = temp("race");
        let root = d.join("inner");
        std::fs::write(root.join("sub/f"), b"in").unwrap();
        std::fs::create_dir_all(d.join("out")).unwrap();
        std::fs::write(d.join("out/f"), b"out").unwrap();
        std::os::unix::fs::symlink("../out", root.join("swap")).unwrap();
        for r in RESOLVERS {
            let f = Folder::open_with(&root, r).unwrap();
            let stop = AtomicBool::new(false);
            let (mut inside, mut refused) = (0, 0);
            std::thread::scope(|s| {
                s.spawn(|| {
                    while !stop.load(Ordering::Relaxed) {
                        rustix::fs::renameat_with(
                            rustix::fs::CWD,
                            root.join("sub"),
                            rustix::fs::CWD,
                            root.join("swap"),
                            rustix::fs::RenameFlags::EXCHANGE,
                        )
                        .unwrap();
                    }
                });
                // At least 1,000 rounds, and on until both states were seen
                // (on a busy machine the swapper may not run for a while).
                let t = std::time::Instant::now();
                let mut rounds = 0;
                while rounds < 1000 || (inside == 0 || refused == 0) && t.elapsed().as_secs() < 20 {
                    rounds += 1;
                    match f.open_file(Path::new("sub/f")).and_then(|o| o.read_prefix(2)) {
                        Ok(b) => {
                            assert_eq!(b, b"in", "{r:?} read outside");
                            inside += 1;
                        }
                        Err(ConfineError::Outside { .. }) => refused += 1,
                        Err(e) => panic!("{r:?}: {e}"),
                    }
                    match f.write_atomic(Path::new("sub/w"), b"w") {
                        Ok(_) | Err(ConfineError::Outside { .. }) => {}
                        Err(e) => panic!("{r:?}: {e}"),
                    }
                }
                stop.store(true, Ordering::Relaxed);
            });
            assert!(inside > 0 && refused > 0, "{r:?}: {inside} inside, {refused} refused");
            assert!(!d.join("out/w").exists(), "{r:?} wrote outside");
        }
        std::fs::remove_dir_all(&d).ok();
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_not_opened() {
        assert!(matches!(
            open_regular(Path::new("/dev/zero")).and_then(|o| o.read_prefix(16)),
            Err(ConfineError::NotRegular("a character device"))
        ));
        assert!(matches!(
            open_regular(Path::new("/")),
            Err(ConfineError::NotRegular("a directory"))
        ));
        for r in RESOLVERS {
            let f = Folder::open_with(Path::new("/dev"), r).unwrap();
            assert!(matches!(
                f.open_file(Path::new("zero")),
                Err(ConfineError::NotRegular("a character device"))
            ));
        }
    }
}
