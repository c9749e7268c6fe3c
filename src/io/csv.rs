//! CSV tables: a header row and rows of numbers, written atomically.

use anyhow::Result;
use std::path::Path;

/// Writes `header` and `rows` (each as many values as header columns) to `path`.
pub fn write_table(
    path: &Path,
    header: &[&str],
    rows: impl Iterator<Item = Vec<f64>>,
) -> Result<()> {
    super::atomic::write_atomic_with(path, |w| {
        writeln!(w, "{}", header.join(","))?;
        for row in rows {
            let line: Vec<String> = row.iter().map(|v| format!("{v:.10e}")).collect();
            writeln!(w, "{}", line.join(","))?;
        }
        Ok(())
    })
}

/// Writes `header` and rows of already formatted cells to `path`.
pub fn write_rows(
    path: &Path,
    header: &[&str],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<()> {
    super::atomic::write_atomic_with(path, |w| {
        writeln!(w, "{}", header.join(","))?;
        for row in rows {
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    })
}
