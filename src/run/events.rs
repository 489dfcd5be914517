//! The run's story (events.jsonl): when a pair entered and left the safety margin, when
//! the main QP stopped being solved and why, each change of safe action, each contact
//! with its peak depth and force, joints at their limits, motors saturated, and the task
//! lost and regained — all judged on the engine's measurement, one line per event.

use super::observer::{Moment, Observer};
use super::{StepRecord, Summary};
use crate::control::SafeAction;
use crate::physics::Truth;
use crate::physics::shape_label;
use crate::solver::Status;
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A joint counts as at its limit within this of it [rad or m].
pub const JOINT_LIMIT_BAND: f64 = 1e-3;

/// One moment of the story.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Simulated time \[s\] (0: the start state).
    pub time: f64,
    /// What happened.
    #[serde(flatten)]
    pub what: What,
}

/// What happened, with its names (links and shapes as reports name them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum What {
    /// A link shape–obstacle pair came within the safety margin \[m\].
    MarginEnter {
        /// Link name.
        link: String,
        /// The link's shape (index and kind).
        shape: String,
        /// Obstacle name.
        obstacle: String,
        /// Clearance at that step \[m\].
        clearance: f64,
    },
    /// The pair left the margin again.
    MarginLeave {
        /// Link name.
        link: String,
        /// The link's shape.
        shape: String,
        /// Obstacle name.
        obstacle: String,
        /// Clearance at that step \[m\].
        clearance: f64,
    },
    /// Two links' shapes came within the safety margin (self-collision guarded).
    SelfMarginEnter {
        /// One link.
        link: String,
        /// Its shape.
        shape: String,
        /// The other link.
        other: String,
        /// Its shape.
        other_shape: String,
        /// Distance at that step \[m\].
        clearance: f64,
    },
    /// They left it.
    SelfMarginLeave {
        /// One link.
        link: String,
        /// Its shape.
        shape: String,
        /// The other link.
        other: String,
        /// Its shape.
        other_shape: String,
        /// Distance at that step \[m\].
        clearance: f64,
    },
    /// The first step of a stretch whose main QP was not solved.
    Unsolved {
        /// infeasible, not_converged or not_built.
        status: String,
        /// Answers the independent check rejected in that step.
        rejected: usize,
    },
    /// The main QP solved again after a stretch.
    Solved {
        /// Steps the stretch lasted.
        steps: usize,
    },
    /// The safe action changed (`none`: the main QP's answer went to the motors).
    SafeAction {
        /// The previous action.
        from: String,
        /// The new one.
        to: String,
    },
    /// A link shape began touching an obstacle.
    ContactBegin {
        /// Link name.
        link: String,
        /// The link's shape.
        shape: String,
        /// Obstacle name.
        obstacle: String,
        /// Penetration depth \[m\].
        depth: f64,
        /// Contact force \[N\] (0 when only the signed distance showed it).
        force: f64,
    },
    /// It stopped touching.
    ContactEnd {
        /// Link name.
        link: String,
        /// The link's shape.
        shape: String,
        /// Obstacle name.
        obstacle: String,
        /// Deepest penetration over the contact \[m\].
        peak_depth: f64,
        /// Largest force over the contact \[N\].
        peak_force: f64,
        /// Steps in contact.
        steps: usize,
    },
    /// Two links began touching.
    SelfContactBegin {
        /// One link.
        link: String,
        /// Its shape.
        shape: String,
        /// The other link.
        other: String,
        /// Its shape.
        other_shape: String,
        /// Penetration depth \[m\].
        depth: f64,
    },
    /// They stopped touching.
    SelfContactEnd {
        /// One link.
        link: String,
        /// Its shape.
        shape: String,
        /// The other link.
        other: String,
        /// Its shape.
        other_shape: String,
        /// Deepest penetration over the contact \[m\].
        peak_depth: f64,
        /// Steps in contact.
        steps: usize,
    },
    /// A joint came within [`JOINT_LIMIT_BAND`] of a URDF position limit.
    JointLimitBegin {
        /// Joint name.
        joint: String,
        /// `lower` or `upper`.
        side: String,
    },
    /// It left the band.
    JointLimitEnd {
        /// Joint name.
        joint: String,
        /// Steps at the limit.
        steps: usize,
    },
    /// Some motor stopped following its command (`SATURATION_RATE_ERROR`).
    SaturationBegin,
    /// Every motor followed again.
    SaturationEnd {
        /// Steps saturated.
        steps: usize,
    },
    /// The tool left its task's tolerance.
    TaskLost {
        /// Position error at that step \[m\].
        error: f64,
    },
    /// The tool came back within the tolerance.
    TaskRegained {
        /// How long it was off \[s\].
        after: f64,
        /// Worst position error while off \[m\].
        worst: f64,
    },
    /// The engine's state stopped being finite: the run stopped.
    Diverged,
}

type PairKey = (usize, usize, usize);

/// What one step of [`stretches`] changed: the keys that began a stretch, with their
/// value, and those that ended one, with its final state.
type Changed<K, V, S> = (Vec<(K, V)>, Vec<(K, S)>);

/// One step of the stretches kept in `tracked` (a key per ongoing stretch, with its
/// state): a key of `now` not tracked yet begins one (state `begin(value)`), a tracked
/// key still in `now` goes on (`go_on`), a tracked key absent from `now` ends it.
/// Returns the begun keys with their value and the ended ones with their final state,
/// each in key order.
fn stretches<K: Ord + Copy, V: Copy, S>(
    tracked: &mut BTreeMap<K, S>,
    now: &BTreeMap<K, V>,
    begin: impl Fn(V) -> S,
    go_on: impl Fn(&mut S, V),
) -> Changed<K, V, S> {
    let mut begun = Vec::new();
    for (&k, &v) in now {
        match tracked.get_mut(&k) {
            Some(state) => go_on(state, v),
            None => {
                tracked.insert(k, begin(v));
                begun.push((k, v));
            }
        }
    }
    let gone: Vec<K> = tracked
        .keys()
        .filter(|k| !now.contains_key(k))
        .copied()
        .collect();
    let ended = gone
        .into_iter()
        .map(|k| (k, tracked.remove(&k).expect("tracked")))
        .collect();
    (begun, ended)
}
type SelfKey = (usize, usize, usize, usize);

/// Builds the story as the run goes ([`Observer`]); `events` holds it.
#[derive(Debug, Default)]
pub struct EventLog {
    /// The events, in time order.
    pub events: Vec<Event>,
    in_margin: BTreeMap<PairKey, ()>,
    self_in_margin: BTreeMap<SelfKey, ()>,
    unsolved: usize,
    action: Option<SafeAction>,
    touching: BTreeMap<PairKey, (f64, f64, usize)>,
    self_touching: BTreeMap<SelfKey, (f64, usize)>,
    at_limit: BTreeMap<usize, usize>,
    saturated: usize,
    off_since: Option<(f64, f64)>,
}

impl EventLog {
    /// The events as JSON Lines (events.jsonl).
    pub fn jsonl(&self) -> String {
        let mut s = String::new();
        for e in &self.events {
            s += &serde_json::to_string(e).expect("events serialize");
            s.push('\n');
        }
        s
    }

    /// Reads events.jsonl text; `Err` names the first bad line (1-based).
    pub fn parse(text: &str) -> Result<Vec<Event>, (usize, String)> {
        text.lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, l)| serde_json::from_str(l).map_err(|e| (i + 1, e.to_string())))
            .collect()
    }

    fn push(&mut self, time: f64, what: What) {
        self.events.push(Event { time, what });
    }

    fn observe(&mut self, w: &World, truth: &Truth, r: Option<&StepRecord>) {
        let m = &truth.exact;
        let t = m.time;
        let robot = &w.robot;
        let margin = w.controller.params.safety_margin;
        let label = |l: usize, s: usize| shape_label(robot, l, s);
        // pairs in the margin
        let now: BTreeMap<PairKey, f64> = m
            .pairs
            .iter()
            .filter(|p| p.proximity.distance < margin)
            .map(|p| ((p.link, p.shape, p.obstacle), p.proximity.distance))
            .collect();
        let (entered, left) = stretches(&mut self.in_margin, &now, |_| (), |_, _| ());
        for ((l, s, o), d) in entered {
            self.push(
                t,
                What::MarginEnter {
                    link: robot.links[l].name.clone(),
                    shape: label(l, s),
                    obstacle: w.body_name(o).to_string(),
                    clearance: d,
                },
            );
        }
        for ((l, s, o), ()) in left {
            let d = m
                .pairs
                .iter()
                .find(|p| (p.link, p.shape, p.obstacle) == (l, s, o))
                .map_or(margin, |p| p.proximity.distance);
            self.push(
                t,
                What::MarginLeave {
                    link: robot.links[l].name.clone(),
                    shape: label(l, s),
                    obstacle: w.body_name(o).to_string(),
                    clearance: d,
                },
            );
        }
        if w.controller.self_collision {
            let now: BTreeMap<SelfKey, f64> = m
                .self_pairs
                .iter()
                .filter(|p| p.proximity.distance < margin)
                .map(|p| {
                    (
                        (p.link, p.shape, p.other, p.other_shape),
                        p.proximity.distance,
                    )
                })
                .collect();
            let (entered, left) = stretches(&mut self.self_in_margin, &now, |_| (), |_, _| ());
            for ((l, s, o, os), d) in entered {
                self.push(
                    t,
                    What::SelfMarginEnter {
                        link: robot.links[l].name.clone(),
                        shape: label(l, s),
                        other: robot.links[o].name.clone(),
                        other_shape: label(o, os),
                        clearance: d,
                    },
                );
            }
            for ((l, s, o, os), ()) in left {
                let d = m
                    .self_pairs
                    .iter()
                    .find(|p| (p.link, p.shape, p.other, p.other_shape) == (l, s, o, os))
                    .map_or(margin, |p| p.proximity.distance);
                self.push(
                    t,
                    What::SelfMarginLeave {
                        link: robot.links[l].name.clone(),
                        shape: label(l, s),
                        other: robot.links[o].name.clone(),
                        other_shape: label(o, os),
                        clearance: d,
                    },
                );
            }
        }
        // contacts: (deepest, strongest) per shape pair this step; peaks and steps per stretch
        let mut touching: BTreeMap<PairKey, (f64, f64)> = BTreeMap::new();
        for c in &truth.touches {
            let e = touching.entry((c.link, c.shape, c.obstacle)).or_default();
            *e = (e.0.max(c.depth), e.1.max(c.force));
        }
        let (begun, ended) = stretches(
            &mut self.touching,
            &touching,
            |(d, f)| (d, f, 1),
            |p, (d, f)| *p = (p.0.max(d), p.1.max(f), p.2 + 1),
        );
        for ((l, s, o), (depth, force)) in begun {
            self.push(
                t,
                What::ContactBegin {
                    link: robot.links[l].name.clone(),
                    shape: label(l, s),
                    obstacle: w.body_name(o).to_string(),
                    depth,
                    force,
                },
            );
        }
        for ((l, s, o), (peak_depth, peak_force, steps)) in ended {
            self.push(
                t,
                What::ContactEnd {
                    link: robot.links[l].name.clone(),
                    shape: label(l, s),
                    obstacle: w.body_name(o).to_string(),
                    peak_depth,
                    peak_force,
                    steps,
                },
            );
        }
        let mut self_touching: BTreeMap<SelfKey, f64> = BTreeMap::new();
        for c in &truth.self_touches {
            let e = self_touching
                .entry((c.link, c.shape, c.other, c.other_shape))
                .or_default();
            *e = e.max(c.depth);
        }
        let (begun, ended) = stretches(
            &mut self.self_touching,
            &self_touching,
            |d| (d, 1),
            |p, d| *p = (p.0.max(d), p.1 + 1),
        );
        for ((l, s, o, os), depth) in begun {
            self.push(
                t,
                What::SelfContactBegin {
                    link: robot.links[l].name.clone(),
                    shape: label(l, s),
                    other: robot.links[o].name.clone(),
                    other_shape: label(o, os),
                    depth,
                },
            );
        }
        for ((l, s, o, os), (peak_depth, steps)) in ended {
            self.push(
                t,
                What::SelfContactEnd {
                    link: robot.links[l].name.clone(),
                    shape: label(l, s),
                    other: robot.links[o].name.clone(),
                    other_shape: label(o, os),
                    peak_depth,
                    steps,
                },
            );
        }
        // joints at their limits
        for (j, (joint, q)) in robot.movable_joints().zip(&m.joint_positions).enumerate() {
            let Some(lim) = joint.limits else { continue };
            let side = if lim.lower.is_finite() && *q <= lim.lower + JOINT_LIMIT_BAND {
                Some("lower")
            } else if lim.upper.is_finite() && *q >= lim.upper - JOINT_LIMIT_BAND {
                Some("upper")
            } else {
                None
            };
            match (side, self.at_limit.get_mut(&j)) {
                (Some(_), Some(n)) => *n += 1,
                (Some(side), None) => {
                    self.at_limit.insert(j, 1);
                    self.push(
                        t,
                        What::JointLimitBegin {
                            joint: joint.name.clone(),
                            side: side.into(),
                        },
                    );
                }
                (None, Some(_)) => {
                    let steps = self.at_limit.remove(&j).expect("present");
                    self.push(
                        t,
                        What::JointLimitEnd {
                            joint: joint.name.clone(),
                            steps,
                        },
                    );
                }
                (None, None) => {}
            }
        }
        let Some(r) = r else { return };
        // the main QP's status stretches
        let status = r.command.report.status;
        // a controller without a QP has no solve to lose
        if matches!(status, Status::Solved | Status::NoQp) {
            if self.unsolved > 0 {
                let steps = std::mem::take(&mut self.unsolved);
                self.push(t, What::Solved { steps });
            }
        } else {
            if self.unsolved == 0 {
                self.push(
                    t,
                    What::Unsolved {
                        status: status.to_string(),
                        rejected: r.command.rejected,
                    },
                );
            }
            self.unsolved += 1;
        }
        let action = r.command.safe_action;
        if self.action.is_some_and(|a| a != action)
            || (self.action.is_none() && action != SafeAction::None)
        {
            self.push(
                t,
                What::SafeAction {
                    from: self.action.unwrap_or(SafeAction::None).name().into(),
                    to: action.name().into(),
                },
            );
        }
        self.action = Some(action);
        // saturation
        if r.metrics.saturated {
            if self.saturated == 0 {
                self.push(t, What::SaturationBegin);
            }
            self.saturated += 1;
        } else if self.saturated > 0 {
            let steps = std::mem::take(&mut self.saturated);
            self.push(t, What::SaturationEnd { steps });
        }
        // the task
        let off = r.tracking_error > w.judge.tolerance
            || r.orientation_error > w.judge.orientation_tolerance;
        match (off, self.off_since) {
            (true, None) => {
                self.off_since = Some((t, r.tracking_error));
                self.push(
                    t,
                    What::TaskLost {
                        error: r.tracking_error,
                    },
                );
            }
            (true, Some((since, worst))) => {
                self.off_since = Some((since, worst.max(r.tracking_error)));
            }
            (false, Some((since, worst))) => {
                self.off_since = None;
                self.push(
                    t,
                    What::TaskRegained {
                        after: t - since,
                        worst,
                    },
                );
            }
            (false, None) => {}
        }
    }
}

impl Observer for EventLog {
    fn start(&mut self, at: &Moment) -> std::io::Result<()> {
        self.observe(at.world, at.truth, None);
        Ok(())
    }

    fn step(&mut self, at: &Moment) -> std::io::Result<()> {
        self.observe(at.world, at.truth, Some(at.record));
        Ok(())
    }

    fn finish(&mut self, s: &Summary) -> std::io::Result<()> {
        if let Some(d) = &s.divergence {
            self.push(d.time, What::Diverged);
        }
        Ok(())
    }
}

/// One event as a line of the printed story: its time, then [`describe_what`].
pub fn describe(e: &Event) -> String {
    format!("{:>8.3} s  {}", e.time, describe_what(&e.what))
}

/// What happened, in the story's words (without the time).
pub fn describe_what(what: &What) -> String {
    let mm = |v: f64| format!("{:.1} mm", 1e3 * v);
    match what {
        What::MarginEnter {
            link,
            shape,
            obstacle,
            clearance,
        } => format!(
            "{obstacle} enters the margin of {link} {shape} ({})",
            mm(*clearance)
        ),
        What::MarginLeave {
            link,
            shape,
            obstacle,
            clearance,
        } => format!(
            "{obstacle} leaves the margin of {link} {shape} ({})",
            mm(*clearance)
        ),
        What::SelfMarginEnter {
            link,
            shape,
            other,
            other_shape,
            clearance,
        } => format!(
            "{link} {shape} and {other} {other_shape} come within the margin ({})",
            mm(*clearance)
        ),
        What::SelfMarginLeave {
            link,
            shape,
            other,
            other_shape,
            clearance,
        } => format!(
            "{link} {shape} and {other} {other_shape} leave the margin ({})",
            mm(*clearance)
        ),
        What::Unsolved { status, rejected } => {
            if *rejected > 0 {
                format!("main QP {status} ({rejected} answers rejected by the check)")
            } else {
                format!("main QP {status}")
            }
        }
        What::Solved { steps } => format!("main QP solved again after {steps} steps"),
        What::SafeAction { from, to } => format!("safe action {from} → {to}"),
        What::ContactBegin {
            link,
            shape,
            obstacle,
            depth,
            force,
        } => format!(
            "CONTACT {link} {shape} – {obstacle} (depth {}, force {force:.1} N)",
            mm(*depth)
        ),
        What::ContactEnd {
            link,
            shape,
            obstacle,
            peak_depth,
            peak_force,
            steps,
        } => format!(
            "contact {link} {shape} – {obstacle} ends after {steps} steps (peak depth {}, peak force {peak_force:.1} N)",
            mm(*peak_depth)
        ),
        What::SelfContactBegin {
            link,
            shape,
            other,
            other_shape,
            depth,
        } => format!(
            "SELF-CONTACT {link} {shape} – {other} {other_shape} (depth {})",
            mm(*depth)
        ),
        What::SelfContactEnd {
            link,
            other,
            peak_depth,
            steps,
            ..
        } => format!(
            "self-contact {link} – {other} ends after {steps} steps (peak depth {})",
            mm(*peak_depth)
        ),
        What::JointLimitBegin { joint, side } => format!("joint {joint} at its {side} limit"),
        What::JointLimitEnd { joint, steps } => {
            format!("joint {joint} leaves its limit after {steps} steps")
        }
        What::SaturationBegin => "motors saturated".to_string(),
        What::SaturationEnd { steps } => format!("motors follow again after {steps} steps"),
        What::TaskLost { error } => format!("task lost ({} off)", mm(*error)),
        What::TaskRegained { after, worst } => {
            format!("task regained after {after:.3} s (worst {})", mm(*worst))
        }
        What::Diverged => "DIVERGED: the run stopped".to_string(),
    }
}

/// The event in a word or two, for a timeline's mark (the playback page's, Fig. 7's
/// strip): the partner's name for a margin or a contact, the new safe action, the status.
pub fn short(what: &What) -> String {
    match what {
        What::MarginEnter { obstacle, .. } => format!("{obstacle} in margin"),
        What::MarginLeave { obstacle, .. } => format!("{obstacle} out"),
        What::SelfMarginEnter { .. } => "self in margin".into(),
        What::SelfMarginLeave { .. } => "self out".into(),
        What::Unsolved { status, .. } => status.clone(),
        What::Solved { .. } => "solved".into(),
        What::SafeAction { to, .. } => format!("→ {to}"),
        What::ContactBegin { obstacle, .. } => format!("CONTACT {obstacle}"),
        What::ContactEnd { .. } => "contact ends".into(),
        What::SelfContactBegin { .. } => "SELF-CONTACT".into(),
        What::SelfContactEnd { .. } => "self-contact ends".into(),
        What::JointLimitBegin { joint, .. } => format!("{joint} at limit"),
        What::JointLimitEnd { joint, .. } => format!("{joint} off limit"),
        What::SaturationBegin => "saturated".into(),
        What::SaturationEnd { .. } => "unsaturated".into(),
        What::TaskLost { .. } => "task lost".into(),
        What::TaskRegained { .. } => "task regained".into(),
        What::Diverged => "DIVERGED".into(),
    }
}

impl What {
    /// The `kind` word of events.jsonl (`margin_enter`, `contact_begin`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            What::MarginEnter { .. } => "margin_enter",
            What::MarginLeave { .. } => "margin_leave",
            What::SelfMarginEnter { .. } => "self_margin_enter",
            What::SelfMarginLeave { .. } => "self_margin_leave",
            What::Unsolved { .. } => "unsolved",
            What::Solved { .. } => "solved",
            What::SafeAction { .. } => "safe_action",
            What::ContactBegin { .. } => "contact_begin",
            What::ContactEnd { .. } => "contact_end",
            What::SelfContactBegin { .. } => "self_contact_begin",
            What::SelfContactEnd { .. } => "self_contact_end",
            What::JointLimitBegin { .. } => "joint_limit_begin",
            What::JointLimitEnd { .. } => "joint_limit_end",
            What::SaturationBegin => "saturation_begin",
            What::SaturationEnd { .. } => "saturation_end",
            What::TaskLost { .. } => "task_lost",
            What::TaskRegained { .. } => "task_regained",
            What::Diverged => "diverged",
        }
    }

    /// One event of each kind, with placeholder names and values: what a reference or
    /// a test can hold the kinds and their fields against.
    pub fn examples() -> Vec<What> {
        let n = || "x".to_string();
        vec![
            What::MarginEnter {
                link: n(),
                shape: n(),
                obstacle: n(),
                clearance: 0.01,
            },
            What::MarginLeave {
                link: n(),
                shape: n(),
                obstacle: n(),
                clearance: 0.05,
            },
            What::SelfMarginEnter {
                link: n(),
                shape: n(),
                other: n(),
                other_shape: n(),
                clearance: 0.01,
            },
            What::SelfMarginLeave {
                link: n(),
                shape: n(),
                other: n(),
                other_shape: n(),
                clearance: 0.05,
            },
            What::Unsolved {
                status: "infeasible".into(),
                rejected: 0,
            },
            What::Solved { steps: 3 },
            What::SafeAction {
                from: "none".into(),
                to: "relax".into(),
            },
            What::ContactBegin {
                link: n(),
                shape: n(),
                obstacle: n(),
                depth: 0.0,
                force: 1.0,
            },
            What::ContactEnd {
                link: n(),
                shape: n(),
                obstacle: n(),
                peak_depth: 0.001,
                peak_force: 2.0,
                steps: 4,
            },
            What::SelfContactBegin {
                link: n(),
                shape: n(),
                other: n(),
                other_shape: n(),
                depth: 0.0,
            },
            What::SelfContactEnd {
                link: n(),
                shape: n(),
                other: n(),
                other_shape: n(),
                peak_depth: 0.0,
                steps: 1,
            },
            What::JointLimitBegin {
                joint: n(),
                side: "lower".into(),
            },
            What::JointLimitEnd {
                joint: n(),
                steps: 2,
            },
            What::SaturationBegin,
            What::SaturationEnd { steps: 2 },
            What::TaskLost { error: 0.02 },
            What::TaskRegained {
                after: 0.5,
                worst: 0.03,
            },
            What::Diverged,
        ]
    }
}

/// The story in at most `max` lines: the first events, then how many more.
pub fn story(events: &[Event], max: usize) -> Vec<String> {
    let mut lines: Vec<String> = events.iter().take(max).map(describe).collect();
    if events.len() > max {
        lines.push(format!(
            "    … and {} more events (events.jsonl)",
            events.len() - max
        ));
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn kind_is_the_events_jsonl_kind_and_every_kind_has_words() {
        let all = What::examples();
        let kinds: BTreeSet<&str> = all.iter().map(What::kind).collect();
        assert_eq!(kinds.len(), all.len(), "one kind word per variant");
        for what in all {
            let line = serde_json::to_value(Event {
                time: 1.0,
                what: what.clone(),
            })
            .unwrap();
            assert_eq!(line["kind"], what.kind());
            assert!(!short(&what).is_empty() && !describe_what(&what).is_empty());
        }
    }
}
