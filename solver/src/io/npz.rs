//! Writer for NumPy `.npz` archives, used for particle snapshots and maps, and a
//! reader for the float64 and uint64 arrays it writes.
//!
//! An `.npz` file is a zip archive whose entries are `.npy` arrays; each
//! entry `name.npy` becomes the key `name` in the object returned by
//! `numpy.load`. Entries are stored uncompressed and use NumPy format
//! version 1.0 with little-endian data in C order.

use std::fs::{self, File};
use std::io::{self, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// Magic string that opens every `.npy` file.
const NPY_MAGIC: &[u8] = b"\x93NUMPY";
/// NumPy format version 1.0 (major, minor).
const NPY_VERSION: [u8; 2] = [1, 0];
/// The full `.npy` header (magic, version, length, dict) is padded to a
/// multiple of this many bytes.
const NPY_HEADER_ALIGN: usize = 64;
/// Size of the chunks in which array data is encoded before writing.
const CHUNK_BYTES: usize = 64 * 1024;

/// Writes a NumPy .npz archive (a zip of .npy arrays, NumPy format version 1.0).
///
/// The archive is written to `path.with_extension("npz.tmp")` and only
/// renamed to its final path by [`NpzWriter::finish`], so a crash never
/// leaves a truncated file under the final name.
pub struct NpzWriter {
    zip: ZipWriter<ArchiveFile>,
    tmp_path: PathBuf,
    path: PathBuf,
}

/// The archive's temporary file. After its first failed write (a full disk) it
/// takes every later write without writing: the archive is abandoned, and the
/// zip writer, dropped after the error, then closes it quietly.
struct ArchiveFile {
    file: BufWriter<File>,
    failed: bool,
}

impl Write for ArchiveFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.failed {
            return Ok(buf.len());
        }
        self.file.write(buf).inspect_err(|_| self.failed = true)
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.failed {
            return Ok(());
        }
        self.file.flush().inspect_err(|_| self.failed = true)
    }
}

impl Seek for ArchiveFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        if self.failed {
            return self.file.get_mut().seek(pos);
        }
        self.file.seek(pos).inspect_err(|_| self.failed = true)
    }
}

impl NpzWriter {
    /// Starts a new archive that will end up at `path` once finished.
    pub fn create(path: &Path) -> io::Result<Self> {
        let tmp_path = path.with_extension("npz.tmp");
        let file = ArchiveFile { file: BufWriter::new(File::create(&tmp_path)?), failed: false };
        Ok(Self { zip: ZipWriter::new(file), tmp_path, path: path.to_path_buf() })
    }

    /// Little-endian float64 array ('<f8'), C order; `shape` product must
    /// equal data.len() (else io::Error InvalidInput).
    ///
    /// `name` is the array key (the entry is `name.npy`); an empty `shape`
    /// writes a 0-d scalar array holding exactly one value.
    pub fn add_f64(&mut self, name: &str, shape: &[usize], data: &[f64]) -> io::Result<()> {
        self.add_array(name, "<f8", shape, data, |v| v.to_le_bytes())
    }

    /// Little-endian uint64 array ('<u8').
    ///
    /// The same rules as for [`NpzWriter::add_f64`] apply to `shape`.
    pub fn add_u64(&mut self, name: &str, shape: &[usize], data: &[u64]) -> io::Result<()> {
        self.add_array(name, "<u8", shape, data, |v| v.to_le_bytes())
    }

    /// Flushes and closes the archive.
    ///
    /// The data is synced to disk before the temporary file is renamed to
    /// the final path.
    pub fn finish(self) -> io::Result<()> {
        let archive = self.zip.finish()?;
        if archive.failed {
            return Err(io::Error::other("an earlier write failed"));
        }
        let file = archive.file.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&self.tmp_path, &self.path)
    }

    /// Writes one `name.npy` entry with element type `descr`, encoding each
    /// element with `to_le`.
    fn add_array<T, const N: usize>(
        &mut self,
        name: &str,
        descr: &str,
        shape: &[usize],
        data: &[T],
        to_le: impl Fn(&T) -> [u8; N],
    ) -> io::Result<()> {
        let count = shape
            .iter()
            .try_fold(1usize, |acc, &dim| acc.checked_mul(dim))
            .ok_or_else(|| invalid_input(format!("shape {shape:?} of array '{name}' overflows")))?;
        if count != data.len() {
            return Err(invalid_input(format!(
                "shape {shape:?} of array '{name}' holds {count} elements but {} were given",
                data.len()
            )));
        }
        let header = npy_header(descr, shape)?;

        let entry_bytes = header.len() as u64 + (data.len() as u64) * N as u64;
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Stored)
            .large_file(entry_bytes >= u64::from(u32::MAX));
        self.zip.start_file(format!("{name}.npy"), options)?;
        self.zip.write_all(&header)?;

        let mut buf = Vec::with_capacity(CHUNK_BYTES);
        for chunk in data.chunks(CHUNK_BYTES / N) {
            buf.clear();
            for value in chunk {
                buf.extend_from_slice(&to_le(value));
            }
            self.zip.write_all(&buf)?;
        }
        Ok(())
    }
}

/// Reads array `name` of an `.npz` archive as little-endian float64 in C order
/// (the layout [`NpzWriter::add_f64`] writes): its shape and its values. Any
/// other element type, Fortran order, a truncated entry or one whose checksum
/// fails is an error naming the file and the array; a missing array is
/// [`io::ErrorKind::NotFound`].
pub fn read_f64(path: &Path, name: &str) -> io::Result<(Vec<usize>, Vec<f64>)> {
    let (shape, data) = read_array(path, name, "<f8")?;
    Ok((shape, data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect()))
}

/// [`read_f64`] for little-endian uint64 arrays ([`NpzWriter::add_u64`]).
pub fn read_u64(path: &Path, name: &str) -> io::Result<(Vec<usize>, Vec<u64>)> {
    let (shape, data) = read_array(path, name, "<u8")?;
    Ok((shape, data.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes"))).collect()))
}

/// The names of the arrays in an `.npz` archive, in archive order.
pub fn array_names(path: &Path) -> io::Result<Vec<String>> {
    let file =
        File::open(path).map_err(|e| io::Error::new(e.kind(), format!("cannot open {}: {e}", path.display())))?;
    let archive = zip::ZipArchive::new(file)
        .map_err(|e| io::Error::other(format!("{}: not an npz archive: {e}", path.display())))?;
    archive
        .file_names()
        .map(|name| {
            let name = name.map_err(|e| io::Error::other(format!("{}: unreadable array name: {e}", path.display())))?;
            Ok(name.strip_suffix(".npy").unwrap_or(name.as_ref()).to_string())
        })
        .collect()
}

/// The shape and raw C-order data of an 8-byte-element array of type `descr`.
fn read_array(path: &Path, name: &str, descr: &str) -> io::Result<(Vec<usize>, Vec<u8>)> {
    let bad =
        |what: &str| io::Error::new(io::ErrorKind::InvalidData, format!("{}: array '{name}' {what}", path.display()));
    let file =
        File::open(path).map_err(|e| io::Error::new(e.kind(), format!("cannot open {}: {e}", path.display())))?;
    let mut archive = zip::ZipArchive::new(file)
        .map_err(|e| io::Error::other(format!("{}: not an npz archive: {e}", path.display())))?;
    let mut entry = archive.by_name(&format!("{name}.npy")).map_err(|e| match e {
        zip::result::ZipError::FileNotFound => {
            io::Error::new(io::ErrorKind::NotFound, format!("{}: array '{name}' is missing", path.display()))
        }
        e => bad(&format!("cannot be read: {e}")),
    })?;
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).map_err(|e| bad(&format!("cannot be read: {e}")))?;
    if bytes.len() < 10 || &bytes[..6] != NPY_MAGIC || bytes[6] != 1 {
        return Err(bad("is not a NumPy version 1 array"));
    }
    let header_len = 10 + usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    let dict =
        bytes.get(10..header_len).and_then(|d| std::str::from_utf8(d).ok()).ok_or_else(|| bad("has a bad header"))?;
    if !dict.contains(&format!("'descr': '{descr}'")) || !dict.contains("'fortran_order': False") {
        return Err(bad(&format!("is not {descr} in C order: {}", dict.trim())));
    }
    let tuple = dict.split("'shape': (").nth(1).and_then(|t| t.split(')').next()).ok_or_else(|| bad("has no shape"))?;
    let shape = tuple
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| d.parse::<usize>().map_err(|_| bad(&format!("has a bad shape ({tuple})"))))
        .collect::<io::Result<Vec<usize>>>()?;
    let bytes_wanted = shape.iter().try_fold(8usize, |acc, &dim| acc.checked_mul(dim));
    let data = bytes.split_off(header_len);
    if bytes_wanted != Some(data.len()) {
        return Err(bad(&format!("holds {} bytes for shape {shape:?}", data.len())));
    }
    Ok((shape, data))
}

/// Builds the complete `.npy` version 1.0 header for a C-order array.
fn npy_header(descr: &str, shape: &[usize]) -> io::Result<Vec<u8>> {
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {}, }}", shape_tuple(shape));
    // magic + version + u16 length + dict + trailing newline
    let unpadded = NPY_MAGIC.len() + NPY_VERSION.len() + 2 + dict.len() + 1;
    let padding = (NPY_HEADER_ALIGN - unpadded % NPY_HEADER_ALIGN) % NPY_HEADER_ALIGN;
    dict.extend(std::iter::repeat_n(' ', padding));
    dict.push('\n');
    let dict_len =
        u16::try_from(dict.len()).map_err(|_| invalid_input(format!("npy header for shape {shape:?} is too long")))?;

    let mut header = Vec::with_capacity(unpadded + padding);
    header.extend_from_slice(NPY_MAGIC);
    header.extend_from_slice(&NPY_VERSION);
    header.extend_from_slice(&dict_len.to_le_bytes());
    header.extend_from_slice(dict.as_bytes());
    Ok(header)
}

/// Formats `shape` as a Python tuple: `()`, `(N,)` or `(N, M, ...)`.
fn shape_tuple(shape: &[usize]) -> String {
    match shape {
        [] => "()".to_string(),
        [n] => format!("({n},)"),
        dims => {
            let parts: Vec<String> = dims.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// Builds an [`io::ErrorKind::InvalidInput`] error with message `msg`.
fn invalid_input(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn read_f64_returns_what_add_f64_wrote() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("map.npz");
        let values = [0.5, -1.0, 1e-300, f64::MAX, 3.0, 7.25];
        let mut writer = NpzWriter::create(&path).unwrap();
        writer.add_f64("sigma", &[2, 3], &values).unwrap();
        writer.add_f64("time", &[], &[74.8]).unwrap();
        writer.add_u64("id", &[2], &[1, 2]).unwrap();
        writer.finish().unwrap();
        assert_eq!(read_f64(&path, "sigma").unwrap(), (vec![2, 3], values.to_vec()));
        assert_eq!(read_f64(&path, "time").unwrap(), (vec![], vec![74.8]));
        let wrong_type = read_f64(&path, "id").unwrap_err().to_string();
        assert!(wrong_type.contains("'id' is not <f8 in C order"), "{wrong_type}");
        assert_eq!(read_u64(&path, "id").unwrap(), (vec![2], vec![1, 2]));
        assert!(read_u64(&path, "time").is_err());
        let missing = read_f64(&path, "rho").unwrap_err().to_string();
        assert!(missing.contains("'rho' is missing"), "{missing}");
    }

    /// A parsed `.npy` entry: the header dict text and the raw data bytes.
    struct NpyEntry {
        dict: String,
        data: Vec<u8>,
    }

    fn read_entry(archive: &mut zip::ZipArchive<File>, name: &str) -> NpyEntry {
        let mut file = archive.by_name(name).expect("entry exists");
        assert_eq!(file.compression(), CompressionMethod::Stored);
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).unwrap();

        assert_eq!(&bytes[..6], NPY_MAGIC);
        assert_eq!(&bytes[6..8], &[1, 0], "format version 1.0");
        let dict_len = usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
        let header_len = 10 + dict_len;
        assert_eq!(header_len % 64, 0, "header length {header_len}");
        let dict = std::str::from_utf8(&bytes[10..header_len]).unwrap().to_string();
        assert!(dict.ends_with('\n'));
        NpyEntry { dict, data: bytes[header_len..].to_vec() }
    }

    fn le_f64(data: &[f64]) -> Vec<u8> {
        data.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    fn le_u64(data: &[u64]) -> Vec<u8> {
        data.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    #[test]
    fn round_trips_arrays_and_headers() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("snap.npz");
        let pos = [0.0, 1.5, -2.25, 1e-300, f64::MAX, f64::NAN];
        let ids = [0, 7, u64::MAX];
        let time = [3.75];

        let mut writer = NpzWriter::create(&path).unwrap();
        writer.add_f64("pos", &[3, 2], &pos).unwrap();
        writer.add_u64("id", &[3], &ids).unwrap();
        writer.add_f64("time", &[], &time).unwrap();
        writer.finish().unwrap();

        assert!(path.exists());
        assert!(!path.with_extension("npz.tmp").exists());

        let mut archive = zip::ZipArchive::new(File::open(&path).unwrap()).unwrap();
        assert_eq!(archive.len(), 3);

        let entry = read_entry(&mut archive, "pos.npy");
        assert!(entry.dict.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }"));
        assert_eq!(entry.data, le_f64(&pos));

        let entry = read_entry(&mut archive, "id.npy");
        assert!(entry.dict.starts_with("{'descr': '<u8', 'fortran_order': False, 'shape': (3,), }"));
        assert_eq!(entry.data, le_u64(&ids));

        let entry = read_entry(&mut archive, "time.npy");
        assert!(entry.dict.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (), }"));
        assert_eq!(entry.data, le_f64(&time));
    }

    #[test]
    fn writes_empty_and_chunked_arrays() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.npz");
        let big: Vec<u64> = (0..20_000).collect();

        let mut writer = NpzWriter::create(&path).unwrap();
        writer.add_f64("empty", &[0, 2], &[]).unwrap();
        writer.add_u64("big", &[big.len()], &big).unwrap();
        writer.finish().unwrap();

        let mut archive = zip::ZipArchive::new(File::open(&path).unwrap()).unwrap();
        let entry = read_entry(&mut archive, "empty.npy");
        assert!(entry.dict.contains("'shape': (0, 2), }"));
        assert!(entry.data.is_empty());
        let entry = read_entry(&mut archive, "big.npy");
        assert!(entry.dict.contains("'shape': (20000,), }"));
        assert_eq!(entry.data, le_u64(&big));
    }

    #[test]
    fn rejects_shape_length_mismatch() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.npz");
        let mut writer = NpzWriter::create(&path).unwrap();

        let err = writer.add_f64("pos", &[2, 2], &[1.0, 2.0, 3.0]).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        let err = writer.add_u64("id", &[], &[]).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        let err = writer.add_u64("id", &[usize::MAX, 2], &[1]).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);

        // A rejected array leaves the writer usable.
        writer.add_u64("id", &[1], &[5]).unwrap();
        writer.finish().unwrap();
        let mut archive = zip::ZipArchive::new(File::open(&path).unwrap()).unwrap();
        assert_eq!(archive.len(), 1);
        assert_eq!(read_entry(&mut archive, "id.npy").data, le_u64(&[5]));
    }
}
