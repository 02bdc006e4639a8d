//! File input and output: TOML model files, CSV tables, the state-space file format
//! ([`state_space_file`]), atomic writes.
//!
//! Everything that touches the file system lives here, so that the physics modules stay pure.
//! Writers go through [`write_atomic`]: the content is written to a temporary file beside the
//! target and renamed over it, so an interrupted run never leaves a half-written file; the
//! binary defers every rename to the end of the run ([`output`]), so a failed run replaces none.

pub mod csv_table;
pub mod matrix_rows;
pub mod output;
pub mod state_space_file;
pub mod toml_file;

pub use csv_table::{read_csv_columns, CsvTable};
pub use toml_file::{from_toml_str, load_toml, to_toml_string};

use crate::error::{Error, Result};
use std::path::Path;

/// Write `bytes` to `path` atomically (temporary file in the same folder, then rename; with
/// [`output::defer_renames`] the rename waits for [`output::commit`]).
///
/// The parent folder is created when missing.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    output::write_output(path, bytes)
}

/// Read a whole text file, with the path in the error; files above
/// [`crate::limits::MAX_INPUT_FILE_BYTES`] are refused before reading.
pub fn read_text(path: &Path) -> Result<String> {
    let io_err = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let len = std::fs::metadata(path).map_err(io_err)?.len();
    if len > crate::limits::MAX_INPUT_FILE_BYTES {
        return Err(Error::invalid(
            "input file",
            format!(
                "{}: {} is larger than the {} an input may have",
                path.display(),
                crate::limits::fmt_bytes(len as f64),
                crate::limits::fmt_bytes(crate::limits::MAX_INPUT_FILE_BYTES as f64)
            ),
        ));
    }
    let bytes = std::fs::read(path).map_err(io_err)?;
    String::from_utf8(bytes).map_err(|e| Error::Parse {
        file: path.display().to_string(),
        message: format!(
            "not a text file (invalid UTF-8 at byte {}); expected TOML or CSV text",
            e.utf8_error().valid_up_to()
        ),
    })
}
