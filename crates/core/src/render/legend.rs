//! The legend band of heatmaps and depth images: a caption, the colour bar and its numbers,
//! drawn into the image so that a saved PNG explains itself. Text uses the public-domain 8×8
//! bitmap font of the `font8x8` crate.

use super::shade::{HeatScale, depth_grey, fmt_number};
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

/// Draw a heatmap's band starting at row `top`: `caption`, the bar from 0 to `max`, and the
/// numbers 0, max/2 and max (the last marked `>=` since larger values saturate).
pub fn draw_legend(pic: &mut Picture, top: u32, colormap: Colormap, max: f32, caption: &str) {
    let labels = ["0".to_string(), fmt_number(max / 2.0), format!(">={}", fmt_number(max))];
    draw_band(pic, top, caption, |f| colormap.color(f), &labels);
}

/// Draw a depth image's band starting at row `top`: the grey ramp of [`depth_grey`] from the
/// nearest hit (left) to the farthest (right), with their distances from the eye; `None`
/// when nothing was hit.
pub fn draw_depth_legend(pic: &mut Picture, top: u32, range: Option<(f32, f32)>) {
    let Some((near, far)) = range else {
        draw_band(pic, top, "depth: nothing hit", |_| LEGEND_BACKGROUND, &[]);
        return;
    };
    let caption =
        *fit(pic.width, &["distance from the eye, near (light) to far (dark)", "distance from the eye", "distance"]);
    let labels = [near, (near + far) / 2.0, far].map(fmt_number);
    draw_band(pic, top, caption, |f| depth_grey(1.0 - f), &labels);
}

/// The heatmap caption: what is counted, its mean over the frame, and what the top colour
/// stands for, in words where the image is wide enough (8 pixels a character), else shorter.
pub fn heat_caption(what: &str, mean: f32, scale: HeatScale, width: u32) -> String {
    let m = fmt_number(mean);
    let variants = match scale {
        HeatScale::Percentile(p) => {
            let ord = ordinal(p);
            vec![
                format!("{what} mean {m}; top colour: {ord} percentile"),
                format!("{what} mean {m}, top: {ord} percentile"),
                format!("{what} mean {m}, {ord} pct"),
                format!("{what} mean {m} p{p}"),
            ]
        }
        HeatScale::Fixed(_) => vec![format!("{what} mean {m}; fixed scale"), format!("{what} mean {m} fixed")],
        HeatScale::Shared(_) => {
            vec![format!("{what} mean {m}; scale shared by both"), format!("{what} mean {m} shared")]
        }
    };
    fit(width, &variants).clone()
}

/// The first of `variants` (not empty) that fits a band `width` pixels wide, else the last.
fn fit<S: AsRef<str>>(width: u32, variants: &[S]) -> &S {
    let room = width.saturating_sub(2 * BAR_MARGIN) as usize / 8;
    variants.iter().find(|v| v.as_ref().len() <= room).unwrap_or(&variants[variants.len() - 1])
}

/// `99` as "99th", `1` as "1st", `92.5` as "92.5th".
fn ordinal(p: f32) -> String {
    if p != p.round() {
        return format!("{p}th");
    }
    let n = p as u32;
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// Fill the band from row `top`: `caption`, a bar coloured by `color` (0 at its left end, 1 at
/// its right) and `labels` under its left end, middle and right end.
fn draw_band(pic: &mut Picture, top: u32, caption: &str, color: impl Fn(f32) -> [u8; 4], labels: &[String]) {
    let w = pic.width;
    for y in top..pic.height {
        for x in 0..w {
            pic.set(x, y, LEGEND_BACKGROUND);
        }
    }
    draw_text(pic, BAR_MARGIN, top + 4, caption);
    let bar = w.saturating_sub(2 * BAR_MARGIN).max(1);
    for x in 0..bar {
        let c = color(x as f32 / (bar - 1).max(1) as f32);
        for y in BAR_ROWS {
            pic.set(BAR_MARGIN + x, top + y, c);
        }
    }
    for (at, text) in [0.0, 0.5, 1.0].into_iter().zip(labels) {
        let width = 8 * text.len() as u32;
        let centre = BAR_MARGIN + (at * (bar - 1) as f32) as u32;
        let x = centre.saturating_sub(width / 2).min(w.saturating_sub(width));
        draw_text(pic, x, top + 29, text);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn at(pic: &Picture, x: u32, y: u32) -> [u8; 4] {
        pic.pixels[(y * pic.width + x) as usize]
    }

    /// Words where they fit, shorter forms as the image narrows, never wider than the band
    /// but for the last resort.
    #[test]
    fn captions_say_what_the_top_colour_means() {
        let caption = |scale, width| heat_caption("nodes/px", 2.5, scale, width);
        let p99 = HeatScale::Percentile(99.0);
        assert_eq!(caption(p99, 420), "nodes/px mean 2.50; top colour: 99th percentile");
        assert_eq!(caption(p99, 340), "nodes/px mean 2.50, top: 99th percentile");
        assert_eq!(caption(p99, 250), "nodes/px mean 2.50, 99th pct");
        assert_eq!(caption(p99, 96), "nodes/px mean 2.50 p99");
        assert_eq!(caption(HeatScale::Fixed(40.0), 280), "nodes/px mean 2.50; fixed scale");
        assert_eq!(caption(HeatScale::Shared(40.0), 200), "nodes/px mean 2.50 shared");
        for width in [96, 200, 280, 300, 420, 800] {
            let c = caption(p99, width);
            assert!(8 * c.len() as u32 <= width - 2 * BAR_MARGIN || c.ends_with("p99"), "{width}: {c}");
        }
        let ordinals = [1.0, 2.0, 3.0, 4.0, 11.0, 12.0, 13.0, 21.0, 50.0, 92.5, 100.0].map(ordinal);
        assert_eq!(ordinals, ["1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "50th", "92.5th", "100th"]);
    }

    /// A depth band runs from the nearest hit's grey (left) to the farthest's (right) and
    /// prints the distances; with nothing hit it says so and draws no bar.
    #[test]
    fn depth_band_maps_grey_to_distance() {
        let mut pic = Picture::new(200, LEGEND_HEIGHT);
        draw_depth_legend(&mut pic, 0, Some((2.0, 6.0)));
        let y = BAR_ROWS.start + 2;
        assert_eq!(at(&pic, BAR_MARGIN, y), depth_grey(1.0), "near end light");
        assert_eq!(at(&pic, pic.width - BAR_MARGIN - 1, y), depth_grey(0.0), "far end dark");
        let text = |rows: std::ops::Range<u32>| {
            rows.flat_map(|y| (0..200).map(move |x| (x, y))).filter(|&(x, y)| at(&pic, x, y) == LEGEND_TEXT).count()
        };
        assert!(text(4..12) > 50 && text(29..37) > 10, "caption and distances");
        let mut none = Picture::new(200, LEGEND_HEIGHT);
        draw_depth_legend(&mut none, 0, None);
        assert_eq!(at(&none, BAR_MARGIN, y), LEGEND_BACKGROUND, "no bar without hits");
    }
}
