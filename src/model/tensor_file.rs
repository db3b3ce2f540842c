//! The model's files: named tensors in the safetensors format (readable from Python with
//! `safetensors.numpy.load_file`), plus one JSON metadata entry (`"dynadog"`) for names and
//! tables.
//!
//! Everything lives in one metadata key because safetensors keeps its metadata in a hash map,
//! whose order would otherwise change the bytes of the file from one run to the next; the
//! model files must be reproducible bit for bit.

use crate::error::{Error, Result};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde_json::Value;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// The elements of a tensor.
#[derive(Clone, Debug, PartialEq)]
pub enum Data {
    /// 32-bit floats.
    F32(Vec<f32>),
    /// 32-bit signed integers.
    I32(Vec<i32>),
    /// 16-bit unsigned integers.
    U16(Vec<u16>),
    /// Bytes.
    U8(Vec<u8>),
}

impl Data {
    fn len(&self) -> usize {
        match self {
            Data::F32(v) => v.len(),
            Data::I32(v) => v.len(),
            Data::U16(v) => v.len(),
            Data::U8(v) => v.len(),
        }
    }

    fn dtype(&self) -> Dtype {
        match self {
            Data::F32(_) => Dtype::F32,
            Data::I32(_) => Dtype::I32,
            Data::U16(_) => Dtype::U16,
            Data::U8(_) => Dtype::U8,
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Data::F32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Data::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Data::U16(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Data::U8(v) => v.clone(),
        }
    }
}

/// A tensor: row-major data of a shape.
#[derive(Clone, Debug, PartialEq)]
pub struct Tensor {
    /// Dimensions.
    pub shape: Vec<usize>,
    /// Elements, `shape.iter().product()` of them.
    pub data: Data,
}

impl Tensor {
    /// A tensor, checking that the data fills the shape.
    pub fn new(shape: Vec<usize>, data: Data) -> Self {
        assert_eq!(shape.iter().product::<usize>(), data.len(), "tensor data does not fill its shape");
        Self { shape, data }
    }
}

/// A set of named tensors and their metadata.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TensorFile {
    /// Tensors by name.
    pub tensors: BTreeMap<String, Tensor>,
    /// Names and tables (a JSON object).
    pub metadata: Value,
}

/// The metadata key.
const KEY: &str = "dynadog";

impl TensorFile {
    /// Adds a tensor.
    pub fn insert(&mut self, name: &str, shape: Vec<usize>, data: Data) {
        self.tensors.insert(name.to_string(), Tensor::new(shape, data));
    }

    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let bytes: Vec<(String, Vec<u8>, Dtype, Vec<usize>)> =
            self.tensors.iter().map(|(n, t)| (n.clone(), t.data.bytes(), t.data.dtype(), t.shape.clone())).collect();
        let views: Vec<(String, TensorView)> = bytes
            .iter()
            .map(|(n, b, d, s)| (n.clone(), TensorView::new(*d, s.clone(), b).expect("shape checked at insertion")))
            .collect();
        let meta = HashMap::from([(KEY.to_string(), self.metadata.to_string())]);
        safetensors::serialize(views, Some(meta)).expect("tensors of checked shapes serialise")
    }

    /// Reads a file's bytes; `path` names it in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self> {
        let st =
            SafeTensors::deserialize(bytes).map_err(|e| Error::file(path, format!("not a safetensors file: {e}")))?;
        let (_, header) =
            SafeTensors::read_metadata(bytes).map_err(|e| Error::file(path, format!("bad safetensors header: {e}")))?;
        let metadata = match header.metadata().as_ref().and_then(|m| m.get(KEY)) {
            Some(s) => serde_json::from_str(s).map_err(|e| Error::file(path, format!("bad metadata: {e}")))?,
            None => Value::Null,
        };
        let mut tensors = BTreeMap::new();
        for (name, view) in st.tensors() {
            let raw = view.data();
            let data = match view.dtype() {
                Dtype::F32 => {
                    Data::F32(raw.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
                }
                Dtype::I32 => {
                    Data::I32(raw.chunks_exact(4).map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
                }
                Dtype::U16 => Data::U16(raw.chunks_exact(2).map(|c| u16::from_le_bytes([c[0], c[1]])).collect()),
                Dtype::U8 => Data::U8(raw.to_vec()),
                other => return Err(Error::file(path, format!("tensor {name}: unsupported type {other:?}"))),
            };
            tensors.insert(name, Tensor { shape: view.shape().to_vec(), data });
        }
        Ok(Self { tensors, metadata })
    }

    /// Writes the file atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        let bytes = self.to_bytes();
        crate::output::atomic_write(path, |tmp| {
            std::fs::write(tmp, &bytes).map_err(|e| Error::file(path, e.to_string()))
        })
    }

    /// Reads a file.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::file(path, e.to_string()))?;
        Self::from_bytes(&bytes, path)
    }

    /// The f32 tensor `name`, which must have `shape` (`0` in `shape` matches any size).
    pub fn f32s(&self, name: &str, shape: &[usize], path: &Path) -> Result<&[f32]> {
        match self.get(name, shape, path)? {
            Data::F32(v) => Ok(v),
            _ => Err(Error::file(path, format!("tensor {name} is not f32"))),
        }
    }

    /// The u16 tensor `name` of `shape`.
    pub fn u16s(&self, name: &str, shape: &[usize], path: &Path) -> Result<&[u16]> {
        match self.get(name, shape, path)? {
            Data::U16(v) => Ok(v),
            _ => Err(Error::file(path, format!("tensor {name} is not u16"))),
        }
    }

    /// The i32 tensor `name` of `shape`.
    pub fn i32s(&self, name: &str, shape: &[usize], path: &Path) -> Result<&[i32]> {
        match self.get(name, shape, path)? {
            Data::I32(v) => Ok(v),
            _ => Err(Error::file(path, format!("tensor {name} is not i32"))),
        }
    }

    /// The u8 tensor `name` of `shape`.
    pub fn u8s(&self, name: &str, shape: &[usize], path: &Path) -> Result<&[u8]> {
        match self.get(name, shape, path)? {
            Data::U8(v) => Ok(v),
            _ => Err(Error::file(path, format!("tensor {name} is not u8"))),
        }
    }

    fn get(&self, name: &str, shape: &[usize], path: &Path) -> Result<&Data> {
        let t = self.tensors.get(name).ok_or_else(|| Error::file(path, format!("no tensor {name}")))?;
        let ok = t.shape.len() == shape.len() && t.shape.iter().zip(shape).all(|(&a, &b)| b == 0 || a == b);
        if !ok {
            return Err(Error::file(path, format!("tensor {name} has shape {:?}, expected {shape:?}", t.shape)));
        }
        Ok(&t.data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn round_trip_is_exact_and_bytes_are_reproducible() {
        let mut f =
            TensorFile { metadata: json!({"joints": ["root", "spine01"], "b": 1, "a": 2}), ..Default::default() };
        f.insert("mean", vec![2, 3], Data::F32(vec![0.0, 1.5, -2.0, f32::MIN_POSITIVE, 3.25, 1e30]));
        f.insert("faces", vec![1, 3], Data::I32(vec![0, 1, 2]));
        f.insert("joints", vec![2, 4], Data::U16(vec![0, 1, 2, 3, 42, 0, 0, 0]));
        f.insert("texels", vec![4], Data::U8(vec![0, 128, 255, 7]));
        let bytes = f.to_bytes();
        assert_eq!(bytes, f.clone().to_bytes());
        let g = TensorFile::from_bytes(&bytes, Path::new("m.safetensors")).unwrap();
        assert_eq!(g, f);
        let p = Path::new("m.safetensors");
        assert_eq!(g.f32s("mean", &[2, 0], p).unwrap()[1], 1.5);
        assert!(g.f32s("mean", &[3, 2], p).unwrap_err().to_string().contains("shape"));
        assert!(g.f32s("faces", &[1, 3], p).unwrap_err().to_string().contains("not f32"));
        assert!(g.u8s("nothing", &[1], p).is_err());
    }

    #[test]
    fn corrupt_bytes_are_an_error_naming_the_file() {
        let e = TensorFile::from_bytes(b"\x10\0\0\0\0\0\0\0{not json", Path::new("bad.safetensors")).unwrap_err();
        assert!(e.to_string().starts_with("bad.safetensors"), "{e}");
        assert!(TensorFile::from_bytes(b"", Path::new("x")).is_err());
    }
}
