//! The report page: one self-contained HTML file (charts as inline SVG, pictures as data URIs,
//! no scripts, no external fonts or styles), so it can be mailed, archived next to the dataset
//! and opened offline. The page is a function of the data only (no dates), so the same dataset
//! gives the same file.

use super::collect::{DEPTH_BINS, DEPTH_RANGE, DatasetStats};
use super::gallery::Tile;
use super::image_stats::{FIGURES, ImageSetStats, LEVELS};
use super::plots::{self, CHANNELS, Hist, Points, REFERENCE, SYNTHETIC};
use crate::error::Result;
use crate::math::statistics::{js_divergence, ks_two_sample, wasserstein1};
use base64::Engine;
use std::fmt::Write;

/// Real photos for the side-by-side.
pub struct RealSet<'a> {
    /// The folder's name as given.
    pub name: String,
    /// Photos found under it.
    pub found: usize,
    /// Their statistics.
    pub stats: &'a ImageSetStats,
    /// A few thumbnails (JPEG).
    pub thumbnails: Vec<Vec<u8>>,
}

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn data_uri(jpeg: &[u8]) -> String {
    format!("data:image/jpeg;base64,{}", base64::engine::general_purpose::STANDARD.encode(jpeg))
}

/// `values` in `bins` equal bins of [lo, hi] (log bins with `log`); values outside are clamped.
pub fn bin(values: &[f64], bins: usize, lo: f64, hi: f64, log: bool) -> Vec<u64> {
    let mut c = vec![0u64; bins];
    let (a, b) = if log { (lo.ln(), hi.ln()) } else { (lo, hi) };
    for &v in values {
        let x = if log { v.max(lo).ln() } else { v };
        let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
        c[((t * bins as f64) as usize).min(bins - 1)] += 1;
    }
    c
}

fn figure(svg: &str, caption: &str) -> String {
    format!("<figure>{svg}<figcaption>{caption}</figcaption></figure>\n")
}

/// A legend for the page: a coloured square before each name.
fn swatches(items: &[(&str, plots::Colour)]) -> String {
    items
        .iter()
        .map(|(name, (r, g, b))| {
            format!(
                "<span style=\"display:inline-block;width:11px;height:11px;background:rgb({r},{g},{b})\"></span> {name}"
            )
        })
        .collect::<Vec<_>>()
        .join(" &nbsp; ")
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() { 0.0 } else { v.iter().sum::<f64>() / v.len() as f64 }
}

const STYLE: &str = "body{font-family:sans-serif;margin:24px auto;max-width:1240px;color:#222;background:#fafafa}\
h1{margin-bottom:4px}h2{border-bottom:2px solid #ddd;padding-bottom:4px;margin-top:36px}\
.meta{color:#555}nav a{margin-right:14px}\
.grid{display:flex;flex-wrap:wrap;gap:12px}figure{margin:0;background:#fff;border:1px solid #ddd;padding:6px}\
figcaption{font-size:13px;color:#444;max-width:560px;margin-top:4px}\
table{border-collapse:collapse;background:#fff;font-size:14px}td,th{border:1px solid #ddd;padding:4px 10px;text-align:right}\
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}\
.gallery{display:grid;grid-template-columns:repeat(auto-fill,minmax(300px,1fr));gap:10px}\
.gallery figure img{width:100%;display:block}.pair{display:flex;flex-direction:column;gap:2px}\
.thumbs img{height:120px;margin:2px}";

/// The placement prior's box sizes (longer side / frame) and their two-sample KS test against
/// the dataset's: the summary and the placement section both quote it.
struct PriorSizes {
    sizes: Vec<f64>,
    ks: (f64, f64),
}

impl PriorSizes {
    fn new(st: &DatasetStats) -> Self {
        let sizes: Vec<f64> =
            st.prior.as_ref().map(|p| p.records.iter().map(|r| r.w.max(r.h) as f64).collect()).unwrap_or_default();
        let ks = ks_two_sample(&mut st.box_sizes.clone(), &mut sizes.clone());
        Self { sizes, ks }
    }
}

/// The fraction of `conv`'s keypoints flagged visible over all samples.
fn visible_rate(st: &DatasetStats, conv: &str) -> Option<f64> {
    let (_, kps) = st.visibility.iter().find(|(c, _)| c == conv)?;
    let (v, n) = kps.iter().fold((0, 0), |(v, n), (_, c)| (v + c[0], n + c.iter().sum::<u64>()));
    Some(v as f64 / n.max(1) as f64)
}

/// The page.
pub fn page(dir_name: &str, st: &DatasetStats, real: Option<&RealSet>, tiles: &[Tile]) -> Result<String> {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>dynadog report: {}</title><style>{STYLE}</style></head><body>\n",
        escape(dir_name)
    );
    let _ = writeln!(
        h,
        "<h1>Dataset report</h1><p class=\"meta\">{} samples of {} x {} from <code>{}</code>, read by dynadog {}.</p>",
        st.count,
        st.size.0,
        st.size.1,
        escape(dir_name),
        env!("CARGO_PKG_VERSION")
    );
    h += "<nav><a href=\"#summary\">summary</a><a href=\"#placement\">placement</a><a href=\"#masks\">silhouettes &amp; depth</a>\
<a href=\"#keypoints\">keypoints</a><a href=\"#coverage\">coverage</a><a href=\"#colour\">colour</a><a href=\"#gallery\">gallery</a></nav>\n";
    let prior = PriorSizes::new(st);
    summary(&mut h, st, real, &prior);
    placement(&mut h, st, &prior)?;
    silhouettes_and_depth(&mut h, st)?;
    keypoints(&mut h, st)?;
    coverage(&mut h, st)?;
    colour(&mut h, st, real)?;
    gallery(&mut h, tiles);
    h += "</body></html>\n";
    Ok(h)
}

/// The table of headline figures.
fn summary(h: &mut String, st: &DatasetStats, real: Option<&RealSet>, prior: &PriorSizes) {
    *h += "<h2 id=\"summary\">Summary</h2><table><tr><th>figure</th><th>value</th></tr>\n";
    let mut row = |k: &str, v: String| {
        let _ = writeln!(h, "<tr><td>{k}</td><td>{v}</td></tr>");
    };
    row("samples", st.count.to_string());
    row("box size (longer side / frame), mean", format!("{:.3}", mean(&st.box_sizes)));
    if !prior.sizes.is_empty() {
        let (ks_d, ks_p) = prior.ks;
        row("box size vs placement prior, two-sample KS", format!("D = {ks_d:.3}, p = {ks_p:.3}"));
    }
    row("mask area / frame, mean", format!("{:.3}", mean(&st.mask_areas)));
    row("d_root (m), mean", format!("{:.2}", mean(&st.root_depths)));
    for (conv, _) in &st.visibility {
        if let Some(r) = visible_rate(st, conv) {
            row(&format!("{} visible", escape(conv)), format!("{:.1}%", 100.0 * r));
        }
    }
    for (what, counts) in &st.coverage {
        row(&format!("distinct {what}s"), counts.len().to_string());
    }
    if let Some(r) = real {
        let js: Vec<String> =
            (0..3).map(|c| format!("{:.3}", js_divergence(&st.colour.all.counts[c], &r.stats.all.counts[c]))).collect();
        row("colour histograms vs real photos, JS divergence R G B (bits)", js.join(" "));
    }
    *h += "</table>\n";
}

/// Box sizes, centres and areas against the placement prior.
fn placement(h: &mut String, st: &DatasetStats, prior: &PriorSizes) -> Result<()> {
    *h += "<h2 id=\"placement\">Placement</h2><p>The dog's distance is set so that its box has the size of a real box \
drawn from the placement prior, and its image position is drawn from a Gaussian over the centres of real boxes of similar \
area. Both should follow the prior.</p><div class=\"grid\">\n";
    let size_bins = 30;
    let synth_sizes = bin(&st.box_sizes, size_bins, 0.0, 1.0, false);
    let mut series = vec![Hist { name: "dynadog".into(), colour: SYNTHETIC, counts: &synth_sizes, dashed: false }];
    let prior_hist = bin(&prior.sizes, size_bins, 0.0, 1.0, false);
    if !prior.sizes.is_empty() {
        series.push(Hist { name: "placement prior".into(), colour: REFERENCE, counts: &prior_hist, dashed: true });
    }
    let (ks_d, ks_p) = prior.ks;
    *h += &figure(
        &plots::histograms("Box size", "longer box side / frame side", 0.0, 1.0, false, &series)?,
        &format!(
            "Box sizes of {} samples{}.",
            st.count,
            if prior.sizes.is_empty() {
                String::new()
            } else {
                format!(
                    " against the {} boxes of the prior ({}); KS D = {ks_d:.3}, p = {ks_p:.3}",
                    prior.sizes.len(),
                    escape(&st.prior.as_ref().map(|p| p.source.clone()).unwrap_or_default())
                )
            }
        ),
    );
    let prior_centres: Vec<(f64, f64)> =
        st.prior.as_ref().map(|p| p.records.iter().map(|r| (r.cx as f64, r.cy as f64)).collect()).unwrap_or_default();
    let mut pts = Vec::new();
    if !prior_centres.is_empty() {
        pts.push(Points { name: "placement prior".into(), colour: REFERENCE, xy: &prior_centres });
    }
    pts.push(Points { name: "dynadog".into(), colour: SYNTHETIC, xy: &st.centres });
    *h += &figure(
        &plots::image_scatter("Box centres", &pts)?,
        "Centres of the boxes in the frame (y down, as in the image).",
    );
    let area_bins = bin(&st.box_areas, 30, 0.0, 1.0, false);
    let prior_areas: Vec<f64> =
        st.prior.as_ref().map(|p| p.records.iter().map(|r| r.area() as f64).collect()).unwrap_or_default();
    let prior_area_bins = bin(&prior_areas, 30, 0.0, 1.0, false);
    let mut series = vec![Hist { name: "dynadog".into(), colour: SYNTHETIC, counts: &area_bins, dashed: false }];
    if !prior_areas.is_empty() {
        series.push(Hist { name: "placement prior".into(), colour: REFERENCE, counts: &prior_area_bins, dashed: true });
    }
    *h += &figure(
        &plots::histograms("Box area", "box area / frame area", 0.0, 1.0, false, &series)?,
        "Box areas; the prior's photos have other aspect ratios than the frame, so areas need not match where the longer \
sides do.",
    );
    *h += "</div>\n";
    Ok(())
}

/// Mask areas and the depths of the dog's pixels and root.
fn silhouettes_and_depth(h: &mut String, st: &DatasetStats) -> Result<()> {
    *h += "<h2 id=\"masks\">Silhouettes and depth</h2><div class=\"grid\">\n";
    let mask_bins = bin(&st.mask_areas, 30, 0.0, 0.6, false);
    *h += &figure(
        &plots::histograms(
            "Mask area",
            "mask pixels / frame",
            0.0,
            0.6,
            false,
            &[Hist { name: "dynadog".into(), colour: SYNTHETIC, counts: &mask_bins, dashed: false }],
        )?,
        &format!("Fraction of the frame covered by the dog (coverage >= 0.5); mean {:.3}.", mean(&st.mask_areas)),
    );
    let root_bins = bin(&st.root_depths, DEPTH_BINS, DEPTH_RANGE[0], DEPTH_RANGE[1], true);
    *h += &figure(
        &plots::histograms(
            "Depth",
            "metres (log scale)",
            DEPTH_RANGE[0],
            DEPTH_RANGE[1],
            true,
            &[
                Hist { name: "dog pixels (Z)".into(), colour: SYNTHETIC, counts: &st.pixel_depths, dashed: false },
                Hist { name: "d_root per sample".into(), colour: REFERENCE, counts: &root_bins, dashed: true },
            ],
        )?,
        "Depth of every dog pixel (the EXR's Z inside the mask) and the root's distance per sample.",
    );
    *h += "</div>\n";
    Ok(())
}

/// Each keypoint's visibility flags, per convention.
fn keypoints(h: &mut String, st: &DatasetStats) -> Result<()> {
    *h += "<h2 id=\"keypoints\">Keypoint visibility</h2><p>Visibility is traced: visible (2), occluded by the dog \
itself or the scene (1), outside the frame (0), as COCO flags it.</p><div class=\"grid\">\n";
    for (conv, kps) in &st.visibility {
        let labels: Vec<String> = kps.iter().map(|(n, _)| n.clone()).collect();
        let stacks: Vec<Vec<f64>> = kps
            .iter()
            .map(|(_, c)| {
                let n = c.iter().sum::<u64>().max(1) as f64;
                c.iter().map(|&v| v as f64 / n).collect()
            })
            .collect();
        let legend = [("visible", (44, 160, 44)), ("occluded", (214, 39, 40)), ("outside the frame", (170, 170, 170))];
        *h += &figure(
            &plots::stacked_bars(conv, "fraction of samples", &labels, &stacks, &legend.map(|l| l.1))?,
            &format!(
                "{}<br>{}: {:.1}% of all points visible.",
                swatches(&legend),
                escape(conv),
                100.0 * visible_rate(st, conv).unwrap_or(0.0)
            ),
        );
    }
    *h += "</div>\n";
    Ok(())
}

/// Samples by breed, coat, clip and the other drawn categories.
fn coverage(h: &mut String, st: &DatasetStats) -> Result<()> {
    *h += "<h2 id=\"coverage\">Coverage</h2><div class=\"grid\">\n";
    for (what, counts) in &st.coverage {
        let mut items: Vec<(&String, &u64)> = counts.iter().collect();
        items.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
        let labels: Vec<String> = items.iter().map(|(k, _)| (*k).clone()).collect();
        let stacks: Vec<Vec<f64>> = items.iter().map(|(_, v)| vec![**v as f64]).collect();
        *h += &figure(
            &plots::stacked_bars(&format!("Samples by {what}"), "samples", &labels, &stacks, &[SYNTHETIC])?,
            &format!("{} distinct values over {} samples.", counts.len(), st.count),
        );
    }
    *h += "</div>\n";
    Ok(())
}

/// The channels, as the captions name them.
const CHANNEL_NAMES: [&str; 3] = ["red", "green", "blue"];

/// Bins of the coarse colour histograms.
const COARSE: usize = 64;

/// Colour histograms and per-image figures, beside the real photos when there are some.
fn colour(h: &mut String, st: &DatasetStats, real: Option<&RealSet>) -> Result<()> {
    *h += "<h2 id=\"colour\">Colour statistics</h2>";
    *h += if real.is_some() {
        "<p>The composites (solid) against the real photos (dashed): per-channel histograms of the 8-bit sRGB values, \
and per-image figures. A first look at the domain gap; distances are listed below.</p>"
    } else {
        "<p>Per-channel histograms of the composites' 8-bit sRGB values and per-image figures (pass <code>--real DIR</code> \
to lay a folder of real photos beside them).</p>"
    };
    *h += "<div class=\"grid\">\n";
    channel_histograms(h, st, real)?;
    dog_against_background(h, st)?;
    let figure_rows = image_figures(h, st, real)?;
    *h += "</div>\n";
    if let Some(r) = real {
        against_real(h, st, r, &figure_rows);
    }
    Ok(())
}

/// One histogram per channel of every composite's pixels.
fn channel_histograms(h: &mut String, st: &DatasetStats, real: Option<&RealSet>) -> Result<()> {
    for (c, name) in CHANNEL_NAMES.iter().enumerate() {
        let s = st.colour.all.coarse(c, COARSE);
        let r = real.map(|r| r.stats.all.coarse(c, COARSE));
        let mut series = vec![Hist { name: "dynadog".into(), colour: CHANNELS[c], counts: &s, dashed: false }];
        if let (Some(r), Some(real)) = (&r, real) {
            series.push(Hist { name: escape(&real.name), colour: REFERENCE, counts: r, dashed: true });
        }
        *h += &figure(
            &plots::histograms(&format!("{name} channel"), "sRGB level / 255", 0.0, 1.0, false, &series)?,
            &format!("Mean {:.3}.", st.colour.all.mean(c)),
        );
    }
    Ok(())
}

/// The rendered dog's colours against the photo's around it.
fn dog_against_background(h: &mut String, st: &DatasetStats) -> Result<()> {
    let dog = [0, 1, 2].map(|c| st.dog_colour.coarse(c, COARSE));
    let bg = [0, 1, 2].map(|c| st.background_colour.coarse(c, COARSE));
    let luma_series: Vec<Hist> = (0..3)
        .flat_map(|c| {
            let name = CHANNEL_NAMES[c];
            [
                Hist { name: format!("dog {name}"), colour: CHANNELS[c], counts: &dog[c], dashed: false },
                Hist { name: format!("background {name}"), colour: CHANNELS[c], counts: &bg[c], dashed: true },
            ]
        })
        .collect();
    *h += &figure(
        &plots::histograms("Dog vs background", "sRGB level / 255", 0.0, 1.0, false, &luma_series)?,
        &format!(
            "The rendered dog's pixels (solid) against the photo around it (dashed). Means: dog {:.3} {:.3} {:.3}, \
background {:.3} {:.3} {:.3}.",
            st.dog_colour.mean(0),
            st.dog_colour.mean(1),
            st.dog_colour.mean(2),
            st.background_colour.mean(0),
            st.background_colour.mean(1),
            st.background_colour.mean(2)
        ),
    );
    Ok(())
}

/// A histogram of each per-image figure; returns the table rows comparing them with the real
/// photos' (none without real photos).
fn image_figures(h: &mut String, st: &DatasetStats, real: Option<&RealSet>) -> Result<String> {
    let mut figure_rows = String::new();
    for (name, get) in FIGURES {
        let mut s: Vec<f64> = st.colour.per_image.iter().map(get).collect();
        let mut r: Vec<f64> = real.map(|r| r.stats.per_image.iter().map(get).collect()).unwrap_or_default();
        let hi = s.iter().chain(&r).copied().fold(0.0f64, f64::max).max(1e-6) * 1.02;
        let sb = bin(&s, 30, 0.0, hi, false);
        let rb = bin(&r, 30, 0.0, hi, false);
        let mut series = vec![Hist { name: "dynadog".into(), colour: SYNTHETIC, counts: &sb, dashed: false }];
        if let Some(real) = real {
            series.push(Hist { name: escape(&real.name), colour: REFERENCE, counts: &rb, dashed: true });
        }
        *h += &figure(
            &plots::histograms(&format!("Per-image {name}"), name, 0.0, hi, false, &series)?,
            &format!("{} of each image.", name),
        );
        if real.is_some() {
            let (ms, mr) = (mean(&s), mean(&r));
            let (d, p) = ks_two_sample(&mut s, &mut r);
            let _ = writeln!(
                figure_rows,
                "<tr><td>{name}</td><td>{ms:.4}</td><td>{mr:.4}</td><td>{d:.3}</td><td>{p:.3}</td></tr>"
            );
        }
    }
    Ok(figure_rows)
}

/// The distances to the real photos, per channel and per image figure, and a few of the photos.
fn against_real(h: &mut String, st: &DatasetStats, r: &RealSet, figure_rows: &str) {
    let _ = writeln!(
        h,
        "<h3>Against {} ({} photos used of {} found)</h3><table><tr><th>channel</th><th>mean, dynadog</th><th>mean, real</th>\
<th>JS divergence (bits)</th><th>Wasserstein-1 (levels / 255)</th></tr>",
        escape(&r.name),
        r.stats.per_image.len(),
        r.found
    );
    for (c, name) in CHANNEL_NAMES.iter().enumerate() {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td></tr>",
            name,
            st.colour.all.mean(c),
            r.stats.all.mean(c),
            js_divergence(&st.colour.all.counts[c], &r.stats.all.counts[c]),
            wasserstein1(&st.colour.all.counts[c], &r.stats.all.counts[c], 1.0 / (LEVELS - 1) as f64)
        );
    }
    *h += "</table><p></p><table><tr><th>per-image figure</th><th>mean, dynadog</th><th>mean, real</th><th>KS D</th><th>KS p</th></tr>\n";
    *h += figure_rows;
    *h += "</table>\n<div class=\"thumbs\">";
    for t in &r.thumbnails {
        let _ = write!(h, "<img alt=\"real photo\" src=\"{}\">", data_uri(t));
    }
    *h += "</div>\n";
}

/// The samples with their labels drawn and their part segmentation.
fn gallery(h: &mut String, tiles: &[Tile]) {
    let _ = writeln!(
        h,
        "<h2 id=\"gallery\">Gallery</h2><p>{} samples: silhouette outline (blue), box (yellow), keypoints and limbs \
(green visible, red occluded); below, the part segmentation.</p><div class=\"gallery\">",
        tiles.len()
    );
    for t in tiles {
        let _ = writeln!(
            h,
            "<figure class=\"pair\"><img alt=\"{} labels\" src=\"{}\"><img alt=\"{} parts\" src=\"{}\"><figcaption>{}</figcaption></figure>",
            escape(&t.stem),
            data_uri(&t.labels_jpeg),
            escape(&t.stem),
            data_uri(&t.parts_jpeg),
            escape(&t.caption)
        );
    }
    *h += "</div>\n";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binning_clamps_and_logs() {
        assert_eq!(bin(&[0.0, 0.5, 0.99, 2.0, -1.0], 2, 0.0, 1.0, false), vec![2, 3]);
        assert_eq!(bin(&[0.5, 5.0, 50.0], 3, 0.1, 100.0, true), vec![1, 1, 1]);
        assert_eq!(escape("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;");
    }
}
