//! Drawing labels on images (contact sheets, the report's gallery): text in a 5 x 7 pixel
//! font of capitals, digits and a few signs, drawn at twice its size with a light halo so it
//! reads on any background; discs and lines; the pasting of tiles into a sheet.

/// Copies an RGB8 tile of `tw x th` into an RGB8 sheet `sheet_width` wide, its top-left
/// corner at pixel (x, y).
pub fn paste_tile(sheet: &mut [u8], sheet_width: u32, tile: &[u8], tw: u32, th: u32, x: u32, y: u32) {
    let row = (tw * 3) as usize;
    for ty in 0..th {
        let dst = (((y + ty) * sheet_width + x) * 3) as usize;
        let src = (ty * tw * 3) as usize;
        sheet[dst..dst + row].copy_from_slice(&tile[src..src + row]);
    }
}

/// Rows of a glyph, top first; bit 4 is the leftmost pixel.
fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_uppercase() {
        'A' => [0x0e, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11],
        'B' => [0x1e, 0x11, 0x11, 0x1e, 0x11, 0x11, 0x1e],
        'C' => [0x0e, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0e],
        'D' => [0x1e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1e],
        'E' => [0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x1f],
        'F' => [0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x10],
        'G' => [0x0e, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0f],
        'H' => [0x11, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11],
        'I' => [0x0e, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0c],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1f],
        'M' => [0x11, 0x1b, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e],
        'P' => [0x1e, 0x11, 0x11, 0x1e, 0x10, 0x10, 0x10],
        'Q' => [0x0e, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0d],
        'R' => [0x1e, 0x11, 0x11, 0x1e, 0x14, 0x12, 0x11],
        'S' => [0x0f, 0x10, 0x10, 0x0e, 0x01, 0x01, 0x1e],
        'T' => [0x1f, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0a, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0a],
        'X' => [0x11, 0x11, 0x0a, 0x04, 0x0a, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x0a, 0x04, 0x04, 0x04, 0x04],
        'Z' => [0x1f, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1f],
        '0' => [0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e],
        '1' => [0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e],
        '2' => [0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f],
        '3' => [0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e],
        '4' => [0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02],
        '5' => [0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e],
        '6' => [0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e],
        '7' => [0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e],
        '9' => [0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c],
        '+' => [0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00],
        '-' => [0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c],
        ':' => [0x00, 0x0c, 0x0c, 0x00, 0x0c, 0x0c, 0x00],
        '_' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1f],
        _ => [0; 7],
    }
}

/// Draws `text` into an RGB8 image of `width x height` with its top-left corner at (x, y):
/// at twice the font's size where it fits the width, else at its own size, clipped.
pub fn draw_text(img: &mut [u8], width: u32, height: u32, x: u32, y: u32, text: &str, colour: [u8; 3]) {
    let chars = text.chars().count() as u32;
    let scale: u32 = if x + chars * 12 <= width { 2 } else { 1 };
    let mut put = |px: i64, py: i64, c: [u8; 3]| {
        if px >= 0 && py >= 0 && (px as u32) < width && (py as u32) < height {
            let i = ((py as u32 * width + px as u32) * 3) as usize;
            img[i..i + 3].copy_from_slice(&c);
        }
    };
    for pass in 0..2 {
        for (k, ch) in text.chars().enumerate() {
            let g = glyph(ch);
            let gx = x as i64 + (k as i64) * 6 * scale as i64;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) == 0 {
                        continue;
                    }
                    for sy in 0..scale as i64 {
                        for sx in 0..scale as i64 {
                            let (px, py) = (gx + col * scale as i64 + sx, y as i64 + row as i64 * scale as i64 + sy);
                            if pass == 0 {
                                // The halo first, then the glyph over it.
                                for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                                    put(px + dx, py + dy, [245, 245, 245]);
                                }
                            } else {
                                put(px, py, colour);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// A filled disc of radius `r` with a dark rim, centred at (cx, cy) of an RGB8 image.
pub fn disc(img: &mut [u8], w: u32, h: u32, cx: f32, cy: f32, r: f32, colour: [u8; 3]) {
    let rim = r + 1.0;
    let (x0, x1) = ((cx - rim).floor().max(0.0) as u32, ((cx + rim).ceil() as u32).min(w));
    let (y0, y1) = ((cy - rim).floor().max(0.0) as u32, ((cy + rim).ceil() as u32).min(h));
    for y in y0..y1 {
        for x in x0..x1 {
            let d = ((x as f32 + 0.5 - cx).powi(2) + (y as f32 + 0.5 - cy).powi(2)).sqrt();
            let c = if d <= r {
                colour
            } else if d <= rim {
                [0, 0, 0]
            } else {
                continue;
            };
            let i = ((y * w + x) * 3) as usize;
            img[i..i + 3].copy_from_slice(&c);
        }
    }
}

/// A line of `width` pixels from (x0, y0) to (x1, y1) on an RGB8 image, blended with `alpha`:
/// every pixel whose centre lies within width / 2 of the segment.
#[allow(clippy::too_many_arguments)]
pub fn line(img: &mut [u8], w: u32, h: u32, from: [f32; 2], to: [f32; 2], width: f32, colour: [u8; 3], alpha: f32) {
    let r = width / 2.0;
    let (lo_x, hi_x) = (from[0].min(to[0]) - r, from[0].max(to[0]) + r);
    let (lo_y, hi_y) = (from[1].min(to[1]) - r, from[1].max(to[1]) + r);
    let (x0, x1) = (lo_x.floor().max(0.0) as u32, (hi_x.ceil().max(0.0) as u32).min(w));
    let (y0, y1) = (lo_y.floor().max(0.0) as u32, (hi_y.ceil().max(0.0) as u32).min(h));
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let len2 = dx * dx + dy * dy;
    for y in y0..y1 {
        for x in x0..x1 {
            let (px, py) = (x as f32 + 0.5 - from[0], y as f32 + 0.5 - from[1]);
            let t = if len2 > 0.0 { ((px * dx + py * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let (ex, ey) = (px - t * dx, py - t * dy);
            if ex * ex + ey * ey <= r * r {
                let i = ((y * w + x) * 3) as usize;
                for k in 0..3 {
                    img[i + k] = (img[i + k] as f32 * (1.0 - alpha) + colour[k] as f32 * alpha).round() as u8;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_marks_pixels_and_stays_inside_the_image() {
        let (w, h) = (60, 20);
        let mut img = vec![0u8; (w * h * 3) as usize];
        draw_text(&mut img, w, h, 2, 2, "A1-", [200, 0, 0]);
        assert!(img.chunks(3).any(|p| p == [200, 0, 0]));
        // Clipped at the edges without panicking.
        draw_text(&mut img, w, h, 55, 15, "WIDE TEXT", [1, 2, 3]);
        assert!(glyph('a') == glyph('A') && glyph('?') == [0; 7]);
    }
}
