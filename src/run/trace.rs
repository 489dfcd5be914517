//! `trace.csv`: its columns, defined once; the writer; and the reader by column name.

use super::StepRecord;
use crate::physics::Truth;
use crate::world::World;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The column names of trace.csv, for the writer and every reader.
///
/// Row 0 is the start (t = 0, before any step): the first measurement, the desired
/// position equal to the measured start tool position, and no command yet — its command
/// columns hold the motors' targets before the first command (0: both engines start
/// their motors at rest), `objective` and `iterations` 0, `status` `start` (that row
/// only), `safe_action` `none`, the step columns (`critical_points`, `row_switch`,
/// `joint_acceleration`, `saturated`) 0, and `rate_error` the targets against the
/// measured start rates (0 at rest). Row k ≥ 1 (t = k·dt) holds the state measured
/// after step k and the command applied over that step.
pub mod col {
    /// Simulated time \[s\].
    pub const TIME: &str = "time";
    /// Prefix of the measured joint positions, one column per movable URDF joint:
    /// `q[S1]` [rad or m].
    pub const JOINT_POSITION: &str = "q";
    /// Prefix of the measured joint rates: `qdot[S1]` [rad/s or m/s].
    pub const JOINT_RATE: &str = "qdot";
    /// Prefix of the commanded joint rates: `qdot_cmd[S1]` [rad/s or m/s]; at t = 0 the
    /// motors' targets before the first command (0).
    pub const JOINT_RATE_COMMANDED: &str = "qdot_cmd";
    /// Prefix of the desired tool position rd_x, rd_y, rd_z \[m\].
    pub const DESIRED: &str = "rd";
    /// Prefix of the measured tool position re_x, re_y, re_z \[m\].
    pub const ACTUAL: &str = "re";
    /// |rd − re| \[m\].
    pub const TRACKING_ERROR: &str = "tracking_error";
    /// Prefix of each obstacle's clearance, followed by its name \[m\].
    pub const CLEARANCE: &str = "clearance_";
    /// ½‖θ̇‖² of the commanded rates [rad²/s²]; 0 at t = 0.
    pub const OBJECTIVE: &str = "objective";
    /// Iterations of the main solve; 0 at t = 0.
    pub const ITERATIONS: &str = "iterations";
    /// How the main solve ended (a word); [`START`] at t = 0.
    pub const STATUS: &str = "status";
    /// The status word of the t = 0 row, which has no solve.
    pub const START: &str = "start";
    /// The safe action taken (a word).
    pub const SAFE_ACTION: &str = "safe_action";
    /// Number of critical points that produced rows.
    pub const CRITICAL_POINTS: &str = "critical_points";
    /// 1 when the set of (link, obstacle) pairs with rows changed at this step.
    pub const ROW_SWITCH: &str = "row_switch";
    /// Largest |Δθ̇_cmd|/dt over the joints [rad/s² or m/s²].
    pub const JOINT_ACCELERATION: &str = "joint_acceleration";
    /// RMS over the joints of commanded − measured rate [rad/s or m/s].
    pub const RATE_ERROR: &str = "rate_error";
    /// 1 when some motor could not follow its command.
    pub const SATURATED: &str = "saturated";
    /// Answers of the step's solves (main and fallbacks) the independent check
    /// rejected; 0 at t = 0.
    pub const REJECTED: &str = "rejected";
    /// The touching link shapes and obstacles, `LINK/SHAPE:OBSTACLE` separated by `;`
    /// (SHAPE the index among the link's collision shapes); empty without a contact.
    pub const CONTACTS: &str = "contacts";
    /// Columns that hold words, not numbers.
    pub const TEXT: [&str; 3] = [STATUS, SAFE_ACTION, CONTACTS];
    /// Axis suffixes of a position's three columns.
    pub const AXES: [&str; 3] = ["x", "y", "z"];

    /// The name of joint `name`'s column of `prefix` (`q[S1]`); the brackets keep every
    /// prefix from being a prefix of another (`q[` vs `qdot[`).
    pub fn joint(prefix: &str, name: &str) -> String {
        format!("{prefix}[{name}]")
    }

    /// The joint name in `column` when it is a column of `prefix` (`q[S1]` → `S1`).
    pub fn joint_name<'a>(prefix: &str, column: &'a str) -> Option<&'a str> {
        column
            .strip_prefix(prefix)?
            .strip_prefix('[')?
            .strip_suffix(']')
    }

    /// The name of obstacle `name`'s clearance column.
    pub fn clearance(name: &str) -> String {
        format!("{CLEARANCE}{name}")
    }
}

/// The header line of `w`'s trace.
pub(super) fn header(w: &World) -> String {
    let mut h = vec![col::TIME.to_string()];
    for prefix in [
        col::JOINT_POSITION,
        col::JOINT_RATE,
        col::JOINT_RATE_COMMANDED,
    ] {
        h.extend(
            w.robot
                .movable_joints()
                .map(|j| col::joint(prefix, &j.name)),
        );
    }
    for p in [col::DESIRED, col::ACTUAL] {
        h.extend(col::AXES.iter().map(|a| format!("{p}_{a}")));
    }
    h.push(col::TRACKING_ERROR.into());
    h.extend(w.bodies().iter().map(|o| col::clearance(&o.name)));
    h.extend(
        [
            col::OBJECTIVE,
            col::ITERATIONS,
            col::STATUS,
            col::SAFE_ACTION,
            col::CRITICAL_POINTS,
            col::ROW_SWITCH,
            col::JOINT_ACCELERATION,
            col::RATE_ERROR,
            col::SATURATED,
            col::REJECTED,
            col::CONTACTS,
        ]
        .map(String::from),
    );
    h.join(",")
}

/// Formats one step's trace row (columns as in [`header`]) into `line`, from the step's
/// record and the measurement taken after it.
pub(super) fn row(line: &mut String, w: &World, r: &StepRecord, m: &Truth) {
    write_row(line, w, r, m, &r.command.report.status);
}

/// Formats the t = 0 row into `line`, from the start record and the first measurement
/// (status [`col::START`]: no solve yet).
pub(super) fn start_row(line: &mut String, w: &World, r: &StepRecord, m: &Truth) {
    write_row(line, w, r, m, &col::START);
}

fn write_row(
    line: &mut String,
    w: &World,
    r: &StepRecord,
    truth: &Truth,
    status: &dyn std::fmt::Display,
) {
    let m = &truth.exact;
    use std::fmt::Write as _;
    line.clear();
    let _ = write!(line, "{:.6}", r.time);
    for v in &m.joint_positions {
        let _ = write!(line, ",{v:.9}");
    }
    for v in m.joint_rates.iter().chain(&r.command.rates) {
        let _ = write!(line, ",{v:.9}");
    }
    for v in r.desired.iter().chain(r.actual.iter()) {
        let _ = write!(line, ",{v:.9}");
    }
    let _ = write!(line, ",{:.9e}", r.tracking_error);
    for v in &r.clearance {
        let _ = write!(line, ",{v:.9}");
    }
    let c = &r.command;
    let h = &r.metrics;
    let _ = write!(
        line,
        ",{:.9e},{},{},{},{},{},{:.6e},{:.6e},{},{}",
        c.objective,
        c.report.iterations,
        status,
        c.safe_action,
        c.critical_points.len(),
        u8::from(h.row_switch),
        h.joint_acceleration,
        h.rate_error,
        u8::from(h.saturated),
        c.rejected
    );
    line.push(',');
    for (k, t) in truth.touches.iter().enumerate() {
        let sep = if k > 0 { ";" } else { "" };
        let link = &w.robot.links[t.link].name;
        let obstacle = w.body_name(t.obstacle);
        let _ = write!(line, "{sep}{link}/{}:{obstacle}", t.shape);
    }
}

/// Why a run's trace could not be read.
#[derive(Debug, Error)]
pub enum TraceError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A file's content is not what `clearance run` writes.
    #[error("{path}:{line}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What was expected.
        message: String,
    },
}

/// The columns of a trace: numbers by name, plus the text columns.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Column names in file order.
    pub names: Vec<String>,
    numbers: HashMap<String, Vec<f64>>,
    text: HashMap<String, Vec<String>>,
}

impl Trace {
    /// Reads `trace.csv`; every non-text cell must be a number.
    pub fn read(path: &Path) -> Result<Trace, TraceError> {
        let text = crate::input::read_text(path, crate::input::MAX_TRACE_BYTES).map_err(|e| {
            TraceError::Io {
                path: path.to_path_buf(),
                message: format!("cannot read: {e}"),
            }
        })?;
        Self::parse(&text, path)
    }

    /// Parses trace text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Trace, TraceError> {
        let fail = |line: usize, message: String| TraceError::Format {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text.lines();
        let header = lines
            .next()
            .ok_or_else(|| fail(1, "empty file; expected a trace.csv header".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        if names.first().map(String::as_str) != Some(col::TIME) {
            return Err(fail(
                1,
                format!("first column is '{}'; expected '{}'", names[0], col::TIME),
            ));
        }
        let mut trace = Trace {
            names: names.clone(),
            ..Trace::default()
        };
        for (k, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != names.len() {
                return Err(fail(
                    k + 2,
                    format!(
                        "{} cells; expected {} as in the header",
                        cells.len(),
                        names.len()
                    ),
                ));
            }
            for (name, cell) in names.iter().zip(cells) {
                if col::TEXT.contains(&name.as_str()) {
                    trace
                        .text
                        .entry(name.clone())
                        .or_default()
                        .push(cell.to_string());
                } else {
                    let v: f64 = cell.trim().parse().map_err(|_| {
                        fail(
                            k + 2,
                            format!("column '{name}' holds '{cell}'; expected a number"),
                        )
                    })?;
                    trace.numbers.entry(name.clone()).or_default().push(v);
                }
            }
        }
        if trace.is_empty() {
            return Err(fail(
                2,
                "no rows; expected the start and one per simulated step".into(),
            ));
        }
        Ok(trace)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.numbers.get(col::TIME).map_or(0, Vec::len)
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A numeric column, if present.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.numbers.get(name).map(Vec::as_slice)
    }

    /// A text column, if present.
    pub fn text(&self, name: &str) -> Option<&[String]> {
        self.text.get(name).map(Vec::as_slice)
    }

    /// The joint columns of `prefix` with their joint names (`q[S1]` → `S1` for prefix
    /// `q`), in file order.
    pub fn joints(&self, prefix: &str) -> Vec<(String, String)> {
        self.names
            .iter()
            .filter_map(|n| col::joint_name(prefix, n).map(|j| (n.clone(), j.to_string())))
            .collect()
    }

    /// Columns starting with `prefix`, with the rest of the name (`clearance_O1` → `O1`).
    pub fn named(&self, prefix: &str) -> Vec<(String, String)> {
        self.names
            .iter()
            .filter_map(|n| n.strip_prefix(prefix).map(|r| (n.clone(), r.to_string())))
            .collect()
    }
}
