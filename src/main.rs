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

#[derive(Subcommand)]
enum Command {
    /// Render a Mitsuba 3 XML scene to an EXR of beauty and AOV channels.
    Render {
        /// The scene file.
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
        /// Shape ids whose coverage goes into mask.Y (default: all shapes).
        #[arg(long, value_delimiter = ',')]
        mask: Option<Vec<String>>,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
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

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render { scene, output, png, exposure, tonemap, spp, seed, threads, define, mask, quiet } => {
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
            let scene = dynadog::scene::load_file(&scene, &LoadOptions { params })?;
            let t_load = t0.elapsed();
            let opts = RenderOptions { spp, seed, threads, mask, progress: !quiet };
            let t1 = Instant::now();
            let img = dynadog::render::render(&scene, &opts)?;
            let t_render = t1.elapsed();
            dynadog::output::exr::write_exr(&img, &output)?;
            if let Some(p) = &png {
                dynadog::output::png::write_png(&img.rgb(), img.width, img.height, p, exposure, tonemap)?;
            }
            if !quiet {
                eprintln!(
                    "{}x{} at {} spp: loaded in {:.2} s, rendered in {:.2} s -> {}",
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

fn main() -> ExitCode {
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
