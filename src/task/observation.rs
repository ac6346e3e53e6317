//! Observations declared once as named fields; index ranges, the README
//! table and the tests all derive from the declaration.

use std::ops::Range;

/// One named part of an observation vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObsField {
    /// Field name, with its unit.
    pub name: &'static str,
    /// Number of f32 entries.
    pub len: usize,
    /// What it holds.
    pub doc: &'static str,
}

/// An ordered set of fields: the observation's layout for one task. It does
/// not depend on N, which is what lets a policy survive a fidelity switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObsLayout {
    /// The fields in order.
    pub fields: &'static [ObsField],
}

impl ObsLayout {
    /// Total length.
    pub const fn dim(&self) -> usize {
        let mut total = 0;
        let mut i = 0;
        while i < self.fields.len() {
            total += self.fields[i].len;
            i += 1;
        }
        total
    }

    /// Index range of a field, or None when the layout has no such field.
    pub fn range(&self, name: &str) -> Option<Range<usize>> {
        let mut start = 0;
        for f in self.fields {
            if f.name == name {
                return Some(start..start + f.len);
            }
            start += f.len;
        }
        None
    }

    /// Iterates (field, range) in order.
    pub fn ranges(&self) -> impl Iterator<Item = (&'static ObsField, Range<usize>)> + '_ {
        let mut start = 0;
        self.fields.iter().map(move |f| {
            let r = start..start + f.len;
            start += f.len;
            (f, r)
        })
    }

    /// The layout as a markdown table (for the README and `--help`).
    pub fn markdown_table(&self) -> String {
        let mut s = String::from("| field | indices | length | meaning |\n|---|---|---|---|\n");
        for (f, r) in self.ranges() {
            s.push_str(&format!(
                "| `{}` | {}..{} | {} | {} |\n",
                f.name, r.start, r.end, f.len, f.doc
            ));
        }
        s
    }

    /// Splits an observation into (name, values) pairs.
    pub fn split<'a>(&self, obs: &'a [f32]) -> Vec<(&'static str, &'a [f32])> {
        self.ranges().map(|(f, r)| (f.name, &obs[r])).collect()
    }
}

/// Number of backbone points every observation samples, at arc-length
/// fractions 1/20, 2/20, ..., 1 (the last is the tip).
pub const BACKBONE_POINTS: usize = 20;

/// Backbone position field shared by both tasks.
pub const BACKBONE_POS: ObsField = ObsField {
    name: "backbone_pos_m",
    len: 2 * BACKBONE_POINTS,
    doc: "20 centre-line points at arc fractions 1/20..1 (last = tip), plane (lateral, along), m",
};
/// Backbone velocity field shared by both tasks.
pub const BACKBONE_VEL: ObsField = ObsField {
    name: "backbone_vel_m_s",
    len: 2 * BACKBONE_POINTS,
    doc: "velocities of the same 20 points, m/s",
};
/// Applied torques, shared by both tasks.
pub const APPLIED_TORQUE: ObsField = ObsField {
    name: "applied_torque_frac",
    len: 4,
    doc: "torque each actuator applies now (after the ramp), fraction of max torque",
};
