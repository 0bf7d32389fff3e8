//! `patwin impact`: a scenario's first contact as ISO/TS 15066 sees it (Annex A's two-body
//! model against the twin's own physics).

use std::path::PathBuf;

use anyhow::Context;

use patwin::contact::Mover;
use patwin::scenario::{RealismSpec, Setup};
use patwin::sim::{self, Ending, RunOptions};

/// Who moves in the impact (`--moving`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MovingArg {
    /// The operator's body region, launched free at the speed.
    BodyRegion,
    /// The arm, launched at the speed into the resting region (with `--controller off`).
    Arm,
}

/// The controller during the impact (`--controller`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerArg {
    /// The scenario's controller runs.
    Holding,
    /// The drives give only the nominal gravity torque; the arm coasts.
    Off,
}

/// Arguments of `patwin impact`.
#[derive(Debug, clap::Args)]
pub struct ImpactArgs {
    /// A scenario whose operator touches (scenarios/impact_position.json, impact_pvai.json).
    pub scenario: PathBuf,
    /// The relative speed (m/s), overriding `operator.touch.speed_m_per_s`.
    #[arg(long, allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// What moves: the free body region or the arm (makes the touch a free flight).
    #[arg(long, value_enum)]
    pub moving: Option<MovingArg>,
    /// The gap the mover closes (m), overriding `operator.touch.standoff_m`: a coasting arm
    /// slows on its joints' friction, so launch it a millimetre or so away.
    #[arg(long, allow_negative_numbers = true)]
    pub standoff: Option<f64>,
    /// The controller: the scenario's holding, or off (`control.off`).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Write the run as MCAP here (default: no recording).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulated duration (s), overriding the scenario's.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Run under this realism profile (ideal, realistic) instead of the scenario's.
    #[arg(long, value_name = "PROFILE")]
    pub realism: Option<patwin::scenario::Profile>,
    /// One JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Exit code of an impact within the region's transient limit.
pub const EXIT_WITHIN: i32 = 0;
/// Exit code of an impact above it, or of a run in which the region never met the arm.
pub const EXIT_ABOVE: i32 = 2;

pub fn run(args: ImpactArgs) -> anyhow::Result<i32> {
    super::run::check_seconds("--duration", args.duration)?;
    if let Some(v) = args.speed
        && !(v > 0.0 && v.is_finite())
    {
        anyhow::bail!("--speed {v}: a speed is a positive number of m/s");
    }
    if let Some(d) = args.standoff
        && !(d >= 0.0 && d.is_finite())
    {
        anyhow::bail!("--standoff {d}: a gap is a number of m >= 0");
    }
    if let Some(out) = &args.out {
        super::run::check_output_file("--out", out)?;
    }
    let file = &args.scenario;
    let mut scenario = patwin::scenario::load(file)?;
    if let Some(p) = args.realism {
        scenario.realism = RealismSpec::profile(p);
    }
    let touch = scenario
        .operator
        .as_mut()
        .and_then(|o| o.touch.as_mut())
        .with_context(|| {
            format!(
                "{}: operator.touch: an impact needs an operator that touches (see \
                 scenarios/impact_position.json)",
                file.display()
            )
        })?;
    if let Some(v) = args.speed {
        touch.speed_m_per_s = v;
    }
    if let Some(d) = args.standoff {
        touch.standoff_m = d;
    }
    if let Some(m) = args.moving {
        touch.free_flight = true;
        touch.moving = match m {
            MovingArg::BodyRegion => Mover::BodyRegion,
            MovingArg::Arm => Mover::Arm,
        };
    }
    if let Some(c) = args.controller {
        scenario.control.off = c == ControllerArg::Off;
    }
    let region = scenario
        .operator
        .as_ref()
        .map(|o| o.body_region)
        .unwrap_or_default();
    let setup = Setup::build(scenario, file, args.duration)?;
    if let Some(out) = &args.out {
        super::run::check_space(
            out,
            (setup.duration_s() / setup.scenario().ts_s).round(),
            1,
            true,
        )?;
    }
    let name = setup.scenario().name.clone();
    let moving = setup
        .scenario()
        .operator
        .as_ref()
        .and_then(|o| o.touch.as_ref())
        .map_or("body region", |t| match (t.free_flight, t.moving) {
            (true, Mover::Arm) => "arm",
            (true, Mover::BodyRegion) => "body region (free)",
            (false, _) => "body region (held by the person's arm)",
        });
    let controller = if setup.scenario().control.off {
        "off (gravity compensation only)".to_string()
    } else {
        format!("{:?} holding", setup.scenario().control.control_type).to_lowercase()
    };
    let opts = RunOptions {
        interrupt: Some(super::run::interrupt_flag()),
        ..match &args.out {
            Some(out) => RunOptions::recording(out),
            None => RunOptions::default(),
        }
    };
    let summary = sim::run(setup, opts);
    match &summary.ending {
        Ending::Failed(r) => anyhow::bail!("{}: {r}", file.display()),
        Ending::Interrupted => return Ok(super::run::EXIT_INTERRUPTED),
        _ => {}
    }
    let impact = summary.impact.clone();
    let within = impact.as_ref().is_some_and(|i| i.peak_n <= i.limit_n)
        && !matches!(summary.ending, Ending::Diverged(_));
    if args.json {
        let doc = serde_json::json!({
            "scenario": name,
            "body_region": region,
            "moving": moving,
            "controller": controller,
            "impact": impact,
            "power_force_limiting": summary.power_force_limiting,
            "ending": summary.ending,
            "recording": args.out,
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print!(
            "{}",
            report(&name, region, moving, &controller, &summary, &args.out)
        );
    }
    Ok(if within { EXIT_WITHIN } else { EXIT_ABOVE })
}

/// The text report of an impact run.
fn report(
    name: &str,
    region: patwin::contact::BodyRegion,
    moving: &str,
    controller: &str,
    summary: &sim::Summary,
    out: &Option<PathBuf>,
) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let region_name = serde_json::to_value(region)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let _ = writeln!(s, "{name}: {moving} moving, controller {controller}");
    let Some(i) = &summary.impact else {
        let _ = writeln!(
            s,
            "  no contact: the {region_name} never met the arm ({:?}){}",
            summary.ending,
            if moving == "arm" {
                "; a coasting arm slows on its joints' friction: launch it closer (--standoff \
                 0.001)"
            } else {
                ""
            }
        );
        return s;
    };
    let mu = if i.robot_mass_kg.is_finite() {
        i.robot_mass_kg * i.region_mass_kg / (i.robot_mass_kg + i.region_mass_kg)
    } else {
        i.region_mass_kg
    };
    let rows = [
        ("first contact", format!("{:.4} s on {}", i.time_s, i.link)),
        ("closing speed v", format!("{:.3} m/s", i.speed_m_per_s)),
        (
            "robot mass m_R",
            format!(
                "{:.3} kg (1/(u J M^-1 J^T u) from the twin's model, along the contact normal)",
                i.robot_mass_kg
            ),
        ),
        (
            "body region",
            format!(
                "{region_name}: m_H {:.2} kg, k {:.0} N/mm (ISO/TS 15066 Tables A.2, A.3)",
                i.region_mass_kg,
                i.stiffness_n_per_m / 1e3
            ),
        ),
        ("reduced mass mu", format!("{mu:.3} kg")),
        (
            "v sqrt(mu k)",
            format!("{:.1} N (ISO/TS 15066 Annex A)", i.predicted_peak_n),
        ),
        (
            "peak",
            format!(
                "{:.1} N ({:+.1} % of v sqrt(mu k)); the monitor's sensor read {:.1} N",
                i.peak_n,
                100.0 * (i.peak_n / i.predicted_peak_n - 1.0),
                i.sensed_peak_n
            ),
        ),
        (
            "duration",
            format!(
                "{:.2} ms{} (pi sqrt(mu/k) = {:.2} ms)",
                i.duration_s * 1e3,
                if i.ended { "" } else { ", still touching" },
                std::f64::consts::PI * (mu / i.stiffness_n_per_m).sqrt() * 1e3
            ),
        ),
        (
            "transient limit",
            format!(
                "{:.0} N: {}; v_max {:.3} m/s, v at {:.2} of it",
                i.limit_n,
                if i.peak_n <= i.limit_n {
                    "within"
                } else {
                    "ABOVE"
                },
                i.v_max_m_per_s,
                i.speed_m_per_s / i.v_max_m_per_s
            ),
        ),
    ];
    for (k, v) in rows {
        let _ = writeln!(s, "  {k:<16} {v}");
    }
    if let Ending::Diverged(r) = &summary.ending {
        let _ = writeln!(s, "  {:<16} diverged: {r}", "ending");
    }
    if let Some(out) = out {
        let _ = writeln!(s, "  {:<16} {}", "recording", out.display());
    }
    s
}
