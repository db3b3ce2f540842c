//! OpenEXR output (and input, for tests and tools): 32-bit float, one named channel per plane,
//! in a single unnamed layer so that channels are called exactly `R`, `Z`, `mask.Y`, ...

use crate::error::{Error, Result};
use crate::film::FilmImage;
use exr::prelude::*;
use std::path::Path;

/// Writes every channel of `img` as 32-bit float to `path`, atomically (temporary name, then
/// rename), so an existing file is never left half-written. Compressed on one thread, for
/// callers that are already parallel (the dataset generator writes one image per thread).
pub fn write_exr(img: &FilmImage, path: &Path) -> Result<()> {
    write_exr_with(img, path, false)
}

/// [`write_exr`], compressing the blocks on all cores when `parallel` (the same bytes: blocks
/// are written in order whatever finishes first).
pub fn write_exr_with(img: &FilmImage, path: &Path, parallel: bool) -> Result<()> {
    let size = (img.width as usize, img.height as usize);
    let channels: Vec<AnyChannel<FlatSamples>> = img
        .names
        .iter()
        .zip(&img.planes)
        .map(|(name, plane)| {
            let clean = plane.iter().map(|&v| if v.is_finite() { v } else { 0.0 }).collect();
            AnyChannel::new(name.as_str(), FlatSamples::F32(clean))
        })
        .collect();
    let layer = Layer::new(
        size,
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels.into_iter().collect()),
    );
    let image = Image::from_layer(layer);
    super::atomic_write(path, |tmp| {
        let writer = if parallel { image.write() } else { image.write().non_parallel() };
        writer.to_file(tmp).map_err(|e| Error::file(path, format!("cannot write EXR: {e}")))
    })
}

/// Reads all channels of an EXR's first layer (flat, any channel names). Channels of other
/// sample types are converted to f32.
pub fn read_exr(path: &Path) -> Result<FilmImage> {
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| Error::file(path, format!("cannot read EXR: {e}")))?;
    let layer = &image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let mut names = Vec::new();
    let mut planes = Vec::new();
    for ch in &layer.channel_data.list {
        names.push(ch.name.to_string());
        planes.push(ch.sample_data.values_as_f32().collect::<Vec<f32>>());
    }
    Ok(FilmImage { width: w as u32, height: h as u32, names, planes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_names_and_values() {
        let img = FilmImage {
            width: 3,
            height: 2,
            names: vec!["R".into(), "mask.Y".into(), "Z".into()],
            planes: vec![vec![0.0, 1.5, -2.0, 1e6, 3.25, 0.125], vec![1.0; 6], vec![f32::NAN, 1.0, 2.0, 3.0, 4.0, 5.0]],
        };
        let dir = std::env::temp_dir().join(format!("dynadog-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.exr");
        write_exr(&img, &p).unwrap();
        let back = read_exr(&p).unwrap();
        assert_eq!((back.width, back.height), (3, 2));
        let r = back.channel("R").unwrap();
        assert_eq!(r, img.planes[0].as_slice());
        assert_eq!(back.channel("Z").unwrap()[0], 0.0, "NaN must never be written");
        assert_eq!(back.channel("mask.Y").unwrap(), &[1.0; 6]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn parallel_compression_writes_the_same_bytes() {
        // 70 rows: five blocks of 16 scanlines, compressed on several threads.
        let (w, h) = (37u32, 70u32);
        let plane = |k: f32| (0..w * h).map(|i| ((i as f32 * 0.37 + k).sin() * 100.0).round() / 7.0).collect();
        let img = FilmImage {
            width: w,
            height: h,
            names: vec!["R".into(), "G".into()],
            planes: vec![plane(0.0), plane(1.0)],
        };
        let dir = std::env::temp_dir().join(format!("dynadog-exr-par-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("seq.exr"), dir.join("par.exr"));
        write_exr(&img, &a).unwrap();
        write_exr_with(&img, &b, true).unwrap();
        let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        let first = x.iter().zip(&y).position(|(p, q)| p != q);
        assert_eq!(x, y, "lengths {} {}, first difference at {first:?}", x.len(), y.len());
        let back = read_exr(&b).unwrap();
        assert_eq!((back.channel("R").unwrap(), back.channel("G").unwrap()), (&img.planes[0][..], &img.planes[1][..]));
        std::fs::remove_dir_all(&dir).ok();
    }
}
