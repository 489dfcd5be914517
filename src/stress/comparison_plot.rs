//! The comparison's figure: contact rate against the fastest obstacle's speed, over all
//! runs (solid) and over the engaged runs (dashed), one colour per variant, each point
//! with its 95 % Wilson interval.

use super::Comparison;
use crate::report::plot::{Chart, Series};

impl Comparison {
    /// Contact rate per speed band (at the band's mean fastest-obstacle speed), over all
    /// runs and over the engaged ones, with interval bars.
    pub fn chart(&self) -> Chart {
        let mut series = Vec::new();
        for (i, v) in self.variants.iter().enumerate() {
            let at = |r: &super::BandFigures| r.mean_max_speed;
            series.push(Series {
                label: v.name.clone(),
                points: v
                    .by_speed
                    .iter()
                    .map(|r| (at(r), r.collision_rate))
                    .collect(),
                color: i,
                dashed: false,
                pale: false,
                intervals: v
                    .by_speed
                    .iter()
                    .map(|r| (at(r), r.collision_ci95.0, r.collision_ci95.1))
                    .collect(),
            });
            let engaged = |r: &super::BandFigures| r.outcomes.engaged_contact;
            series.push(Series {
                label: String::new(),
                points: v
                    .by_speed
                    .iter()
                    .filter(|r| r.outcomes.engaged > 0)
                    .map(|r| (at(r), engaged(r).rate))
                    .collect(),
                color: i,
                dashed: true,
                pale: true,
                intervals: v
                    .by_speed
                    .iter()
                    .filter(|r| r.outcomes.engaged > 0)
                    .map(|r| (at(r), engaged(r).ci95.0, engaged(r).ci95.1))
                    .collect(),
            });
        }
        Chart {
            title: "Contact rate by obstacle speed (95 % intervals)".into(),
            x_label: "fastest obstacle speed [m/s]".into(),
            y_label: "contact rate".into(),
            series,
            hlines: Vec::new(),
            keys: vec![
                ("over all runs".into(), false),
                ("over engaged runs".into(), true),
            ],
            ..Chart::default()
        }
    }
}
