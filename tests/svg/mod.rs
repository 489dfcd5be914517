//! Just enough of the figures' SVG (as plotters writes it) to check what a reader
//! sees: the numbered ticks on each axis, the lines (polylines) with their colour and
//! points, the filled rectangles, and pixels mapped back to data through the tick labels.

/// One `<polyline>`.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    pub(crate) stroke: String,
    pub(crate) width: String,
    /// opacity, 1 when not given.
    pub(crate) opacity: f64,
    pub(crate) points: Vec<(f64, f64)>,
}

/// One `<rect>`: pixel x, y, width, height and fill.
#[derive(Debug, Clone)]
pub(crate) struct Rect {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) width: f64,
    pub(crate) height: f64,
    pub(crate) fill: String,
}

/// One `<polygon>`: fill, opacity and pixel points.
#[derive(Debug, Clone)]
pub(crate) struct Polygon {
    pub(crate) fill: String,
    pub(crate) opacity: f64,
    pub(crate) points: Vec<(f64, f64)>,
}

/// One `<line>` (a segment) or `<circle>` outline: stroke and pixel geometry.
#[derive(Debug, Clone)]
pub(crate) struct Mark {
    pub(crate) stroke: String,
    /// A segment's ends, or a circle's centre twice.
    pub(crate) from: (f64, f64),
    pub(crate) to: (f64, f64),
    /// A circle's radius; 0 for a segment.
    pub(crate) r: f64,
}

/// A figure's ticks and lines.
#[derive(Debug)]
pub(crate) struct Figure {
    /// (value, pixel x) of the numbered x ticks.
    pub(crate) x_ticks: Vec<(f64, f64)>,
    /// (value, pixel y) of the numbered y ticks.
    pub(crate) y_ticks: Vec<(f64, f64)>,
    /// Pixel x of each y tick's label.
    y_tick_x: Vec<f64>,
    /// Each y tick's label as written.
    pub(crate) y_tick_labels: Vec<String>,
    pub(crate) lines: Vec<Line>,
    pub(crate) rects: Vec<Rect>,
    pub(crate) polygons: Vec<Polygon>,
    /// Segments and circles.
    pub(crate) marks: Vec<Mark>,
    /// (text, pixel x, pixel y) of every text that is not a number.
    pub(crate) texts: Vec<(String, f64, f64)>,
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(tag[start..start + len].to_string())
}

/// Parses the SVG text of one figure.
pub(crate) fn parse(svg: &str) -> Figure {
    let mut x_ticks = Vec::new();
    let mut y_ticks = Vec::new();
    let mut y_tick_x = Vec::new();
    let mut y_tick_labels = Vec::new();
    let mut lines = Vec::new();
    let mut rects = Vec::new();
    let mut polygons = Vec::new();
    let mut marks = Vec::new();
    let mut texts = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        let end = rest.find('>').expect("an unterminated tag");
        let tag = &rest[..=end];
        if tag.starts_with("<polyline") {
            let points = attr(tag, "points")
                .unwrap_or_default()
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').expect("a point x,y");
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            lines.push(Line {
                stroke: attr(tag, "stroke").unwrap_or_default(),
                width: attr(tag, "stroke-width").unwrap_or_default(),
                opacity: attr(tag, "opacity").map_or(1.0, |o| o.parse().unwrap()),
                points,
            });
        } else if tag.starts_with("<polygon") {
            polygons.push(Polygon {
                fill: attr(tag, "fill").unwrap_or_default(),
                opacity: attr(tag, "opacity").map_or(1.0, |o| o.parse().unwrap()),
                points: attr(tag, "points")
                    .unwrap_or_default()
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').expect("a point x,y");
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect(),
            });
        } else if tag.starts_with("<line ") || tag.starts_with("<circle") {
            let num = |name: &str| attr(tag, name).map_or(0.0, |v| v.parse().unwrap());
            let stroke = attr(tag, "stroke").unwrap_or_default();
            marks.push(match tag.starts_with("<line") {
                true => Mark {
                    stroke,
                    from: (num("x1"), num("y1")),
                    to: (num("x2"), num("y2")),
                    r: 0.0,
                },
                false => Mark {
                    stroke,
                    from: (num("cx"), num("cy")),
                    to: (num("cx"), num("cy")),
                    r: num("r"),
                },
            });
        } else if tag.starts_with("<rect") {
            let num = |name: &str| attr(tag, name).map_or(0.0, |v| v.parse().unwrap());
            rects.push(Rect {
                x: num("x"),
                y: num("y"),
                width: num("width"),
                height: num("height"),
                fill: attr(tag, "fill").unwrap_or_default(),
            });
        } else if tag.starts_with("<text") {
            let body_end = rest.find("</text>").expect("an unterminated text");
            let body = rest[end + 1..body_end].trim();
            if let Ok(v) = body.parse::<f64>() {
                let x: f64 = attr(tag, "x").unwrap().parse().unwrap();
                let y: f64 = attr(tag, "y").unwrap().parse().unwrap();
                match attr(tag, "text-anchor").as_deref() {
                    Some("end") => {
                        y_ticks.push((v, y));
                        y_tick_x.push(x);
                        y_tick_labels.push(body.to_string());
                    }
                    Some("middle") => x_ticks.push((v, x)),
                    _ => {}
                }
            } else {
                let x: f64 = attr(tag, "x").unwrap().parse().unwrap();
                let y: f64 = attr(tag, "y").unwrap().parse().unwrap();
                texts.push((unescape(body), x, y));
            }
        }
        rest = &rest[end + 1..];
    }
    Figure {
        x_ticks,
        y_ticks,
        y_tick_x,
        y_tick_labels,
        lines,
        rects,
        polygons,
        marks,
        texts,
    }
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Least-squares line value = a + b·pixel through the ticks.
fn fit(ticks: &[(f64, f64)]) -> (f64, f64) {
    assert!(ticks.len() >= 2, "fewer than two numbered ticks: {ticks:?}");
    let n = ticks.len() as f64;
    let mp = ticks.iter().map(|t| t.1).sum::<f64>() / n;
    let mv = ticks.iter().map(|t| t.0).sum::<f64>() / n;
    let spp: f64 = ticks.iter().map(|t| (t.1 - mp).powi(2)).sum();
    let spv: f64 = ticks.iter().map(|t| (t.1 - mp) * (t.0 - mv)).sum();
    let b = spv / spp;
    (mv - b * mp, b)
}

impl Figure {
    /// The part of the figure between pixel x `from` and `to` (one panel of several):
    /// its ticks, the lines that start there, and its texts.
    pub(crate) fn panel(&self, from: f64, to: f64) -> Figure {
        let inside = |x: f64| (from..to).contains(&x);
        Figure {
            x_ticks: self
                .x_ticks
                .iter()
                .copied()
                .filter(|t| inside(t.1))
                .collect(),
            y_ticks: (self.y_ticks.iter().zip(&self.y_tick_x))
                .filter(|(_, x)| inside(**x))
                .map(|(t, _)| *t)
                .collect(),
            y_tick_x: self
                .y_tick_x
                .iter()
                .copied()
                .filter(|x| inside(*x))
                .collect(),
            y_tick_labels: (self.y_tick_labels.iter().zip(&self.y_tick_x))
                .filter(|(_, x)| inside(**x))
                .map(|(t, _)| t.clone())
                .collect(),
            lines: self
                .lines
                .iter()
                .filter(|l| l.points.first().is_some_and(|p| inside(p.0)))
                .cloned()
                .collect(),
            rects: self.rects.iter().filter(|r| inside(r.x)).cloned().collect(),
            polygons: self
                .polygons
                .iter()
                .filter(|p| p.points.first().is_some_and(|q| inside(q.0)))
                .cloned()
                .collect(),
            marks: self
                .marks
                .iter()
                .filter(|m| inside(m.from.0))
                .cloned()
                .collect(),
            texts: self.texts.iter().filter(|t| inside(t.1)).cloned().collect(),
        }
    }

    /// True when some text reads `s` exactly.
    pub(crate) fn has_text(&self, s: &str) -> bool {
        self.texts.iter().any(|t| t.0 == s)
    }

    /// Data x of pixel x.
    pub(crate) fn x(&self, px: f64) -> f64 {
        let (a, b) = fit(&self.x_ticks);
        a + b * px
    }

    /// Data y of pixel y.
    pub(crate) fn y(&self, py: f64) -> f64 {
        let (a, b) = fit(&self.y_ticks);
        a + b * py
    }

    /// Data per pixel along x and y (the resolution of a mapped-back value).
    pub(crate) fn per_pixel(&self) -> (f64, f64) {
        (fit(&self.x_ticks).1.abs(), fit(&self.y_ticks).1.abs())
    }

    /// The lines drawn in `stroke` with `width`.
    pub(crate) fn lines_in(&self, stroke: &str, width: &str) -> Vec<&Line> {
        self.lines
            .iter()
            .filter(|l| l.stroke == stroke && l.width == width)
            .collect()
    }

    /// The longest black straight lines: the axes' pixel extent (x0, x1) and (y0, y1).
    pub(crate) fn plot_area(&self) -> ((f64, f64), (f64, f64)) {
        let black = self.lines_in("#000000", "1");
        let longest = |horizontal: bool| {
            black
                .iter()
                .filter(|l| l.points.len() == 2)
                .filter(|l| (l.points[0].1 == l.points[1].1) == horizontal)
                .max_by(|a, b| span(a, horizontal).total_cmp(&span(b, horizontal)))
                .map(|l| {
                    let (p, q) = (l.points[0], l.points[1]);
                    if horizontal {
                        (p.0.min(q.0), p.0.max(q.0))
                    } else {
                        (p.1.min(q.1), p.1.max(q.1))
                    }
                })
                .expect("an axis line")
        };
        (longest(true), longest(false))
    }

    /// Dashed horizontal lines: pixel y of each row of at least ten short black
    /// horizontal dashes inside the plot area (not the y axis' tick marks left of it),
    /// with the x extent they cover.
    pub(crate) fn dashed_hlines(&self) -> Vec<(f64, f64, f64)> {
        let ((x0, _), _) = self.plot_area();
        let mut rows: Vec<(f64, f64, f64, usize)> = Vec::new();
        for l in self.lines_in("#000000", "1") {
            let &[p, q] = &l.points[..] else {
                continue;
            };
            if p.1 != q.1 || (q.0 - p.0).abs() > 10.0 || p.0.min(q.0) < x0 {
                continue;
            }
            match rows.iter_mut().find(|r| r.0 == p.1) {
                Some(r) => {
                    r.1 = r.1.min(p.0.min(q.0));
                    r.2 = r.2.max(p.0.max(q.0));
                    r.3 += 1;
                }
                None => rows.push((p.1, p.0.min(q.0), p.0.max(q.0), 1)),
            }
        }
        rows.into_iter()
            .filter(|r| r.3 >= 10)
            .map(|r| (r.0, r.1, r.2))
            .collect()
    }
}

fn span(l: &Line, horizontal: bool) -> f64 {
    let (p, q) = (l.points[0], l.points[1]);
    if horizontal {
        (p.0 - q.0).abs()
    } else {
        (p.1 - q.1).abs()
    }
}
