//! The legend band of heatmaps: a caption, the colour bar and its numbers, drawn into the image
//! so that a saved PNG explains itself. Text uses the public-domain 8×8 bitmap font of the
//! `font8x8` crate.

use super::shade::fmt_number;
use super::{Colormap, Picture};

/// Height of the band below a heatmap.
pub const LEGEND_HEIGHT: u32 = 40;
/// Background of the band.
pub const LEGEND_BACKGROUND: [u8; 4] = [16, 16, 20, 255];
/// Colour of its text.
pub const LEGEND_TEXT: [u8; 4] = [235, 235, 235, 255];
/// Margin left and right of the bar, in pixels.
pub const BAR_MARGIN: u32 = 8;
/// Rows of the colour bar within the band.
pub const BAR_ROWS: std::ops::Range<u32> = 16..26;

/// Draw the band starting at row `top`: `caption`, the bar from 0 to `max`, and the numbers
/// 0, max/2 and max (the last marked `>=` since larger values saturate).
pub fn draw_legend(pic: &mut Picture, top: u32, colormap: Colormap, max: f32, caption: &str) {
    let w = pic.width;
    for y in top..pic.height {
        for x in 0..w {
            pic.set(x, y, LEGEND_BACKGROUND);
        }
    }
    draw_text(pic, BAR_MARGIN, top + 4, caption);
    let bar = w.saturating_sub(2 * BAR_MARGIN).max(1);
    for x in 0..bar {
        let c = colormap.color(x as f32 / (bar - 1).max(1) as f32);
        for y in BAR_ROWS {
            pic.set(BAR_MARGIN + x, top + y, c);
        }
    }
    let labels = [(0.0, "0".to_string()), (0.5, fmt_number(max / 2.0)), (1.0, format!(">={}", fmt_number(max)))];
    for (at, text) in labels {
        let width = 8 * text.len() as u32;
        let centre = BAR_MARGIN + (at * (bar - 1) as f32) as u32;
        let x = centre.saturating_sub(width / 2).min(w.saturating_sub(width));
        draw_text(pic, x, top + 29, &text);
    }
}

/// Draw ASCII text with its top-left corner at (x, y), clipped to the picture.
pub fn draw_text(pic: &mut Picture, x: u32, y: u32, text: &str) {
    for (k, ch) in text.chars().enumerate() {
        let glyph = font8x8::legacy::BASIC_LEGACY.get(ch as usize).copied().unwrap_or([0; 8]);
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits >> col & 1 == 1 {
                    pic.set(x + 8 * k as u32 + col, y + row as u32, LEGEND_TEXT);
                }
            }
        }
    }
}
