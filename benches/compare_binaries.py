#!/usr/bin/env python3
"""Speed of one dynadog build against another on the test scenes: is a change faster?

Not a test: a measurement to run by hand, on an otherwise idle machine.

    cp target/release/dynadog /tmp/dynadog-before     # before the change
    cargo build --release                              # after it
    .venv/bin/python benches/compare_binaries.py /tmp/dynadog-before target/release/dynadog
    .venv/bin/python benches/compare_binaries.py OLD NEW --spp 1024 --pairs 8 mesh_normals cbox

(the virtualenv of compare_mitsuba.py, whose render call this shares).

For each scene both binaries render `tests/scenes/SCENE.xml` at the same spp (wall-clock of the
whole process) in ABBA order, `--pairs` times: old then new, then new then old, and so on, so
that a drift of the machine's speed during the run falls on both alike. It prints the speedup
of the fastest renders (other work on the machine only ever adds time) and the median of the
per-pair ratios; when the two disagree by more than a few percent, the machine was too noisy
for the difference being measured: run more pairs or more spp. Both builds render the same
seed, so their images can be compared for identity with `cmp` (a change meant to keep images
byte-identical should), which `--check-identical` does at 16 spp.
"""

import argparse
import filecmp
import os
import statistics
import sys
import tempfile

from compare_mitsuba import SCENES, run_dynadog


def render(exe, scene, spp, out):
    """Wall-clock seconds of one whole render process (seed 0); exits with the renderer's error
    if it fails."""
    times, err = run_dynadog(exe, os.path.join(SCENES, scene + ".xml"), spp, 0, out)
    if err:
        sys.exit(f"{exe} failed on {scene}: {err}")
    return times[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old", help="the dynadog binary before the change")
    ap.add_argument("new", help="the dynadog binary after it")
    ap.add_argument("scenes", nargs="*", help="scene names (default: every tests/scenes/*.xml)")
    ap.add_argument("--spp", type=int, default=256, help="samples per pixel (default 256)")
    ap.add_argument("--pairs", type=int, default=6, help="renders per binary and scene (default 6)")
    ap.add_argument(
        "--check-identical", action="store_true", help="also say whether the 16 spp EXRs are byte-identical"
    )
    args = ap.parse_intermixed_args()
    for exe in (args.old, args.new):
        if not os.access(exe, os.X_OK):
            sys.exit(f"{exe}: not an executable")
    scenes = args.scenes or sorted(f[:-4] for f in os.listdir(SCENES) if f.endswith(".xml"))
    tmp = tempfile.mkdtemp(prefix="dynadog-ab-")
    out = os.path.join(tmp, "out.exr")
    head = f"{'scene':18s} {'old s':>7s} {'new s':>7s} {'speedup (min)':>14s} {'(median pair)':>14s}"
    print(head + (" identical" if args.check_identical else ""))
    for scene in scenes:
        old_t, new_t, ratios = [], [], []
        for k in range(args.pairs):
            if k % 2 == 0:
                a = render(args.old, scene, args.spp, out)
                b = render(args.new, scene, args.spp, out)
            else:
                b = render(args.new, scene, args.spp, out)
                a = render(args.old, scene, args.spp, out)
            old_t.append(a)
            new_t.append(b)
            ratios.append(a / b)
        speedup = min(old_t) / min(new_t)
        line = f"{scene:18s} {min(old_t):7.3f} {min(new_t):7.3f} {speedup:14.3f} {statistics.median(ratios):14.3f}"
        if args.check_identical:
            a, b = os.path.join(tmp, "a.exr"), os.path.join(tmp, "b.exr")
            render(args.old, scene, 16, a)
            render(args.new, scene, 16, b)
            line += f" {'yes' if filecmp.cmp(a, b, shallow=False) else 'no':>9s}"
        print(line, flush=True)


if __name__ == "__main__":
    main()
