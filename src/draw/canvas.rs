//! Marks on an RGB8 picture (discs, lines) and the pasting of tiles into a sheet. Pictures are
//! row-major `[r, g, b, r, g, b, ...]` of `width x height` pixels; what falls outside is clipped.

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

    fn pixel(img: &[u8], w: u32, x: u32, y: u32) -> [u8; 3] {
        let i = ((y * w + x) * 3) as usize;
        [img[i], img[i + 1], img[i + 2]]
    }

    #[test]
    fn a_tile_lands_at_its_corner() {
        let (w, h) = (6, 5);
        let mut sheet = vec![0u8; (w * h * 3) as usize];
        let tile: Vec<u8> = (0..2 * 2 * 3).map(|i| i as u8 + 1).collect();
        paste_tile(&mut sheet, w, &tile, 2, 2, 3, 1);
        assert_eq!(pixel(&sheet, w, 3, 1), [1, 2, 3]);
        assert_eq!(pixel(&sheet, w, 4, 2), [10, 11, 12]);
        assert_eq!(pixel(&sheet, w, 2, 1), [0, 0, 0]);
        assert_eq!(sheet.iter().filter(|&&v| v != 0).count(), tile.len());
    }

    #[test]
    fn a_disc_has_its_colour_inside_a_dark_rim_and_clips_at_the_edges() {
        let (w, h) = (20, 20);
        let mut img = vec![128u8; (w * h * 3) as usize];
        disc(&mut img, w, h, 10.0, 10.0, 3.0, [0, 200, 0]);
        assert_eq!(pixel(&img, w, 10, 10), [0, 200, 0]);
        assert_eq!(pixel(&img, w, 13, 10), [0, 0, 0]);
        assert_eq!(pixel(&img, w, 16, 10), [128, 128, 128]);
        disc(&mut img, w, h, 0.0, 19.5, 4.0, [9, 9, 9]);
        assert_eq!(pixel(&img, w, 0, 19), [9, 9, 9]);
    }

    #[test]
    fn a_line_blends_the_pixels_within_half_its_width() {
        let (w, h) = (20, 10);
        let mut img = vec![0u8; (w * h * 3) as usize];
        line(&mut img, w, h, [2.0, 5.0], [18.0, 5.0], 2.0, [200, 100, 0], 0.5);
        assert_eq!(pixel(&img, w, 10, 4), [100, 50, 0]);
        assert_eq!(pixel(&img, w, 10, 5), [100, 50, 0]);
        assert_eq!(pixel(&img, w, 10, 7), [0, 0, 0]);
        assert_eq!(pixel(&img, w, 0, 5), [0, 0, 0]);
    }
}
