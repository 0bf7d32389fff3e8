//! Whether a run passed as an experiment: the objectives graded from the truth against their
//! fixed limits and floors, and the conditions of [`super::conditions`] (an unexpected or
//! misplaced stop, saturation, re-contacts, a divergence, nothing graded). Every reason is a
//! [`Failure`] with its numbers; a run passes when there is none.

use crate::contact::Trip;
use crate::scenario::{ContactBody, Scenario};
use crate::sim::conditions::{self, ContactHistory, WindowSaturation};
use crate::sim::objectives::{self, Objective, Verdict};
use crate::sim::summary::{Ending, Failure, FailureKind};

/// Why a run fails as an experiment: objectives over their limits or below their floors, and
/// the conditions of [`conditions`] (an unexpected stop, saturation, re-contacts, a
/// divergence).
pub fn failures(
    scenario: &Scenario,
    ending: &Ending,
    trip: Option<&Trip>,
    objectives: &[Objective],
    objectives_note: Option<&str>,
    saturation: &[WindowSaturation],
    contacts: &[(ContactBody, &ContactHistory)],
) -> Vec<Failure> {
    let (verdict, events) = (&scenario.verdict, &scenario.events_s);
    let mut out = Vec::new();
    let mut fail = |kind, what: String| out.push(Failure { kind, what });
    match ending {
        Ending::Diverged(r) => fail(FailureKind::Diverged, format!("diverged: {r}")),
        Ending::Failed(r) => fail(FailureKind::Ended, format!("failed: {r}")),
        Ending::Interrupted => fail(FailureKind::Ended, "interrupted".into()),
        Ending::Completed | Ending::ProtectiveStop => {}
    }
    // An expected stop is one that trips during one of the scenario's aperiodic events (where
    // its operator acts): a stop at any other time is not the one the scenario means.
    let in_event = |t: f64| events.iter().any(|e| t >= e[0] && t <= e[1]);
    match (trip, verdict.expect_protective_stop) {
        (Some(t), true) if !in_event(t.time_s) => fail(
            FailureKind::ProtectiveStop,
            format!(
                "protective stop at {:.4} s ({} {:.1} N), outside the scenario's events where it \
                 expects one",
                t.time_s, t.body, t.force_n
            ),
        ),
        (Some(t), false) => fail(
            FailureKind::ProtectiveStop,
            format!(
                "protective stop at {:.4} s: {} {:.1} N ({})",
                t.time_s, t.body, t.force_n, t.reason
            ),
        ),
        (None, true) if matches!(ending, Ending::Completed) => fail(
            FailureKind::ProtectiveStop,
            "the scenario expects a protective stop (verdict.expect_protective_stop) and none \
             tripped"
                .into(),
        ),
        _ => {}
    }
    for o in objectives {
        let label = o.label();
        match o.verdict {
            Verdict::Fail => fail(
                FailureKind::Objective,
                format!(
                    "{label}: {} > {:.1} %{}",
                    objectives::percent(o.truth.relative_rms_error),
                    100.0 * o.threshold,
                    if o.threshold_set_by_scenario {
                        " (set by the scenario)"
                    } else {
                        ""
                    }
                ),
            ),
            // Not graded in a window whose reference is diluted (a steady window around a
            // short touch) while another window of the same objective is graded: it was shown.
            Verdict::NotGraded
                if objectives.iter().any(|x| {
                    (&x.joint, x.part, x.kind) == (&o.joint, o.part, o.kind)
                        && matches!(x.verdict, Verdict::Pass | Verdict::Fail)
                }) => {}
            Verdict::NotGraded => {
                let (r, floor, unit) = if o.units == "rad" {
                    (1e3 * o.truth.reference_rms, 1e3 * o.reference_floor, "mrad")
                } else {
                    (o.truth.reference_rms, o.reference_floor, "N m")
                };
                fail(
                    FailureKind::NotGraded,
                    format!(
                        "{label}: not graded, its reference ({}) is {r:.3} {unit} RMS, below the \
                         {floor} {unit} floor",
                        o.reference
                    ),
                )
            }
            Verdict::Pass | Verdict::Short => {}
        }
    }
    if !objectives.iter().any(|o| {
        matches!(
            o.verdict,
            Verdict::Pass | Verdict::Fail | Verdict::NotGraded
        )
    }) && !matches!(
        ending,
        Ending::Diverged(_) | Ending::Failed(_) | Ending::Interrupted
    ) {
        fail(
            FailureKind::NoObjectives,
            format!(
                "no objective was graded{}",
                objectives_note
                    .map(|n| format!(": {n}"))
                    .unwrap_or_default()
            ),
        );
    }
    for w in saturation
        .iter()
        .filter(|w| w.fraction > conditions::SATURATION_LIMIT)
    {
        fail(
            FailureKind::Saturation,
            format!(
                "{} at its current limit {:.1} % of the {} window {:.1}-{:.2} s{} (limit {:.0} %)",
                w.joint,
                100.0 * w.fraction,
                w.window,
                w.from_s,
                w.until_s,
                if w.cut_short { ", cut short" } else { "" },
                100.0 * conditions::SATURATION_LIMIT
            ),
        );
    }
    for (body, h) in contacts {
        if h.recontacts.is_empty() || verdict.expect_recontact.contains(body) {
            continue;
        }
        let name = match body {
            ContactBody::Wall => "wall",
            ContactBody::Operator => "operator",
        };
        let r = &h.recontacts[0];
        fail(
            FailureKind::Recontact,
            format!(
                "the {name} left the arm and touched it again {} time(s): first at {:.4} s after \
                 {:.1} ms off, peak {:.1} N (worst {:.1} N)",
                h.recontacts.len(),
                r.time_s,
                1e3 * r.gap_s,
                r.peak_n,
                h.worst_peak_n()
            ),
        );
    }
    out
}
