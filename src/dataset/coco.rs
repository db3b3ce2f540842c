//! COCO labels for the dataset: run-length encoded instance masks ([`Rle`]) and the `coco.json`
//! document ([`coco_document`]) with one "dog" category carrying keypoints and a skeleton, in the
//! form pycocotools loads.
//!
//! The RLE conventions are COCO's, so that a mask written here decodes to the same pixels in any
//! COCO tool: pixels are visited column by column (Fortran order), and the counts alternate
//! between runs of outside and inside pixels, always starting with an outside run (of length 0
//! when the first pixel is inside).

use crate::error::{Error, Result};
use serde_json::{Value, json};
use std::collections::HashSet;
use std::io::Write;
use std::path::Path;

/// 8-bit coverage at or above this is inside the instance mask: the mask is the coverage
/// thresholded at 0.5, so a pixel belongs to the dog when most of it is dog.
pub const COVERAGE_THRESHOLD: u8 = 128;

/// The id of the one category, "dog".
pub const DOG_CATEGORY_ID: u64 = 1;

/// Run-length encoding of a binary mask in COCO's convention: column-major (Fortran) order,
/// counts alternate starting with a run of zeros (possibly of length 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Rle {
    /// Rows of the mask.
    pub height: u32,
    /// Columns of the mask.
    pub width: u32,
    /// Run lengths, outside first; they add up to `width * height`.
    pub counts: Vec<u32>,
}

impl Rle {
    /// From a row-major mask (`width * height` bytes, nonzero = inside).
    pub fn encode(mask: &[u8], width: u32, height: u32) -> Result<Rle> {
        Self::encode_where(mask, width, height, |v| v != 0)
    }

    /// From a row-major 8-bit coverage image (0 = outside .. 255 = fully inside), thresholded at
    /// [`COVERAGE_THRESHOLD`]. This is the mask the dataset's `masks/ID.png` stands for.
    pub fn from_coverage(coverage: &[u8], width: u32, height: u32) -> Result<Rle> {
        Self::encode_where(coverage, width, height, |v| v >= COVERAGE_THRESHOLD)
    }

    fn encode_where(mask: &[u8], width: u32, height: u32, inside: impl Fn(u8) -> bool) -> Result<Rle> {
        let pixels = u64::from(width) * u64::from(height);
        // A single run can be the whole mask, and counts are 32-bit as in COCO's C code.
        if pixels > u64::from(u32::MAX) {
            return Err(Error::msg(format!("mask of {width} x {height} pixels is too large for COCO RLE")));
        }
        if mask.len() as u64 != pixels {
            return Err(Error::msg(format!("mask has {} bytes but {width} x {height} needs {pixels}", mask.len())));
        }
        let (w, h) = (width as usize, height as usize);
        let mut counts = Vec::new();
        let mut in_run = false;
        let mut run = 0u32;
        for x in 0..w {
            for y in 0..h {
                let v = inside(mask[y * w + x]);
                if v != in_run {
                    counts.push(run);
                    run = 0;
                    in_run = v;
                }
                run += 1;
            }
        }
        counts.push(run);
        Ok(Rle { height, width, counts })
    }

    /// Back to a row-major 0/1 mask.
    pub fn decode(&self) -> Vec<u8> {
        let (w, h) = (self.width as usize, self.height as usize);
        let total = w * h;
        let mut mask = vec![0u8; total];
        for (first, end) in self.inside_runs() {
            for p in first..end {
                mask[(p % h) * w + p / h] = 1;
            }
        }
        mask
    }

    /// Column-major `[first, end)` index ranges of the inside runs, cut at the mask's end so that
    /// counts that overshoot (the fields are public) cannot index past it.
    fn inside_runs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let total = self.width as usize * self.height as usize;
        let mut pos = 0usize;
        self.counts.iter().enumerate().filter_map(move |(i, &c)| {
            let first = pos;
            pos = (pos + c as usize).min(total);
            (i % 2 == 1 && pos > first).then_some((first, pos))
        })
    }

    /// Pixels inside.
    pub fn area(&self) -> u64 {
        self.inside_runs().map(|(first, end)| (end - first) as u64).sum()
    }

    /// COCO's compressed string form, as pycocotools' rleToString writes it: a LEB128-like 6-bit
    /// encoding of the counts, delta-coded from the fourth count on, chars offset by 48.
    ///
    /// Each count becomes little-endian groups of 5 bits, a sixth bit saying another group
    /// follows, and the last group's top bit being the sign. From the fourth count on, what is
    /// stored is the difference from the count two before (the previous run of the same kind),
    /// which for smooth shapes is small and fits one character.
    pub fn to_compressed(&self) -> String {
        let mut s = String::new();
        for (i, &c) in self.counts.iter().enumerate() {
            let mut x = i64::from(c) - if i > 2 { i64::from(self.counts[i - 2]) } else { 0 };
            loop {
                let group = (x & 0x1f) as u8;
                // Arithmetic shift: a negative value ends in all ones, not zeros.
                x >>= 5;
                let last = if group & 0x10 != 0 { x == -1 } else { x == 0 };
                s.push(char::from(48 + group + if last { 0 } else { 0x20 }));
                if last {
                    break;
                }
            }
        }
        s
    }

    /// The inverse of [`Rle::to_compressed`], for a mask of `height` x `width` (the order of
    /// COCO's `size`). Errors on characters outside the alphabet, a truncated or overlong count,
    /// a negative count, or counts that do not add up to the mask's pixels.
    pub fn from_compressed(s: &str, height: u32, width: u32) -> Result<Rle> {
        // Seven groups carry 35 bits, more than any difference of two 32-bit counts needs.
        const MAX_GROUPS: u32 = 7;
        let mut counts: Vec<u32> = Vec::new();
        let (mut x, mut groups) = (0i64, 0u32);
        for (at, b) in s.bytes().enumerate() {
            if !(48..48 + 64).contains(&b) {
                return Err(Error::msg(format!(
                    "COCO RLE string: byte {b:#04x} at {at} is not one of the 64 characters '0'..'o'"
                )));
            }
            if groups == MAX_GROUPS {
                return Err(Error::msg(format!("COCO RLE string: count {} is too long (at {at})", counts.len())));
            }
            let c = i64::from(b - 48);
            x |= (c & 0x1f) << (5 * groups);
            groups += 1;
            if c & 0x20 == 0 {
                if c & 0x10 != 0 {
                    x |= -1i64 << (5 * groups);
                }
                let i = counts.len();
                let value = if i > 2 { x + i64::from(counts[i - 2]) } else { x };
                let value = u32::try_from(value).map_err(|_| {
                    Error::msg(format!("COCO RLE string: count {i} is {value}, not a run length (at {at})"))
                })?;
                counts.push(value);
                (x, groups) = (0, 0);
            }
        }
        if groups != 0 {
            return Err(Error::msg("COCO RLE string ends inside a count"));
        }
        let total: u64 = counts.iter().map(|&c| u64::from(c)).sum();
        let pixels = u64::from(height) * u64::from(width);
        if total != pixels {
            return Err(Error::msg(format!(
                "COCO RLE counts add up to {total} pixels, but {height} x {width} has {pixels}"
            )));
        }
        Ok(Rle { height, width, counts })
    }

    /// Tight box [x, y, w, h] of the inside pixels (COCO's toBbox), or None if empty.
    pub fn bbox(&self) -> Option<[f32; 4]> {
        let h = self.height as usize;
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for (first, end) in self.inside_runs() {
            let last = end - 1;
            let (fx, fy, lx, ly) = (first / h, first % h, last / h, last % h);
            x0 = x0.min(fx);
            x1 = x1.max(lx);
            if fx == lx {
                y0 = y0.min(fy);
                y1 = y1.max(ly);
            } else {
                // A run that wraps into the next column covers the bottom row of one and the
                // top row of the next.
                y0 = 0;
                y1 = h - 1;
            }
        }
        (x0 != usize::MAX).then(|| [x0 as f32, y0 as f32, (x1 - x0 + 1) as f32, (y1 - y0 + 1) as f32])
    }
}

/// One image of the dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct CocoImage {
    /// Unique among the images.
    pub id: u64,
    /// Path relative to the dataset directory, e.g. "images/000042.png".
    pub file_name: String,
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
}

/// One dog instance.
#[derive(Clone, Debug, PartialEq)]
pub struct CocoInstance {
    /// Unique among the instances, and at least 1 (see [`validate`]).
    pub id: u64,
    /// The [`CocoImage::id`] the dog is in.
    pub image_id: u64,
    /// x, y, w, h in pixels.
    pub bbox: [f32; 4],
    /// x, y, v with COCO's v: 0 not labelled/outside, 1 occluded, 2 visible; (0,0,0) for v = 0.
    /// One per [`KeypointSchema::names`], in that order.
    pub keypoints: Vec<[f32; 3]>,
    /// The instance mask, the size of the image.
    pub segmentation: Rle,
}

/// The category's keypoint names and skeleton (1-based pairs, as COCO).
#[derive(Clone, Debug, PartialEq)]
pub struct KeypointSchema {
    /// Keypoint names in the order of [`CocoInstance::keypoints`].
    pub names: Vec<String>,
    /// Bones as pairs of 1-based indices into `names`.
    pub skeleton: Vec<[u32; 2]>,
}

/// The whole coco.json document: info, licenses (empty), images, annotations (segmentation as
/// `{"size":[h,w],"counts":compressed string}`, area = mask area, iscrowd 0, num_keypoints = count
/// with v > 0, keypoints flattened), categories (one: id 1, name "dog", supercategory "animal",
/// keypoints, skeleton).
///
/// This only formats; [`validate`] the parts first to catch what pycocotools would choke on.
/// Objects come out with sorted keys (serde_json's map is ordered), so the same input gives the
/// same bytes.
pub fn coco_document(info: Value, images: &[CocoImage], instances: &[CocoInstance], schema: &KeypointSchema) -> Value {
    let images: Vec<Value> = images
        .iter()
        .map(|im| json!({"id": im.id, "file_name": im.file_name, "width": im.width, "height": im.height}))
        .collect();
    let annotations: Vec<Value> = instances.iter().map(annotation).collect();
    json!({
        "info": info,
        "licenses": [],
        "images": images,
        "annotations": annotations,
        "categories": [{
            "id": DOG_CATEGORY_ID,
            "name": "dog",
            "supercategory": "animal",
            "keypoints": schema.names,
            "skeleton": schema.skeleton,
        }],
    })
}

fn annotation(a: &CocoInstance) -> Value {
    let mut keypoints = Vec::with_capacity(3 * a.keypoints.len());
    let mut labelled = 0u32;
    for &[x, y, v] in &a.keypoints {
        match visibility(v) {
            // COCO's files carry no position for an unlabelled point; keep that even if the
            // caller left one in.
            0 => keypoints.extend([json!(0), json!(0), json!(0)]),
            v => {
                labelled += 1;
                keypoints.extend([number(x), number(y), json!(v)]);
            }
        }
    }
    let seg = &a.segmentation;
    json!({
        "id": a.id,
        "image_id": a.image_id,
        "category_id": DOG_CATEGORY_ID,
        "bbox": a.bbox.map(number),
        "area": seg.area(),
        "iscrowd": 0,
        "num_keypoints": labelled,
        "keypoints": keypoints,
        "segmentation": {"size": [seg.height, seg.width], "counts": seg.to_compressed()},
    })
}

/// COCO's integer visibility from the stored float: nearest of 0, 1, 2 (NaN as 0).
fn visibility(v: f32) -> u8 {
    if v >= 1.5 {
        2
    } else if v >= 0.5 {
        1
    } else {
        0
    }
}

/// A JSON number with the f32's shortest decimal form: widening to f64 directly would write
/// 0.1f32 as 0.10000000149011612. Non-finite values have no JSON form and become null.
fn number(f: f32) -> Value {
    f.to_string().parse::<f64>().ok().and_then(serde_json::Number::from_f64).map_or(Value::Null, Value::Number)
}

/// Checks the parts of a document for what would make pycocotools fail or mislead: repeated ids,
/// annotation id 0 (COCOeval's matching treats 0 as "unmatched"), an instance in a missing image
/// or with a mask not the image's size, the wrong number of keypoints, a visibility other than
/// 0, 1, 2, non-finite numbers, a negative box size, and skeleton indices out of range.
pub fn validate(images: &[CocoImage], instances: &[CocoInstance], schema: &KeypointSchema) -> Result<()> {
    let k = schema.names.len();
    for (b, bone) in schema.skeleton.iter().enumerate() {
        if bone.iter().any(|&j| j == 0 || j as usize > k) {
            return Err(Error::msg(format!("skeleton bone {b} {bone:?} is not a 1-based pair of the {k} keypoints")));
        }
    }
    let mut sizes = std::collections::HashMap::new();
    for im in images {
        if sizes.insert(im.id, (im.width, im.height)).is_some() {
            return Err(Error::msg(format!("image id {} is used twice", im.id)));
        }
        if im.file_name.is_empty() {
            return Err(Error::msg(format!("image {} has no file name", im.id)));
        }
    }
    let mut ids = HashSet::new();
    for a in instances {
        let bad = |what: String| Err(Error::msg(format!("annotation {}: {what}", a.id)));
        if a.id == 0 {
            return bad("ids must start at 1".into());
        }
        if !ids.insert(a.id) {
            return bad("id is used twice".into());
        }
        let Some(&(w, h)) = sizes.get(&a.image_id) else {
            return bad(format!("image {} is not in the dataset", a.image_id));
        };
        let seg = &a.segmentation;
        if (seg.width, seg.height) != (w, h) {
            return bad(format!("mask is {} x {} but the image is {w} x {h}", seg.width, seg.height));
        }
        let total: u64 = seg.counts.iter().map(|&c| u64::from(c)).sum();
        if total != u64::from(w) * u64::from(h) {
            return bad(format!("mask counts add up to {total} pixels, not {w} x {h}"));
        }
        if a.bbox.iter().any(|v| !v.is_finite()) || a.bbox[2] < 0.0 || a.bbox[3] < 0.0 {
            return bad(format!("bbox {:?} is not a box", a.bbox));
        }
        if a.keypoints.len() != k {
            return bad(format!("{} keypoints, the schema has {k}", a.keypoints.len()));
        }
        for (j, p) in a.keypoints.iter().enumerate() {
            if ![0.0, 1.0, 2.0].contains(&p[2]) || !p[0].is_finite() || !p[1].is_finite() {
                return bad(format!("keypoint {j} ({}) is {p:?}", schema.names[j]));
            }
        }
    }
    Ok(())
}

/// Writes `doc` as compact JSON to `path`, atomically (a crash leaves no half-written coco.json).
pub fn write_document(path: &Path, doc: &Value) -> Result<()> {
    crate::output::atomic_write(path, |tmp| {
        let fail = |e: &dyn std::fmt::Display| Error::file(path, format!("cannot write COCO JSON: {e}"));
        let file = std::fs::File::create(tmp).map_err(|e| fail(&e))?;
        let mut out = std::io::BufWriter::new(file);
        serde_json::to_writer(&mut out, doc).map_err(|e| fail(&e))?;
        out.write_all(b"\n").and_then(|()| out.flush()).map_err(|e| fail(&e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg32;

    /// Row-major mask from rows of 0/1.
    fn mask(rows: &[&[u8]]) -> (Vec<u8>, u32, u32) {
        (rows.concat(), rows[0].len() as u32, rows.len() as u32)
    }

    fn round_trip(m: &[u8], w: u32, h: u32) {
        let rle = Rle::encode(m, w, h).unwrap();
        let binary: Vec<u8> = m.iter().map(|&v| u8::from(v != 0)).collect();
        assert_eq!(rle.decode(), binary, "{w} x {h}");
        assert_eq!(rle.area(), binary.iter().map(|&v| u64::from(v)).sum::<u64>());
        assert_eq!(rle.counts.iter().map(|&c| u64::from(c)).sum::<u64>(), u64::from(w) * u64::from(h));
        // Canonical: only the first run may be empty.
        assert!(rle.counts.iter().skip(1).all(|&c| c > 0), "{:?}", rle.counts);
        let s = rle.to_compressed();
        assert_eq!(Rle::from_compressed(&s, h, w).unwrap(), rle, "{s}");
        assert_eq!(rle.bbox(), brute_bbox(&binary, w, h));
    }

    fn brute_bbox(m: &[u8], w: u32, h: u32) -> Option<[f32; 4]> {
        let inside: Vec<(u32, u32)> =
            (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| m[(y * w + x) as usize] != 0).collect();
        let x0 = inside.iter().map(|p| p.0).min()?;
        let x1 = inside.iter().map(|p| p.0).max()?;
        let y0 = inside.iter().map(|p| p.1).min()?;
        let y1 = inside.iter().map(|p| p.1).max()?;
        Some([x0 as f32, y0 as f32, (x1 - x0 + 1) as f32, (y1 - y0 + 1) as f32])
    }

    #[test]
    fn random_masks_round_trip() {
        let mut rng = Pcg32::seed_from_u64(42);
        for _ in 0..300 {
            let (w, h) = (rng.random_range(1..40u32), rng.random_range(1..40u32));
            // Vary the density so there are long runs (large counts, multi-character) as well
            // as salt and pepper.
            let p: f64 = rng.random_range(0.0..1.0);
            let m: Vec<u8> =
                (0..w * h).map(|_| if rng.random_bool(p) { rng.random_range(1..=255u8) } else { 0 }).collect();
            round_trip(&m, w, h);
        }
    }

    #[test]
    fn edge_masks_round_trip() {
        for (w, h) in [(1, 1), (5, 3), (1, 9), (9, 1), (64, 64)] {
            let n = (w * h) as usize;
            round_trip(&vec![0; n], w, h);
            round_trip(&vec![255; n], w, h);
            for corner in [(0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1)] {
                let mut m = vec![0; n];
                m[(corner.1 * w + corner.0) as usize] = 1;
                round_trip(&m, w, h);
            }
        }
        assert_eq!(Rle::encode(&[0; 6], 3, 2).unwrap().counts, [6]);
        assert_eq!(Rle::encode(&[1; 6], 3, 2).unwrap().counts, [0, 6]);
        assert_eq!(Rle::encode(&[1; 6], 3, 2).unwrap().bbox(), Some([0.0, 0.0, 3.0, 2.0]));
        assert_eq!(Rle::encode(&[0; 6], 3, 2).unwrap().bbox(), None);
    }

    #[test]
    fn long_runs_and_negative_deltas_round_trip() {
        // Counts up to 2^20 (four characters) and differences of both signs.
        let counts = vec![0, 1, 1 << 20, 3, 70_000, 1, 5, 1 << 20, 100];
        let total: u32 = counts.iter().sum();
        let rle = Rle { height: 1, width: total, counts };
        assert_eq!(Rle::from_compressed(&rle.to_compressed(), 1, total).unwrap(), rle);
    }

    /// Masks small enough to work by hand; the strings were produced by pycocotools 2.0.11
    /// `mask.encode` on the same masks (as Fortran-ordered uint8 arrays), and the boxes by its
    /// `mask.toBbox`.
    #[test]
    fn hand_worked_masks_match_pycocotools() {
        let (m, w, h) = mask(&[&[0, 1, 1, 0], &[0, 1, 0, 0], &[1, 1, 0, 1]]);
        let rle = Rle::encode(&m, w, h).unwrap();
        // Columns top to bottom: 001 111 100 001.
        assert_eq!(rle.counts, [2, 5, 4, 1]);
        assert_eq!(rle.to_compressed(), "254L");
        assert_eq!(rle.area(), 6);
        assert_eq!(rle.bbox(), Some([0.0, 0.0, 4.0, 3.0]));

        let (m, w, h) = mask(&[&[0, 1, 1, 0, 1, 0, 0]]);
        let rle = Rle::encode(&m, w, h).unwrap();
        assert_eq!(rle.counts, [1, 2, 1, 1, 2]);
        assert_eq!(rle.to_compressed(), "121O1");
        assert_eq!(rle.bbox(), Some([1.0, 0.0, 4.0, 1.0]));

        let (m, w, h) = mask(&[&[1], &[1], &[0], &[0], &[0], &[1], &[0]]);
        let rle = Rle::encode(&m, w, h).unwrap();
        assert_eq!(rle.counts, [0, 2, 3, 1, 1]);
        assert_eq!(rle.to_compressed(), "023ON");
        assert_eq!(rle.bbox(), Some([0.0, 0.0, 1.0, 6.0]));

        assert_eq!(Rle::encode(&[0; 6], 3, 2).unwrap().to_compressed(), "6");
        assert_eq!(Rle::encode(&[1; 6], 3, 2).unwrap().to_compressed(), "06");

        // A run wrapping from the bottom of column 0 to the top of column 1.
        let (m, w, h) = mask(&[&[0, 1, 0], &[0, 0, 0], &[0, 0, 0], &[1, 0, 0]]);
        let rle = Rle::encode(&m, w, h).unwrap();
        assert_eq!(rle.counts, [3, 2, 7]);
        assert_eq!(rle.to_compressed(), "327");
        assert_eq!(rle.bbox(), Some([0.0, 0.0, 2.0, 4.0]));

        // 20 x 30 (h x w): a 6-row, 5-column block at rows 3..9, columns 7..12, and one pixel at
        // row 15, column 20: repeated deltas of 0 and multi-character counts.
        let (w, h) = (30u32, 20u32);
        let mut m = vec![0u8; (w * h) as usize];
        for y in 3..9 {
            for x in 7..12 {
                m[y * 30 + x] = 1;
            }
        }
        m[15 * 30 + 20] = 1;
        let rle = Rle::encode(&m, w, h).unwrap();
        assert_eq!(rle.counts, [143, 6, 14, 6, 14, 6, 14, 6, 14, 6, 186, 1, 184]);
        assert_eq!(rle.to_compressed(), "_46>0000000\\5KN");
        assert_eq!(rle.area(), 31);
        assert_eq!(rle.bbox(), Some([7.0, 3.0, 14.0, 13.0]));

        // 300 x 400 (h x w): a one-column line at rows 100..250 of column 120 and a pixel at
        // row 10, column 300: counts of five characters and a large negative delta.
        let (w, h) = (400u32, 300u32);
        let mut m = vec![0u8; (w * h) as usize];
        for y in 100..250 {
            m[y * 400 + 120] = 1;
        }
        m[10 * 400 + 300] = 1;
        let rle = Rle::encode(&m, w, h).unwrap();
        assert_eq!(rle.to_compressed(), "TXS1f4P`d1[KUiXO");
        assert_eq!(rle.area(), 151);
        assert_eq!(rle.bbox(), Some([120.0, 10.0, 181.0, 240.0]));
        assert_eq!(Rle::from_compressed("TXS1f4P`d1[KUiXO", h, w).unwrap(), rle);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(Rle::encode(&[0; 5], 3, 2).is_err());
        assert!(Rle::encode(&[], 70_000, 70_000).is_err());
        // Outside the alphabet, truncated, overlong, negative, wrong total.
        assert!(Rle::from_compressed("25 4L", 3, 4).is_err());
        assert!(Rle::from_compressed("254l", 3, 4).is_err());
        assert!(Rle::from_compressed("oooooooo0", 1, 1).is_err());
        assert!(Rle::from_compressed("O", 1, 1).is_err());
        assert!(Rle::from_compressed("254L", 4, 4).is_err());
        assert!(Rle::from_compressed("254L", 3, 4).is_ok());
        // A hand-built RLE whose counts overshoot decodes without indexing past the mask.
        let rle = Rle { height: 2, width: 2, counts: vec![1, 10] };
        assert_eq!(rle.decode(), [0, 1, 1, 1]);
        assert_eq!(rle.area(), 3);
    }

    #[test]
    fn coverage_threshold_is_half() {
        let rle = Rle::from_coverage(&[0, 127, 128, 255], 4, 1).unwrap();
        assert_eq!(rle.decode(), [0, 0, 1, 1]);
    }

    fn schema() -> KeypointSchema {
        KeypointSchema { names: vec!["nose".into(), "tail".into(), "paw".into()], skeleton: vec![[1, 2], [2, 3]] }
    }

    fn sample() -> (Vec<CocoImage>, Vec<CocoInstance>) {
        let (m, w, h) = mask(&[&[0, 1, 1, 0], &[0, 1, 0, 0], &[1, 1, 0, 1]]);
        let seg = Rle::encode(&m, w, h).unwrap();
        let images = vec![CocoImage { id: 7, file_name: "images/000007.png".into(), width: 4, height: 3 }];
        let instances = vec![CocoInstance {
            id: 1,
            image_id: 7,
            bbox: seg.bbox().unwrap(),
            keypoints: vec![[1.5, 0.1, 2.0], [9.0, 9.0, 0.0], [3.0, 2.0, 1.0]],
            segmentation: seg,
        }];
        (images, instances)
    }

    #[test]
    fn document_has_the_coco_structure() {
        let (images, instances) = sample();
        validate(&images, &instances, &schema()).unwrap();
        let doc = coco_document(json!({"description": "test"}), &images, &instances, &schema());
        let expected = json!({
            "info": {"description": "test"},
            "licenses": [],
            "images": [{"id": 7, "file_name": "images/000007.png", "width": 4, "height": 3}],
            "annotations": [{
                "id": 1, "image_id": 7, "category_id": 1,
                "bbox": [0.0, 0.0, 4.0, 3.0], "area": 6, "iscrowd": 0, "num_keypoints": 2,
                "keypoints": [1.5, 0.1, 2, 0, 0, 0, 3.0, 2.0, 1],
                "segmentation": {"size": [3, 4], "counts": "254L"},
            }],
            "categories": [{
                "id": 1, "name": "dog", "supercategory": "animal",
                "keypoints": ["nose", "tail", "paw"], "skeleton": [[1, 2], [2, 3]],
            }],
        });
        assert_eq!(doc, expected);
        // Same input, same bytes, and f32s written in their short form.
        let text = serde_json::to_string(&doc).unwrap();
        assert_eq!(
            text,
            serde_json::to_string(&coco_document(json!({"description": "test"}), &images, &instances, &schema()))
                .unwrap()
        );
        assert!(text.contains("[1.5,0.1,2,0,0,0,3.0,2.0,1]"), "{text}");
    }

    #[test]
    fn validate_rejects_what_pycocotools_would_choke_on() {
        let s = schema();
        let (images, instances) = sample();
        let broken = |f: &dyn Fn(&mut CocoInstance)| {
            let mut i = instances.clone();
            f(&mut i[0]);
            validate(&images, &i, &s).is_err()
        };
        assert!(broken(&|a| a.id = 0));
        assert!(broken(&|a| a.image_id = 8));
        assert!(broken(&|a| {
            a.keypoints.pop();
        }));
        assert!(broken(&|a| a.keypoints[0][2] = 3.0));
        assert!(broken(&|a| a.keypoints[0][0] = f32::NAN));
        assert!(broken(&|a| a.bbox[2] = -1.0));
        assert!(broken(&|a| a.segmentation.width = 5));
        assert!(broken(&|a| a.segmentation.counts.push(1)));
        let twice = [instances[0].clone(), instances[0].clone()];
        assert!(validate(&images, &twice, &s).is_err());
        let bad_skeleton = KeypointSchema { skeleton: vec![[0, 1]], ..schema() };
        assert!(validate(&images, &instances, &bad_skeleton).is_err());
    }

    /// A tiny fake dataset on disk (coverage masks, images, coco.json) in the layout the
    /// generator writes, read back here. Set DYNADOG_COCO_FAKE_DIR to keep it there, for
    /// `python tests/coco/check_coco.py DIR`.
    #[test]
    fn fake_dataset_on_disk_reads_back() {
        let keep = std::env::var_os("DYNADOG_COCO_FAKE_DIR").map(std::path::PathBuf::from);
        let dir =
            keep.clone().unwrap_or_else(|| std::env::temp_dir().join(format!("dynadog-coco-{}", std::process::id())));
        std::fs::create_dir_all(dir.join("images")).unwrap();
        std::fs::create_dir_all(dir.join("masks")).unwrap();
        let s = schema();
        let (mut images, mut instances) = (Vec::new(), Vec::new());
        let mut rng = Pcg32::seed_from_u64(3);
        // Not square, so a swapped width and height shows. Radius 0 means speckle instead of a
        // disc: many short runs, so deltas of both signs reach pycocotools' decoder.
        let specs = [(37u32, 23u32, 12.3f32, 9.7f32, 8.2f32), (40, 61, 25.0, 40.5, 14.9), (53, 31, 20.0, 10.0, 0.0)];
        for (id, (w, h, cx, cy, r)) in specs.into_iter().enumerate() {
            let id = id as u64 + 1;
            // A disc with an anti-aliased rim, so the coverage has values on both sides of 128.
            let coverage: Vec<u8> = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| {
                    let d = ((x as f32 + 0.5 - cx).powi(2) + (y as f32 + 0.5 - cy).powi(2)).sqrt();
                    if r > 0.0 { ((r + 0.5 - d).clamp(0.0, 1.0) * 255.0).round() as u8 } else { rng.random() }
                })
                .collect();
            let stem = format!("{id:06}");
            image::GrayImage::from_raw(w, h, coverage.clone())
                .unwrap()
                .save(dir.join(format!("masks/{stem}.png")))
                .unwrap();
            image::RgbImage::from_pixel(w, h, image::Rgb([90, 60, 30]))
                .save(dir.join(format!("images/{stem}.png")))
                .unwrap();
            let seg = Rle::from_coverage(&coverage, w, h).unwrap();
            images.push(CocoImage { id, file_name: format!("images/{stem}.png"), width: w, height: h });
            instances.push(CocoInstance {
                id,
                image_id: id,
                bbox: seg.bbox().unwrap(),
                keypoints: vec![[cx, cy, 2.0], [cx + r + 1.0, cy, 1.0], [0.0, 0.0, 0.0]],
                segmentation: seg,
            });
        }
        validate(&images, &instances, &s).unwrap();
        let doc = coco_document(json!({"description": "fake"}), &images, &instances, &s);
        let path = dir.join("coco.json");
        write_document(&path, &doc).unwrap();

        let back: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!(back, doc);
        for (a, inst) in back["annotations"].as_array().unwrap().iter().zip(&instances) {
            let (h, w) =
                (a["segmentation"]["size"][0].as_u64().unwrap(), a["segmentation"]["size"][1].as_u64().unwrap());
            let rle = Rle::from_compressed(a["segmentation"]["counts"].as_str().unwrap(), h as u32, w as u32).unwrap();
            let png = image::open(dir.join(format!("masks/{:06}.png", inst.image_id))).unwrap().into_luma8();
            let expected: Vec<u8> = png.as_raw().iter().map(|&v| u8::from(v >= COVERAGE_THRESHOLD)).collect();
            assert_eq!(rle.decode(), expected);
            assert_eq!(a["area"].as_u64().unwrap(), rle.area());
        }
        if keep.is_none() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }
}
