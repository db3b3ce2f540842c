#!/usr/bin/env bash
# Writes the report of a dataset and renders it in headless Chromium (Debian's `chromium`),
# then checks that the screenshot is a page of charts and pictures, not a blank or an error
# page: many distinct colours, and the gallery's pictures present.
#
#   bash tests/report/render_in_chromium.sh DATASET_DIR SCREENSHOT.png [PYTHON_WITH_PILLOW]
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset="$1"
shot="$2"
python="${3:-python3}"
html="${shot%.png}.html"
cargo run --release --quiet -- report "$dataset" --real assets/backgrounds -o "$html" --quiet
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1280,9000 \
    --screenshot="$shot" "file://$(realpath "$html")" >/dev/null 2>&1
"$python" - "$shot" <<'PY'
import sys
from PIL import Image
im = Image.open(sys.argv[1]).convert("RGB")
w, h = im.size
colours = len(im.resize((w // 2, h // 2)).getcolors(1 << 24))
non_white_rows = sum(1 for y in range(0, h, 10) if any(sum(im.getpixel((x, y))) < 600 for x in range(0, w, 8)))
print(f"report screenshot {w}x{h}: {colours} distinct colours, {non_white_rows} of {h // 10} sampled rows drawn")
if colours < 2000 or non_white_rows < h // 40:
    sys.exit("the report did not render: the screenshot is nearly blank")
PY
