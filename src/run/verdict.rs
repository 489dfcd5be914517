//! The verdicts beside the collision verdict, measured on the simulated bodies: whether
//! the task was kept (and what leaving it cost), whether the run was engaged at all, and
//! the run's outcome class, so a "collision free" never hides an abandoned task and a
//! sweep's rate can be taken over the runs that were tested.

use crate::world::Judge;
use serde::{Deserialize, Serialize};

/// Whether the tool stayed on its task, and what leaving it cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TaskVerdict {
    /// Every step within [`TaskVerdict::tolerance`] (and the orientation tolerance where
    /// the task holds an orientation); false for a diverged run.
    pub kept: bool,
    /// Position tolerance \[m\] (`[task] tolerance`).
    pub tolerance: f64,
    /// Orientation tolerance \[rad\] (`[task] orientation_tolerance`); absent for a free
    /// orientation.
    pub orientation_tolerance: Option<f64>,
    /// Simulated time off the task: steps beyond a tolerance × dt \[s\].
    pub time_off: f64,
    /// Longest run of consecutive steps off the task \[s\].
    pub longest_off: f64,
    /// Time of the first step off the task \[s\]; absent when it was kept.
    pub first_off: Option<f64>,
    /// Largest |rd − re| \[m\].
    pub worst_position_error: f64,
    /// Largest tool orientation error \[rad\]; absent for a free orientation.
    pub worst_orientation_error: Option<f64>,
}

named_enum! {
    /// What a run was, in one word: the classes a sweep counts.
    #[derive(
        Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
    )]
    #[serde(rename_all = "snake_case")]
    pub enum Outcome("outcome") {
        /// No guarded pair ever came within the engaged distance: nothing was tested.
        #[default]
        Untested = "untested",
        /// Engaged, no contact, task kept.
        Avoided = "avoided",
        /// Engaged, no contact, but the task was left (beyond its tolerance).
        AvoidedOffTask = "avoided_off_task",
        /// An arm–obstacle contact.
        Collided = "collided",
        /// A contact between two links of the arm (no obstacle contact).
        SelfCollided = "self_collided",
        /// The engine's state stopped being finite.
        Diverged = "diverged",
    }
}

impl Outcome {
    /// The class of a run: diverged, then collided, then self-collided, then untested
    /// (never engaged), then avoided with or without the task.
    pub fn of(
        diverged: bool,
        collision_free: bool,
        self_collision_free: bool,
        engaged: bool,
        task_kept: bool,
    ) -> Outcome {
        if diverged {
            Outcome::Diverged
        } else if !collision_free {
            Outcome::Collided
        } else if !self_collision_free {
            Outcome::SelfCollided
        } else if !engaged {
            Outcome::Untested
        } else if task_kept {
            Outcome::Avoided
        } else {
            Outcome::AvoidedOffTask
        }
    }
}

/// Accumulates the task verdict and engagement step by step.
#[derive(Debug, Clone)]
pub(super) struct VerdictTally {
    judge: Judge,
    engaged_distance: f64,
    orientation: bool,
    dt: f64,
    off_steps: usize,
    stretch: usize,
    longest: usize,
    first_off: Option<f64>,
    worst_position: f64,
    worst_orientation: f64,
    /// Time the run first came within the engaged distance [s].
    pub(super) first_engaged: Option<f64>,
}

impl VerdictTally {
    /// A tally judged by `judge`, engaged below `engaged_distance` [m]; `orientation`:
    /// the task holds an orientation.
    pub(super) fn new(engaged_distance: f64, judge: Judge, orientation: bool, dt: f64) -> Self {
        VerdictTally {
            judge,
            engaged_distance,
            orientation,
            dt,
            off_steps: 0,
            stretch: 0,
            longest: 0,
            first_off: None,
            worst_position: 0.0,
            worst_orientation: 0.0,
            first_engaged: None,
        }
    }

    /// Counts one step at `time`: the tool's position error [m], its orientation error
    /// [rad] (0 for a free orientation), and the closest guarded pair's clearance [m].
    pub(super) fn step(&mut self, time: f64, position: f64, orientation: f64, closest: f64) {
        self.engaged(time, closest);
        self.worst_position = self.worst_position.max(position);
        self.worst_orientation = self.worst_orientation.max(orientation);
        let off = position > self.judge.tolerance
            || (self.orientation && orientation > self.judge.orientation_tolerance);
        if off {
            self.off_steps += 1;
            self.stretch += 1;
            self.longest = self.longest.max(self.stretch);
            self.first_off.get_or_insert(time);
        } else {
            self.stretch = 0;
        }
    }

    /// Notes the closest guarded pair's clearance at `time` (the start state, or a step).
    pub(super) fn engaged(&mut self, time: f64, closest: f64) {
        if closest < self.engaged_distance {
            self.first_engaged.get_or_insert(time);
        }
    }

    /// The verdict; `diverged` runs never kept their task.
    pub(super) fn finish(&self, diverged: bool) -> TaskVerdict {
        TaskVerdict {
            kept: !diverged && self.off_steps == 0,
            tolerance: self.judge.tolerance,
            orientation_tolerance: self.orientation.then_some(self.judge.orientation_tolerance),
            time_off: self.off_steps as f64 * self.dt,
            longest_off: self.longest as f64 * self.dt,
            first_off: self.first_off,
            worst_position_error: self.worst_position,
            worst_orientation_error: self.orientation.then_some(self.worst_orientation),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn judge() -> Judge {
        Judge {
            tolerance: 0.01,
            orientation_tolerance: 0.05,
            engaged_distance: None,
        }
    }

    #[test]
    fn stretches_and_time_off_count_steps_beyond_either_tolerance() {
        let mut t = VerdictTally::new(0.05, judge(), true, 0.5);
        // on, off (position), off (orientation), on, off
        for (i, (p, o)) in [
            (0.0, 0.0),
            (0.02, 0.0),
            (0.0, 0.06),
            (0.009, 0.049),
            (0.011, 0.0),
        ]
        .into_iter()
        .enumerate()
        {
            t.step(i as f64, p, o, 1.0);
        }
        let v = t.finish(false);
        assert!(!v.kept);
        assert_eq!(v.time_off, 1.5);
        assert_eq!(v.longest_off, 1.0);
        assert_eq!(v.first_off, Some(1.0));
        assert_eq!(v.worst_position_error, 0.02);
        assert_eq!(v.worst_orientation_error, Some(0.06));
        assert_eq!(t.first_engaged, None);
    }

    #[test]
    fn a_free_orientation_is_not_judged_and_a_diverged_run_never_kept_its_task() {
        let mut t = VerdictTally::new(0.05, judge(), false, 0.1);
        t.step(0.1, 0.001, 3.0, 0.04);
        assert_eq!(t.first_engaged, Some(0.1));
        assert!(t.finish(false).kept);
        assert_eq!(t.finish(false).worst_orientation_error, None);
        assert!(!t.finish(true).kept);
    }

    #[test]
    fn outcome_precedence() {
        use Outcome::*;
        assert_eq!(Outcome::of(true, false, false, true, false), Diverged);
        assert_eq!(Outcome::of(false, false, false, true, true), Collided);
        assert_eq!(Outcome::of(false, true, false, true, true), SelfCollided);
        assert_eq!(Outcome::of(false, true, true, false, false), Untested);
        assert_eq!(Outcome::of(false, true, true, true, true), Avoided);
        assert_eq!(Outcome::of(false, true, true, true, false), AvoidedOffTask);
    }
}
