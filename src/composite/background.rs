//! Photographic backgrounds: which image files a run may use ([`BackgroundSet`]: the bundled
//! photos, a SUN397 root restricted to some classes, or any folder), and one of them cut and
//! scaled to the frame in linear RGB ([`load_background`]).
//!
//! Nothing here draws random numbers: the caller picks the file and passes the uniforms that
//! place the crop, so the same inputs give the same pixels on any number of threads.

use crate::math::spectrum::srgb_to_linear_f64;
use crate::{Error, Result};
use image::imageops::{self, FilterType};
use image::{DynamicImage, ImageFormat, ImageReader, Rgb, Rgb32FImage};
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::io::Cursor;
use std::path::{Component, Path, PathBuf};

/// Where the bundled photos live in the source tree.
pub const BUNDLED_DIR: &str = "assets/backgrounds";

/// The file SUN397 keeps its class list in; its presence marks a SUN397 root.
const CLASS_LIST: &str = "ClassName.txt";

/// The smallest crop scale, as a fraction of the largest crop of the frame's aspect: small
/// enough to vary the framing, large enough that the photo is not magnified into mush.
const MIN_SCALE: f64 = 0.6;

/// The largest frame side accepted: past this the buffer is an accident, not a request.
const MAX_FRAME_SIDE: u32 = 16384;

/// A sorted, deterministic list of background image files.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BackgroundSet {
    /// The folder the files are relative to.
    pub root: PathBuf,
    /// The image files, relative to `root`, sorted; never empty.
    pub files: Vec<PathBuf>,
}

impl BackgroundSet {
    /// The bundled photos (assets/backgrounds, found relative to the cwd or else
    /// `env!("CARGO_MANIFEST_DIR")`, so `cargo run` works from any directory of the checkout).
    pub fn bundled() -> Result<Self> {
        let here = PathBuf::from(BUNDLED_DIR);
        let dir = if here.is_dir() { here } else { Path::new(env!("CARGO_MANIFEST_DIR")).join(BUNDLED_DIR) };
        Self::open(&dir, None, None)
    }

    /// A SUN397 root (has ClassName.txt; images at `<root>/<letter>/<class>[/<sub>]/sun_*.jpg`,
    /// class names like "/a/abbey" or "/a/apartment_building/outdoor") restricted to `classes`
    /// (all classes when `None`; a name may omit the leading "/a/"-style prefix: "abbey",
    /// "/a/abbey" and "apartment_building/outdoor" are all accepted), minus the files listed in
    /// `exclude` (one path per line as SUN397's partition files write them,
    /// "/a/abbey/sun_xxx.jpg"; blank lines and `#` comments ignored).
    ///
    /// Without ClassName.txt, `root` is any folder: every .jpg/.jpeg/.png under it, recursively
    /// (extension case-insensitive), minus `exclude` (paths relative to `root`).
    ///
    /// Hidden files and folders and non-images are ignored; symlinked folders are not followed
    /// (a link loop would never end). Errors name the path: a missing folder, no images found, an
    /// unknown class, classes asked of a folder that is not a SUN397 root, an unreadable exclude
    /// file.
    pub fn open(root: &Path, classes: Option<&[String]>, exclude: Option<&Path>) -> Result<Self> {
        if !root.is_dir() {
            let what = if root.exists() { "is not a folder" } else { "no such folder" };
            return Err(Error::file(root, what));
        }
        let excluded = match exclude {
            Some(path) => read_exclude(path)?,
            None => BTreeSet::new(),
        };
        let class_list = root.join(CLASS_LIST);
        let mut files = if class_list.is_file() {
            sun397_files(root, &class_list, classes)?
        } else if classes.is_some() {
            return Err(Error::file(
                root,
                format!("classes were given but there is no {CLASS_LIST}: not a SUN397 root"),
            ));
        } else {
            let mut found = Vec::new();
            walk_images(root, Path::new(""), &mut found)?;
            found
        };
        files.retain(|f| !excluded.contains(&slash_path(f)));
        files.sort();
        files.dedup();
        if files.is_empty() {
            let why = if excluded.is_empty() { "no images found" } else { "no images left after the exclude list" };
            return Err(Error::file(root, format!("{why} (looked for .jpg, .jpeg, .png)")));
        }
        Ok(Self { root: root.to_path_buf(), files })
    }

    /// The full path of `files[index]`, if there is one.
    pub fn path(&self, index: usize) -> Option<PathBuf> {
        self.files.get(index).map(|f| self.root.join(f))
    }
}

/// The part of a source photo used, in source pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Crop {
    /// Left edge.
    pub x: u32,
    /// Top edge.
    pub y: u32,
    /// Width, at least 1.
    pub width: u32,
    /// Height, at least 1.
    pub height: u32,
}

/// A background ready for compositing.
#[derive(Clone, Debug, PartialEq)]
pub struct Background {
    /// The source file, relative to the set's root.
    pub file: PathBuf,
    /// The source photo's width and height in pixels.
    pub source_size: (u32, u32),
    /// The part of the source that was used.
    pub crop: Crop,
    /// Linear RGB (sRGB decoded) in [0, 1], row-major, frame width x height.
    pub linear: Vec<[f32; 3]>,
}

/// The crop of a `source` (width, height) photo for a `width` x `height` frame: the frame's
/// aspect, a fraction of the largest such crop given by `u[0]` ([0, 1) maps to scale
/// [0.6, 1.0]), placed by `u[1]`, `u[2]` uniformly over the integer positions where it fits.
/// Uniforms outside [0, 1) (or NaN) are clamped, so any input gives a crop inside the source.
pub fn crop_for(source: (u32, u32), u: [f32; 3], width: u32, height: u32) -> Result<Crop> {
    let (sw, sh) = source;
    if sw < 2 || sh < 2 {
        return Err(Error::msg(format!("source image is {sw}x{sh}, smaller than 2x2")));
    }
    check_frame(width, height)?;
    let aspect = f64::from(width) / f64::from(height);
    let scale = MIN_SCALE + (1.0 - MIN_SCALE) * unit(u[0]);
    // Round the side that binds, then derive the other from it: the aspect is then as close as
    // whole pixels allow, instead of both sides carrying their own rounding error.
    let (cw, ch) = if f64::from(sw) / f64::from(sh) > aspect {
        let ch = round_within(f64::from(sh) * scale, sh);
        (round_within(f64::from(ch) * aspect, sw), ch)
    } else {
        let cw = round_within(f64::from(sw) * scale, sw);
        (cw, round_within(f64::from(cw) / aspect, sh))
    };
    Ok(Crop { x: position(unit(u[1]), sw - cw), y: position(unit(u[2]), sh - ch), width: cw, height: ch })
}

/// Loads `set.files[index]`, takes the crop [`crop_for`] gives for the frame, decodes sRGB to
/// linear (the exact sRGB EOTF; float sources are taken as linear already) and resizes the crop
/// to `width` x `height` with a triangle filter whose footprint widens with the reduction (a
/// true area filter when downsampling, bilinear when the crop is smaller than the frame).
///
/// The resize is done on linear values because filtering averages light: averaging the encoded
/// values would darken every fine bright-dark texture. Alpha, where a PNG has it, is ignored.
///
/// A corrupt, truncated or unreadable file is an `Err` naming the file (the caller
/// warns and skips it), as is an image smaller than 2x2 or an index past the end of the set.
pub fn load_background(set: &BackgroundSet, index: usize, u: [f32; 3], width: u32, height: u32) -> Result<Background> {
    check_frame(width, height)?;
    let Some(rel) = set.files.get(index) else {
        return Err(Error::file(
            &set.root,
            format!("background {index} asked for, but the set has {}", set.files.len()),
        ));
    };
    let path = set.root.join(rel);
    let img = decode(&path)?;
    let source_size = (img.width(), img.height());
    let crop = crop_for(source_size, u, width, height).map_err(|e| Error::file(&path, e.message))?;
    let part = img.crop_imm(crop.x, crop.y, crop.width, crop.height);
    drop(img);
    let resized = imageops::resize(&to_linear(&part), width, height, FilterType::Triangle);
    // The triangle filter's weights are positive, so this only trims float rounding at the ends.
    let linear = resized.pixels().map(|p| p.0.map(|c| c.clamp(0.0, 1.0))).collect();
    Ok(Background { file: rel.clone(), source_size, crop, linear })
}

fn check_frame(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_FRAME_SIDE || height > MAX_FRAME_SIDE {
        return Err(Error::msg(format!("background frame {width}x{height}: each side must be 1 to {MAX_FRAME_SIDE}")));
    }
    Ok(())
}

/// `u` clamped into [0, 1], NaN as 0.
fn unit(u: f32) -> f64 {
    if u.is_nan() { 0.0 } else { f64::from(u).clamp(0.0, 1.0) }
}

/// `v` rounded to a whole number of pixels in 1..=max.
fn round_within(v: f64, max: u32) -> u32 {
    (v.round() as u32).clamp(1, max)
}

/// One of the `slack + 1` integer offsets, chosen by `u` in [0, 1] (1 gives the last).
fn position(u: f64, slack: u32) -> u32 {
    ((u * (f64::from(slack) + 1.0)).floor() as u32).min(slack)
}

/// Decodes an image, guessing the format from its bytes (SUN397 has files whose extension
/// lies), with every failure as an error naming the file.
fn decode(path: &Path) -> Result<DynamicImage> {
    let bytes = fs::read(path).map_err(|e| Error::file(path, format!("cannot read image: {e}")))?;
    let reader = ImageReader::new(Cursor::new(bytes.as_slice()))
        .with_guessed_format()
        .map_err(|e| Error::file(path, format!("cannot read image: {e}")))?;
    // The JPEG decoder fills a cut-off file's missing rows with grey and reports success; a
    // background with a grey band would go into training data unnoticed, so refuse it here.
    if reader.format() == Some(ImageFormat::Jpeg) && !ends_jpeg(&bytes) {
        return Err(Error::file(path, "truncated JPEG (no end-of-image marker near the end)"));
    }
    // The decoders are meant to return errors on bad data, but a panic deep in one on some
    // hostile file must still be just one skipped background, not the end of a long run.
    let decoded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| reader.decode()))
        .map_err(|_| Error::file(path, "the image decoder crashed on this file"))?;
    let img = decoded.map_err(|e| Error::file(path, format!("cannot decode image: {e}")))?;
    if img.width() < 2 || img.height() < 2 {
        return Err(Error::file(path, format!("image is {}x{}, smaller than 2x2", img.width(), img.height())));
    }
    Ok(img)
}

/// Whether a JPEG's end-of-image marker (FF D9) is in its last 4 KiB. Looking only near the end
/// lets a little trailing data after the marker pass while an embedded thumbnail's own marker,
/// near the start of any but a tiny file, does not make a cut-off file look whole.
fn ends_jpeg(bytes: &[u8]) -> bool {
    let tail = &bytes[bytes.len().saturating_sub(4096)..];
    tail.windows(2).any(|w| w == [0xFF, 0xD9])
}

/// The image as linear RGB: integer formats are sRGB-encoded, float formats (EXR, HDR) already
/// linear (clamped to [0, 1], non-finite values as 0, since a background is a reflectance-like
/// plate, not a light source).
fn to_linear(img: &DynamicImage) -> Rgb32FImage {
    let (w, h) = (img.width(), img.height());
    match img {
        DynamicImage::ImageLuma8(_)
        | DynamicImage::ImageLumaA8(_)
        | DynamicImage::ImageRgb8(_)
        | DynamicImage::ImageRgba8(_) => {
            let lut: [f32; 256] = std::array::from_fn(|i| srgb_to_linear_f64(i as f64 / 255.0) as f32);
            let src = img.to_rgb8();
            Rgb32FImage::from_fn(w, h, |x, y| Rgb(src.get_pixel(x, y).0.map(|c| lut[usize::from(c)])))
        }
        DynamicImage::ImageRgb32F(_) | DynamicImage::ImageRgba32F(_) => {
            let mut out = img.to_rgb32f();
            for c in out.iter_mut() {
                *c = if c.is_finite() { c.clamp(0.0, 1.0) } else { 0.0 };
            }
            out
        }
        // 16-bit and any format added later: 16 bits keep whatever precision there is.
        _ => {
            let src = img.to_rgb16();
            Rgb32FImage::from_fn(w, h, |x, y| {
                Rgb(src.get_pixel(x, y).0.map(|c| srgb_to_linear_f64(f64::from(c) / 65535.0) as f32))
            })
        }
    }
}

/// Whether a file name is one of the image types a set takes.
fn is_image_name(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    lower.ends_with(".jpg") || lower.ends_with(".jpeg") || lower.ends_with(".png")
}

/// Whether a name is hidden (dotfiles, and with them ".", "..", macOS's "._x" litter).
fn is_hidden(name: &str) -> bool {
    name.starts_with('.')
}

/// Appends every image under `root/rel` to `out` (relative to `root`), recursively.
fn walk_images(root: &Path, rel: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let dir = root.join(rel);
    let entries = fs::read_dir(&dir).map_err(|e| Error::file(&dir, format!("cannot list folder: {e}")))?;
    for entry in entries {
        let entry = entry.map_err(|e| Error::file(&dir, format!("cannot list folder: {e}")))?;
        let Some(name) = entry.file_name().to_str().map(str::to_owned) else {
            continue; // not UTF-8: cannot be named in labels or errors reliably
        };
        if is_hidden(&name) {
            continue;
        }
        let kind = entry.file_type().map_err(|e| Error::file(entry.path(), e.to_string()))?;
        if kind.is_dir() {
            walk_images(root, &rel.join(&name), out)?;
        } else if is_image_name(&name) && (kind.is_file() || (kind.is_symlink() && entry.path().is_file())) {
            out.push(rel.join(&name));
        }
    }
    Ok(())
}

/// The images directly in each chosen class folder of a SUN397 root (not in sub-folders: those
/// are other classes, like "/a/apartment_building/outdoor" under "apartment_building").
fn sun397_files(root: &Path, class_list: &Path, classes: Option<&[String]>) -> Result<Vec<PathBuf>> {
    let text = fs::read_to_string(class_list).map_err(|e| Error::file(class_list, format!("cannot read: {e}")))?;
    let known: Vec<String> =
        text.lines().map(|l| l.trim().trim_matches('/').to_string()).filter(|l| !l.is_empty()).collect();
    if known.is_empty() {
        return Err(Error::file(class_list, "lists no classes"));
    }
    // Every accepted spelling ("a/abbey", "abbey") of each class, to its canonical "a/abbey".
    let mut by_name: BTreeMap<&str, &str> = BTreeMap::new();
    for class in &known {
        by_name.insert(class, class);
        if let Some((_letter, rest)) = class.split_once('/') {
            by_name.entry(rest).or_insert(class);
        }
    }
    let chosen: BTreeSet<&str> = match classes {
        None => known.iter().map(String::as_str).collect(),
        Some([]) => return Err(Error::file(class_list, "an empty list of classes was given")),
        Some(names) => {
            let mut chosen = BTreeSet::new();
            for name in names {
                let key = name.trim().trim_matches('/');
                let Some(class) = by_name.get(key) else {
                    return Err(Error::file(class_list, unknown_class(name, &known)));
                };
                chosen.insert(*class);
            }
            chosen
        }
    };
    let mut files = Vec::new();
    for class in chosen {
        let rel = PathBuf::from(class);
        let dir = root.join(&rel);
        if !dir.is_dir() {
            if classes.is_none() {
                continue; // a partial download: take the classes that are there
            }
            return Err(Error::file(&dir, format!("class /{class} has no folder")));
        }
        let entries = fs::read_dir(&dir).map_err(|e| Error::file(&dir, format!("cannot list folder: {e}")))?;
        for entry in entries {
            let entry = entry.map_err(|e| Error::file(&dir, format!("cannot list folder: {e}")))?;
            let Some(name) = entry.file_name().to_str().map(str::to_owned) else { continue };
            if !is_hidden(&name) && is_image_name(&name) && entry.path().is_file() {
                files.push(rel.join(name));
            }
        }
    }
    Ok(files)
}

/// The message for a class not in ClassName.txt, with a few that are (the ones sharing its
/// first letter when there are any, so a typo's neighbours show).
fn unknown_class(name: &str, known: &[String]) -> String {
    let key = name.trim().trim_matches('/');
    let short = |c: &String| c.split_once('/').map_or(c.clone(), |(_, rest)| rest.to_string());
    let bare = match key.split_once('/') {
        Some((letter, rest)) if letter.len() == 1 => rest,
        _ => key,
    };
    let first = bare.chars().next();
    let mut hints: Vec<String> = known.iter().map(short).filter(|c| first.is_some_and(|f| c.starts_with(f))).collect();
    if hints.is_empty() {
        hints = known.iter().map(short).collect();
    }
    let more = if hints.len() > 5 { ", ..." } else { "" };
    hints.truncate(5);
    format!("unknown class \"{name}\" (known classes include {}{more})", hints.join(", "))
}

/// The exclude list: normalised relative paths ("a/abbey/sun_x.jpg").
fn read_exclude(path: &Path) -> Result<BTreeSet<String>> {
    let text = fs::read_to_string(path).map_err(|e| Error::file(path, format!("cannot read exclude list: {e}")))?;
    Ok(text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| l.trim_start_matches('/').replace('\\', "/"))
        .collect())
}

/// A relative path with '/' between its parts, as exclude lists write them.
fn slash_path(p: &Path) -> String {
    let parts: Vec<_> = p
        .components()
        .filter_map(|c| match c {
            Component::Normal(s) => s.to_str(),
            _ => None,
        })
        .collect();
    parts.join("/")
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::RgbImage;

    /// A fresh, empty scratch folder for one test (removed first, in case a run was killed).
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("dynadog-bg-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Writes an 8x6 gradient image (format from the extension).
    fn write_image(path: &Path) {
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        let img = RgbImage::from_fn(8, 6, |x, y| Rgb([(x * 30) as u8, (y * 40) as u8, 200]));
        let format = ImageFormat::from_path(path).unwrap();
        img.save_with_format(path, format).unwrap();
    }

    /// A fake SUN397 root: three classes (one a sub-class), images, a hidden file, a non-image.
    fn fake_sun397(name: &str) -> PathBuf {
        let root = scratch(name);
        fs::write(root.join(CLASS_LIST), "/a/abbey\n/a/apartment_building/outdoor\n/b/beach\n").unwrap();
        for f in [
            "a/abbey/sun_aaa.jpg",
            "a/abbey/sun_bbb.jpg",
            "a/abbey/sun_ccc.png",
            "a/apartment_building/outdoor/sun_ddd.jpg",
            "b/beach/sun_eee.JPG",
        ] {
            write_image(&root.join(f));
        }
        fs::write(root.join("a/abbey/.sun_hidden.jpg"), b"not looked at").unwrap();
        fs::write(root.join("a/abbey/notes.txt"), b"not an image").unwrap();
        root
    }

    fn names(set: &BackgroundSet) -> Vec<String> {
        set.files.iter().map(|f| slash_path(f)).collect()
    }

    #[test]
    fn sun397_classes_in_any_spelling_and_exclude_list() {
        let root = fake_sun397("sun");
        let all = BackgroundSet::open(&root, None, None).unwrap();
        assert_eq!(
            names(&all),
            [
                "a/abbey/sun_aaa.jpg",
                "a/abbey/sun_bbb.jpg",
                "a/abbey/sun_ccc.png",
                "a/apartment_building/outdoor/sun_ddd.jpg",
                "b/beach/sun_eee.JPG"
            ]
        );
        // The parent class's folder holds the sub-class's: choosing "abbey" must not pull in others.
        let classes = ["abbey".to_string(), "/a/apartment_building/outdoor".to_string()];
        let some = BackgroundSet::open(&root, Some(&classes), None).unwrap();
        assert_eq!(names(&some).len(), 4);
        let sub = BackgroundSet::open(&root, Some(&["apartment_building/outdoor".to_string()]), None).unwrap();
        assert_eq!(names(&sub), ["a/apartment_building/outdoor/sun_ddd.jpg"]);

        let exclude = root.join("test.txt");
        fs::write(&exclude, "# held out\n/a/abbey/sun_aaa.jpg\n\n  /a/abbey/sun_ccc.png  \n/z/zoo/sun_zzz.jpg\n")
            .unwrap();
        let kept = BackgroundSet::open(&root, Some(&["/a/abbey".to_string()]), Some(&exclude)).unwrap();
        assert_eq!(names(&kept), ["a/abbey/sun_bbb.jpg"]);
        assert_eq!(kept.root, root);

        let err = BackgroundSet::open(&root, Some(&["abbbey".to_string()]), None).unwrap_err().to_string();
        assert!(err.contains("ClassName.txt") && err.contains("abbbey") && err.contains("abbey"), "{err}");
        let err = BackgroundSet::open(&root, Some(&["/a/apartment_building/outdor".to_string()]), None).unwrap_err();
        assert!(err.to_string().contains("include abbey, apartment_building/outdoor)"), "{err}");
        let err = BackgroundSet::open(&root, None, Some(&root.join("missing.txt"))).unwrap_err().to_string();
        assert!(err.contains("missing.txt"), "{err}");
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn plain_folder_recursive_and_errors() {
        let root = scratch("plain");
        for f in ["x.jpeg", "sub/y.PNG", "sub/deeper/z.jpg", ".hidden/w.jpg"] {
            write_image(&root.join(f));
        }
        fs::write(root.join("readme.md"), "text").unwrap();
        let set = BackgroundSet::open(&root, None, None).unwrap();
        assert_eq!(names(&set), ["sub/deeper/z.jpg", "sub/y.PNG", "x.jpeg"]);
        let err = BackgroundSet::open(&root, Some(&["abbey".to_string()]), None).unwrap_err().to_string();
        assert!(err.contains("SUN397"), "{err}");

        let empty = scratch("empty");
        fs::write(empty.join("a.txt"), "no images").unwrap();
        let err = BackgroundSet::open(&empty, None, None).unwrap_err().to_string();
        assert!(err.starts_with(&empty.display().to_string()) && err.contains("no images"), "{err}");
        let missing = empty.join("nowhere");
        let err = BackgroundSet::open(&missing, None, None).unwrap_err().to_string();
        assert!(err.contains("nowhere") && !err.contains('\n'), "{err}");
        fs::remove_dir_all(&root).unwrap();
        fs::remove_dir_all(&empty).unwrap();
    }

    #[test]
    fn corrupt_truncated_and_tiny_images_are_errors_naming_the_file() {
        let root = scratch("corrupt");
        write_image(&root.join("good.jpg"));
        fs::write(root.join("bad.jpg"), b"\xff\xd8\xff\xe0 this is not really a jpeg at all").unwrap();
        let good = fs::read(root.join("good.jpg")).unwrap();
        fs::write(root.join("cut.jpg"), &good[..good.len() / 3]).unwrap();
        let mut trailing = good.clone();
        trailing.extend_from_slice(&[0; 100]);
        fs::write(root.join("trailing.jpg"), trailing).unwrap();
        // A real photo cut off at two thirds (the decoder alone would call it fine).
        let photo = fs::read(BackgroundSet::bundled().unwrap().path(0).unwrap()).unwrap();
        fs::write(root.join("photo_cut.jpg"), &photo[..photo.len() * 2 / 3]).unwrap();
        fs::write(root.join("empty.png"), b"").unwrap();
        RgbImage::new(1, 5).save(root.join("thin.png")).unwrap();
        let set = BackgroundSet::open(&root, None, None).unwrap();
        for (i, f) in set.files.iter().enumerate() {
            let name = f.to_str().unwrap();
            let got = load_background(&set, i, [0.5; 3], 16, 9);
            match name {
                "good.jpg" | "trailing.jpg" => assert!(got.is_ok(), "{name}"),
                _ => {
                    let e = got.unwrap_err().to_string();
                    assert!(e.contains(name) && !e.contains('\n'), "{e}");
                }
            }
        }
        assert!(load_background(&set, set.files.len(), [0.5; 3], 16, 9).is_err());
        let good = set.files.iter().position(|f| f == Path::new("good.jpg")).unwrap();
        assert!(load_background(&set, good, [0.5; 3], 0, 9).is_err());
        assert!(load_background(&set, good, [0.5; 3], 16, 0).is_err());
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn crop_has_the_frame_aspect_and_lies_inside_the_source() {
        let sources = [(2, 2), (8, 6), (6, 8), (960, 639), (641, 960), (3000, 2), (2, 3000), (1000, 1000)];
        let frames = [(455, 256), (256, 455), (1, 1), (640, 480), (1000, 10), (10, 1000)];
        let us = [0.0, 0.25, 0.5, 0.999_999, 1.0, -3.0, 7.0, f32::NAN];
        for &src in &sources {
            for &(w, h) in &frames {
                let aspect = f64::from(w) / f64::from(h);
                let (mut smallest, mut largest) = (u32::MAX, 0);
                for &a in &us {
                    for &b in &us {
                        let c = crop_for(src, [a, b, 1.0 - b], w, h).unwrap();
                        assert!(c.width >= 1 && c.height >= 1);
                        assert!(c.x + c.width <= src.0 && c.y + c.height <= src.1, "{c:?} outside {src:?}");
                        // Whole pixels: within one of the aspect along one side, unless the source is
                        // too thin to hold even one pixel of the other.
                        let (cw, ch) = (f64::from(c.width), f64::from(c.height));
                        let fits = (cw - ch * aspect).abs() <= 1.0 || (ch - cw / aspect).abs() <= 1.0;
                        assert!(fits || c.width == 1 || c.height == 1, "{c:?} for {w}x{h} from {src:?}");
                        smallest = smallest.min(c.width);
                        largest = largest.max(c.width);
                    }
                }
                // u[0] spans scales 0.6 to 1.0 of the largest crop.
                if src.0 >= 100 && src.1 >= 100 && (1..=4).contains(&(w / h).max(h / w)) {
                    let ratio = f64::from(smallest) / f64::from(largest);
                    assert!((ratio - 0.6).abs() < 0.01, "{ratio} for {w}x{h} from {src:?}");
                }
            }
        }
        // Position uniform over the valid offsets: both ends reachable.
        assert_eq!(crop_for((100, 50), [0.99999, 0.0, 0.0], 1, 1).unwrap().x, 0);
        assert_eq!(crop_for((100, 50), [0.99999, 0.99999, 0.0], 1, 1).unwrap().x, 50);
        assert!(crop_for((1, 50), [0.5; 3], 1, 1).is_err());
        assert!(crop_for((50, 50), [0.5; 3], 0, 1).is_err());
    }

    #[test]
    fn output_is_linear_in_range_and_deterministic() {
        let root = scratch("load");
        // A flat sRGB 188 photo: every output pixel is its exact linear value, whatever the filter.
        RgbImage::from_pixel(40, 30, Rgb([188, 188, 188])).save(root.join("flat.png")).unwrap();
        write_image(&root.join("grad.png"));
        let set = BackgroundSet::open(&root, None, None).unwrap();
        let flat = load_background(&set, 0, [0.3, 0.6, 0.9], 24, 10).unwrap();
        assert_eq!(flat.file, Path::new("flat.png"));
        assert_eq!(flat.source_size, (40, 30));
        assert_eq!(flat.linear.len(), 24 * 10);
        let want = srgb_to_linear_f64(188.0 / 255.0) as f32;
        assert!(flat.linear.iter().flatten().all(|&c| (c - want).abs() < 1e-6), "want {want}");
        assert!((srgb_to_linear_f64(0.5) - 0.214_041_140_5).abs() < 1e-9);

        for (w, h) in [(455, 256), (3, 2), (1, 1), (5, 40)] {
            let a = load_background(&set, 1, [0.1, 0.7, 0.2], w, h).unwrap();
            assert_eq!(a.linear.len(), (w * h) as usize);
            assert!(a.linear.iter().flatten().all(|c| (0.0..=1.0).contains(c)));
            let b = load_background(&set, 1, [0.1, 0.7, 0.2], w, h).unwrap();
            assert_eq!(a, b);
            let bits = |bg: &Background| bg.linear.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b));
        }
        // Different threads, same answer (nothing inside depends on scheduling).
        let set = &set;
        let runs: Vec<Background> = std::thread::scope(|s| {
            let hs: Vec<_> =
                (0..4).map(|_| s.spawn(move || load_background(set, 1, [0.4, 0.5, 0.6], 64, 36).unwrap())).collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert!(runs.windows(2).all(|p| p[0] == p[1]));
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn bundled_set_opens_and_every_photo_loads() {
        let set = BackgroundSet::bundled().unwrap();
        assert!(set.files.len() >= 8, "{:?}", set.files);
        for i in 0..set.files.len() {
            let bg = load_background(&set, i, [0.5, 0.5, 0.5], 455, 256).unwrap();
            assert_eq!(bg.linear.len(), 455 * 256);
            let (sw, sh) = bg.source_size;
            assert!(sw.max(sh) == 960, "{:?} is {sw}x{sh}", bg.file);
            assert!(bg.linear.iter().flatten().all(|c| (0.0..=1.0).contains(c)));
            // A real photo, not a blank: some spread of values.
            let mean = bg.linear.iter().map(|p| p[1]).sum::<f32>() / bg.linear.len() as f32;
            assert!(bg.linear.iter().any(|p| (p[1] - mean).abs() > 0.05), "{:?} looks flat", bg.file);
        }
    }
}
