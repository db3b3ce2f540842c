//! Ground truth for the evaluation: a folder of mask or trimap PNGs, or one JSON file of COCO
//! or StanfordExtra annotations. Every image is reduced to a [`TruthMap`] of object,
//! background and (for a trimap's border, when so asked) ignored pixels.
//!
//! - Binary masks (PNG, grey, 8 or 16 bit): a label mask whose levels all lie below half the
//!   range (0/1, or small class ids) counts every nonzero pixel as the object; a 0..255 (or
//!   0..65535) coverage mask counts levels of at least half the range (128, 32768), as
//!   dynadog's own `masks/` are meant. A colour mask counts every non-black pixel.
//! - Oxford-IIIT Pet trimaps (1 = pet, 2 = background, 3 = border): DynaDog+T converted them
//!   to binary maps without saying how the border went; here it is the pet by default (the
//!   border is the band where the annotators' outline runs, so it belongs to the silhouette),
//!   or background, or left out of every count (`--border pet|background|ignore`). With
//!   `--gt-format auto` (the default) a PNG whose levels are all in {1, 2, 3} and include 2 or
//!   3 is read as a trimap.
//! - COCO (`images`, `annotations`, `categories`): the union of the annotations of the "dog"
//!   category (or of the only category) of each image; an image without one is all
//!   background. Segmentations as RLE (compressed string or counts list) or polygons; polygons
//!   are filled at pixel centres (even-odd), which can differ from pycocotools' rasteriser on
//!   boundary pixels.
//! - StanfordExtra (a list of records with `img_path`, `img_width`, `img_height` and `seg`, a
//!   compressed COCO RLE string).
//!
//! Images are named by file stem: `Abyssinian_1.png` and the COCO `file_name`
//! `000000000139.jpg` are `Abyssinian_1` and `000000000139`.

use super::metrics::Truth;
use crate::dataset::coco::Rle;
use crate::error::{Error, Result};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How a ground-truth PNG is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GtFormat {
    /// Trimap when the levels say so, else a mask.
    Auto,
    /// Always a binary mask.
    Mask,
    /// Always a trimap (levels other than 1, 2, 3 are an error).
    Trimap,
}

/// What a trimap's border (level 3) counts as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Border {
    /// Part of the pet.
    Pet,
    /// Background.
    Background,
    /// Not counted.
    Ignore,
}

/// The ground truth of one image, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthMap {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// One per pixel.
    pub truth: Vec<Truth>,
    /// How it was read: "mask", "trimap", "rle" or "polygon".
    pub kind: &'static str,
}

/// Options for reading PNG ground truth.
#[derive(Clone, Copy, Debug)]
pub struct GtOptions {
    /// Mask, trimap or decide per file.
    pub format: GtFormat,
    /// What a trimap's border is.
    pub border: Border,
}

/// One image's annotations in a JSON file.
#[derive(Clone, Debug)]
struct JsonImage {
    width: u32,
    height: u32,
    /// COCO `segmentation` values (or StanfordExtra `seg` strings).
    segmentations: Vec<Value>,
}

/// Where the ground truth comes from.
#[derive(Debug)]
pub enum GroundTruth {
    /// Files of a folder by stem.
    Folder {
        /// The folder.
        dir: PathBuf,
        /// Stem -> file.
        files: BTreeMap<String, PathBuf>,
        /// How the PNGs are read.
        opts: GtOptions,
    },
    /// Images of an annotation file by stem.
    Json {
        /// The file.
        path: PathBuf,
        /// Stem -> annotations.
        images: BTreeMap<String, JsonImageRef>,
    },
}

/// The annotations of one image of a JSON file (opaque).
#[derive(Clone, Debug)]
pub struct JsonImageRef(JsonImage);

/// Files of `dir` with one of `extensions` (lower case), by stem. Two files of one stem are an
/// error; files of other extensions are returned apart, so that they can be reported.
pub fn files_by_stem(dir: &Path, extensions: &[&str]) -> Result<(BTreeMap<String, PathBuf>, Vec<PathBuf>)> {
    let mut files = BTreeMap::new();
    let mut other = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|e| Error::file(dir, format!("cannot list: {e}")))?;
    for e in entries {
        let p = e.map_err(|e| Error::file(dir, format!("cannot list: {e}")))?.path();
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name.starts_with('.') || !p.is_file() {
            continue;
        }
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or_default().to_ascii_lowercase();
        if !extensions.contains(&ext.as_str()) {
            other.push(p);
            continue;
        }
        let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if let Some(prev) = files.insert(stem.clone(), p.clone()) {
            return Err(Error::file(
                &p,
                format!("two files for image \"{stem}\" (also {}): which one is meant?", prev.display()),
            ));
        }
    }
    other.sort();
    Ok((files, other))
}

impl GroundTruth {
    /// Opens a folder of PNGs or a JSON annotation file.
    pub fn open(path: &Path, opts: GtOptions) -> Result<GroundTruth> {
        if path.is_dir() {
            let (files, _) = files_by_stem(path, &["png"])?;
            if files.is_empty() {
                return Err(Error::file(path, "no PNG masks or trimaps in this folder"));
            }
            return Ok(GroundTruth::Folder { dir: path.to_path_buf(), files, opts });
        }
        if !path.exists() {
            return Err(Error::file(path, "no such file or folder"));
        }
        let text = std::fs::read_to_string(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
        let json: Value = serde_json::from_str(&text)
            .map_err(|e| Error::line(path, e.line() as u32, format!("not valid JSON: {e}")))?;
        let images = if let Some(list) = json.as_array() {
            stanford_extra(list, path)?
        } else if json.get("annotations").is_some() && json.get("images").is_some() {
            coco(&json, path)?
        } else {
            return Err(Error::file(path, "neither a COCO annotation file nor a StanfordExtra list"));
        };
        Ok(GroundTruth::Json { path: path.to_path_buf(), images })
    }

    /// The image stems, sorted.
    pub fn stems(&self) -> Vec<String> {
        match self {
            GroundTruth::Folder { files, .. } => files.keys().cloned().collect(),
            GroundTruth::Json { images, .. } => images.keys().cloned().collect(),
        }
    }

    /// Whether every ground-truth image needs a prediction: a folder is the test set, an
    /// annotation file usually covers more images than were predicted.
    pub fn is_folder(&self) -> bool {
        matches!(self, GroundTruth::Folder { .. })
    }

    /// The file or folder, for messages.
    pub fn source(&self) -> &Path {
        match self {
            GroundTruth::Folder { dir, .. } => dir,
            GroundTruth::Json { path, .. } => path,
        }
    }

    /// The file an image's ground truth comes from, for messages.
    pub fn file_of(&self, stem: &str) -> PathBuf {
        match self {
            GroundTruth::Folder { files, dir, .. } => files.get(stem).cloned().unwrap_or_else(|| dir.join(stem)),
            GroundTruth::Json { path, .. } => path.clone(),
        }
    }

    /// Loads the ground truth of image `stem`.
    pub fn load(&self, stem: &str) -> Result<TruthMap> {
        match self {
            GroundTruth::Folder { files, opts, dir } => {
                let p = files.get(stem).ok_or_else(|| Error::file(dir, format!("no ground truth for \"{stem}\"")))?;
                read_png_truth(p, *opts)
            }
            GroundTruth::Json { path, images } => {
                let img =
                    &images.get(stem).ok_or_else(|| Error::file(path, format!("no image \"{stem}\" in the file")))?.0;
                json_truth(img, path, stem)
            }
        }
    }
}

/// Reads a mask or trimap PNG.
pub fn read_png_truth(path: &Path, opts: GtOptions) -> Result<TruthMap> {
    let img = crate::texture::image::open_image(path)?;
    let (width, height) = (img.width(), img.height());
    // Grey levels (the first channel), the level range, and whether any pixel has colour.
    let (levels, range, colour): (Vec<u16>, u32, bool) = match img {
        image::DynamicImage::ImageLuma8(b) => (b.into_raw().into_iter().map(u16::from).collect(), 255, false),
        image::DynamicImage::ImageLuma16(b) => (b.into_raw(), 65535, false),
        image::DynamicImage::ImageLumaA8(b) => (b.into_raw().chunks(2).map(|p| u16::from(p[0])).collect(), 255, false),
        image::DynamicImage::ImageLumaA16(b) => (b.into_raw().chunks(2).map(|p| p[0]).collect(), 65535, false),
        other => {
            let rgb = other.into_rgb16();
            let colour = rgb.pixels().any(|p| p.0[0] != p.0[1] || p.0[1] != p.0[2]);
            let levels = rgb.pixels().map(|p| if colour { p.0.iter().copied().max().unwrap_or(0) } else { p.0[0] });
            (levels.collect(), 65535, colour)
        }
    };
    let present = |l: u16| levels.contains(&l);
    let trimap_like = levels.iter().all(|&l| (1..=3).contains(&l)) && (present(2) || present(3));
    let as_trimap = match opts.format {
        GtFormat::Trimap => true,
        GtFormat::Mask => false,
        GtFormat::Auto => trimap_like && !colour,
    };
    if as_trimap {
        let mut truth = Vec::with_capacity(levels.len());
        for (i, &l) in levels.iter().enumerate() {
            truth.push(match l {
                1 => Truth::Object,
                2 => Truth::Background,
                3 => match opts.border {
                    Border::Pet => Truth::Object,
                    Border::Background => Truth::Background,
                    Border::Ignore => Truth::Ignore,
                },
                _ => {
                    return Err(Error::file(
                        path,
                        format!(
                            "level {l} at pixel ({}, {}): a trimap has only 1 (pet), 2 (background) and 3 (border)",
                            i as u32 % width,
                            i as u32 / width
                        ),
                    ));
                }
            });
        }
        return Ok(TruthMap { width, height, truth, kind: "trimap" });
    }
    let max = levels.iter().copied().max().unwrap_or(0) as u32;
    let half = range.div_ceil(2);
    let inside = |l: u16| if colour || max < half { l > 0 } else { l as u32 >= half };
    let truth = levels.iter().map(|&l| if inside(l) { Truth::Object } else { Truth::Background }).collect();
    Ok(TruthMap { width, height, truth, kind: "mask" })
}

fn stem_of(name: &str) -> String {
    Path::new(name).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

fn dims(v: &Value, w: &str, h: &str) -> Option<(u32, u32)> {
    let get = |k: &str| v.get(k)?.as_u64().filter(|&n| n > 0 && n <= 1 << 20).map(|n| n as u32);
    Some((get(w)?, get(h)?))
}

fn stanford_extra(list: &[Value], path: &Path) -> Result<BTreeMap<String, JsonImageRef>> {
    let mut images = BTreeMap::new();
    for (i, rec) in list.iter().enumerate() {
        let name = rec.get("img_path").and_then(Value::as_str);
        let (Some(name), Some((width, height))) = (name, dims(rec, "img_width", "img_height")) else {
            return Err(Error::file(path, format!("record {i} lacks img_path, img_width or img_height")));
        };
        let seg = rec.get("seg").cloned().unwrap_or(Value::Null);
        if !seg.is_string() {
            return Err(Error::file(path, format!("record {i} ({name}) has no \"seg\" RLE string")));
        }
        // Several records of one image (several dogs) add up.
        images
            .entry(stem_of(name))
            .or_insert_with(|| JsonImageRef(JsonImage { width, height, segmentations: vec![] }))
            .0
            .segmentations
            .push(seg);
    }
    if images.is_empty() {
        return Err(Error::file(path, "no records"));
    }
    Ok(images)
}

fn coco(json: &Value, path: &Path) -> Result<BTreeMap<String, JsonImageRef>> {
    let cats = json.get("categories").and_then(Value::as_array).cloned().unwrap_or_default();
    let dog = cats.iter().find(|c| c.get("name").and_then(Value::as_str) == Some("dog"));
    let only = if cats.len() == 1 { cats.first() } else { None };
    let category = dog
        .or(only)
        .ok_or_else(|| Error::file(path, "no \"dog\" category (and more than one category)"))?
        .get("id")
        .and_then(Value::as_u64)
        .ok_or_else(|| Error::file(path, "a category without an id"))?;
    let mut by_id = BTreeMap::new();
    for (i, img) in json["images"].as_array().into_iter().flatten().enumerate() {
        let id = img.get("id").and_then(Value::as_u64);
        let name = img.get("file_name").and_then(Value::as_str);
        let (Some(id), Some(name), Some((width, height))) = (id, name, dims(img, "width", "height")) else {
            return Err(Error::file(path, format!("image {i} lacks id, file_name, width or height")));
        };
        by_id.insert(id, (stem_of(name), JsonImage { width, height, segmentations: vec![] }));
    }
    for (i, a) in json["annotations"].as_array().into_iter().flatten().enumerate() {
        if a.get("category_id").and_then(Value::as_u64) != Some(category) {
            continue;
        }
        let id = a.get("image_id").and_then(Value::as_u64);
        let Some(entry) = id.and_then(|id| by_id.get_mut(&id)) else {
            return Err(Error::file(path, format!("annotation {i} refers to no listed image")));
        };
        let seg = a.get("segmentation").cloned().unwrap_or(Value::Null);
        if seg.is_null() {
            return Err(Error::file(path, format!("annotation {i} has no segmentation")));
        }
        entry.1.segmentations.push(seg);
    }
    let mut images = BTreeMap::new();
    for (_, (stem, img)) in by_id {
        if images.insert(stem.clone(), JsonImageRef(img)).is_some() {
            return Err(Error::file(path, format!("two images named \"{stem}\"")));
        }
    }
    if images.is_empty() {
        return Err(Error::file(path, "no images"));
    }
    Ok(images)
}

/// The union of an image's segmentations.
fn json_truth(img: &JsonImage, path: &Path, stem: &str) -> Result<TruthMap> {
    let (w, h) = (img.width, img.height);
    let mut mask = vec![false; (w as usize) * (h as usize)];
    let mut kind = "rle";
    let err = |m: String| Error::file(path, format!("image \"{stem}\": {m}"));
    for seg in &img.segmentations {
        let rle = match seg {
            Value::String(s) => Some(Rle::from_compressed(s, h, w).map_err(|e| err(e.message))?),
            Value::Object(o) => {
                let size: Vec<u64> = o
                    .get("size")
                    .and_then(Value::as_array)
                    .map(|a| a.iter().filter_map(Value::as_u64).collect())
                    .unwrap_or_default();
                if size != [u64::from(h), u64::from(w)] {
                    return Err(err(format!("RLE size {size:?} is not the image's [{h}, {w}]")));
                }
                match o.get("counts") {
                    Some(Value::String(s)) => Some(Rle::from_compressed(s, h, w).map_err(|e| err(e.message))?),
                    Some(Value::Array(a)) => {
                        let counts: Option<Vec<u32>> =
                            a.iter().map(|c| c.as_u64().and_then(|c| u32::try_from(c).ok())).collect();
                        let counts = counts.ok_or_else(|| err("RLE counts must be non-negative integers".into()))?;
                        let total: u64 = counts.iter().map(|&c| u64::from(c)).sum();
                        if total != u64::from(w) * u64::from(h) {
                            return Err(err(format!("RLE counts add up to {total}, not {w} x {h}")));
                        }
                        Some(Rle { height: h, width: w, counts })
                    }
                    _ => return Err(err("RLE without counts".into())),
                }
            }
            Value::Array(polys) => {
                kind = "polygon";
                for p in polys {
                    let xy: Option<Vec<f64>> = p.as_array().map(|a| a.iter().filter_map(Value::as_f64).collect());
                    match xy {
                        Some(xy) if xy.len() >= 6 && xy.len() % 2 == 0 && xy.iter().all(|v| v.is_finite()) => {
                            fill_polygon(&mut mask, w, h, &xy)
                        }
                        _ => return Err(err("a polygon must be a list of at least 3 x, y pairs".into())),
                    }
                }
                None
            }
            _ => return Err(err("segmentation is neither RLE nor polygons".into())),
        };
        if let Some(rle) = rle {
            for (m, v) in mask.iter_mut().zip(rle.decode()) {
                *m |= v != 0;
            }
        }
    }
    let truth = mask.into_iter().map(|m| if m { Truth::Object } else { Truth::Background }).collect();
    Ok(TruthMap { width: w, height: h, truth, kind })
}

/// Sets the pixels of `mask` whose centres lie inside polygon `xy` (x0, y0, x1, y1, ...) by
/// the even-odd rule.
pub fn fill_polygon(mask: &mut [bool], w: u32, h: u32, xy: &[f64]) {
    let n = xy.len() / 2;
    let mut xs = Vec::new();
    for y in 0..h {
        let cy = y as f64 + 0.5;
        xs.clear();
        for i in 0..n {
            let (x0, y0) = (xy[2 * i], xy[2 * i + 1]);
            let j = (i + 1) % n;
            let (x1, y1) = (xy[2 * j], xy[2 * j + 1]);
            // Half-open in y, so a vertex on the scanline is counted once.
            if (y0 <= cy) != (y1 <= cy) {
                xs.push(x0 + (cy - y0) / (y1 - y0) * (x1 - x0));
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            // Pixels with centre x + 0.5 in [a, b).
            let first = (pair[0] - 0.5).ceil().max(0.0);
            let end = (pair[1] - 0.5).ceil().min(w as f64);
            if end > first {
                let row = (y * w) as usize;
                for m in &mut mask[row + first as usize..row + end as usize] {
                    *m = true;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("dynadog-gt-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn truth_of(levels: &[u8], w: u32, opts: GtOptions) -> Result<TruthMap> {
        let d = tmp(&format!("png{}", levels.iter().map(|l| l.to_string()).collect::<String>()));
        let p = d.join("m.png");
        image::GrayImage::from_raw(w, levels.len() as u32 / w, levels.to_vec()).unwrap().save(&p).unwrap();
        let r = read_png_truth(&p, opts);
        std::fs::remove_dir_all(&d).ok();
        r
    }

    const AUTO: GtOptions = GtOptions { format: GtFormat::Auto, border: Border::Pet };

    #[test]
    fn masks_and_trimaps() {
        use Truth::{Background as B, Ignore as I, Object as O};
        assert_eq!(truth_of(&[0, 1, 1, 0], 2, AUTO).unwrap().truth, [B, O, O, B]);
        assert_eq!(truth_of(&[0, 255, 127, 128], 2, AUTO).unwrap().truth, [B, O, B, O]);
        let t = truth_of(&[1, 2, 3, 2], 2, AUTO).unwrap();
        assert_eq!((t.kind, t.truth), ("trimap", vec![O, B, O, B]));
        let ignore = GtOptions { border: Border::Ignore, ..AUTO };
        assert_eq!(truth_of(&[1, 2, 3, 2], 2, ignore).unwrap().truth, [O, B, I, B]);
        let bg = GtOptions { border: Border::Background, ..AUTO };
        assert_eq!(truth_of(&[1, 2, 3, 2], 2, bg).unwrap().truth, [O, B, B, B]);
        // Forced trimap with a 0: an error naming the pixel.
        let forced = GtOptions { format: GtFormat::Trimap, ..AUTO };
        let e = truth_of(&[1, 0, 3, 2], 2, forced).unwrap_err().to_string();
        assert!(e.contains("level 0 at pixel (1, 0)"), "{e}");
        // Forced mask reads 1/2/3 as all nonzero.
        let mask = GtOptions { format: GtFormat::Mask, ..AUTO };
        assert_eq!(truth_of(&[1, 2, 3, 2], 2, mask).unwrap().truth, [O; 4]);
    }

    #[test]
    fn polygon_fill_at_pixel_centres() {
        // The square [1, 3] x [1, 3] covers the centres of pixels (1..3, 1..3) of a 4 x 4.
        let mut m = vec![false; 16];
        fill_polygon(&mut m, 4, 4, &[1.0, 1.0, 3.0, 1.0, 3.0, 3.0, 1.0, 3.0]);
        let inside: Vec<usize> = (0..16).filter(|&i| m[i]).collect();
        assert_eq!(inside, [5, 6, 9, 10]);
        // A triangle half off the image is clipped, not a panic.
        let mut m = vec![false; 16];
        fill_polygon(&mut m, 4, 4, &[-5.0, -5.0, 10.0, 2.0, -5.0, 9.0]);
        assert!(m.iter().filter(|&&b| b).count() > 4);
    }

    #[test]
    fn coco_and_stanford_extra_files() {
        let d = tmp("json");
        let mask = [0u8, 1, 1, 0, 0, 1]; // 3 x 2 row-major
        let rle = Rle::encode(&mask, 3, 2).unwrap();
        let coco = serde_json::json!({
            "images": [{"id": 7, "file_name": "a/x.jpg", "width": 3, "height": 2},
                       {"id": 8, "file_name": "y.jpg", "width": 3, "height": 2}],
            "annotations": [
                {"id": 1, "image_id": 7, "category_id": 18, "segmentation": {"size": [2, 3], "counts": rle.counts}},
                {"id": 2, "image_id": 7, "category_id": 1, "segmentation": [[0.0, 0.0, 3.0, 0.0, 3.0, 2.0, 0.0, 2.0]]}
            ],
            "categories": [{"id": 1, "name": "person"}, {"id": 18, "name": "dog"}]
        });
        let p = d.join("coco.json");
        std::fs::write(&p, coco.to_string()).unwrap();
        let gt = GroundTruth::open(&p, AUTO).unwrap();
        assert_eq!(gt.stems(), ["x", "y"]);
        let x = gt.load("x").unwrap();
        let got: Vec<u8> = x.truth.iter().map(|t| (*t == Truth::Object) as u8).collect();
        assert_eq!(got, mask, "the person does not count");
        assert!(gt.load("y").unwrap().truth.iter().all(|t| *t == Truth::Background));
        let se = serde_json::json!([
            {"img_path": "n02085620-Chihuahua/n02085620_1.jpg", "img_width": 3, "img_height": 2, "seg": rle.to_compressed()}
        ]);
        let p = d.join("se.json");
        std::fs::write(&p, se.to_string()).unwrap();
        let gt = GroundTruth::open(&p, AUTO).unwrap();
        assert_eq!(gt.stems(), ["n02085620_1"]);
        assert_eq!(gt.load("n02085620_1").unwrap().truth, x.truth);
        // A wrong size is an error naming the file and the image.
        let bad =
            serde_json::json!([{"img_path": "z.jpg", "img_width": 4, "img_height": 2, "seg": rle.to_compressed()}]);
        std::fs::write(&p, bad.to_string()).unwrap();
        let e = GroundTruth::open(&p, AUTO).unwrap().load("z").unwrap_err().to_string();
        assert!(e.contains("se.json") && e.contains("\"z\""), "{e}");
        std::fs::remove_dir_all(&d).ok();
    }
}
