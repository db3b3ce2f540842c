#!/usr/bin/env python3
"""Checks a generated dataset's coco.json with pycocotools, the way a user would load it.

Usage: python tests/coco/check_coco.py DATASET_DIR

DATASET_DIR holds coco.json, images/ID.png and masks/ID.png (8-bit grey coverage). Every
annotation's mask must decode to exactly the coverage thresholded at 0.5 (pixel >= 128), since
that is how the generator makes it; area and bbox must agree with the mask; keypoints must match
the category's schema and visible ones must lie in the image. Prints a one-line summary and exits
0, or prints each failure and exits 1.
"""

import contextlib
import io
import sys
from pathlib import Path

import numpy as np
from PIL import Image
from pycocotools import mask as mask_utils
from pycocotools.coco import COCO

# The coverage value from which a mask pixel counts as inside (0.5 of 255, rounded up).
THRESHOLD = 128
# Failures printed before the rest are only counted, so a systematic bug stays readable.
MAX_REPORTED = 30


def check(root):
    failures = []
    path = root / "coco.json"
    try:
        # pycocotools prints progress to stdout; keep stdout for the verdict.
        with contextlib.redirect_stdout(io.StringIO()):
            coco = COCO(str(path))
    except Exception as e:  # any failure to load is the finding
        return None, [f"{path}: pycocotools cannot load it: {type(e).__name__}: {e}"]

    cats = coco.cats
    for cid, cat in cats.items():
        n = len(cat.get("keypoints", []))
        for bone in cat.get("skeleton", []):
            if len(bone) != 2 or not all(1 <= j <= n for j in bone):
                failures.append(f"category {cid}: skeleton bone {bone} is not a 1-based pair of {n} keypoints")

    for img_id, img in coco.imgs.items():
        file = root / img["file_name"]
        if not file.is_file():
            failures.append(f"image {img_id}: {file} does not exist")
            continue
        with Image.open(file) as im:
            size = im.size
        if size != (img["width"], img["height"]):
            failures.append(
                f"image {img_id}: {file} is {size[0]} x {size[1]}, coco.json says {img['width']} x {img['height']}"
            )

    masks = {}
    for ann_id, ann in coco.anns.items():
        where = f"annotation {ann_id}"
        img = coco.imgs.get(ann["image_id"])
        if img is None:
            failures.append(f"{where}: image {ann['image_id']} is not in coco.json")
            continue
        cat = cats.get(ann.get("category_id"))
        if cat is None:
            failures.append(f"{where}: category {ann.get('category_id')} is not in coco.json")
            continue
        h, w = img["height"], img["width"]
        if ann.get("iscrowd", 0) != 0:
            failures.append(f"{where}: iscrowd is {ann['iscrowd']}, expected 0")
        seg = ann.get("segmentation")
        if not isinstance(seg, dict) or list(seg.get("size", [])) != [h, w]:
            failures.append(f"{where}: segmentation is not an RLE of size [{h}, {w}]")
            continue

        stem = Path(img["file_name"]).stem
        mask_file = root / "masks" / f"{stem}.png"
        if stem not in masks:
            if not mask_file.is_file():
                failures.append(f"{where}: {mask_file} does not exist")
                continue
            with Image.open(mask_file) as im:
                if im.mode != "L":
                    failures.append(f"{where}: {mask_file} is mode {im.mode}, expected 8-bit grey (L)")
                    continue
                masks[stem] = np.asarray(im) >= THRESHOLD
        expected = masks[stem]
        if expected.shape != (h, w):
            failures.append(f"{where}: {mask_file} is {expected.shape[1]} x {expected.shape[0]}, image is {w} x {h}")
            continue

        try:
            rle = coco.annToRLE(ann)
            got = coco.annToMask(ann).astype(bool)
        except Exception as e:
            failures.append(f"{where}: pycocotools cannot decode the segmentation: {type(e).__name__}: {e}")
            continue
        if got.shape != expected.shape or not np.array_equal(got, expected):
            diff = int(np.count_nonzero(got != expected)) if got.shape == expected.shape else "all"
            failures.append(f"{where}: mask differs from {mask_file} >= {THRESHOLD} in {diff} pixels")
        if ann.get("area") != int(expected.sum()):
            failures.append(f"{where}: area is {ann.get('area')}, the mask has {int(expected.sum())} pixels")
        box = mask_utils.toBbox(rle).tolist()
        if len(ann.get("bbox", [])) != 4 or not np.allclose(ann["bbox"], box, rtol=0, atol=1e-3):
            failures.append(f"{where}: bbox is {ann.get('bbox')}, toBbox of the mask is {box}")

        names = cat.get("keypoints", [])
        kps = ann.get("keypoints", [])
        if len(kps) != 3 * len(names):
            failures.append(f"{where}: {len(kps)} keypoint numbers, expected 3 x {len(names)}")
            continue
        labelled = 0
        for j, name in enumerate(names):
            x, y, v = kps[3 * j : 3 * j + 3]
            if v not in (0, 1, 2):
                failures.append(f"{where}: keypoint {name} has visibility {v}")
            if v > 0:
                labelled += 1
            # Continuous pixel coordinates: the image spans [0, w) x [0, h).
            if v == 2 and not (0 <= x < w and 0 <= y < h):
                failures.append(f"{where}: visible keypoint {name} at ({x}, {y}) is outside the {w} x {h} image")
        if ann.get("num_keypoints") != labelled:
            failures.append(f"{where}: num_keypoints is {ann.get('num_keypoints')}, {labelled} have v > 0")
    return coco, failures


def main():
    if len(sys.argv) != 2:
        print("usage: check_coco.py DATASET_DIR", file=sys.stderr)
        return 2
    coco, failures = check(Path(sys.argv[1]))
    if failures:
        for f in failures[:MAX_REPORTED]:
            print(f)
        if len(failures) > MAX_REPORTED:
            print(f"... and {len(failures) - MAX_REPORTED} more")
        print(f"coco.json: {len(failures)} problem(s)")
        return 1
    print(f"coco.json: {len(coco.imgs)} images, {len(coco.anns)} annotations, all masks match")
    return 0


if __name__ == "__main__":
    sys.exit(main())
