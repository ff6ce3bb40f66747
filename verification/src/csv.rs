//! Plain CSV files for the data behind every figure.

use std::io::Write;
use std::path::Path;

/// Writes `header` and one line per row, numbers in full precision.
pub fn write(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "{}", header.join(","))?;
    for row in rows {
        let line: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        writeln!(out, "{}", line.join(","))?;
    }
    out.flush()
}

/// The columns `names` of a CSV file with a header line, in that order.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let index: Vec<usize> = names
        .iter()
        .map(|name| {
            header.iter().position(|h| h == name).ok_or_else(|| format!("{}: no column `{name}`", path.display()))
        })
        .collect::<Result<_, _>>()?;
    let mut columns = vec![Vec::new(); names.len()];
    for (row, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        for ((column, &k), name) in columns.iter_mut().zip(&index).zip(names) {
            let cell = cells.get(k).ok_or_else(|| format!("{}: row {}: too few cells", path.display(), row + 2))?;
            column.push(cell.parse().map_err(|e| format!("{}: row {}: {name}: {e}", path.display(), row + 2))?);
        }
    }
    Ok(columns)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_read_back_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        write(&path, &["t", "x", "y"], &[vec![0.0, 1.5, 2.0], vec![1.0, -3.0, 4.0]]).unwrap();
        assert_eq!(read_columns(&path, &["y", "t"]).unwrap(), [vec![2.0, 4.0], vec![0.0, 1.0]]);
        let e = read_columns(&path, &["z"]).unwrap_err();
        assert!(e.contains("no column `z`"), "{e}");
    }
}
