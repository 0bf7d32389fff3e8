//! What fails an experiment besides an objective over its limit, watched tick by tick: current
//! saturation over a graded window, and a lift-off and re-contact at the wall or the hand.
//!
//! Neither is hidden by the objectives' settling skip: saturation is counted over each
//! window's whole span (an event from its first tick), and every re-contact is counted with
//! its peak force, whenever it happens while the arm runs.

use serde::Serialize;

/// A window in which more than this fraction of the ticks had a joint's current at its limit
/// fails the experiment: its response was clipped, not controlled. 1 % is 20 ms of every 2 s
/// period; a bumpless switch or a contact's first tick stays well below it.
pub const SATURATION_LIMIT: f64 = 0.01;

/// A contact force below this (N) is no contact: rapier reports exactly 0 without one, and
/// the speculative contacts of a body within the prediction distance carry no more.
pub const CONTACT_FORCE_N: f64 = 1e-3;

/// The peak of a re-contact is the largest force within this time after it (s): the impact.
pub const RECONTACT_PEAK_S: f64 = 0.05;

/// One window's worst current saturation.
#[derive(Debug, Clone, Serialize)]
pub struct WindowSaturation {
    /// "steady" or "event".
    pub window: String,
    /// The window's start (s).
    pub from_s: f64,
    /// Its real end (s): the last tick counted, earlier than planned when the run stopped.
    pub until_s: f64,
    /// True when the run ended (a stop, a divergence) before the window's planned end.
    pub cut_short: bool,
    /// The joint with the most ticks at its current limit in the window.
    pub joint: String,
    /// Its ticks at the limit over the window's ticks.
    pub fraction: f64,
}

/// Counts, per window span and joint, the ticks with the current at its limit.
#[derive(Debug, Clone)]
pub struct SaturationMonitor {
    /// (name, from, until) (s).
    spans: Vec<(&'static str, f64, f64)>,
    /// Ticks in each span.
    ticks: Vec<u64>,
    /// Saturated ticks per span and joint.
    saturated: Vec<Vec<u64>>,
    /// The last tick counted in each span (s).
    last: Vec<f64>,
    /// The tick (s), to tell a window cut short.
    ts: f64,
}

impl SaturationMonitor {
    /// The steady span (`steady_from` to `end`) and each event's whole span, for `n` joints.
    pub fn new(steady_from: f64, end: f64, events: &[[f64; 2]], n: usize, ts: f64) -> Self {
        let mut spans = vec![("steady", steady_from, end)];
        spans.extend(
            events
                .iter()
                .filter(|e| e[0] < end)
                .map(|e| ("event", e[0], e[1].min(end))),
        );
        Self {
            ticks: vec![0; spans.len()],
            saturated: vec![vec![0; n]; spans.len()],
            last: vec![f64::NEG_INFINITY; spans.len()],
            ts,
            spans,
        }
    }

    /// Adds one tick at `t` (s) while the arm runs; `at_limit(j)` says whether joint `j`'s
    /// current is at its limit.
    pub fn push(&mut self, t: f64, at_limit: impl Fn(usize) -> bool) {
        for (k, (_, from, until)) in self.spans.iter().enumerate() {
            if t >= *from && t <= *until {
                self.ticks[k] += 1;
                self.last[k] = t;
                for (j, c) in self.saturated[k].iter_mut().enumerate() {
                    if at_limit(j) {
                        *c += 1;
                    }
                }
            }
        }
    }

    /// Each span that saw a tick: its worst joint and fraction.
    pub fn report(&self, names: &[String]) -> Vec<WindowSaturation> {
        self.spans
            .iter()
            .enumerate()
            .filter(|(k, _)| self.ticks[*k] > 0)
            .map(|(k, (name, from, until))| {
                let (j, c) = self.saturated[k]
                    .iter()
                    .enumerate()
                    .max_by_key(|(_, c)| **c)
                    .map(|(j, c)| (j, *c))
                    .unwrap_or((0, 0));
                WindowSaturation {
                    window: name.to_string(),
                    from_s: *from,
                    until_s: self.last[k],
                    cut_short: self.last[k] + 1.5 * self.ts < *until,
                    joint: names.get(j).cloned().unwrap_or_default(),
                    fraction: c as f64 / self.ticks[k] as f64,
                }
            })
            .collect()
    }
}

/// A contact that began again after the body had left the arm.
#[derive(Debug, Clone, Serialize)]
pub struct Recontact {
    /// When the force came back (s).
    pub time_s: f64,
    /// How long the body was off the arm before it (s).
    pub gap_s: f64,
    /// The largest force within [`RECONTACT_PEAK_S`] of it (N).
    pub peak_n: f64,
}

/// One body's contact history with the arm.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ContactHistory {
    /// When the body first touched the arm (s); `None`: never.
    pub first_contact_s: Option<f64>,
    /// Times the body left the arm after touching it.
    pub lift_offs: u32,
    /// Every contact after the first one, in order.
    pub recontacts: Vec<Recontact>,
    #[serde(skip)]
    touching: bool,
    #[serde(skip)]
    left_at: f64,
}

impl ContactHistory {
    /// Adds the body's contact force `force_n` (N) over the tick ending at `t` (s).
    pub fn push(&mut self, t: f64, force_n: f64) {
        let touching = force_n > CONTACT_FORCE_N;
        if let Some(r) = self.recontacts.last_mut()
            && t <= r.time_s + RECONTACT_PEAK_S
        {
            r.peak_n = r.peak_n.max(force_n);
        }
        match (self.touching, touching) {
            (false, true) if self.first_contact_s.is_none() => self.first_contact_s = Some(t),
            (false, true) => self.recontacts.push(Recontact {
                time_s: t,
                gap_s: t - self.left_at,
                peak_n: force_n,
            }),
            (true, false) => {
                self.lift_offs += 1;
                self.left_at = t;
            }
            _ => {}
        }
        self.touching = touching;
    }

    /// The largest re-contact peak (N), 0 without one.
    pub fn worst_peak_n(&self) -> f64 {
        self.recontacts.iter().map(|r| r.peak_n).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bounce_is_one_recontact_with_its_peak() {
        let mut h = ContactHistory::default();
        let ts = 1e-4;
        // Touch from 0.1 s, leave at 0.2 s for 10 ms, come back with a 400 N spike, leave.
        for k in 0..4000 {
            let t = k as f64 * ts;
            let f = match t {
                t if t < 0.1 => 0.0,
                t if t < 0.2 => 50.0,
                t if t < 0.21 => 0.0,
                t if t < 0.2102 => 400.0,
                t if t < 0.3 => 60.0,
                _ => 0.0,
            };
            h.push(t, f);
        }
        assert!((h.first_contact_s.unwrap() - 0.1).abs() < 2.0 * ts);
        assert_eq!(h.lift_offs, 2);
        assert_eq!(h.recontacts.len(), 1);
        let r = &h.recontacts[0];
        assert!((r.time_s - 0.21).abs() < 2.0 * ts);
        assert!((r.gap_s - 0.01).abs() < 2.0 * ts);
        assert_eq!(r.peak_n, 400.0);
        assert_eq!(h.worst_peak_n(), 400.0);
    }

    #[test]
    fn saturation_is_counted_over_the_whole_event() {
        let mut m = SaturationMonitor::new(14.0, 40.0, &[[36.0, 38.0]], 2, 1e-3);
        let ts = 1e-3;
        for k in 0..40_000 {
            let t = k as f64 * ts;
            // Joint 1 saturates for the first 50 ms of the event only.
            m.push(t, |j| j == 1 && (36.0..36.05).contains(&t));
        }
        let r = m.report(&["a".into(), "b".into()]);
        assert_eq!(r.len(), 2);
        assert_eq!(r[1].joint, "b");
        // 50 of 2001 ticks: 2.5 %, over the limit although inside a settling skip.
        assert!(
            (r[1].fraction - 50.0 / 2001.0).abs() < 1e-3,
            "{}",
            r[1].fraction
        );
        assert!(r[1].fraction > SATURATION_LIMIT);
        assert!(r[0].fraction < SATURATION_LIMIT);
    }
}
