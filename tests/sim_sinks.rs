//! A sink of the user's own: it gets every tick, reports through `SinkExtra` into the summary
//! (its JSON under its key, its line in the text, its value back by type), and its typed error
//! ends the run as failed with its message.

mod common;

use std::sync::Arc;

use patwin::record::tick::Tick;
use patwin::scenario::Setup;
use patwin::sim::{self, Ending, RunInfo, RunOptions, SinkError, SinkExtra, SinkReport, TickSink};

#[derive(Debug)]
struct Counted {
    ticks: u64,
    peak_wall_n: f64,
}

impl SinkExtra for Counted {
    fn key(&self) -> &'static str {
        "counted"
    }
    fn to_json(&self) -> serde_json::Value {
        serde_json::json!({ "ticks": self.ticks, "peak_wall_n": self.peak_wall_n })
    }
    fn summary_line(&self) -> Option<String> {
        Some(format!("{} ticks", self.ticks))
    }
}

/// Counts ticks; fails at tick `fail_at` if given.
struct Counter {
    ticks: u64,
    peak: f64,
    fail_at: Option<u64>,
}

impl TickSink for Counter {
    fn open(&mut self, run: &RunInfo) -> Result<(), SinkError> {
        assert!(!run.joint_names.is_empty());
        Ok(())
    }
    fn push(&mut self, tick: Tick) -> Result<(), SinkError> {
        self.ticks += 1;
        self.peak = self.peak.max(tick.contact.wall_force);
        if Some(self.ticks) == self.fail_at {
            return Err(SinkError::other(
                "counter",
                std::io::Error::other("the counter's disk is gone"),
            ));
        }
        Ok(())
    }
    fn close(&mut self) -> Result<SinkReport, SinkError> {
        Ok(SinkReport::Extra(Arc::new(Counted {
            ticks: self.ticks,
            peak_wall_n: self.peak,
        })))
    }
}

fn setup() -> Setup {
    let mut s = common::load("pvaf");
    s.duration_s = 0.05;
    s.events_s = vec![];
    Setup::build(s, &common::scenario_path("pvaf"), None).unwrap()
}

#[test]
fn a_users_sink_reports_into_the_summary() {
    let summary = sim::run(
        setup(),
        RunOptions::default().with_sink(Counter {
            ticks: 0,
            peak: 0.0,
            fail_at: None,
        }),
    );
    let c = summary
        .sink_report::<Counted>()
        .expect("the counter's report");
    assert_eq!(c.ticks, summary.steps);
    assert!((c.peak_wall_n - summary.max_wall_force_n).abs() < 1e-9);
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["counted"]["ticks"], summary.steps);
    assert!(
        summary
            .table()
            .contains(&format!("{} ticks", summary.steps))
    );
}

#[test]
fn a_sinks_error_fails_the_run_with_its_message() {
    let summary = sim::run(
        setup(),
        RunOptions::default().with_sink(Counter {
            ticks: 0,
            peak: 0.0,
            fail_at: Some(100),
        }),
    );
    match &summary.ending {
        // The sink's own error, kept typed, and its one line.
        Ending::Failed(why @ patwin::sim::RunFailure::Sink(e)) => {
            assert!(matches!(
                **e,
                patwin::sim::SinkError::Other {
                    sink: "counter",
                    ..
                }
            ));
            assert_eq!(why.to_string(), "counter: the counter's disk is gone");
        }
        e => panic!("ended {e:?}"),
    }
    assert_eq!(summary.steps, 100);
}
