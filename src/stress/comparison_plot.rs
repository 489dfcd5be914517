//! The comparison's figure: collision rate against the fastest obstacle's speed, one line
//! per variant.

use super::Comparison;
use crate::report::plot::{Chart, Series};

impl Comparison {
    /// Collision rate per speed band (at the band's mean fastest-obstacle speed), one
    /// series per variant.
    pub fn chart(&self) -> Chart {
        Chart {
            title: "Collision rate by obstacle speed".into(),
            x_label: "fastest obstacle speed [m/s]".into(),
            y_label: "collision rate".into(),
            series: self
                .variants
                .iter()
                .enumerate()
                .map(|(i, v)| Series {
                    label: v.name.clone(),
                    points: v
                        .by_speed
                        .iter()
                        .map(|r| (r.mean_max_speed, r.collision_rate))
                        .collect(),
                    color: i,
                    dashed: false,
                    pale: false,
                })
                .collect(),
            hlines: Vec::new(),
            keys: Vec::new(),
        }
    }
}
