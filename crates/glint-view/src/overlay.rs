//! The overlay: statistics, the cost heat map's scale, help, notes, scene errors and the
//! inspected pixel's listing, as 8x8 text on shaded panels over the picture.

use crate::text::{Canvas, LINE, rgb, wrap};
use glint::integrator::debug::heat_srgb;

/// The colours of the overlay's text.
pub const WHITE: u32 = rgb(235, 235, 235);
pub const GREY: u32 = rgb(170, 175, 185);
pub const YELLOW: u32 = rgb(255, 220, 90);
pub const RED: u32 = rgb(255, 90, 80);

/// The heat map's scale as the overlay shows it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CostScale {
    /// The cost at the hot end.
    pub max: u32,
    /// What is counted, for the caption.
    pub counted: &'static str,
}

/// Everything the overlay shows; the viewer fills it in each frame.
#[derive(Clone, Debug, Default)]
pub struct Overlay {
    /// The statistics panel's lines, top left.
    pub stats: Vec<(String, u32)>,
    /// In the cost mode: the heat map's scale, drawn under the statistics.
    pub cost: Option<CostScale>,
    /// Labels of the 2D view, at window positions.
    pub labels: Vec<(i32, i32, String)>,
    /// The last scene file error.
    pub error: Option<String>,
    pub note: Option<String>,
    /// The inspected pixel's listing.
    pub listing: Vec<String>,
    pub help: Option<Vec<(String, String)>>,
}

/// Width of the cost scale's colour bar in pixels.
pub const BAR: usize = 256;

impl Overlay {
    /// Draws it into `canvas`; the statistics and the cost scale start at column
    /// `stats_x`, the rest sits over the left half, bottom up.
    pub fn draw(&self, canvas: &mut Canvas, stats_x: i32) {
        canvas.panel(stats_x, 0, &self.stats);
        let mut top = (self.stats.len() * LINE + 6) as i32 * i32::from(!self.stats.is_empty());
        if let Some(scale) = &self.cost {
            top += 2;
            draw_cost_scale(canvas, stats_x, top, scale);
        }
        for (x, y, label) in &self.labels {
            canvas.text(*x, *y, label, WHITE);
        }

        let mut bottom = canvas.height as i32;
        if let Some(err) = &self.error {
            let mut lines = vec![("scene error; showing the last good scene:".to_owned(), RED)];
            lines.extend(wrap(err, 62).into_iter().map(|l| (l, RED)));
            bottom -= (lines.len() * LINE + 6) as i32;
            canvas.panel(0, bottom, &lines);
        }
        if let Some(note) = &self.note {
            bottom -= (LINE + 6) as i32;
            canvas.panel(0, bottom, &[(note.clone(), YELLOW)]);
        }
        if !self.listing.is_empty() {
            let mut lines: Vec<(String, u32)> =
                self.listing.iter().map(|l| (l.clone(), WHITE)).collect();
            // What fits between the statistics and the panels below.
            let room = ((bottom - 80).max(0) as usize / LINE).saturating_sub(1);
            if lines.len() > room {
                let more = lines.len() - room.saturating_sub(1);
                lines.truncate(room.saturating_sub(1));
                lines.push((format!("... {more} more lines (all on stdout)"), GREY));
            }
            bottom -= (lines.len() * LINE + 6) as i32;
            canvas.panel(0, bottom, &lines);
        }
        if let Some(keys) = &self.help {
            let mut lines = vec![("keys".to_owned(), YELLOW)];
            lines.extend(keys.iter().map(|(k, what)| (format!("{k:<11} {what}"), WHITE)));
            let h = (lines.len() * LINE + 6) as i32;
            canvas.panel(40, (canvas.height as i32 - h) / 2, &lines);
        }
    }
}

/// The heat map's scale at `(x, y)`: a caption, the colour bar from 0 to `max`, and its
/// end values.
fn draw_cost_scale(canvas: &mut Canvas, x: i32, y: i32, scale: &CostScale) {
    let lines = [
        (format!("cost per camera ray: {}", scale.counted), YELLOW),
        (String::new(), WHITE),
        (format!("0{:>width$}", scale.max, width = BAR / 8 - 1), WHITE),
    ];
    canvas.panel(x, y, &lines);
    let bar_y = y + 4 + LINE as i32;
    for dx in 0..BAR {
        let [r, g, b] = heat_srgb(dx as f32 / (BAR - 1) as f32).map(|c| (c * 255.0 + 0.5) as u8);
        for dy in 0..LINE as i32 - 2 {
            canvas.fill(x + 4 + dx as i32, bar_y + dy, rgb(r, g, b));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::text::GLYPH;

    #[test]
    fn the_cost_scale_runs_from_cold_to_hot_below_the_statistics() {
        let (w, h) = (300, 120);
        let mut pixels = vec![0x123456u32; w * h];
        let mut canvas = Canvas { pixels: &mut pixels, width: w, height: h };
        let overlay = Overlay {
            stats: vec![("a".into(), WHITE), ("b".into(), WHITE)],
            cost: Some(CostScale { max: 37, counted: "primitive tests" }),
            ..Overlay::default()
        };
        overlay.draw(&mut canvas, 0);
        // Two stats lines: 26 pixels of panel, then 2 of gap; the bar is on the scale's
        // second line.
        let bar_y = 26 + 2 + 4 + LINE;
        let at = |x: usize| pixels[bar_y * w + 4 + x];
        assert_eq!(at(0), 0, "cold end: black");
        assert_eq!(at(BAR - 1), 0xffffff, "hot end: white");
        let mid = at(BAR / 2);
        assert!(mid >> 16 & 0xff > 200 && mid & 0xff < 80, "the middle is red: {mid:06x}");
        // Beside the bar, the background is only shaded, not replaced.
        assert_ne!(pixels[bar_y * w + 4 + BAR + GLYPH * 2], 0x123456);
    }

    #[test]
    fn a_long_listing_is_cut_to_the_room_left_with_a_count() {
        let (w, h) = (520, 200);
        let mut pixels = vec![0u32; w * h];
        let mut canvas = Canvas { pixels: &mut pixels, width: w, height: h };
        let listing: Vec<String> = (0..50).map(|i| format!("line {i}")).collect();
        let overlay = Overlay { listing, ..Overlay::default() };
        overlay.draw(&mut canvas, 0);
        // Room: (200 - 80) / 10 - 1 = 11 lines, the last of them the count, on a panel at
        // the bottom whose text starts 4 pixels below its top.
        let lit: Vec<usize> = (0..h).filter(|&y| (0..w).any(|x| pixels[y * w + x] != 0)).collect();
        let (first, last) = (lit[0], lit[lit.len() - 1]);
        assert_eq!(first, h - (11 * LINE + 6) + 4);
        assert_eq!((last - first) / LINE, 10, "11 lines: {first}..{last}");
    }
}
