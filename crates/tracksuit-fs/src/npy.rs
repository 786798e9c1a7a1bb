//! `.npy` (NumPy format 1.0) arrays: [`NpyWriter`] streams one to disk atomically,
//! [`read_f32_array`] reads one back. Errors name the file.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use crate::AtomicFile;

/// Element types the dataset writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NpyType {
    /// Little-endian f32 (`<f4`).
    F32,
    /// Little-endian i32 (`<i4`).
    I32,
}

impl NpyType {
    fn descr(self) -> &'static str {
        match self {
            NpyType::F32 => "<f4",
            NpyType::I32 => "<i4",
        }
    }
}

/// Writes one array of known shape, value by value, to a temporary file renamed on `finish`.
pub struct NpyWriter {
    out: AtomicFile,
    path: PathBuf,
    expected: usize,
    written: usize,
}

fn file_error(path: &Path, error: impl std::fmt::Display) -> io::Error {
    io::Error::other(format!("{}: {error}", path.display()))
}

/// The `.npy` header for `dtype` and `shape`, padded so the data starts on 64 bytes.
fn header(dtype: NpyType, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_text = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut dict = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}",
        dtype.descr(),
        shape_text
    );
    let unpadded = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

impl NpyWriter {
    /// Starts `path` as an array of `dtype` and `shape`.
    pub fn create(path: &Path, dtype: NpyType, shape: &[usize]) -> io::Result<Self> {
        let mut out = AtomicFile::create(path).map_err(|e| file_error(path, e))?;
        out.write_all(&header(dtype, shape))
            .map_err(|e| file_error(path, e))?;
        Ok(Self {
            out,
            path: path.to_path_buf(),
            expected: shape.iter().product(),
            written: 0,
        })
    }

    /// Appends f32 values.
    pub fn write_f32(&mut self, values: &[f32]) -> io::Result<()> {
        for v in values {
            self.out
                .write_all(&v.to_le_bytes())
                .map_err(|e| file_error(&self.path, e))?;
        }
        self.written += values.len();
        Ok(())
    }

    /// Appends i32 values.
    pub fn write_i32(&mut self, values: &[i32]) -> io::Result<()> {
        for v in values {
            self.out
                .write_all(&v.to_le_bytes())
                .map_err(|e| file_error(&self.path, e))?;
        }
        self.written += values.len();
        Ok(())
    }

    /// Checks the value count, flushes, syncs and renames the file into place.
    pub fn finish(self) -> io::Result<()> {
        if self.written != self.expected {
            let msg = format!(
                "wrote {} values, the shape holds {}",
                self.written, self.expected
            );
            return Err(file_error(&self.path, msg));
        }
        self.out.commit().map_err(|e| file_error(&self.path, e))
    }
}

/// Writes a whole f32 array.
pub fn write_f32_array(path: &Path, shape: &[usize], values: &[f32]) -> io::Result<()> {
    let mut w = NpyWriter::create(path, NpyType::F32, shape)?;
    w.write_f32(values)?;
    w.finish()
}

/// Reads back a little-endian f32 `.npy` (for tests and tools): shape and values.
pub fn read_f32_array(path: &Path) -> io::Result<(Vec<usize>, Vec<f32>)> {
    let bytes = std::fs::read(path).map_err(|e| file_error(path, e))?;
    let bad = |what: &str| file_error(path, what);
    if bytes.get(..8) != Some(b"\x93NUMPY\x01\x00".as_slice()) {
        return Err(bad("not a version 1.0 .npy file"));
    }
    let len = bytes
        .get(8..10)
        .map(|b| u16::from_le_bytes([b[0], b[1]]) as usize)
        .ok_or_else(|| bad("truncated header"))?;
    let dict = bytes
        .get(10..10 + len)
        .map(String::from_utf8_lossy)
        .ok_or_else(|| bad("truncated header"))?;
    if !dict.contains("'<f4'") {
        return Err(bad("not little-endian f32"));
    }
    let shape_text = dict
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad("no shape"))?;
    let shape: Vec<usize> = shape_text
        .split(',')
        .filter_map(|d| d.trim().parse().ok())
        .collect();
    let data = bytes.get(10 + len..).unwrap_or_default();
    let values: Vec<f32> = data
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if values.len() != shape.iter().product::<usize>() {
        return Err(bad("data length does not match the shape"));
    }
    Ok((shape, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_parsable() {
        for shape in [vec![3], vec![2, 10, 90], vec![0, 120]] {
            let h = header(NpyType::F32, &shape);
            assert_eq!(h.len() % 64, 0);
            assert_eq!(*h.last().unwrap(), b'\n');
        }
    }

    #[test]
    fn round_trip_and_count_check() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.npy");
        write_f32_array(&path, &[2, 3], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
        let (shape, values) = read_f32_array(&path).unwrap();
        assert_eq!(shape, vec![2, 3]);
        assert_eq!(values[5], 6.0);
        let short = write_f32_array(&dir.path().join("b.npy"), &[4], &[1.0]);
        assert!(short.is_err());
        assert!(!dir.path().join("b.npy").exists(), "no partial file");
    }
}
