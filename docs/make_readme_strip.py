"""Compose docs/readme_strip.png, the picture at the top of the README.

Each column is one generated sample: the composite, its silhouette mask, and the
StanfordExtra-24 keypoints of its label file drawn over the composite (green where
visible, red where occluded; keypoints out of frame are not drawn).

Needs Pillow and numpy (PyPI), e.g. in a virtualenv:

    python3 -m venv /tmp/strip-venv && /tmp/strip-venv/bin/pip install pillow numpy
    cargo run --release -- generate --out /tmp/strip --count 8 --quiet
    /tmp/strip-venv/bin/python docs/make_readme_strip.py /tmp/strip docs/readme_strip.png

The README's strip is samples 0, 2, 3, 6 and 7 of that run (the defaults, seed 0).
"""

import argparse
import json
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

GREEN = (40, 220, 60)
RED = (235, 40, 40)
GAP = 4
BACKDROP = (255, 255, 255)


def keypoint_panel(image: Image.Image, label: dict, convention: str, scale: float) -> Image.Image:
    """The (already scaled) composite with the keypoints drawn as dots with a dark rim."""
    panel = image.copy()
    draw = ImageDraw.Draw(panel)
    radius = 3.2
    for kp in label["keypoints"][convention]:
        if kp["visibility"] == 0:
            continue
        x, y = (c * scale for c in kp["pixel"])
        colour = GREEN if kp["visibility"] == 2 else RED
        draw.ellipse(
            [x - radius, y - radius, x + radius, y + radius],
            fill=colour,
            outline=(0, 0, 0),
            width=1,
        )
    return panel


def column(dataset: Path, sample_id: int, convention: str, scale: float) -> list[Image.Image]:
    """The three panels of one sample, scaled."""
    label = json.loads((dataset / "labels" / f"{sample_id:06d}.json").read_text())
    image = Image.open(dataset / label["files"]["image"]).convert("RGB")
    size = (round(image.width * scale), round(image.height * scale))
    image = image.resize(size, Image.Resampling.LANCZOS)
    mask = Image.open(dataset / label["files"]["mask"]).convert("L")
    mask = np.asarray(mask.resize(size, Image.Resampling.LANCZOS))
    mask_rgb = Image.fromarray(np.repeat(mask[:, :, None], 3, axis=2))
    return [image, mask_rgb, keypoint_panel(image, label, convention, scale)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset", type=Path, help="a folder written by dynadog generate")
    parser.add_argument("out", type=Path, help="the PNG (or JPEG) to write")
    parser.add_argument("--ids", default="0,2,3,6,7", help="sample ids, comma-separated")
    parser.add_argument("--scale", type=float, default=0.5, help="panel size / image size")
    parser.add_argument("--keypoints", default="stanford_extra", help="keypoint convention")
    args = parser.parse_args()

    ids = [int(i) for i in args.ids.split(",")]
    columns = [column(args.dataset, i, args.keypoints, args.scale) for i in ids]
    w, h = columns[0][0].size
    strip = Image.new("RGB", (len(ids) * w + (len(ids) - 1) * GAP, 3 * h + 2 * GAP), BACKDROP)
    for c, panels in enumerate(columns):
        for r, panel in enumerate(panels):
            strip.paste(panel, (c * (w + GAP), r * (h + GAP)))
    if args.out.suffix.lower() in (".jpg", ".jpeg"):
        strip.save(args.out, quality=88, optimize=True)
    else:
        strip.save(args.out, optimize=True)
    print(f"{args.out}: {strip.width} x {strip.height}, {args.out.stat().st_size / 1024:.0f} KB")


if __name__ == "__main__":
    main()
