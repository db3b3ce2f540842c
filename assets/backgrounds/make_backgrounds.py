#!/usr/bin/env python3
"""Rebuilds the bundled background photos from Debian's lomiri-wallpapers-16.04 package.

    apt-get install -y lomiri-wallpapers-16.04
    python3 -m venv /tmp/bgvenv && /tmp/bgvenv/bin/pip install pillow
    /tmp/bgvenv/bin/python assets/backgrounds/make_backgrounds.py /usr/share/backgrounds

Each chosen photo is downscaled so that its longer side is 960 px and written as a baseline JPEG
at quality 85 with no metadata, next to this script (or into --out). The same source and the same
Pillow build give the same bytes, so rerunning it leaves git clean.

The list below is the selection, not the package: friends_by_Aitzol_Berasategi.jpg shows dogs
(a background with a real dog in it would be a mislabelled training image), umang_by_Abhishek_Mudgal.jpg
is an abstract gradient rather than a photograph, and the CC-BY-SA-4.0 photos are left out so that
every bundled file is CC-BY-4.0 or CC0-1.0 (no share-alike terms on the images composited over them).
ATTRIBUTION.md beside this script credits each one as the package's copyright file does.
"""

import argparse
import pathlib
import sys

from PIL import Image, ImageOps

# The longer side of every output, in pixels.
LONG_SIDE = 960
QUALITY = 85

# Source file names in /usr/share/backgrounds, in the order they are written.
PHOTOS = [
    "aitzgorri_by_Aitzol_Berasategi.jpg",
    "life_by_Aitzol_Berasategi.jpg",
    "picosdeeuropa_by_Aitzol_Berasategi.jpg",
    "Picture_0B_by_freespace.jpg",
    "Picture_1A_by_freespace.jpg",
    "seeding_by_Clements_Engelhardt.jpg",
    "sunset_by_Aitzol_Berasategi.jpg",
    "Wine_by_Jakkub_Mede.jpg",
]


def downscaled(img: Image.Image) -> Image.Image:
    """The image turned upright, in RGB, with its longer side LONG_SIDE (never upscaled)."""
    img = ImageOps.exif_transpose(img).convert("RGB")
    w, h = img.size
    scale = LONG_SIDE / max(w, h)
    if scale >= 1.0:
        return img
    # Rounded, not truncated, so the aspect ratio is kept as closely as integers allow.
    size = (max(1, round(w * scale)), max(1, round(h * scale)))
    # reducing_gap=None: one Lanczos pass over the full image, without a cheaper box pre-reduction.
    return img.resize(size, Image.Resampling.LANCZOS, reducing_gap=None)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=pathlib.Path, help="folder holding the package's photos")
    parser.add_argument(
        "--out",
        type=pathlib.Path,
        default=pathlib.Path(__file__).resolve().parent,
        help="where to write the copies (default: beside this script)",
    )
    args = parser.parse_args()

    missing = [name for name in PHOTOS if not (args.source / name).is_file()]
    if missing:
        print(f"error: {args.source}: missing {', '.join(missing)}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    for name in PHOTOS:
        with Image.open(args.source / name) as img:
            small = downscaled(img)
        dest = args.out / name
        # No exif/icc: the sources carry none worth keeping, and metadata would only add bytes.
        small.save(dest, "JPEG", quality=QUALITY, optimize=True, progressive=False, subsampling="4:2:0")
        print(f"{dest}: {small.size[0]}x{small.size[1]}, {dest.stat().st_size} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
