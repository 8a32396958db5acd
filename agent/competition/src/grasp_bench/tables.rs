//! The benchmark's summary: per hand, grasp procedure and object class (and over all objects,
//! and over the hand-sized ones) the success rate and the count of each failure kind, as JSON
//! and Markdown.

use std::collections::BTreeMap;

use serde::Serialize;

use super::classes::ObjectClass;
use super::run::{CaseResult, FAILURE_KINDS};
use crate::trial::Approach;

/// One row of the summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SummaryRow {
    pub hand: String,
    pub approach: Approach,
    /// An object class's label, `hand-sized` or `all`.
    pub objects: String,
    pub cases: usize,
    pub lifted: usize,
    /// `lifted / cases`.
    pub success_rate: f64,
    /// Cases of each failure kind (every kind listed, zeros included).
    pub failures: BTreeMap<&'static str, usize>,
}

/// A group of a hand's cases: one row of the summary.
#[derive(Clone, Copy)]
enum Group {
    Class(ObjectClass),
    HandSized,
    All,
}

impl Group {
    /// The groups in table order: the classes, then the hand-sized objects, then all.
    fn all() -> impl Iterator<Item = Group> {
        ObjectClass::ALL
            .into_iter()
            .map(Group::Class)
            .chain([Group::HandSized, Group::All])
    }

    fn label(self) -> String {
        match self {
            Group::Class(c) => c.label().to_string(),
            Group::HandSized => "hand-sized".into(),
            Group::All => "all".into(),
        }
    }

    fn holds(self, case: &CaseResult) -> bool {
        match self {
            Group::Class(c) => case.class == c,
            Group::HandSized => case.hand_sized,
            Group::All => true,
        }
    }
}

/// The summary of `results`: hands and their procedures in order of first appearance, empty
/// groups left out.
pub fn summarize(results: &[CaseResult]) -> Vec<SummaryRow> {
    let mut runs: Vec<(&str, Approach)> = Vec::new();
    for r in results {
        if !runs.contains(&(r.hand.as_str(), r.approach)) {
            runs.push((&r.hand, r.approach));
        }
    }
    let mut rows = Vec::new();
    for (hand, approach) in runs {
        for group in Group::all() {
            let cases: Vec<&CaseResult> = results
                .iter()
                .filter(|r| r.hand == hand && r.approach == approach && group.holds(r))
                .collect();
            if cases.is_empty() {
                continue;
            }
            let lifted = cases.iter().filter(|c| c.success).count();
            let mut failures: BTreeMap<&'static str, usize> =
                FAILURE_KINDS.iter().map(|(k, _)| (*k, 0)).collect();
            for kind in cases.iter().filter_map(|c| c.failure_kind()) {
                *failures.entry(kind).or_default() += 1;
            }
            rows.push(SummaryRow {
                hand: hand.to_string(),
                approach,
                objects: group.label(),
                cases: cases.len(),
                lifted,
                success_rate: lifted as f64 / cases.len() as f64,
                failures,
            });
        }
    }
    rows
}

/// The summary as a Markdown table under a heading line that names the case set.
pub fn markdown(title: &str, rows: &[SummaryRow]) -> String {
    let mut out = format!("{title}\n\n| hand | approach | objects | cases | lifted | rate |");
    for (_, label) in FAILURE_KINDS {
        out.push_str(&format!(" {label} |"));
    }
    out.push_str("\n|---|---|---|---:|---:|---:|");
    out.push_str(&"---:|".repeat(FAILURE_KINDS.len()));
    out.push('\n');
    for row in rows {
        let objects = match row.objects.as_str() {
            "hand-sized" | "all" => format!("**{}**", row.objects),
            other => other.to_string(),
        };
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.0} % |",
            row.hand,
            row.approach,
            objects,
            row.cases,
            row.lifted,
            100.0 * row.success_rate
        ));
        for (key, _) in FAILURE_KINDS {
            out.push_str(&format!(" {} |", row.failures[key]));
        }
        out.push('\n');
    }
    out
}
