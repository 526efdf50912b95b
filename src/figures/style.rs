//! The one style of every figure: fonts (DejaVu Sans, embedded), sizes, colours, line widths.

use plotters::style::{FontStyle, RGBColor, register_font};
use std::sync::Once;

/// The font family every text uses; registered from the embedded DejaVu Sans, so figures
/// render the same on a machine without system fonts.
pub const FONT: &str = "sans-serif";

/// Okabe-Ito: distinguishable with every common colour-vision deficiency.
pub const COLORS: [RGBColor; 7] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(230, 159, 0),   // orange
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),       // black
];

/// The colour of series `i`.
pub fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// Light grey for guides and secondary curves.
pub const GUIDE: RGBColor = RGBColor(150, 150, 150);

/// Figure sizes in pixels (SVG user units and PNG pixels): one column and two columns of a
/// journal page at about 180 pixels per inch.
pub const ONE_COLUMN: (u32, u32) = (640, 460);
/// Two columns, one row.
pub const TWO_COLUMN: (u32, u32) = (1280, 520);
/// Height of a panel in a stacked figure.
pub const PANEL_HEIGHT: u32 = 300;

/// Axis label size.
pub const LABEL: u32 = 20;
/// Tick label size.
pub const TICK: u32 = 16;
/// Legend text size.
pub const LEGEND: u32 = 15;
/// Data line width.
pub const LINE: u32 = 2;

/// Registers the embedded fonts once per process.
pub fn init() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // the bytes are the crate's own valid TTF files
        register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("embedded DejaVu Sans is a valid font"));
        register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .unwrap_or_else(|_| panic!("embedded DejaVu Sans Bold is a valid font"));
    });
}
