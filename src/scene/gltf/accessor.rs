//! Reading glTF accessors into plain arrays, for every component type the specification and
//! KHR_mesh_quantization allow: f32, and (normalized or not) i8, u8, i16, u16, u32, with byte
//! strides, matrix column padding and sparse substitution.
//!
//! Written here rather than taken from the `gltf` crate's readers because those read positions
//! and normals as f32 only, and because every bound is checked: a bad accessor is an error that
//! names it, never a panic.

use crate::error::{Error, Result};
use gltf::accessor::{DataType, Dimensions};
use std::path::Path;

/// Number of components of an element of this type.
fn components(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 => 4,
        Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// Byte offsets of an element's components: matrices with 1- or 2-byte components pad every
/// column to a multiple of 4 bytes.
fn component_offsets(d: Dimensions, size: usize) -> Vec<usize> {
    let columns = match d {
        Dimensions::Mat2 => 2,
        Dimensions::Mat3 => 3,
        Dimensions::Mat4 => 4,
        _ => return (0..components(d)).map(|i| i * size).collect(),
    };
    let column_bytes = (columns * size).div_ceil(4) * 4;
    (0..columns).flat_map(|c| (0..columns).map(move |r| c * column_bytes + r * size)).collect()
}

/// One component at `bytes[0..]`, as f32: normalized integers map to [0, 1] or [-1, 1] as the
/// specification's table says; other integers keep their value.
fn decode(bytes: &[u8], ty: DataType, normalized: bool) -> f32 {
    match ty {
        DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
        DataType::I8 => {
            let v = bytes[0] as i8 as f32;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U8 => {
            let v = bytes[0] as f32;
            if normalized { v / 255.0 } else { v }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized { (v / 32767.0).max(-1.0) } else { v }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized { v / 65535.0 } else { v }
        }
    }
}

/// An integer component (indices, joint numbers).
fn decode_int(bytes: &[u8], ty: DataType) -> Option<u32> {
    match ty {
        DataType::U8 => Some(bytes[0] as u32),
        DataType::U16 => Some(u16::from_le_bytes([bytes[0], bytes[1]]) as u32),
        DataType::U32 => Some(u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]])),
        _ => None,
    }
}

/// The bytes of a buffer view, checked against its buffer.
fn view_bytes<'b>(view: &gltf::buffer::View, buffers: &'b [Vec<u8>], file: &Path) -> Result<&'b [u8]> {
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| Error::file(file, format!("bufferView {} names a missing buffer", view.index())))?;
    let end = view.offset().checked_add(view.length()).filter(|&e| e <= buffer.len());
    match end {
        Some(end) => Ok(&buffer[view.offset()..end]),
        None => Err(Error::file(
            file,
            format!(
                "bufferView {} (bytes {}..+{}) runs past the end of buffer {} ({} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index(),
                buffer.len()
            ),
        )),
    }
}

/// True when `count` elements of `element` bytes, `stride` apart from `offset`, lie within
/// `len` bytes (without overflow).
fn fits(len: usize, offset: usize, stride: usize, count: usize, element: usize) -> bool {
    let Some(before_last) = count.checked_sub(1) else { return true };
    let last = before_last.checked_mul(stride).and_then(|b| b.checked_add(offset)).and_then(|b| b.checked_add(element));
    last.is_some_and(|l| l <= len)
}

/// The most elements an accessor without a bufferView (zeros, perhaps with sparse values) may
/// declare: such a count costs memory without costing file size, so an absurd one is refused
/// before allocating (16.7 million, far above any mesh this renderer is given).
const MAX_VIEWLESS_COUNT: usize = 1 << 24;

/// The number of values (`count * components`) an accessor yields, once its dense data is
/// known to fit its buffer view: checked before allocating them, so that a count in the
/// billions is an error, not an allocation failure.
fn value_count(acc: &gltf::Accessor, buffers: &[Vec<u8>], file: &Path, what: &str) -> Result<usize> {
    let n = components(acc.dimensions());
    let size = acc.data_type().size();
    let element = component_offsets(acc.dimensions(), size).last().map_or(0, |o| o + size);
    let ok = match acc.view() {
        Some(view) => {
            let data = view_bytes(&view, buffers, file)?;
            fits(data.len(), acc.offset(), view.stride().unwrap_or(element).max(element), acc.count(), element)
        }
        None => acc.count() <= MAX_VIEWLESS_COUNT,
    };
    if !ok {
        return Err(Error::file(
            file,
            format!("accessor {} ({what}): its count {} does not fit its data", acc.index(), acc.count()),
        ));
    }
    Ok(acc.count() * n)
}

/// Calls `f(element, component, bytes)` for every component of `count` elements laid out from
/// `offset` in `data` with the given stride, after checking the last one fits.
#[allow(clippy::too_many_arguments)]
fn for_each_component(
    data: &[u8],
    offset: usize,
    stride: usize,
    count: usize,
    offsets: &[usize],
    size: usize,
    what: &str,
    mut f: impl FnMut(usize, usize, &[u8]),
) -> Result<()> {
    if count == 0 {
        return Ok(());
    }
    let element = offsets.last().map_or(0, |o| o + size);
    if !fits(data.len(), offset, stride, count, element) {
        return Err(Error::msg(format!(
            "{what}: {count} elements of {element} bytes (stride {stride}) from byte {offset} do not fit in its {} bytes",
            data.len()
        )));
    }
    for e in 0..count {
        let base = offset + e * stride;
        for (c, &o) in offsets.iter().enumerate() {
            f(e, c, &data[base + o..base + o + size]);
        }
    }
    Ok(())
}

/// An accessor's elements as f32, flattened (`count * components` values), sparse values
/// substituted. `what` names the accessor's use in messages ("POSITION of mesh 2").
pub fn read_f32(acc: &gltf::Accessor, buffers: &[Vec<u8>], file: &Path, what: &str) -> Result<Vec<f32>> {
    let n = components(acc.dimensions());
    let ty = acc.data_type();
    let norm = acc.normalized();
    let mut out = vec![0.0f32; value_count(acc, buffers, file, what)?];
    read_with(acc, buffers, file, what, |e, c, b| out[e * n + c] = decode(b, ty, norm))?;
    if let Some(bad) = out.iter().position(|v| !v.is_finite()) {
        return Err(Error::file(file, format!("accessor {} ({what}): element {} is not finite", acc.index(), bad / n)));
    }
    Ok(out)
}

/// An accessor of unsigned integers (indices, joints), flattened.
pub fn read_u32(acc: &gltf::Accessor, buffers: &[Vec<u8>], file: &Path, what: &str) -> Result<Vec<u32>> {
    let n = components(acc.dimensions());
    let ty = acc.data_type();
    if matches!(ty, DataType::F32 | DataType::I8 | DataType::I16) || acc.normalized() {
        return Err(Error::file(
            file,
            format!("accessor {} ({what}): must hold unsigned integers, has {ty:?}", acc.index()),
        ));
    }
    let mut out = vec![0u32; value_count(acc, buffers, file, what)?];
    read_with(acc, buffers, file, what, |e, c, b| out[e * n + c] = decode_int(b, ty).unwrap_or(0))?;
    Ok(out)
}

/// Shared by the readers: the dense part (zeros without a buffer view), then the sparse part.
fn read_with(
    acc: &gltf::Accessor,
    buffers: &[Vec<u8>],
    file: &Path,
    what: &str,
    mut put: impl FnMut(usize, usize, &[u8]),
) -> Result<()> {
    let ty = acc.data_type();
    let size = ty.size();
    let offsets = component_offsets(acc.dimensions(), size);
    let element = offsets.last().map_or(0, |o| o + size);
    let name = |e: Error| Error::file(file, format!("accessor {} ({what}): {}", acc.index(), e.message));
    if let Some(view) = acc.view() {
        let data = view_bytes(&view, buffers, file)?;
        let stride = view.stride().unwrap_or(element);
        if stride < element {
            return Err(Error::file(
                file,
                format!("accessor {} ({what}): byteStride {stride} is shorter than an element", acc.index()),
            ));
        }
        for_each_component(data, acc.offset(), stride, acc.count(), &offsets, size, "dense data", &mut put)
            .map_err(name)?;
    }
    if let Some(sparse) = acc.sparse() {
        let idx = sparse.indices();
        let idx_data = view_bytes(&idx.view(), buffers, file)?;
        let idx_ty = match idx.index_type() {
            gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        if !fits(idx_data.len(), idx.offset(), idx_ty.size(), sparse.count(), idx_ty.size()) {
            return Err(name(Error::msg(format!("{} sparse indices do not fit their bufferView", sparse.count()))));
        }
        let mut targets = vec![0usize; sparse.count()];
        for_each_component(
            idx_data,
            idx.offset(),
            idx_ty.size(),
            sparse.count(),
            &[0],
            idx_ty.size(),
            "sparse indices",
            |e, _, b| targets[e] = decode_int(b, idx_ty).unwrap_or(0) as usize,
        )
        .map_err(name)?;
        if let Some(&t) = targets.iter().find(|&&t| t >= acc.count()) {
            return Err(name(Error::msg(format!("sparse index {t} is out of range (count {})", acc.count()))));
        }
        let values = sparse.values();
        let val_data = view_bytes(&values.view(), buffers, file)?;
        for_each_component(
            val_data,
            values.offset(),
            element,
            sparse.count(),
            &offsets,
            size,
            "sparse values",
            |e, c, b| put(targets[e], c, b),
        )
        .map_err(name)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalized_integers_follow_the_specification() {
        assert_eq!(decode(&[255], DataType::U8, true), 1.0);
        assert_eq!(decode(&[0x81], DataType::I8, true), -1.0); // -127
        assert_eq!(decode(&[0x80], DataType::I8, true), -1.0); // -128 clamps
        assert_eq!(decode(&[0xff, 0x7f], DataType::I16, true), 1.0);
        assert_eq!(decode(&[0x00, 0x80], DataType::I16, true), -1.0);
        assert_eq!(decode(&[0xff, 0xff], DataType::U16, true), 1.0);
        assert_eq!(decode(&[0x34, 0x12], DataType::U16, false), 4660.0);
        assert_eq!(decode(&[0xfe], DataType::I8, false), -2.0);
        assert_eq!(decode(&1.5f32.to_le_bytes(), DataType::F32, false), 1.5);
    }

    #[test]
    fn small_matrix_columns_are_padded_to_four_bytes() {
        // mat3 of u8: columns of 3 bytes padded to 4.
        assert_eq!(component_offsets(Dimensions::Mat3, 1), vec![0, 1, 2, 4, 5, 6, 8, 9, 10]);
        // mat2 of u8: 2 bytes padded to 4.
        assert_eq!(component_offsets(Dimensions::Mat2, 1), vec![0, 1, 4, 5]);
        // mat4 of f32 needs no padding.
        assert_eq!(component_offsets(Dimensions::Mat4, 4), (0..16).map(|i| i * 4).collect::<Vec<_>>());
        assert_eq!(component_offsets(Dimensions::Vec3, 2), vec![0, 2, 4]);
    }

    #[test]
    fn elements_that_do_not_fit_are_an_error() {
        let data = [0u8; 10];
        let r = for_each_component(&data, 0, 4, 3, &[0, 2], 2, "x", |_, _, _| {});
        assert!(r.is_err());
        let mut seen = 0;
        for_each_component(&data, 2, 4, 2, &[0, 2], 2, "x", |_, _, _| seen += 1).unwrap();
        assert_eq!(seen, 4);
    }
}
