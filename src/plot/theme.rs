//! The house style of every figure: the embedded font, sizes, colours, line and marker looks,
//! and the viridis colour map.

use plotters::prelude::*;

/// Figure size in SVG pixels (3:2; text sized like a 10 x 6.7 in figure with 9-12 pt
/// labels); the PNG is rendered at [`PNG_SCALE`] times this.
pub const WIDTH: u32 = 960;
pub const HEIGHT: u32 = 640;
/// 1800 x 1200 PNG: sharp at a column width in print and on screen.
pub const PNG_SCALE: f64 = 1.875;

/// The font family every text uses (DejaVu Sans, registered under this name).
const FAMILY: &str = "sans-serif";

/// Registers the embedded DejaVu Sans once: text layout needs no system font.
pub(super) fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // the embedded files are valid fonts; a failure would show as a drawing error
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Okabe-Ito colour-blind-safe palette (green and black are kept for the optimum and the
/// measurements).
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(230, 159, 0),   // orange
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(110, 110, 110), // grey
];
pub const GREEN: RGBColor = RGBColor(0, 158, 115);
pub const INK: RGBColor = RGBColor(0, 0, 0);
pub const GRID: RGBColor = RGBColor(225, 225, 225);
/// Background band of the cold (swelling) phases.
pub const COLD_BAND: RGBColor = RGBColor(170, 200, 235);
/// Opacity of the background bands (the grid shows through).
pub const BAND_ALPHA: f64 = 0.4;
/// Cells without a value in a heat map.
pub const MISSING: RGBColor = RGBColor(215, 215, 215);

pub fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Sizes scaled to the backend (1 for SVG, [`PNG_SCALE`] for PNG).
#[derive(Debug, Clone, Copy)]
pub struct Scale(pub f64);

impl Scale {
    pub fn px(self, x: f64) -> i32 {
        (x * self.0).round() as i32
    }
    pub fn upx(self, x: f64) -> u32 {
        (x * self.0).round().max(1.0) as u32
    }
    pub fn font(self, size: f64) -> TextStyle<'static> {
        (FAMILY, size * self.0).into_font().color(&INK)
    }
    pub fn bold(self, size: f64) -> TextStyle<'static> {
        (FAMILY, size * self.0, FontStyle::Bold)
            .into_font()
            .color(&INK)
    }
    pub fn stroke(self, color: RGBColor, width: f64) -> ShapeStyle {
        color.stroke_width(self.upx(width))
    }
}

/// How a series is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
}

/// Marker shapes (filled).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
}

pub const MARKERS: [Marker; 5] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
    Marker::Cross,
];

/// How one series looks; also its legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Look {
    pub label: String,
    pub color: RGBColor,
    /// None: markers only.
    pub dash: Option<Dash>,
    pub width: f64,
    pub marker: Option<Marker>,
    pub marker_size: f64,
    /// A filled box (a background band or a colour patch) instead of a line.
    pub patch: bool,
    /// Opacity of a patch.
    pub alpha: f64,
}

impl Look {
    pub fn line(label: impl Into<String>, color: RGBColor, dash: Dash) -> Look {
        Look {
            label: label.into(),
            color,
            dash: Some(dash),
            width: 2.5,
            marker: None,
            marker_size: 5.0,
            patch: false,
            alpha: 1.0,
        }
    }
    pub fn markers(label: impl Into<String>, color: RGBColor, marker: Marker) -> Look {
        Look {
            dash: None,
            marker: Some(marker),
            ..Look::line(label, color, Dash::Solid)
        }
    }
    pub fn patch(label: impl Into<String>, color: RGBColor) -> Look {
        Look {
            patch: true,
            ..Look::line(label, color, Dash::Solid)
        }
    }
    pub fn alpha(mut self, a: f64) -> Look {
        self.alpha = a;
        self
    }
    pub fn with_marker(mut self, m: Marker) -> Look {
        self.marker = Some(m);
        self
    }
    pub fn width(mut self, w: f64) -> Look {
        self.width = w;
        self
    }
    pub fn marker_size(mut self, s: f64) -> Look {
        self.marker_size = s;
        self
    }
}

/// Viridis (matplotlib's perceptually uniform map), t in [0, 1]: matplotlib's colours at
/// t = k/8, linearly interpolated. plotters' own `ViridisRGB` is not used: its eight stops sit at
/// k/7 and its colours differ from these by up to 8 levels (at t = 0.63), which would recolour
/// every heat map and colour bar.
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
    }
}
