//! Opening files beneath a folder held open: every name a stranger's file
//! gives is resolved by the kernel relative to the folder's handle, never
//! by re-resolving a path, so swapping a sub-folder for a symlink between
//! a check and an open cannot redirect a read or a write.
//!
//! On Linux ≥ 5.6 `openat2(RESOLVE_BENEATH | RESOLVE_NO_MAGICLINKS)` does
//! the resolving: symlinks inside the folder still resolve, and leaving it
//! is refused (`EXDEV`). Where `openat2` is missing (`ENOSYS`) or filtered
//! (`EPERM`, as some container sandboxes do), the same walk is done here one
//! component at a time, each opened with `O_NOFOLLOW` relative to the one
//! before, symlinks expanded by hand and `..` never climbing above the
//! folder.

use std::ffi::{OsStr, OsString};
use std::fs::File;
use std::io::Write;
use std::os::fd::{AsFd, BorrowedFd, OwnedFd};
use std::os::unix::ffi::OsStrExt;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU32, AtomicU8, Ordering};

use rustix::fs::{AtFlags, Mode, OFlags, ResolveFlags};
use rustix::io::Errno;

use super::{kind_of, relative_checked, ConfineError};

/// Symlinks followed before giving up, as the kernel does (`ELOOP`).
const MAX_LINKS: usize = 40;

/// Times an `openat2` that answered `EAGAIN` (a rename raced a `..`) is
/// tried again before the error is reported.
const EAGAIN_RETRIES: usize = 16;

/// How names are resolved beneath a folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resolver {
    /// The kernel's `openat2` with `RESOLVE_BENEATH | RESOLVE_NO_MAGICLINKS`.
    Openat2,
    /// One component at a time with `O_NOFOLLOW`.
    Walk,
}

/// 0: not yet known, 1: openat2 works, 2: it does not (walk).
static OPENAT2: AtomicU8 = AtomicU8::new(0);

/// The resolver this process uses: `openat2` unless the kernel lacks or
/// forbids it (tried once), or `PROJTEX_CONFINE=walk` asks for the walk
/// (for tests of the fallback on a kernel that has `openat2`).
pub fn resolver() -> Resolver {
    match OPENAT2.load(Ordering::Relaxed) {
        1 => Resolver::Openat2,
        2 => Resolver::Walk,
        _ => {
            let walk = std::env::var_os("PROJTEX_CONFINE").is_some_and(|v| v == "walk")
                || matches!(
                    rustix::fs::openat2(
                        rustix::fs::CWD,
                        ".",
                        OFlags::PATH | OFlags::DIRECTORY | OFlags::CLOEXEC,
                        Mode::empty(),
                        ResolveFlags::BENEATH,
                    ),
                    Err(Errno::NOSYS | Errno::PERM)
                );
            OPENAT2.store(if walk { 2 } else { 1 }, Ordering::Relaxed);
            if walk {
                Resolver::Walk
            } else {
                Resolver::Openat2
            }
        }
    }
}

/// A folder the person named, held open. Files named by a file in it are
/// opened beneath this handle.
#[derive(Debug)]
pub struct Folder {
    fd: OwnedFd,
    /// The folder resolved, for messages and for the paths of what is
    /// opened.
    shown: PathBuf,
    resolver: Resolver,
}

/// A regular file opened for reading beneath a folder.
pub struct Opened {
    pub file: File,
    pub len: u64,
    /// Where it lies: the folder's path joined with the name as resolved.
    /// For identity and messages only; never opened again.
    pub path: PathBuf,
}

impl Folder {
    /// Opens `root` (an empty path is the current folder). This is the one
    /// step that resolves a path the ordinary way: the person named it.
    pub fn open(root: &Path) -> Result<Self, ConfineError> {
        Self::open_with(root, resolver())
    }

    pub fn open_with(root: &Path, resolver: Resolver) -> Result<Self, ConfineError> {
        let root = if root.as_os_str().is_empty() {
            Path::new(".")
        } else {
            root
        };
        let fd = rustix::fs::openat(
            rustix::fs::CWD,
            root,
            OFlags::RDONLY | OFlags::DIRECTORY | OFlags::CLOEXEC,
            Mode::empty(),
        )
        .map_err(|e| ConfineError::Io(e.into()))?;
        let shown = std::fs::canonicalize(root)?;
        Ok(Self { fd, shown, resolver })
    }

    /// The folder, resolved.
    pub fn path(&self) -> &Path {
        &self.shown
    }

    fn outside(&self) -> ConfineError {
        ConfineError::Outside {
            root: self.shown.clone(),
        }
    }

    /// Opens the regular file `rel` names for reading, without blocking:
    /// the name is resolved beneath the folder to a path-only handle whose
    /// type is checked first (a device or FIFO is never opened for
    /// reading), then opened, and the open file checked again.
    pub fn open_file(&self, rel: &Path) -> Result<Opened, ConfineError> {
        relative_checked(rel, &self.shown)?;
        // Both opens resolve the whole name beneath the folder (a symlink
        // in a sub-folder may lead to a sibling), so neither can leave it.
        let probe = self.open_at(self.fd.as_fd(), rel.as_os_str(), OFlags::PATH)?;
        let meta = File::from(probe).metadata()?;
        if !meta.is_file() {
            return Err(ConfineError::NotRegular(kind_of(&meta)));
        }
        let fd = self.open_at(
            self.fd.as_fd(),
            rel.as_os_str(),
            OFlags::RDONLY | OFlags::NONBLOCK | OFlags::NOCTTY,
        )?;
        let file = File::from(fd);
        let meta = file.metadata()?;
        if !meta.is_file() {
            return Err(ConfineError::NotRegular(kind_of(&meta)));
        }
        let path = self.shown_path(&file, rel);
        Ok(Opened {
            file,
            len: meta.len(),
            path,
        })
    }

    /// Writes `bytes` to `rel` atomically: a temporary file created with
    /// `O_EXCL` in the target's folder (a handle resolved beneath this
    /// one), then renamed over the target within that folder. A symlink at
    /// the name is followed (its target must lie inside too) and stays a
    /// link; anything that is not a regular file is refused, never
    /// replaced. An existing target's permissions are kept. `..` in `rel`
    /// is refused. Returns where the file was written.
    pub fn write_atomic(&self, rel: &Path, bytes: &[u8]) -> Result<PathBuf, ConfineError> {
        self.check_output_name(rel)?;
        let mut rel = rel.to_owned();
        for _ in 0..MAX_LINKS {
            let (dir, name) = self.parent_and_name(&rel)?;
            let dir = self.reopen_dir(dir)?;
            // The entry itself (a symlink is not followed), as a path-only
            // handle whose metadata names its kind as every refusal does.
            let entry = match rustix::fs::openat(
                &dir,
                name.as_os_str(),
                OFlags::PATH | OFlags::NOFOLLOW | OFlags::CLOEXEC,
                Mode::empty(),
            ) {
                Err(Errno::NOENT) => return self.replace(&dir, &name, None, bytes, &rel),
                Err(e) => return Err(ConfineError::Io(e.into())),
                Ok(fd) => fd,
            };
            let meta = File::from(entry.try_clone()?).metadata()?;
            if meta.is_symlink() {
                let link = rustix::fs::readlinkat(&entry, "", Vec::new()).map_err(|e| ConfineError::Io(e.into()))?;
                let link = PathBuf::from(OsStr::from_bytes(link.as_bytes()));
                if link.has_root() {
                    return Err(self.outside());
                }
                rel = rel.parent().unwrap_or(Path::new("")).join(link);
                continue;
            }
            if !meta.is_file() {
                return Err(ConfineError::NotReplaced(kind_of(&meta)));
            }
            let mode = Mode::from_raw_mode(std::os::unix::fs::PermissionsExt::mode(&meta.permissions()));
            return self.replace(&dir, &name, Some(mode), bytes, &rel);
        }
        Err(ConfineError::Io(Errno::LOOP.into()))
    }

    /// The checks on a name to write that need no file system (what
    /// [`Folder::write_atomic`] checks first): relative, without `..`,
    /// naming a file.
    pub fn check_output_name(&self, rel: &Path) -> Result<(), ConfineError> {
        relative_checked(rel, &self.shown)?;
        if rel.components().any(|c| matches!(c, Component::ParentDir)) || !has_name(rel) {
            return Err(self.outside());
        }
        Ok(())
    }

    fn replace(
        &self,
        dir: &OwnedFd,
        name: &OsStr,
        mode: Option<Mode>,
        bytes: &[u8],
        rel: &Path,
    ) -> Result<PathBuf, ConfineError> {
        static SERIAL: AtomicU32 = AtomicU32::new(0);
        let (tmp, fd) = loop {
            let n = SERIAL.fetch_add(1, Ordering::Relaxed);
            let mut tmp = OsString::from(".");
            tmp.push(name);
            tmp.push(format!(".tmp-{}-{n}", std::process::id()));
            // O_EXCL: never follows a symlink planted at the temporary name.
            match rustix::fs::openat(
                dir,
                tmp.as_os_str(),
                OFlags::WRONLY | OFlags::CREATE | OFlags::EXCL | OFlags::CLOEXEC | OFlags::NOFOLLOW,
                Mode::from_raw_mode(0o666),
            ) {
                Ok(fd) => break (tmp, fd),
                Err(Errno::EXIST) if n < 1000 => continue,
                Err(e) => return Err(ConfineError::Io(e.into())),
            }
        };
        let result = (|| -> std::io::Result<()> {
            let mut f = File::from(fd);
            f.write_all(bytes)?;
            if let Some(m) = mode {
                rustix::fs::fchmod(&f, m)?;
            }
            f.sync_all()?;
            drop(f);
            rustix::fs::renameat(dir, tmp.as_os_str(), dir, name)?;
            // The rename itself on disk; a folder that cannot be synced
            // (some filesystems) still has the file.
            let _ = rustix::fs::fsync(dir);
            Ok(())
        })();
        if let Err(e) = result {
            let _ = rustix::fs::unlinkat(dir, tmp.as_os_str(), AtFlags::empty());
            return Err(ConfineError::Io(e));
        }
        Ok(self.shown.join(rel))
    }

    /// The folder `rel`'s last component lies in (resolved beneath this
    /// one) and that component.
    fn parent_and_name(&self, rel: &Path) -> Result<(OwnedFd, OsString), ConfineError> {
        let name = match rel.components().next_back() {
            Some(Component::Normal(n)) => n.to_owned(),
            // `a/..` or `.`: names a folder, never a file.
            _ => return Err(ConfineError::NotRegular("a directory")),
        };
        let parent = rel.parent().filter(|p| !p.as_os_str().is_empty());
        let dir = match parent {
            None => rustix::io::fcntl_dupfd_cloexec(&self.fd, 0).map_err(|e| ConfineError::Io(e.into()))?,
            Some(p) => self.open_at(self.fd.as_fd(), p.as_os_str(), OFlags::PATH | OFlags::DIRECTORY)?,
        };
        Ok((dir, name))
    }

    /// A folder handle that can be written in and synced (an `O_PATH` one
    /// cannot be synced).
    fn reopen_dir(&self, dir: OwnedFd) -> Result<OwnedFd, ConfineError> {
        rustix::fs::openat(
            &dir,
            ".",
            OFlags::RDONLY | OFlags::DIRECTORY | OFlags::CLOEXEC,
            Mode::empty(),
        )
        .map_err(|e| ConfineError::Io(e.into()))
    }

    /// Opens `path` (relative, possibly several components) beneath `dir`,
    /// which lies beneath the folder, with `flags`.
    fn open_at(&self, dir: BorrowedFd<'_>, path: &OsStr, flags: OFlags) -> Result<OwnedFd, ConfineError> {
        let flags = flags | OFlags::CLOEXEC;
        match self.resolver {
            Resolver::Openat2 => {
                let how = ResolveFlags::BENEATH | ResolveFlags::NO_MAGICLINKS;
                let mut tries = 0;
                loop {
                    match rustix::fs::openat2(dir, path, flags, Mode::empty(), how) {
                        Ok(fd) => return Ok(fd),
                        Err(Errno::XDEV) => return Err(self.outside()),
                        Err(Errno::AGAIN) if tries < EAGAIN_RETRIES => tries += 1,
                        Err(e) => return Err(ConfineError::Io(e.into())),
                    }
                }
            }
            Resolver::Walk => self.walk(dir, Path::new(path), flags),
        }
    }

    /// The fallback resolver: each component opened `O_PATH | O_NOFOLLOW`
    /// relative to the folder before it; a symlink's target is read from
    /// its own handle and its components put in front of the rest. `..`
    /// pops a folder and is refused at the folder the walk began in, which
    /// is as far up as `RESOLVE_BENEATH` lets a path go.
    fn walk(&self, start: BorrowedFd<'_>, path: &Path, flags: OFlags) -> Result<OwnedFd, ConfineError> {
        let io = |e: Errno| ConfineError::Io(e.into());
        let mut pending: Vec<OsString> = Vec::new();
        push_components(&mut pending, path).map_err(|()| self.outside())?;
        let mut dirs: Vec<OwnedFd> = Vec::new();
        let mut links = 0;
        while let Some(c) = pending.pop() {
            let here = dirs.last().map_or(start, |d| d.as_fd());
            if c == ".." {
                if dirs.pop().is_none() {
                    return Err(self.outside());
                }
                continue;
            }
            let fd = rustix::fs::openat(
                here,
                c.as_os_str(),
                OFlags::PATH | OFlags::NOFOLLOW | OFlags::CLOEXEC,
                Mode::empty(),
            )
            .map_err(io)?;
            let st = rustix::fs::fstat(&fd).map_err(io)?;
            let kind = rustix::fs::FileType::from_raw_mode(st.st_mode);
            if kind == rustix::fs::FileType::Symlink {
                links += 1;
                if links > MAX_LINKS {
                    return Err(io(Errno::LOOP));
                }
                let target = rustix::fs::readlinkat(&fd, "", Vec::new()).map_err(io)?;
                let target = PathBuf::from(OsStr::from_bytes(target.as_bytes()));
                push_components(&mut pending, &target).map_err(|()| self.outside())?;
                continue;
            }
            if pending.is_empty() {
                if flags.contains(OFlags::PATH)
                    && (!flags.contains(OFlags::DIRECTORY) || kind == rustix::fs::FileType::Directory)
                {
                    return Ok(fd);
                }
                if flags.contains(OFlags::DIRECTORY) && kind != rustix::fs::FileType::Directory {
                    return Err(io(Errno::NOTDIR));
                }
                // The last component is no symlink, so NOFOLLOW opens what
                // was checked (or fails if it was swapped for one).
                return rustix::fs::openat(here, c.as_os_str(), flags | OFlags::NOFOLLOW, Mode::empty()).map_err(io);
            }
            if kind != rustix::fs::FileType::Directory {
                return Err(io(Errno::NOTDIR));
            }
            dirs.push(fd);
        }
        // The path named the folder it began in, or one above it (`a/..`).
        let here = dirs.last().map_or(start, |d| d.as_fd());
        rustix::fs::openat(here, ".", flags, Mode::empty()).map_err(io)
    }

    /// What to show for an opened file: where the kernel says it is, or
    /// the folder joined with the name.
    fn shown_path(&self, file: &File, rel: &Path) -> PathBuf {
        use std::os::fd::AsRawFd;
        std::fs::read_link(format!("/proc/self/fd/{}", file.as_raw_fd()))
            .ok()
            .filter(|p| p.is_absolute())
            .unwrap_or_else(|| self.shown.join(rel))
    }
}

/// Pushes `path`'s components onto a stack whose top is the next one to
/// walk. An absolute path leaves the folder.
fn push_components(stack: &mut Vec<OsString>, path: &Path) -> Result<(), ()> {
    let mut parts = Vec::new();
    for c in path.components() {
        match c {
            Component::Normal(n) => parts.push(n.to_owned()),
            Component::ParentDir => parts.push("..".into()),
            Component::CurDir => {}
            Component::RootDir | Component::Prefix(_) => return Err(()),
        }
    }
    stack.extend(parts.into_iter().rev());
    Ok(())
}

fn has_name(rel: &Path) -> bool {
    matches!(rel.components().next_back(), Some(Component::Normal(_)))
}
