//! All-or-nothing output: every file a run writes goes first to a temporary file beside its
//! target (`.NAME.tmp-PID`) and is renamed over the target only when the whole run has
//! succeeded; a failure, Ctrl-C or SIGTERM leaves every existing output as it was.
//!
//! Two modes:
//! - **immediate** (the default, for library users): [`super::write_atomic`] writes the temporary
//!   file and renames it at once — one file at a time, each atomic.
//! - **deferred** (the binary turns it on with [`defer_renames`]): the temporary files stay until
//!   [`commit`] renames them all, or [`discard`] removes them. A command that writes a CSV, an SVG
//!   and a gain file therefore either replaces all three or none.
//!
//! Before a temporary file is written, the target is checked (not a folder, parent is a folder,
//! not already an output of this run), so that a bad `--plot` path fails before any output is
//! touched. Temporary files are registered in a fixed table that a signal handler
//! ([`install_signal_cleanup`], SIGINT and SIGTERM) walks with `unlink` only — async-signal-safe —
//! before the process exits with 128 + signal. A run killed with SIGKILL cannot clean up: its
//! `.NAME.tmp-PID` files are recognised by the pattern and a PID that is no longer running, and
//! removed by the next run that writes into the same folder ([`remove_stale_temps`]).
//!
//! Long outputs are streamed: [`StreamedFile`] is a buffered writer on a registered temporary
//! file that joins the same commit, so a run-up of an hour never holds its samples in memory.

use crate::error::{Error, Result};
use std::ffi::CString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicPtr, Ordering};
use std::sync::Mutex;

/// Slots of the signal-safe table of temporary files (a run writing more files than this still
/// works; the extra temporary files are then only removed on a normal exit or error).
const SLOTS: usize = 1024;

#[allow(clippy::declare_interior_mutable_const)]
const EMPTY: AtomicPtr<libc::c_char> = AtomicPtr::new(std::ptr::null_mut());
/// Temporary file paths as leaked C strings, for the signal handler.
static TEMPS: [AtomicPtr<libc::c_char>; SLOTS] = [EMPTY; SLOTS];

/// Whether renames wait for [`commit`].
static DEFERRED: AtomicBool = AtomicBool::new(false);

/// A temporary file waiting to be renamed over its target.
#[derive(Debug)]
struct Pending {
    target: PathBuf,
    tmp: PathBuf,
    slot: Option<usize>,
}

/// The pending renames of the deferred mode, in the order written.
static PENDING: Mutex<Vec<Pending>> = Mutex::new(Vec::new());

/// Make every later write wait for [`commit`] (the binary calls this once at start).
pub fn defer_renames() {
    DEFERRED.store(true, Ordering::SeqCst);
}

fn pending() -> std::sync::MutexGuard<'static, Vec<Pending>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Rename every pending temporary file over its target, in the order written.
///
/// Each target was checked when its temporary file was written, so a rename fails only if the
/// folder changed meanwhile; the error then names the file, and the files not yet renamed are
/// removed (those renamed before stay replaced — renames of separate files cannot be one
/// atomic step).
pub fn commit() -> Result<()> {
    let list = std::mem::take(&mut *pending());
    let mut result = Ok(());
    for p in list {
        if result.is_ok() {
            if let Err(source) = std::fs::rename(&p.tmp, &p.target) {
                result = Err(Error::Io {
                    path: p.target.clone(),
                    source,
                });
                let _ = std::fs::remove_file(&p.tmp);
            }
        } else {
            let _ = std::fs::remove_file(&p.tmp);
        }
        unregister(p.slot);
    }
    result
}

/// Remove every pending temporary file: the existing outputs stay as they were.
pub fn discard() {
    let list = std::mem::take(&mut *pending());
    for p in list {
        let _ = std::fs::remove_file(&p.tmp);
        unregister(p.slot);
    }
}

/// The targets waiting for [`commit`].
pub fn pending_targets() -> Vec<PathBuf> {
    pending().iter().map(|p| p.target.clone()).collect()
}

/// The text this run wrote to `target`: the pending temporary file while its rename waits for
/// [`commit`], else the file itself (a report that embeds a figure written earlier in the run).
pub fn read_written(target: &Path) -> Result<String> {
    let tmp = pending()
        .iter()
        .rev()
        .find(|p| p.target == target)
        .map(|p| p.tmp.clone());
    let path = tmp.unwrap_or_else(|| target.to_path_buf());
    std::fs::read_to_string(&path).map_err(|source| Error::Io {
        path: target.to_path_buf(),
        source,
    })
}

fn register(tmp: &Path) -> Option<usize> {
    use std::os::unix::ffi::OsStrExt;
    let c = CString::new(tmp.as_os_str().as_bytes()).ok()?;
    let raw = c.into_raw();
    for (i, slot) in TEMPS.iter().enumerate() {
        if slot
            .compare_exchange(std::ptr::null_mut(), raw, Ordering::SeqCst, Ordering::SeqCst)
            .is_ok()
        {
            return Some(i);
        }
    }
    // Table full: free the string, the file is still removed on error and exit.
    // SAFETY: `raw` came from `CString::into_raw` just above and was not shared.
    drop(unsafe { CString::from_raw(raw) });
    None
}

fn unregister(slot: Option<usize>) {
    if let Some(i) = slot {
        let raw = TEMPS[i].swap(std::ptr::null_mut(), Ordering::SeqCst);
        if !raw.is_null() {
            // SAFETY: every non-null pointer in TEMPS came from `CString::into_raw` in
            // `register`, and the swap gives this call sole ownership.
            drop(unsafe { CString::from_raw(raw) });
        }
    }
}

extern "C" fn on_signal(sig: libc::c_int) {
    // Only async-signal-safe calls: unlink, signal, raise.
    for slot in TEMPS.iter() {
        let p = slot.load(Ordering::SeqCst);
        if !p.is_null() {
            // SAFETY: `p` is a NUL-terminated path owned by the table (never freed while set).
            unsafe {
                libc::unlink(p);
            }
        }
    }
    // SAFETY: restore the default action and re-raise, so the exit status says which signal.
    unsafe {
        libc::signal(sig, libc::SIG_DFL);
        libc::raise(sig);
    }
}

/// Remove the registered temporary files on SIGINT and SIGTERM, then die of the signal
/// (the binary calls this once; the library never installs handlers by itself).
pub fn install_signal_cleanup() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: `on_signal` only calls async-signal-safe functions and touches atomics.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// The temporary file name used for `target`: `.NAME.tmp-PID` in the same folder.
pub fn temp_path(target: &Path) -> Result<PathBuf> {
    let name = target
        .file_name()
        .ok_or_else(|| Error::invalid("output path", format!("{} has no file name", target.display())))?
        .to_string_lossy()
        .into_owned();
    Ok(folder_of(target).join(format!(".{name}.tmp-{}", std::process::id())))
}

fn folder_of(target: &Path) -> PathBuf {
    match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Whether `name` is a temporary file of this module (`.NAME.tmp-PID`) and, if so, its PID.
pub fn temp_file_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?;
    let (stem, pid) = rest.rsplit_once(".tmp-")?;
    if stem.is_empty() || pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let Ok(p) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: signal 0 only checks whether the process exists.
    let r = unsafe { libc::kill(p, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Remove the temporary files that killed runs left in `folder` (pattern `.NAME.tmp-PID` and
/// no process PID running); returns how many were removed. Errors are ignored: a stale file
/// that cannot be removed is harmless (it never replaces an output).
pub fn remove_stale_temps(folder: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = temp_file_pid(&name.to_string_lossy()) else {
            continue;
        };
        let is_file = e.file_type().map(|t| t.is_file()).unwrap_or(false);
        if is_file && !process_alive(pid) && std::fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Check that `target` can be an output: it is not a folder, its parent is (or can be made) a
/// folder, and this run has not written it already. Creates the parent folder when missing.
fn check_target(target: &Path) -> Result<()> {
    let invalid = |m: String| Error::invalid("output path", m);
    if target.is_dir() {
        return Err(invalid(format!("{} is a folder, not a file", target.display())));
    }
    if target.file_name().is_none() {
        return Err(invalid(format!("{} has no file name", target.display())));
    }
    let dir = folder_of(target);
    if dir.exists() && !dir.is_dir() {
        return Err(invalid(format!(
            "{}: {} is not a folder",
            target.display(),
            dir.display()
        )));
    }
    std::fs::create_dir_all(&dir).map_err(|source| Error::Io {
        path: target.to_path_buf(),
        source,
    })?;
    if DEFERRED.load(Ordering::SeqCst) {
        let same = |a: &Path| {
            a == target
                || (a.canonicalize().ok().is_some() && a.canonicalize().ok() == target.canonicalize().ok())
                || (a.file_name() == target.file_name()
                    && folder_of(a).canonicalize().ok() == dir.canonicalize().ok())
        };
        if pending().iter().any(|p| same(&p.target)) {
            return Err(invalid(format!(
                "{} is given for two outputs of this run",
                target.display()
            )));
        }
    }
    remove_stale_temps(&dir);
    Ok(())
}

/// A registered temporary file; removed on drop unless handed on.
struct TempFile {
    target: PathBuf,
    tmp: PathBuf,
    slot: Option<usize>,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl TempFile {
    fn create(target: &Path) -> Result<Self> {
        check_target(target)?;
        let tmp = temp_path(target)?;
        let slot = register(&tmp);
        let file = std::fs::File::create(&tmp).map_err(|source| {
            unregister(slot);
            Error::Io {
                path: target.to_path_buf(),
                source,
            }
        })?;
        Ok(TempFile {
            target: target.to_path_buf(),
            tmp,
            slot,
            file: Some(std::io::BufWriter::with_capacity(1 << 16, file)),
        })
    }

    fn io_err(&self, source: std::io::Error) -> Error {
        Error::Io {
            path: self.target.clone(),
            source,
        }
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        let r = match self.file.as_mut() {
            Some(f) => f.write_all(bytes),
            None => Ok(()),
        };
        r.map_err(|e| self.io_err(e))
    }

    /// Flush and sync, then rename now or queue the rename for [`commit`].
    fn finish(mut self) -> Result<()> {
        if let Some(f) = self.file.take() {
            let r = f
                .into_inner()
                .map_err(|e| e.into_error())
                .and_then(|f| f.sync_all());
            r.map_err(|e| self.io_err(e))?;
        }
        let (target, tmp, slot) = (
            std::mem::take(&mut self.target),
            std::mem::take(&mut self.tmp),
            self.slot.take(),
        );
        if DEFERRED.load(Ordering::SeqCst) {
            pending().push(Pending { target, tmp, slot });
            Ok(())
        } else {
            let r = std::fs::rename(&tmp, &target);
            if r.is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
            unregister(slot);
            r.map_err(|source| Error::Io { path: target, source })
        }
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            self.file.take();
            let _ = std::fs::remove_file(&self.tmp);
            unregister(self.slot.take());
        }
    }
}

/// Write `bytes` as the output `target` (module docs: renamed now, or at [`commit`]).
pub fn write_output(target: &Path, bytes: &[u8]) -> Result<()> {
    let mut t = TempFile::create(target)?;
    t.write_all(bytes)?;
    t.finish()
}

/// An output written piece by piece (rows of a long run), to a temporary file that joins the
/// commit when [`StreamedFile::finish`] is called; dropped unfinished, it is removed.
pub struct StreamedFile(TempFile);

impl StreamedFile {
    /// Start the output `target` (checked as every output is).
    pub fn create(target: &Path) -> Result<Self> {
        Ok(StreamedFile(TempFile::create(target)?))
    }

    /// Append `bytes`.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        self.0.write_all(bytes)
    }

    /// The whole output is written: rename now or at [`commit`].
    pub fn finish(self) -> Result<()> {
        self.0.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_are_recognised() {
        assert_eq!(temp_file_pid(".o.csv.tmp-1234"), Some(1234));
        assert_eq!(temp_file_pid(".a.tmp-b.tmp-7"), Some(7));
        assert_eq!(temp_file_pid("o.csv.tmp-1234"), None);
        assert_eq!(temp_file_pid(".o.csv.tmp-"), None);
        assert_eq!(temp_file_pid(".o.csv.tmp-12a"), None);
        assert_eq!(temp_file_pid("..tmp-12"), None);
    }

    #[test]
    fn stale_temps_of_dead_processes_are_removed_live_ones_kept() {
        let dir = std::env::temp_dir().join(format!("hr-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // PID 4194304 is above Linux's largest PID (2^22), so no process has it.
        let dead = dir.join(".o.csv.tmp-4194304");
        let live = dir.join(format!(".o.csv.tmp-{}", std::process::id()));
        let other = dir.join("o.csv");
        for p in [&dead, &live, &other] {
            std::fs::write(p, b"x").unwrap();
        }
        assert_eq!(remove_stale_temps(&dir), 1);
        assert!(!dead.exists() && live.exists() && other.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn register_and_unregister_free_their_slot() {
        let s = register(Path::new("/nonexistent/x")).unwrap();
        assert!(!TEMPS[s].load(Ordering::SeqCst).is_null());
        unregister(Some(s));
        assert!(TEMPS[s].load(Ordering::SeqCst).is_null());
    }
}
