//! `.npy` (NumPy format version 1.0) writing and reading for the element types magpend produces.

use anyhow::Result;
use std::path::Path;

/// An element type with a NumPy dtype descriptor.
pub trait NpyElement: Copy {
    /// The dtype string, e.g. `<f8`.
    const DESCR: &'static str;
    /// Appends the little-endian bytes.
    fn push_le(self, out: &mut Vec<u8>);
    /// The value of `size_of::<Self>()` little-endian bytes.
    fn from_le(bytes: &[u8]) -> Self;
}

macro_rules! npy_element {
    ($t:ty, $d:expr) => {
        impl NpyElement for $t {
            const DESCR: &'static str = $d;
            fn push_le(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            fn from_le(bytes: &[u8]) -> Self {
                <$t>::from_le_bytes(bytes.try_into().expect("element-sized slice"))
            }
        }
    };
}
npy_element!(i8, "|i1");
npy_element!(u8, "|u1");
npy_element!(i32, "<i4");
npy_element!(u32, "<u4");
npy_element!(f32, "<f4");
npy_element!(f64, "<f8");

/// Encodes a C-ordered array of `shape` as `.npy` bytes.
pub fn encode<T: NpyElement>(data: &[T], shape: &[usize]) -> Vec<u8> {
    assert_eq!(
        data.len(),
        shape.iter().product::<usize>(),
        "npy shape mismatch"
    );
    let mut out = header::<T>(shape);
    for &x in data {
        x.push_le(&mut out);
    }
    out
}

/// Bytes of the `.npy` file of an array of `shape` (header and data), without making it.
pub fn file_bytes<T: NpyElement>(shape: &[usize]) -> u64 {
    let cells: u64 = shape.iter().map(|&d| d as u64).product();
    header::<T>(shape).len() as u64 + cells * std::mem::size_of::<T>() as u64
}

/// The `.npy` header of an array of `shape`.
fn header<T: NpyElement>(shape: &[usize]) -> Vec<u8> {
    let dims = match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}",
        T::DESCR,
        dims
    );
    // Magic (6) + version (2) + header length (2) + header + '\n' must be a multiple of 64.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out
}

/// An array written in C order piece by piece (e.g. band by band of a map), atomically.
pub struct NpyStream<T> {
    file: super::atomic::AtomicFile,
    left: usize,
    buf: Vec<u8>,
    _t: std::marker::PhantomData<T>,
}

impl<T: NpyElement> NpyStream<T> {
    /// Starts an array of `shape`.
    pub fn create(path: &Path, shape: &[usize]) -> Result<Self> {
        let mut file = super::atomic::AtomicFile::create(path)?;
        file.write(&header::<T>(shape))?;
        Ok(NpyStream {
            file,
            left: shape.iter().product(),
            buf: Vec::new(),
            _t: std::marker::PhantomData,
        })
    }

    /// Appends the next elements.
    pub fn append(&mut self, data: impl IntoIterator<Item = T>) -> Result<()> {
        self.buf.clear();
        for x in data {
            x.push_le(&mut self.buf);
        }
        let n = self.buf.len() / std::mem::size_of::<T>();
        anyhow::ensure!(
            n <= self.left,
            "npy stream: {} elements past the end",
            n - self.left
        );
        self.left -= n;
        self.file.write(&self.buf)
    }

    /// Checks that the array is complete and puts the file in place.
    pub fn finish(self) -> Result<()> {
        anyhow::ensure!(self.left == 0, "npy stream: {} elements missing", self.left);
        self.file.commit()
    }
}

/// Writes an array atomically as `.npy`.
pub fn write<T: NpyElement>(path: &Path, data: &[T], shape: &[usize]) -> Result<()> {
    super::atomic::write_atomic(path, &encode(data, shape))
}

/// Reads a C-ordered `.npy` array of element type `T` (version 1.0, as [`write()`] makes it):
/// the elements and the shape. A file of another dtype, Fortran order or a short payload is an error
/// naming the file.
pub fn read<T: NpyElement>(path: &Path) -> Result<(Vec<T>, Vec<usize>)> {
    let bytes =
        std::fs::read(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    decode(&bytes).map_err(|why| anyhow::anyhow!("{} {why}", path.display()))
}

/// Decodes `.npy` bytes; `Err` says what is wrong.
fn decode<T: NpyElement>(bytes: &[u8]) -> Result<(Vec<T>, Vec<usize>), String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" || bytes[6] != 1 {
        return Err("is not a version 1.0 .npy file".into());
    }
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = bytes
        .get(10..10 + hlen)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or("has a truncated header")?;
    let field = |key: &str| {
        let at = header.find(&format!("'{key}':"))? + key.len() + 3;
        Some(header[at..].trim_start())
    };
    let descr = field("descr").ok_or("has no dtype")?;
    if !descr.starts_with(&format!("'{}'", T::DESCR)) {
        return Err(format!("has dtype {descr:.6}: expected '{}'", T::DESCR));
    }
    if !field("fortran_order").is_some_and(|v| v.starts_with("False")) {
        return Err("is not in C order".into());
    }
    let dims = field("shape")
        .and_then(|v| v.strip_prefix('('))
        .and_then(|v| v.split_once(')'))
        .ok_or("has no shape")?
        .0;
    let shape = dims
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| {
            d.parse::<usize>()
                .map_err(|_| format!("has a bad shape ({dims})"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let size = std::mem::size_of::<T>();
    let n: usize = shape.iter().product();
    let payload = &bytes[10 + hlen..];
    if payload.len() != n * size {
        return Err(format!(
            "holds {} bytes of data: expected {} for shape {shape:?}",
            payload.len(),
            n * size
        ));
    }
    Ok((payload.chunks_exact(size).map(T::from_le).collect(), shape))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streamed_array_equals_encoded() {
        let dir = std::env::temp_dir().join(format!("magpend-npy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.npy");
        let mut s = NpyStream::<f64>::create(&path, &[2, 3]).unwrap();
        s.append([1.0, 2.0]).unwrap();
        s.append([3.0, 4.0, 5.0, 6.0]).unwrap();
        s.finish().unwrap();
        assert_eq!(
            std::fs::read(&path).unwrap(),
            encode(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &[2, 3])
        );
        let mut short = NpyStream::<i8>::create(&dir.join("b.npy"), &[4]).unwrap();
        short.append([1i8]).unwrap();
        assert!(short.finish().is_err());
        assert!(!dir.join("b.npy").exists());
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn file_bytes_are_those_written() {
        let data = [1u32, 2, 3, 4, 5, 6];
        assert_eq!(
            encode(&data, &[2, 3]).len() as u64,
            file_bytes::<u32>(&[2, 3])
        );
    }

    #[test]
    fn header_is_aligned_and_parsable() {
        let bytes = encode(&[1i8, 2, 3, 4, 5, 6], &[2, 3]);
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
        assert!(header.contains("'shape': (2, 3)"));
        assert_eq!(&bytes[10 + hlen..], &[1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn read_returns_what_was_written() {
        let data = [1.5f64, -2.0, f64::NAN, 4.25];
        let (back, shape) = decode::<f64>(&encode(&data, &[2, 2])).unwrap();
        assert_eq!(shape, [2, 2]);
        assert_eq!(format!("{back:?}"), format!("{data:?}"));
        let (one, shape) = decode::<u32>(&encode(&[7u32, 8, 9], &[3])).unwrap();
        assert_eq!((one, shape), (vec![7, 8, 9], vec![3]));
        let bytes = encode(&[1i8, 2], &[2]);
        assert!(decode::<f64>(&bytes)
            .unwrap_err()
            .contains("expected '<f8'"));
        assert!(decode::<i8>(&bytes[..bytes.len() - 1])
            .unwrap_err()
            .contains("expected 2"));
        assert!(decode::<i8>(b"not npy").is_err());
    }
}
