//! What a 2D figure holds (its lines, labels and reference lines) and the formats it
//! is drawn in; drawing it is [`super::render`]'s (feature `cli`).

/// Output format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Format {
    /// Vector graphics; text stays text.
    Svg,
    /// Bitmap, text drawn with the bundled DejaVu Sans (combining marks over their
    /// letter).
    Png,
}

impl Format {
    /// File extension.
    pub fn ext(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// One line of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text; empty for no entry of its own (its colour or style is keyed
    /// elsewhere).
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Palette index.
    pub color: usize,
    /// Drawn dashed (e.g. a command next to its solid measurement).
    pub dashed: bool,
    /// Drawn half transparent, so a dashed line over it stays visible where they meet.
    pub pale: bool,
    /// Vertical interval bars (x, low, high) in the series' colour, e.g. a rate's 95 %
    /// confidence interval at each point; empty for none.
    pub intervals: Vec<(f64, f64, f64)>,
}

/// A 2D line chart.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title on top.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Horizontal reference lines (label, y), e.g. the safety margin.
    pub hlines: Vec<(String, f64)>,
    /// Legend entries for a line style alone, drawn black: (text, dashed), e.g.
    /// ("measured", false) and ("commanded", true).
    pub keys: Vec<(String, bool)>,
    /// The y axis counts (iterations): ticks at whole numbers only, labelled without
    /// decimals.
    pub integer_y: bool,
    /// Shaded time intervals (from, to) behind the lines, e.g. the steps in contact,
    /// with their legend text (no entry when there are none).
    pub shaded: Vec<(f64, f64)>,
    /// The legend text of `shaded`.
    pub shaded_label: String,
}
