//! Files that appear under their final name only when complete: written to
//! a temporary file in the same directory, then renamed over the target. An
//! error or an interrupted run leaves the final name untouched (an old file
//! of that name stays as it was). The data is not fsync'ed: this guards
//! against failed and interrupted runs, not against power loss.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::OutputError;

/// A file being written; [`AtomicFile::commit`] publishes it.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    writer: BufWriter<tempfile::NamedTempFile>,
}

impl AtomicFile {
    /// Start writing `target` (its directory must exist).
    pub fn create(target: &Path) -> Result<Self, OutputError> {
        let dir = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".partial");
        #[cfg(unix)]
        {
            // Temporary files are private by default; outputs are ordinary files.
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let tmp = builder.tempfile_in(dir).map_err(|source| OutputError::Io { path: target.to_path_buf(), source })?;
        Ok(Self { target: target.to_path_buf(), writer: BufWriter::with_capacity(1 << 20, tmp) })
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flush and rename into place.
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        let target = self.target;
        let io = |source| OutputError::Io { path: target.clone(), source };
        let tmp = self.writer.into_inner().map_err(|e| io(e.into_error()))?;
        tmp.persist(&target).map_err(|e| io(e.error))?;
        Ok(target)
    }

    /// Write all of `bytes`.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        self.writer.write_all(bytes).map_err(|source| OutputError::Io { path: self.target.clone(), source })
    }
}

/// Writes go to the temporary file (for writers that take a `Write`, such
/// as Parquet's); [`AtomicFile::commit`] publishes it.
impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }
}

/// Remove the temporaries that interrupted writes (a killed run, Ctrl-C)
/// left in `dir`: hidden `.NAME.*.partial` files of [`AtomicFile`] and
/// `.NAME.*.partial.mp4` files of the video writer, for every `NAME` that
/// `ours` accepts. Returns how many were removed.
pub fn remove_stale_partials(dir: &Path, ours: &dyn Fn(&str) -> bool) -> Result<usize, OutputError> {
    let io = |source| OutputError::Io { path: dir.to_path_buf(), source };
    let mut removed = 0;
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(0) };
    for entry in entries {
        let entry = entry.map_err(io)?;
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = file.strip_prefix('.') else { continue };
        let Some(rest) = rest.strip_suffix(".partial").or_else(|| rest.strip_suffix(".partial.mp4")) else {
            continue;
        };
        // NAME, then '.', then the temporary's own part (no dots in it).
        let Some((name, _)) = rest.rsplit_once('.') else { continue };
        if ours(name) && entry.file_type().map_err(io)?.is_file() {
            std::fs::remove_file(entry.path()).map_err(io)?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Write a whole file atomically.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<PathBuf, OutputError> {
    let mut f = AtomicFile::create(target)?;
    f.write_all(bytes)?;
    f.commit()
}
