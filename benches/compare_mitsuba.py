#!/usr/bin/env python3
"""Speed and efficiency of dynadog against Mitsuba 3 on the cross-check scenes.

Not a test: a measurement to run by hand, on an otherwise idle machine.

    cargo build --release
    .venv/bin/python benches/compare_mitsuba.py                       # all scenes, 64 spp
    .venv/bin/python benches/compare_mitsuba.py --spp 256 cbox glass  # some scenes
    .venv/bin/python benches/compare_mitsuba.py --variants scalar_rgb llvm_ad_rgb
    .venv/bin/python benches/compare_mitsuba.py --spp 256 --dog 0 cbox   # + a generator dog

`--dog ID` adds a scene of the dataset generator: sample ID of the default config, written
by `dynadog mitsuba-scene` (PLY meshes, PNG texture, the placement shift as the principal
point offset; the shadow catcher left out), whose reference is rendered here by Mitsuba
(`--dog-ref-spp` per half, two halves, with --ref-variant; cached in the system's temporary
folder by id, spp and variant, and rendered again when the exported scene's files change).

For every scene in tests/scenes/ it renders, at the same spp, on the same cores:

  * dynadog:  target/release/dynadog render SCENE -o OUT.exr --spp N --seed S -D spp=N
    (wall-clock time of the whole process: parse, build, render, write; and the load and
    render times it prints);
  * Mitsuba, per variant, in a fresh Python process: mi.load_file + mi.render (wall-clock of
    load + render, the import of mitsuba excluded), output kept as float32.

and compares each image with the Mitsuba reference (tests/reference/<scene>.{a,b}.exr, the
mean of both halves, rendered at thousands of spp by tests/reference/render_references.py):

  MSE      mean over pixels and R, G, B of (image - reference)^2, minus the reference's own
           noise variance (estimated from its two halves), i.e. an unbiased estimate of the
           image's error against the converged image;
  means    time and MSE are averaged over --seeds renders (3 by default) with seeds --seed,
           --seed + 1, ...: a single image's MSE varies by up to +-30% between seeds;
  eff      (t_mitsuba * MSE_mitsuba) / (t_dynadog * MSE_dynadog): > 1 means dynadog reaches a
           given error in less time (Monte Carlo error falls as 1/time, so time x MSE is the
           usual figure of merit).
  90% CI   a bootstrap interval of eff: both renderers' seeds are resampled with replacement
           (2,000 times) and eff recomputed. On scenes whose error sits in rare bright paths
           (fireflies) the interval is wide; more --seeds or --spp narrow it.
  eff min t  eff with each renderer's fastest render as its time (MSE still the mean). The
           interval above covers the seeds, not the machine: on a shared machine a whole run's
           times drift by 10-20% between runs (2026-12-17: filter_box's Mitsuba mean 0.30 s in
           one run, 0.23 s in the next, with dynadog's unchanged), and other work only ever adds
           time, so minima drift less.
  eff l+r  eff with dynadog's own load + render time (it prints both to the millisecond)
           instead of its whole process: Mitsuba is timed for load_file + render only, after
           the import and without writing its image, while the whole-process time also holds
           dynadog's start-up (about 3 ms) and its EXR write (ZIP, 13 channels: 3-5 ms on the
           test scenes). Both columns are printed; the plain eff is the conservative one.

Both renderers splat every sample into the pixels its filter reaches (the same tabulated
gaussian) and sample only inside the image, so per-pixel MSE compares like with like.

Caveats, printed with the table:
  * with llvm_ad_rgb the first render of a scene includes JIT compilation (use --warmup to
    time a second run; kernels are also cached on disk in ~/.drjit).

llvm_ad_rgb needs LLVM: apt-get install libllvm19; the script sets
DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 when that file exists. Variants
that cannot be loaded are reported and skipped.
"""

import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SCENES = os.path.join(ROOT, "tests", "scenes")
REFERENCE = os.path.join(ROOT, "tests", "reference")
LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"


def read_rgb(path):
    """R, G, B of an EXR as an (H, W, 3) float64 array (any other channels are ignored)."""
    try:
        import OpenEXR

        with OpenEXR.File(path) as f:
            ch = f.channels()
            if all(c in ch for c in "RGB"):
                return np.stack([np.asarray(ch[c].pixels, np.float64) for c in "RGB"], -1)
            for key in ("RGB", "RGBA"):
                if key in ch:
                    return np.asarray(ch[key].pixels, np.float64)[..., :3]
            raise KeyError(f"{path}: no R, G, B channels in {list(ch)}")
    except ImportError:
        pass
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    bmp = mi.Bitmap(path)
    parts = dict(bmp.split())
    if all(c in parts for c in "RGB"):
        return np.stack([np.asarray(parts[c], np.float64)[..., 0] for c in "RGB"], -1)
    return np.asarray(bmp, np.float64)[..., :3]


def reference(scene, folder=REFERENCE):
    a = read_rgb(os.path.join(folder, f"{scene}.a.exr"))
    b = read_rgb(os.path.join(folder, f"{scene}.b.exr"))
    return 0.5 * (a + b), 0.25 * (a - b) ** 2


def dog_scene(exe, sample_id, ref_spp, variant):
    """Writes the generator's sample `sample_id` as a Mitsuba scene and renders its reference
    halves with Mitsuba (once: kept in the temporary folder); returns (xml path, folder of
    dog.a.exr and dog.b.exr)."""
    folder = os.path.join(tempfile.gettempdir(), f"dynadog-dog-scene-{sample_id}-{ref_spp}-{variant}")
    xml = os.path.join(folder, "dog.xml")
    p = subprocess.run([exe, "mitsuba-scene", "--out", folder, "--id", str(sample_id)], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"dynadog mitsuba-scene failed: {p.stderr.strip()}")
    halves = [os.path.join(folder, f"dog.{half}.exr") for half in "ab"]
    # The cached reference belongs to the scene files it was rendered from: a build that
    # writes the scene differently gets a new one.
    digest = hashlib.sha256()
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if path not in halves and name != "scene.sha256":
            digest.update(name.encode() + b"\0")
            with open(path, "rb") as f:
                digest.update(f.read())
    key_path = os.path.join(folder, "scene.sha256")
    if not os.path.exists(key_path) or open(key_path).read() != digest.hexdigest():
        for out in halves:
            if os.path.exists(out):
                os.remove(out)
        with open(key_path, "w") as f:
            f.write(digest.hexdigest())
    for out, seed in zip(halves, (1000, 2001)):
        if os.path.exists(out):
            continue
        print(f"rendering the dog's reference, {os.path.basename(out)}: {ref_spp} spp with {variant} ...", flush=True)
        _, err = run_mitsuba(variant, xml, ref_spp, seed, out, False)
        if err:
            sys.exit(f"Mitsuba could not render the dog's reference: {err}")
    return xml, folder


def mse(img, ref, ref_var):
    if img.shape != ref.shape:
        return float("nan")
    return max(float(np.mean((img - ref) ** 2) - np.mean(ref_var)), 1e-30)


def bootstrap_eff(dyn, mit, rounds=2000, rng_seed=1):
    """5th and 95th percentiles of eff when each renderer's (time, MSE) pairs are resampled."""
    rng = np.random.default_rng(rng_seed)
    d, m = np.asarray(dyn, np.float64), np.asarray(mit, np.float64)
    di = rng.integers(0, len(d), (rounds, len(d)))
    mi_ = rng.integers(0, len(m), (rounds, len(m)))
    dm, mm = d[di].mean(axis=1), m[mi_].mean(axis=1)  # (rounds, 2): mean time, mean MSE
    eff = (mm[:, 0] * mm[:, 1]) / (dm[:, 0] * dm[:, 1])
    lo, hi = np.percentile(eff, [5, 95])
    return float(lo), float(hi)


def worker(args):
    """Runs in a fresh process: one Mitsuba render, prints JSON timings."""
    variant, scene_path, spp, seed, out, warmup = args
    spp, seed, warmup = int(spp), int(seed), warmup == "1"
    import mitsuba as mi

    mi.set_variant(variant)
    if warmup:
        s = mi.load_file(scene_path, spp=str(spp), seed=str(seed))
        mi.render(s, spp=spp, seed=seed + 1)
    t0 = time.perf_counter()
    s = mi.load_file(scene_path, spp=str(spp), seed=str(seed))
    t1 = time.perf_counter()
    img = mi.render(s, spp=spp, seed=seed)
    arr = np.array(img, dtype=np.float32)  # forces evaluation for JIT variants
    t2 = time.perf_counter()
    mi.Bitmap(np.ascontiguousarray(arr[..., :3]), mi.Bitmap.PixelFormat.RGB).write(out)
    print(json.dumps({"load": t1 - t0, "render": t2 - t1}))


def run_mitsuba(variant, scene_path, spp, seed, out, warmup):
    env = dict(os.environ)
    if variant.startswith("llvm") and os.path.exists(LLVM):
        env.setdefault("DRJIT_LIBLLVM_PATH", LLVM)
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", variant, scene_path, str(spp), str(seed), out, "1" if warmup else "0"]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        return None, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else f"exit {p.returncode}"
    t = json.loads(p.stdout.strip().splitlines()[-1])
    # Mitsuba is timed for load + render only: both of run_dynadog's times are that.
    return (t["load"] + t["render"],) * 2, None


STAGES = re.compile(r"loaded in ([0-9.]+) s, rendered in ([0-9.]+) s")


def run_dynadog(exe, scene_path, spp, seed, out, backend="obvhs"):
    """Wall-clock time of the whole process, and the load + render time dynadog reports (the
    stages Mitsuba is timed for), or None and an error."""
    cmd = [exe, "render", scene_path, "-o", out, "--spp", str(spp), "--seed", str(seed), "-D", f"spp={spp}"]
    cmd += ["--backend", backend]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if p.returncode != 0:
        msg = (p.stderr.strip() or p.stdout.strip() or f"exit {p.returncode}").splitlines()[-1]
        return None, msg
    m = STAGES.search(p.stderr)
    if not m:
        return None, f"no stage times in dynadog's output: {p.stderr.strip()[-200:]}"
    return (dt, float(m.group(1)) + float(m.group(2))), None


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        worker(sys.argv[2:])
        return
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="*", help="scene names (default: every tests/scenes/*.xml)")
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel for both renderers")
    ap.add_argument("--seed", type=int, default=12345, help="first seed")
    ap.add_argument(
        "--seeds",
        type=int,
        default=3,
        help="renders per renderer and scene, seeds seed, seed+1, ...; time and MSE are their means "
        "(one image's MSE swings by +-30%% between seeds on scenes whose error sits in a few pixels)",
    )
    ap.add_argument("--dynadog", default=os.path.join(ROOT, "target", "release", "dynadog"))
    ap.add_argument(
        "--backend",
        default="obvhs",
        help="dynadog's ray-tracing backend: obvhs, or embree (build with --features embree)",
    )
    ap.add_argument("--variants", nargs="+", default=["scalar_rgb"], help="Mitsuba variants, e.g. scalar_rgb llvm_ad_rgb")
    ap.add_argument("--warmup", action="store_true", help="render once untimed before timing Mitsuba (JIT variants)")
    ap.add_argument("--json", help="also write the results to this file")
    ap.add_argument("--dog", type=int, help="also compare on sample DOG of the dataset generator (see above)")
    ap.add_argument("--dog-ref-spp", type=int, default=4096, help="samples per pixel of each half of the dog's reference")
    ap.add_argument("--ref-variant", default="llvm_ad_rgb", help="Mitsuba variant that renders the dog's reference")
    args = ap.parse_args()

    scenes = args.scenes or sorted(f[:-4] for f in os.listdir(SCENES) if f.endswith(".xml"))
    extra = {}
    if args.dog is not None:
        extra["dog"] = dog_scene(args.dynadog, args.dog, args.dog_ref_spp, args.ref_variant)
        scenes = scenes + ["dog"]
    exe = args.dynadog
    have_dynadog = os.path.exists(exe)
    if not have_dynadog:
        print(f"note: {exe} not found (cargo build --release); dynadog columns stay empty")

    results = []
    tmp = tempfile.mkdtemp(prefix="dynadog-bench-")
    head = f"{'scene':18s} {'dynadog s':>9s} {'MSE':>9s}"
    for v in args.variants:
        head += f" | {v + ' s':>16s} {'MSE':>9s} {'eff':>7s} {'90% CI':>12s} {'eff min t':>9s} {'eff l+r':>7s}"
    print(head)
    print("-" * len(head))
    for scene in scenes:
        if scene in extra:
            path, ref_folder = extra[scene]
            ref, ref_var = reference(scene, ref_folder)
        else:
            path = os.path.join(SCENES, scene + ".xml")
            ref, ref_var = reference(scene)
        row = {"scene": scene, "spp": args.spp}
        line = f"{scene:18s}"
        seeds = [args.seed + k for k in range(max(1, args.seeds))]

        def measure(render, name):
            """Mean time and MSE over the seeds, or the first error. `render` returns (time,
            time of load + render only)."""
            times, stage_times, mses = [], [], []
            for sd in seeds:
                out = os.path.join(tmp, f"{scene}.{name}.{sd}.exr")
                t, err = render(out, sd)
                if err:
                    return None, None, err
                t, t_stages = t
                times.append(t)
                stage_times.append(t_stages)
                mses.append(mse(read_rgb(out), ref, ref_var))
            row[f"{name}_times"], row[f"{name}_stage_times"], row[f"{name}_mses"] = times, stage_times, mses
            return float(np.mean(times)), float(np.mean(mses)), None

        if have_dynadog:
            t, m, err = measure(lambda out, sd: run_dynadog(exe, path, args.spp, sd, out, args.backend), "dynadog")
            if err:
                row["dynadog_error"] = err
                line += f" {'error':>9s} {'':>9s}"
            else:
                row["dynadog_time"], row["dynadog_mse"] = t, m
                line += f" {t:9.2f} {m:9.2e}"
        else:
            line += f" {'-':>9s} {'-':>9s}"
        for v in args.variants:
            t, m, err = measure(lambda out, sd: run_mitsuba(v, path, args.spp, sd, out, args.warmup), v)
            if err:
                row[f"{v}_error"] = err
                line += f" | {'unavailable':>16s} {'':>9s} {'':>7s} {'':>12s} {'':>9s} {'':>7s}"
                continue
            row[f"{v}_time"], row[f"{v}_mse"] = t, m
            eff, ci, eff_min, eff_lr = "", "", "", ""
            if "dynadog_time" in row:
                row[f"{v}_eff"] = (t * m) / (row["dynadog_time"] * row["dynadog_mse"])
                eff = f"{row[f'{v}_eff']:7.2f}"
                pairs = lambda name: list(zip(row[f"{name}_times"], row[f"{name}_mses"]))  # noqa: E731
                lo, hi = bootstrap_eff(pairs("dynadog"), pairs(v))
                row[f"{v}_eff_ci90"] = [lo, hi]
                ci = f"{lo:.2f}-{hi:.2f}"
                # The fastest render of each, for the time: interference from other work on
                # the machine only ever adds time, so minima drift less between runs.
                t_min = min(row[f"{v}_times"]) / min(row["dynadog_times"])
                row[f"{v}_eff_min_time"] = t_min * m / row["dynadog_mse"]
                eff_min = f"{row[f'{v}_eff_min_time']:9.2f}"
                # Like for like: dynadog's load + render, without process start-up and the
                # EXR write, as Mitsuba is timed (load_file + render, after the import).
                t_lr = float(np.mean(row["dynadog_stage_times"]))
                row[f"{v}_eff_load_render"] = (t * m) / (t_lr * row["dynadog_mse"])
                eff_lr = f"{row[f'{v}_eff_load_render']:7.2f}"
            line += f" | {t:16.2f} {m:9.2e} {eff:>7s} {ci:>12s} {eff_min:>9s} {eff_lr:>7s}"
        print(line, flush=True)
        results.append(row)

    for v in args.variants:
        effs = [r[f"{v}_eff"] for r in results if f"{v}_eff" in r]
        if effs:
            mins = [r[f"{v}_eff_min_time"] for r in results if f"{v}_eff" in r]
            lrs = [r[f"{v}_eff_load_render"] for r in results if f"{v}_eff" in r]
            geo = lambda xs: float(np.exp(np.mean(np.log(xs))))  # noqa: E731
            print(
                f"geometric mean efficiency vs {v}: {geo(effs):.2f} over {len(effs)} scenes "
                f"({geo(mins):.2f} from the fastest renders, {geo(lrs):.2f} from load + render)"
            )
        errs = {r["scene"]: r[f"{v}_error"] for r in results if f"{v}_error" in r}
        if errs:
            print(f"{v} failed on {len(errs)} scenes; first error: {next(iter(errs.values()))}")
    errs = {r["scene"]: r["dynadog_error"] for r in results if "dynadog_error" in r}
    for s, e in errs.items():
        print(f"dynadog failed on {s}: {e}")
    print(
        f"times and MSEs are means over {max(1, args.seeds)} seeds; 90% CI: bootstrap over the seeds; "
        "eff min t: with each renderer's fastest render as its time (the CI covers seeds, not the machine). "
        "eff = (t_mitsuba * MSE_mitsuba) / (t_dynadog * MSE_dynadog), > 1: dynadog more efficient; "
        "t_dynadog is the whole process (start-up, load, render, EXR write), except in eff l+r, which "
        "takes dynadog's own load + render times, the stages Mitsuba is timed for. "
        "JIT variants include compilation unless --warmup."
    )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
