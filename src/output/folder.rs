//! An output folder that holds one whole run: its files appear together or not at all.
//!
//! The files are written into a staging folder beside the target (same file system), then the
//! staging folder takes the target's place by rename. An earlier run's folder is replaced whole,
//! so none of its files stays beside the new ones; a folder that no hopsim run wrote (no
//! [`MARKER`] file) is refused rather than deleted. A failed write (a full disk, a name the file
//! system refuses) removes the staging folder and leaves the target as it was. Staging folders
//! in progress are registered so that a signal handler can remove them ([`remove_staging`]); a
//! run killed outright leaves one, which the next write beside it removes once its process is
//! gone.

use super::output_error;
use crate::Error;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The file that marks a folder as one hopsim run's output; it lists the run's files.
pub const MARKER: &str = ".hopsim-run";

/// Staging folders being written, for [`remove_staging`].
static STAGING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Writes `files` (names relative to `dir`: plain file names, or `sub/name` paths of plain
/// names for files in subfolders, and their bytes) as the whole content of `dir` and returns
/// the paths written, in order. `dir` may be missing (it is created, with its parents), empty,
/// or an earlier run's output folder (replaced whole); any other folder is refused.
pub fn write_folder(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>, Error> {
    let mut seen = HashSet::new();
    for (name, _) in files {
        let path = Path::new(name);
        let plain = path
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if name == MARKER || !plain || path.file_name().is_none() || name.contains('\\') {
            return Err(output_error(
                &dir.join(name),
                "an output file needs a plain file name, or a path of plain names inside the \
                 output folder",
            ));
        }
        if !seen.insert(name.as_str()) {
            return Err(output_error(
                &dir.join(name),
                "two outputs of this run have this file name; one would overwrite the other",
            ));
        }
    }
    let given = dir;
    let dir = &resolve(dir)?;
    check_replaceable(dir)?;
    let name = dir
        .file_name()
        .ok_or_else(|| output_error(dir, "the output folder needs a name"))?
        .to_string_lossy()
        .into_owned();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(|e| output_error(&parent, e))?;
    remove_stale(&parent, &name);
    let pid = std::process::id();
    let staging = parent.join(format!(".{name}.hopsim-{pid}.tmp"));
    let old = parent.join(format!(".{name}.hopsim-{pid}.old"));
    register(&staging);
    let result = stage(&staging, files).and_then(|()| swap(&staging, dir, &old));
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&staging);
    }
    unregister(&staging);
    result?;
    Ok(files.iter().map(|(n, _)| given.join(n)).collect())
}

/// Checks, before any work, that [`write_folder`] may write `dir`: it is missing, empty, or
/// an earlier run's output folder holding only the files that run wrote.
pub fn check_folder(dir: &Path) -> Result<(), Error> {
    let dir = resolve(dir)?;
    if dir.file_name().is_none() {
        return Err(output_error(&dir, "the output folder needs a name"));
    }
    check_replaceable(&dir)
}

/// `dir`, or the folder it links to when it is a symbolic link to one: that folder is the
/// one replaced, and the link keeps pointing at the new one.
fn resolve(dir: &Path) -> Result<PathBuf, Error> {
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => match std::fs::metadata(dir) {
            Ok(t) if t.is_dir() => std::fs::canonicalize(dir).map_err(|e| output_error(dir, e)),
            Ok(_) => Err(output_error(
                dir,
                "is a symbolic link to something that is not a folder",
            )),
            Err(e) => Err(output_error(
                dir,
                format!("is a symbolic link to nothing ({e})"),
            )),
        },
        _ => Ok(dir.to_path_buf()),
    }
}

/// Removes every staging folder still being written: for a signal handler, before it exits.
pub fn remove_staging() {
    let staging = STAGING.lock().map(|s| s.clone()).unwrap_or_default();
    for dir in staging {
        let _ = std::fs::remove_dir_all(dir);
    }
}

fn register(staging: &Path) {
    if let Ok(mut s) = STAGING.lock() {
        s.push(staging.to_path_buf());
    }
}

fn unregister(staging: &Path) {
    if let Ok(mut s) = STAGING.lock() {
        s.retain(|p| p != staging);
    }
}

/// `dir` is missing, empty, or holds an earlier run (its marker).
fn check_replaceable(dir: &Path) -> Result<(), Error> {
    let meta = match std::fs::symlink_metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(output_error(dir, e)),
    };
    if !meta.is_dir() {
        return Err(output_error(dir, "exists and is not a folder"));
    }
    // An earlier run's folder is replaced whole: only if it holds nothing but the files its
    // marker lists, so that a file someone added since (or a folder) is never deleted.
    let listed: Option<HashSet<String>> = std::fs::read_to_string(dir.join(MARKER))
        .ok()
        .map(|l| l.lines().map(str::to_string).collect());
    check_entries(dir, "", listed.as_ref())
}

/// Every entry under `dir`/`prefix` is a file `listed` names (or the marker, at the top) or a
/// folder under which `listed` names files, all of whose entries are so in turn.
fn check_entries(dir: &Path, prefix: &str, listed: Option<&HashSet<String>>) -> Result<(), Error> {
    let here = dir.join(prefix);
    let entries = std::fs::read_dir(&here).map_err(|e| output_error(&here, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| output_error(dir, e))?;
        let file = format!("{prefix}{}", entry.file_name().to_string_lossy());
        let kind = entry.file_type().ok();
        let is_file = kind.is_some_and(|t| t.is_file());
        let is_dir = kind.is_some_and(|t| t.is_dir());
        let folder = format!("{file}/");
        let ours = if is_dir {
            listed.is_some_and(|l| l.iter().any(|f| f.starts_with(&folder)))
        } else {
            is_file && (file == MARKER || listed.is_some_and(|l| l.contains(&file)))
        };
        if ours && is_dir {
            check_entries(dir, &folder, listed)?;
        } else if !ours {
            let why = if listed.is_some() {
                "holds a file the earlier run there did not write"
            } else {
                "holds files no hopsim run wrote"
            };
            return Err(output_error(
                dir,
                format!(
                    "{why} (`{file}`); give a new or empty folder, or one an earlier run \
                     wrote, as it wrote it"
                ),
            ));
        }
    }
    Ok(())
}

fn stage(staging: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    let _ = std::fs::remove_dir_all(staging);
    std::fs::create_dir(staging).map_err(|e| output_error(staging, e))?;
    use rayon::prelude::*;
    // Each file is synced, so that a write error a file system reports only at the sync (NFS,
    // Lustre) fails the run; in parallel, as the journal then commits them together (8 files
    // one after another took 15 ms of a 40 ms sweep).
    let listing: String = files.iter().map(|(name, _)| format!("{name}\n")).collect();
    for (name, _) in files {
        if let Some(parent) = Path::new(name)
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
        {
            let sub = staging.join(parent);
            std::fs::create_dir_all(&sub).map_err(|e| output_error(&sub, e))?;
        }
    }
    files
        .par_iter()
        .map(|(name, bytes)| (staging.join(name), bytes.as_slice()))
        .chain(rayon::iter::once((
            staging.join(MARKER),
            listing.as_bytes(),
        )))
        .try_for_each(|(path, bytes)| write_synced(&path, bytes))
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    use std::io::Write;
    let mut file = std::fs::File::create(path).map_err(|e| output_error(path, e))?;
    file.write_all(bytes)
        .and_then(|()| file.sync_all())
        .map_err(|e| output_error(path, e))
}

/// The staging folder takes `dir`'s place; an earlier `dir` moves aside first and is deleted
/// once the new one is in place (or moved back if that fails).
fn swap(staging: &Path, dir: &Path, old: &Path) -> Result<(), Error> {
    let had_old = dir.exists();
    if had_old {
        let _ = std::fs::remove_dir_all(old);
        std::fs::rename(dir, old).map_err(|e| output_error(dir, e))?;
    }
    if let Err(e) = std::fs::rename(staging, dir) {
        if had_old {
            let _ = std::fs::rename(old, dir);
        }
        return Err(output_error(dir, e));
    }
    if had_old {
        let _ = std::fs::remove_dir_all(old);
    }
    Ok(())
}

/// Removes staging and set-aside folders for `name` in `parent` left by processes that are gone
/// (killed while writing). Only where the system shows which processes live (`/proc`).
fn remove_stale(parent: &Path, name: &str) {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return;
    }
    let prefix = format!(".{name}.hopsim-");
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = file.strip_prefix(&prefix) else {
            continue;
        };
        let pid = rest
            .strip_suffix(".tmp")
            .or_else(|| rest.strip_suffix(".old"));
        if let Some(pid) = pid.and_then(|p| p.parse::<u32>().ok())
            && !proc.join(pid.to_string()).exists()
        {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}
