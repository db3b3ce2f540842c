"""How closely `dynadog eval` rasterises COCO polygons compared with pycocotools.

Draws 60 random star-shaped polygons on 200 x 150 images, rasterises each with pycocotools
(frPyObjects + decode, as annToMask does) into a mask PNG used as the prediction, writes the
polygons as a COCO ground-truth file, and scores the masks against it with `dynadog eval
--binarize fixed`: IoU 1 would mean identical rasters.

    python3 -m venv /tmp/v && /tmp/v/bin/pip install -r tests/coco/requirements.txt
    cargo build --release && /tmp/v/bin/python tests/coco/polygons_vs_pycocotools.py
"""

import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image
from pycocotools import mask as coco_mask

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
W, H, COUNT = 200, 150, 60


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "dynadog")
    rng = np.random.default_rng(1)
    with tempfile.TemporaryDirectory() as tmp:
        pred = os.path.join(tmp, "pred")
        os.makedirs(pred)
        images, annotations = [], []
        for i in range(COUNT):
            n = int(rng.integers(3, 12))
            cx, cy = rng.uniform(20, 180), rng.uniform(20, 130)
            angles = np.sort(rng.uniform(0, 2 * math.pi, n))
            radii = rng.uniform(5, 60, n)
            xy = []
            for a, r in zip(angles, radii):
                xy += [float(cx + r * math.cos(a)), float(cy + r * math.sin(a))]
            m = coco_mask.decode(coco_mask.merge(coco_mask.frPyObjects([xy], H, W)))
            Image.fromarray((m * 255).astype(np.uint8)).save(os.path.join(pred, f"p{i:02}.png"))
            images.append({"id": i, "file_name": f"p{i:02}.jpg", "width": W, "height": H})
            annotations.append({"id": i, "image_id": i, "category_id": 18, "segmentation": [xy], "iscrowd": 0})
        gt = os.path.join(tmp, "gt.json")
        with open(gt, "w") as f:
            json.dump({"images": images, "annotations": annotations, "categories": [{"id": 18, "name": "dog"}]}, f)
        out = os.path.join(tmp, "eval.json")
        cmd = [exe, "eval", "--quiet", "--pred", pred, "--gt", gt, "--binarize", "fixed", "--threshold", "0.5"]
        subprocess.run(cmd + ["--json", out], check=True)
        with open(out) as f:
            r = json.load(f)
        worst = min(r["per_image"], key=lambda p: p["scores"]["iou"])
        size = worst["confusion"]["tp"] + worst["confusion"]["fn"]
        print(f"{COUNT} polygons: pooled IoU {r['pooled']['iou']:.4f}, mean {r['mean']['iou']:.4f}, "
              f"worst {worst['scores']['iou']:.3f} ({worst['stem']}, {size} pixels in pycocotools' mask)")


if __name__ == "__main__":
    main()
