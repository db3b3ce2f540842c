//! The `dynadog` command line.

use clap::{Parser, Subcommand};
use dynadog::error::{Error, Result};
use dynadog::output::png::Tonemap;
use dynadog::render::RenderOptions;
use dynadog::scene::LoadOptions;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "dynadog", version, about = "Synthetic dog images with exact labels, path traced")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Settings for glTF scenes, which leave the image, the lighting and the pose open.
#[derive(clap::Args, Debug, Default)]
struct GltfArgs {
    /// glTF: animation time in seconds (the first animation unless --animation names one).
    #[arg(long, allow_negative_numbers = true)]
    time: Option<f32>,
    /// glTF: animation by name or index (at --time, default 0).
    #[arg(long)]
    animation: Option<String>,
    /// glTF: which camera, by index among the scene's cameras (default: the first; without
    /// one, the scene is framed from +Z).
    #[arg(long)]
    camera: Option<usize>,
    /// glTF: a camera at ox,oy,oz looking at tx,ty,tz (+Y up) instead.
    #[arg(long, value_name = "OX,OY,OZ:TX,TY,TZ", allow_hyphen_values = true)]
    lookat: Option<String>,
    /// glTF: environment light, a radiance (R or R,G,B) or an equirectangular image (+Y up).
    /// Default: none when the file has lights, else uniform radiance 1.
    #[arg(long)]
    env: Option<String>,
    /// glTF: image size WxH, or a width (height from the camera's aspect ratio, else 4:3).
    #[arg(long, default_value = "640")]
    size: String,
    /// glTF: longest path in bounces (-1: unbounded, Russian roulette from 5).
    #[arg(long, default_value_t = -1, allow_negative_numbers = true)]
    max_depth: i32,
}

impl GltfArgs {
    /// True when any glTF-only option was given (they are errors for XML scenes).
    fn any_given(&self) -> bool {
        self.time.is_some()
            || self.animation.is_some()
            || self.camera.is_some()
            || self.lookat.is_some()
            || self.env.is_some()
            || self.size != "640"
            || self.max_depth != -1
    }

    fn options(&self, spp: Option<u32>, seed: Option<u64>) -> Result<dynadog::scene::gltf::GltfOptions> {
        use dynadog::scene::gltf::{Environment, GltfOptions};
        let floats = |s: &str, n: usize, what: &str| -> Result<Vec<f32>> {
            let v: Vec<f32> = s
                .split(',')
                .map(|x| x.trim().parse::<f32>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| Error::msg(format!("{what}: expected {n} comma-separated numbers, got \"{s}\"")))?;
            if v.len() != n || v.iter().any(|x| !x.is_finite()) {
                return Err(Error::msg(format!("{what}: expected {n} finite comma-separated numbers, got \"{s}\"")));
            }
            Ok(v)
        };
        let lookat = match &self.lookat {
            Some(s) => {
                let (o, t) = s
                    .split_once(':')
                    .ok_or_else(|| Error::msg(format!("--lookat expects OX,OY,OZ:TX,TY,TZ, got \"{s}\"")))?;
                let (o, t) = (floats(o, 3, "--lookat")?, floats(t, 3, "--lookat")?);
                Some((glam::Vec3::from_slice(&o), glam::Vec3::from_slice(&t)))
            }
            None => None,
        };
        let environment = match &self.env {
            None => None,
            Some(s) => {
                let looks_numeric = s.split(',').all(|x| x.trim().parse::<f32>().is_ok());
                if looks_numeric {
                    let v = floats(s, if s.contains(',') { 3 } else { 1 }, "--env")?;
                    let c = if v.len() == 1 { glam::Vec3::splat(v[0]) } else { glam::Vec3::from_slice(&v) };
                    if c.min_element() < 0.0 {
                        return Err(Error::msg("--env: radiance must be non-negative"));
                    }
                    Some(Environment::Constant(c))
                } else {
                    Some(Environment::Map(PathBuf::from(s)))
                }
            }
        };
        let (width, height) = match self.size.split_once('x') {
            Some((w, h)) => (w.parse::<u32>().ok(), Some(h.parse::<u32>().ok())),
            None => (self.size.parse::<u32>().ok(), None),
        };
        let bad = || Error::msg(format!("--size expects WxH or W, got \"{}\"", self.size));
        let width = width.ok_or_else(bad)?;
        let height = match height {
            Some(h) => Some(h.ok_or_else(bad)?),
            None => None,
        };
        if let Some(t) = self.time
            && !t.is_finite()
        {
            return Err(Error::msg("--time must be a finite number of seconds"));
        }
        Ok(GltfOptions {
            time: self.time,
            animation: self.animation.clone(),
            camera: self.camera,
            lookat,
            environment,
            width,
            height,
            spp: spp.unwrap_or(64),
            seed: seed.unwrap_or(0),
            max_depth: self.max_depth,
        })
    }
}

#[derive(Subcommand)]
enum Command {
    /// Render a Mitsuba 3 XML scene or a glTF 2.0 file (.gltf, .glb) to an EXR of beauty and
    /// AOV channels.
    Render {
        /// The scene file: Mitsuba 3 XML, or glTF (.gltf, .glb).
        scene: PathBuf,
        /// Output EXR (channels R G B A Z mask.Y normal.* albedo.*, 32-bit float).
        #[arg(short, long)]
        output: PathBuf,
        /// Also write the beauty tonemapped to an 8-bit sRGB PNG.
        #[arg(long)]
        png: Option<PathBuf>,
        /// Exposure for the PNG, in stops.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        exposure: f32,
        /// Tonemapping curve for the PNG: clamp, aces or filmic.
        #[arg(long, default_value = "clamp")]
        tonemap: String,
        /// Samples per pixel (overrides the scene's sampler).
        #[arg(long)]
        spp: Option<u32>,
        /// Random seed (overrides the scene's sampler).
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads (default: all cores). The image does not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Scene parameter: fills `$name` in the file, like Mitsuba's -D.
        #[arg(short = 'D', value_name = "NAME=VALUE")]
        define: Vec<String>,
        /// Shape ids whose coverage goes into mask.Y (default: all shapes). For glTF: node
        /// names, each covering its node and everything below it.
        #[arg(long, value_delimiter = ',')]
        mask: Option<Vec<String>>,
        /// Ray-tracing backend: obvhs, or embree in a build with the `embree` feature.
        #[arg(long, default_value = "obvhs")]
        backend: String,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
        #[command(flatten)]
        gltf: GltfArgs,
    },
    /// Generate a dataset: dogs drawn from the model, placed like dogs in photos, path traced,
    /// composited onto backgrounds, with every label. Resumes where a killed run stopped.
    Generate {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Settings file (TOML; see the README). Flags below override it.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Number of samples (ids 0..COUNT).
        #[arg(long)]
        count: Option<u64>,
        /// Root seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Samples per pixel.
        #[arg(long)]
        spp: Option<u32>,
        /// Image width.
        #[arg(long)]
        width: Option<u32>,
        /// Image height.
        #[arg(long)]
        height: Option<u32>,
        /// Placement prior: StanfordExtra or COCO keypoint JSON (default: the bundled prior).
        #[arg(long)]
        prior: Option<PathBuf>,
        /// Background photos: a SUN397 root or any folder of JPEG/PNG (default: bundled photos).
        #[arg(long)]
        backgrounds: Option<PathBuf>,
        /// SUN397 classes to use, comma-separated (e.g. abbey,beach).
        #[arg(long, value_delimiter = ',')]
        classes: Option<Vec<String>>,
        /// File of background images to leave out (one path per line, SUN397 style).
        #[arg(long)]
        exclude: Option<PathBuf>,
        /// A skinned, animated glTF dog of your own instead of the parametric model.
        #[arg(long)]
        dog: Option<PathBuf>,
        /// The --dog's joint map (TOML): its nodes for dynadog's joints, vertices for the
        /// landmarks, joints or materials for the parts (README: "A dog of your own").
        #[arg(long)]
        joint_map: Option<PathBuf>,
        /// Make only shard I of N (ids with id % N == I). Default: from SLURM_ARRAY_TASK_ID /
        /// SLURM_ARRAY_TASK_COUNT or JOB_COMPLETION_INDEX / DYNADOG_SHARD_COUNT, else all.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Worker threads (default: all cores). The files do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Ray-tracing backend: obvhs, or embree in a build with the `embree` feature. The images
        /// of the two differ in the last bits (hit points), so keep one per dataset.
        #[arg(long, default_value = "obvhs")]
        backend: String,
        /// No progress output.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Write one sample of the dataset generator as a Mitsuba 3 XML scene (PLY meshes, PNG
    /// texture, EXR environment beside it), to render the same dog in Mitsuba or dynadog. The
    /// shadow catcher is left out.
    MitsubaScene {
        /// Output folder (the scene is OUT/dog.xml).
        #[arg(long)]
        out: PathBuf,
        /// Settings file of the dataset (default: the bundled defaults).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Sample id.
        #[arg(long, default_value_t = 0)]
        id: u64,
        /// Root seed of the dataset.
        #[arg(long)]
        seed: Option<u64>,
        /// Samples per pixel (the scene's default).
        #[arg(long)]
        spp: Option<u32>,
    },
    /// Rebuild manifest.jsonl, coco.json and contact_sheet.png of a dataset after a sharded
    /// run; with several folders, the first receives the samples of the others first.
    Merge {
        /// Dataset folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
    },
    /// Score segmentation heatmaps against ground truth as DynaDog+T does: per-image iterative
    /// histogram thresholding from 0.7, then IoU, Dice (F1), F2 and pixel accuracy.
    Eval {
        /// Folder of predicted heatmaps in [0, 1] (PNG 8/16-bit, EXR, NPY), named like the images.
        #[arg(long)]
        pred: PathBuf,
        /// Ground truth: a folder of binary masks or Oxford-IIIT Pet trimaps (PNG), or a COCO or
        /// StanfordExtra JSON file with RLE (or polygon) segmentations.
        #[arg(long)]
        gt: PathBuf,
        /// Binarisation: isodata (iterative intermeans, per image) or fixed.
        #[arg(long, default_value = "isodata")]
        binarize: String,
        /// Initial threshold estimate for isodata (the paper's 0.7).
        #[arg(long, default_value_t = 0.7)]
        init_threshold: f32,
        /// The threshold for --binarize fixed.
        #[arg(long, default_value_t = 0.5)]
        threshold: f32,
        /// Ground-truth PNGs: auto, mask or trimap.
        #[arg(long, default_value = "auto")]
        gt_format: String,
        /// What a trimap's border (3) counts as: pet, background or ignore.
        #[arg(long, default_value = "pet")]
        border: String,
        /// Evaluate the matched images even when some files have no partner (they are listed).
        #[arg(long)]
        allow_unmatched: bool,
        /// Write the summary and per-image results as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write one CSV row per image.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Write a self-contained HTML report of a dataset: placement against its prior, mask
    /// areas, depth, keypoint visibility, breed/coat/clip coverage, colour statistics (beside
    /// real photos with --real) and a gallery of samples with their labels drawn.
    Report {
        /// The dataset folder.
        dir: PathBuf,
        /// A folder of real photos (any folder of JPEG/PNG, or a SUN397 root) to compare with.
        #[arg(long)]
        real: Option<PathBuf>,
        /// Real photos read at most (evenly through the sorted list).
        #[arg(long, default_value_t = 2000)]
        max_real: usize,
        /// Samples in the gallery.
        #[arg(long, default_value_t = 24)]
        gallery: usize,
        /// The HTML file to write.
        #[arg(short, long)]
        output: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Build, inspect and sample the parametric dog.
    Model {
        #[command(subcommand)]
        action: ModelCommand,
    },
}

#[derive(Subcommand)]
enum ModelCommand {
    /// Regenerate the model file from the breed, coat and template specs.
    Build {
        /// The breed library (default: the bundled assets/model/breeds.toml).
        #[arg(long)]
        breeds: Option<PathBuf>,
        /// Output model file.
        #[arg(short, long, default_value = dynadog::model::DEFAULT_MODEL)]
        output: PathBuf,
    },
    /// Draw a dog and write it as glTF 2.0 binary (mesh, skin, coat texture, optional animation).
    Sample {
        /// The model file.
        #[arg(long, default_value = dynadog::model::DEFAULT_MODEL)]
        model: PathBuf,
        /// Random seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Breed to condition the shape on (default: a random breed).
        #[arg(long)]
        breed: Option<String>,
        /// Draw the shape freely, beta ~ N(0, SIGMA^2), instead of from a breed.
        #[arg(long, value_name = "SIGMA")]
        free: Option<f32>,
        /// Coat (default: one of the breed's typical coats).
        #[arg(long)]
        coat: Option<String>,
        /// Spread of the coat coefficients around the coat, in standard deviations.
        #[arg(long, default_value_t = 0.15)]
        coat_noise: f32,
        /// Pose: a clip name (or .bvh file) and a time, CLIP[:SECONDS].
        #[arg(long)]
        pose: Option<String>,
        /// Export a whole clip as a glTF animation.
        #[arg(long)]
        anim: Option<String>,
        /// Output .glb file.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Render a contact sheet of the model with the path tracer: shape and texture components
    /// at -2/0/+2 sigma, every breed, every clip at a few frames.
    Sheet {
        /// The model file.
        #[arg(long, default_value = dynadog::model::DEFAULT_MODEL)]
        model: PathBuf,
        /// Samples per pixel of each tile.
        #[arg(long, default_value_t = 32)]
        spp: u32,
        /// Output PNG.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Components, variance explained, joints, parts, clips.
    Info {
        /// The model file.
        #[arg(long, default_value = dynadog::model::DEFAULT_MODEL)]
        model: PathBuf,
    },
}

/// Fails early, before a long render, when an output cannot be written.
fn check_output_dir(path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(Error::file(path, "the output directory does not exist"));
    }
    Ok(())
}

/// Runs `f` on `--threads` workers (all cores when absent); 0 is refused.
fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> Result<T> + Send) -> Result<T> {
    if threads == Some(0) {
        return Err(Error::msg("--threads must be at least 1"));
    }
    dynadog::threads::with_threads(threads, f)?
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Report { dir, real, max_real, gallery, output, threads, quiet } => {
            check_output_dir(&output)?;
            let opts =
                dynadog::report::ReportOptions { dataset: dir, real, max_real, gallery, output, progress: !quiet };
            let s = with_threads(threads, || dynadog::report::write_report(&opts))?;
            if !quiet {
                eprintln!(
                    "{} samples{} -> {} ({:.1} MB)",
                    s.samples,
                    if s.real_photos > 0 { format!(", {} real photos", s.real_photos) } else { String::new() },
                    opts.output.display(),
                    s.bytes as f64 / 1e6
                );
            }
            Ok(())
        }
        Command::Model { action } => run_model(action),
        Command::Eval {
            pred,
            gt,
            binarize,
            init_threshold,
            threshold,
            gt_format,
            border,
            allow_unmatched,
            json,
            csv,
            threads,
            quiet,
        } => {
            use dynadog::eval::ground_truth::GtOptions;
            use dynadog::eval::threshold::Binarize;
            let unit = |v: f32, flag: &str| {
                if (0.0..=1.0).contains(&v) {
                    Ok(v)
                } else {
                    Err(Error::msg(format!("{flag} must be in [0, 1], got {v}")))
                }
            };
            let binarize = match binarize.as_str() {
                "isodata" => Binarize::Isodata { initial: unit(init_threshold, "--init-threshold")? },
                "fixed" => Binarize::Fixed { threshold: unit(threshold, "--threshold")? },
                other => return Err(Error::msg(format!("--binarize must be isodata or fixed, not \"{other}\""))),
            };
            let gt_opts = GtOptions { format: gt_format.parse()?, border: border.parse()? };
            for p in json.iter().chain(csv.iter()) {
                check_output_dir(p)?;
            }
            let opts =
                dynadog::eval::run::EvalOptions { pred, gt, gt_opts, binarize, allow_unmatched, progress: !quiet };
            let report = with_threads(threads, || dynadog::eval::run::evaluate(&opts))?;
            print!("{}", report.table());
            if let Some(p) = &json {
                let text =
                    serde_json::to_string_pretty(&report.to_json()).map_err(|e| Error::file(p, e.to_string()))?;
                dynadog::output::write_text(p, &(text + "\n"))?;
            }
            if let Some(p) = &csv {
                dynadog::output::write_text(p, &report.csv())?;
            }
            Ok(())
        }
        Command::MitsubaScene { out, config, id, seed, spp } => {
            use dynadog::dataset::config::{DatasetConfig, MAX_COUNT};
            if id >= MAX_COUNT {
                return Err(Error::msg(format!("--id must be below {MAX_COUNT}, got {id}")));
            }
            let mut cfg = DatasetConfig::read_or_default(config.as_deref())?;
            cfg.seed = seed.unwrap_or(cfg.seed);
            cfg.spp = spp.unwrap_or(cfg.spp);
            cfg.count = cfg.count.max(id + 1);
            cfg.validate()?;
            let generator = dynadog::dataset::run::generator(&cfg)?;
            let path = dynadog::dataset::mitsuba_export::write_sample_scene(&generator, id, &out, "dog")?;
            eprintln!("sample {id} -> {}", path.display());
            Ok(())
        }
        Command::Merge { dirs } => {
            let n = dynadog::dataset::manifest::merge(&dirs)?;
            eprintln!("{n} samples in {}", dirs[0].display());
            Ok(())
        }
        Command::Generate {
            out,
            config,
            count,
            seed,
            spp,
            width,
            height,
            prior,
            backgrounds,
            classes,
            exclude,
            dog,
            joint_map,
            shard,
            threads,
            backend,
            quiet,
        } => {
            let backend: dynadog::accel::Backend = backend.parse()?;
            use dynadog::dataset::config::DatasetConfig;
            use dynadog::dataset::shard::Shard;
            let mut cfg = DatasetConfig::read_or_default(config.as_deref())?;
            cfg.count = count.unwrap_or(cfg.count);
            cfg.seed = seed.unwrap_or(cfg.seed);
            cfg.spp = spp.unwrap_or(cfg.spp);
            cfg.width = width.unwrap_or(cfg.width);
            cfg.height = height.unwrap_or(cfg.height);
            if prior.is_some() {
                cfg.placement.prior = prior;
            }
            if backgrounds.is_some() {
                cfg.background.dir = backgrounds;
            }
            if let Some(c) = classes {
                cfg.background.classes = c;
            }
            if exclude.is_some() {
                cfg.background.exclude = exclude;
            }
            if dog.is_some() {
                cfg.dog.file = dog;
            }
            if joint_map.is_some() {
                cfg.dog.joint_map = joint_map;
            }
            cfg.validate()?;
            let shard = match shard {
                Some(s) => Shard::parse(&s)?,
                None => Shard::from_env(|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
            };
            if threads == Some(0) {
                return Err(Error::msg("--threads must be at least 1"));
            }
            let opts = dynadog::dataset::run::GenerateOptions {
                out: out.clone(),
                cfg,
                shard,
                threads,
                progress: !quiet,
                backend,
            };
            let s = dynadog::dataset::run::generate(&opts)?;
            if !quiet {
                let rate = if s.seconds > 0.0 { s.made as f64 / s.seconds * 60.0 } else { 0.0 };
                eprintln!(
                    "{} samples made, {} already there ({} in this {}), {:.1} s, {:.1} images/min -> {}",
                    s.made,
                    s.kept,
                    s.owned,
                    if shard == Shard::ALL {
                        "dataset".to_string()
                    } else {
                        format!("shard {}/{}", shard.index, shard.count)
                    },
                    s.seconds,
                    rate,
                    out.display()
                );
            }
            Ok(())
        }
        Command::Render {
            scene,
            output,
            png,
            exposure,
            tonemap,
            spp,
            seed,
            threads,
            define,
            mask,
            backend,
            quiet,
            gltf,
        } => {
            let backend: dynadog::accel::Backend = backend.parse()?;
            let tonemap: Tonemap = tonemap.parse()?;
            if !exposure.is_finite() {
                return Err(Error::msg("--exposure must be a finite number"));
            }
            let mut params = Vec::new();
            for d in &define {
                let (k, v) =
                    d.split_once('=').ok_or_else(|| Error::msg(format!("-D expects NAME=VALUE, got \"{d}\"")))?;
                if k.is_empty() {
                    return Err(Error::msg(format!("-D expects NAME=VALUE, got \"{d}\"")));
                }
                params.push((k.to_string(), v.to_string()));
            }
            check_output_dir(&output)?;
            if let Some(p) = &png {
                check_output_dir(p)?;
            }
            let t0 = Instant::now();
            let is_gltf = dynadog::scene::gltf::is_gltf(&scene);
            let (scene, mask) = if is_gltf {
                if !params.is_empty() {
                    return Err(Error::msg("-D fills parameters of XML scenes; a glTF file has none"));
                }
                let g = dynadog::scene::gltf::load(&scene, &gltf.options(spp, seed)?)?;
                if !quiet {
                    for w in &g.warnings {
                        eprintln!("warning: {}: {w}", scene.display());
                    }
                }
                let mask = mask.map(|names| g.mask_ids(&names)).transpose()?;
                (g.scene, mask)
            } else {
                if gltf.any_given() {
                    return Err(Error::msg(
                        "--time, --animation, --camera, --lookat, --env, --size and --max-depth are for glTF scenes; \
                         an XML scene sets these itself",
                    ));
                }
                (dynadog::scene::load_file(&scene, &LoadOptions { params })?, mask)
            };
            let t_load = t0.elapsed();
            let opts = RenderOptions { spp, seed, threads, mask, progress: !quiet, catcher: None, backend };
            let t1 = Instant::now();
            let img = dynadog::render::render(&scene, &opts)?;
            let t_render = t1.elapsed();
            // On every core unless told to keep to one.
            dynadog::output::exr::write_exr_with(&img, &output, threads != Some(1))?;
            if let Some(p) = &png {
                dynadog::output::png::write_png(&img.rgb(), img.width, img.height, p, exposure, tonemap)?;
            }
            if !quiet {
                eprintln!(
                    "{}x{} at {} spp: loaded in {:.3} s, rendered in {:.3} s -> {}",
                    img.width,
                    img.height,
                    spp.unwrap_or(scene.sampler.spp),
                    t_load.as_secs_f64(),
                    t_render.as_secs_f64(),
                    output.display()
                );
            }
            Ok(())
        }
    }
}

fn run_model(action: ModelCommand) -> Result<()> {
    use dynadog::model::build::breeds::BreedLibrary;
    match action {
        ModelCommand::Build { breeds, output } => {
            check_output_dir(&output)?;
            let lib = match breeds {
                Some(p) => {
                    let text = std::fs::read_to_string(&p).map_err(|e| Error::file(&p, e.to_string()))?;
                    BreedLibrary::parse(&text, &p)?
                }
                None => BreedLibrary::bundled()?,
            };
            let t0 = Instant::now();
            let (file, s) = dynadog::model::build::build_model(&lib)?;
            file.write(&output)?;
            eprintln!(
                "{} dogs of {} breeds; template {} vertices / {} triangles; shape: {} components ({:.1}% of the variance); texture: {} components ({:.1}%); {:.1} s -> {}",
                s.dogs,
                lib.breeds.len(),
                s.template_size.0,
                s.template_size.1,
                s.shape_components.0,
                100.0 * s.shape_components.1,
                s.texture_components.0,
                100.0 * s.texture_components.1,
                t0.elapsed().as_secs_f64(),
                output.display()
            );
            if !s.repaired.is_empty() {
                let list: Vec<String> = s.repaired.iter().map(|(b, t)| format!("{b} {:.0}%", 100.0 * t)).collect();
                eprintln!(
                    "{} library dogs moved towards the default to keep their template free of self-intersections: {}",
                    s.repaired.len(),
                    list.join(", ")
                );
            }
            Ok(())
        }
        ModelCommand::Sample { model, seed, breed, free, coat, coat_noise, pose, anim, output } => {
            use dynadog::model::sample::{SampleOptions, draw, load_clip, parse_pose_spec, to_gltf};
            use rand::SeedableRng;
            check_output_dir(&output)?;
            if free.is_some_and(|s| !(s.is_finite() && s > 0.0 && s <= 10.0)) {
                return Err(Error::msg("--free SIGMA must be in (0, 10]"));
            }
            if !(coat_noise.is_finite() && (0.0..=5.0).contains(&coat_noise)) {
                return Err(Error::msg("--coat-noise must be in [0, 5]"));
            }
            let m = dynadog::model::DogModel::load(&model)?;
            let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
            let dog = draw(&m, &SampleOptions { breed, free_sigma: free, coat, coat_noise }, &mut rng)?;
            let posed = match &pose {
                Some(spec) => {
                    let (clip, t) = parse_pose_spec(spec)?;
                    let (_, joints) = m.rest(&dog.shape);
                    let hip = dynadog::pose::kinematics::Skeleton::new(joints)?.hip_height();
                    Some((clip.sample_retargeted(t, dynadog::pose::Wrap::Loop, hip), spec.clone()))
                }
                None => None,
            };
            let clip = anim.as_deref().map(load_clip).transpose()?;
            let gltf = to_gltf(&m, &dog, posed.as_ref().map(|(p, s)| (p, s.as_str())), clip.as_ref())?;
            gltf.write(&output)?;
            eprintln!(
                "{} dog, {} coat{}{} -> {}",
                dog.breed.as_deref().unwrap_or("free-shape"),
                dog.coat,
                pose.map(|p| format!(", pose {p}")).unwrap_or_default(),
                anim.map(|a| format!(", animation {a}")).unwrap_or_default(),
                output.display()
            );
            Ok(())
        }
        ModelCommand::Sheet { model, spp, output } => {
            check_output_dir(&output)?;
            if spp == 0 || spp > 65536 {
                return Err(Error::msg("--spp must be in 1..=65536"));
            }
            let m = dynadog::model::DogModel::load(&model)?;
            let t0 = Instant::now();
            let opts = dynadog::draw::model_sheet::SheetOptions { spp, ..Default::default() };
            let (w, h, rgb) = dynadog::draw::model_sheet::contact_sheet(&m, &opts)?;
            dynadog::output::png::write_rgb8(&rgb, w, h, &output)?;
            eprintln!("{w}x{h} sheet in {:.1} s -> {}", t0.elapsed().as_secs_f64(), output.display());
            Ok(())
        }
        ModelCommand::Info { model } => {
            let m = dynadog::model::DogModel::load(&model)?;
            print!("{}", m.info());
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    // Before anything else can run an AVX instruction (and die of SIGILL without a word).
    if let Some(missing) = dynadog::cpu::missing_features() {
        eprintln!(
            "error: this build of dynadog needs CPU features this machine lacks ({missing}); \
             rebuild it for this CPU with RUSTFLAGS=\"-C target-cpu=native\" cargo build --release"
        );
        return ExitCode::from(2);
    }
    // A panic is a bug, but the user still gets one line and a distinct exit code.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!("internal error (please report): {}{at}", msg.replace('\n', " "));
    }));
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
