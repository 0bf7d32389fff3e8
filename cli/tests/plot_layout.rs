//! Where `patwin plot` puts a legend and how it writes tick labels.

use patwin_cli::plot::render::{legend_corner, tick_formatter};
use plotters::prelude::SeriesLabelPosition;

#[test]
fn the_legend_keeps_off_the_event_and_off_the_data() {
    // A line along the top, an event at the right end (36-40 s of 0-40 s).
    let line: Vec<(f64, f64)> = (0..400).map(|i| (i as f64 * 0.1, 0.9)).collect();
    let frame = (0.0, 40.0, 0.0, 1.0);
    let c = legend_corner(std::slice::from_ref(&line), &[(36.0, 40.0)], frame);
    assert!(matches!(c, SeriesLabelPosition::LowerLeft), "{c:?}");
    // Without an event, the empty lower right (ties break to the right).
    let c = legend_corner(&[line], &[], frame);
    assert!(matches!(c, SeriesLabelPosition::LowerRight), "{c:?}");
    // Data in the lower left and an event on the right: the upper left.
    let low: Vec<(f64, f64)> = (0..100).map(|i| (i as f64 * 0.1, 0.1)).collect();
    let c = legend_corner(&[low], &[(30.0, 40.0)], frame);
    assert!(matches!(c, SeriesLabelPosition::UpperLeft), "{c:?}");
}

#[test]
fn tick_labels_are_rounded() {
    let f = tick_formatter(2.0);
    assert_eq!(f(&-5.6e-17), "0");
    assert_eq!(f(&0.25), "0.25");
    assert_eq!(f(&-1.0), "-1");
    let f = tick_formatter(2e-6);
    assert_eq!(f(&1e-6), "1.0e-6");
}
