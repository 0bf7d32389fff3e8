//! `patwin analyze pasf`, `patwin analyze sensitivity`, `patwin analyze stability` and
//! `patwin analyze response` (docs/interfaces.md).
//!
//! Results go to stdout (tables, or one JSON document with `--json`); errors to stderr. Gains
//! at the -300 dB floor (an exact zero) are written as "zero" in the tables, -300 in JSON.

use anyhow::Context;
use patwin::analysis::bode::log_grid;
use patwin::analysis::interference;
use patwin::analysis::pasf_response::{PasfAnalysis, pasf_response};
use patwin::analysis::sensitivity::{Gear, SensitivityParams, default_grid, sensitivity_response};
use patwin::analysis::stability::{margins, max_stable_g};
use patwin::control::ControlType;
use serde::Serialize;

/// The `analyze` subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum AnalyzeCommand {
    /// Frequency response of the PASF: analytic (eq. 5) and measured from the discrete filter.
    Pasf {
        /// Period Π (s).
        #[arg(long)]
        period: f64,
        /// Separation frequency ρ (rad/s).
        #[arg(long)]
        rho: f64,
        /// Order of the PASF (1 = the paper's; m >= 2: Butterworth per phase).
        #[arg(long, default_value_t = 1)]
        order: usize,
        /// Sample time of the discrete filter (s); default: Π split into round(Π/1e-4) samples.
        #[arg(long)]
        ts: Option<f64>,
        /// Lowest frequency of the log grid (rad/s); default 2π/Π/100.
        #[arg(long)]
        omega_min: Option<f64>,
        /// Highest frequency of the log grid (rad/s); default 10·2π/Π.
        #[arg(long)]
        omega_max: Option<f64>,
        /// Points of the log grid (the harmonics k = 0..5 and notches are added).
        #[arg(long, default_value_t = 61)]
        points: usize,
        /// One JSON document on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Complementary sensitivity T(jω) of a control type (eq. 12 ... 37); defaults: Fig. 7.
    Sensitivity {
        #[command(flatten)]
        loop_args: LoopArgs,
        /// Lowest frequency (rad/s).
        #[arg(long, default_value_t = 1e-2)]
        omega_min: f64,
        /// Highest frequency (rad/s).
        #[arg(long, default_value_t = 1e4)]
        omega_max: f64,
        /// Number of log-spaced points.
        #[arg(long, default_value_t = 601)]
        points: usize,
        /// One JSON document on stdout.
        #[arg(long)]
        json: bool,
    },
    /// T(jω) measured on the twin with stepped sines injected into a joint's drive, beside the
    /// analytic T of `analyze sensitivity --scenario` (free space: the joint's viscous friction
    /// as the environment).
    Response {
        #[command(flatten)]
        loop_args: LoopArgs,
        /// Amplitude of the injected current (A); default 0.15 of the joint's current limit.
        #[arg(long)]
        amplitude: Option<f64>,
        /// Lowest test frequency (rad/s).
        #[arg(long, default_value_t = 50.0)]
        omega_min: f64,
        /// Highest test frequency (rad/s); default 0.3 of the Nyquist frequency π/ts.
        #[arg(long)]
        omega_max: Option<f64>,
        /// Number of log-spaced test frequencies (one run each).
        #[arg(long, default_value_t = 6)]
        points: usize,
        /// Settling time before each measurement (s; whole periods, at least two).
        #[arg(long, default_value_t = 0.1)]
        settle: f64,
        /// Whole periods measured per frequency.
        #[arg(long, default_value_t = 4)]
        periods: usize,
        /// Writes the measured points over the analytic curve to this PNG.
        #[arg(long, value_name = "PATH")]
        png: Option<std::path::PathBuf>,
        /// One JSON document on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Stability margins of the nominal loop with its delay, amplifier lag and velocity filter,
    /// and the largest DOB cutoff g it tolerates.
    Stability {
        #[command(flatten)]
        loop_args: LoopArgs,
        /// The largest cutoff g (rad/s) the search for the limit tries.
        #[arg(long, default_value_t = 1e5)]
        g_max: f64,
        /// One JSON document on stdout.
        #[arg(long)]
        json: bool,
    },
}

/// The loop of `analyze sensitivity` and `analyze stability`: flags, or a scenario's joint.
#[derive(clap::Args, Debug)]
pub struct LoopArgs {
    /// Control type: position, force, impedance, pvaf, pfav, pvai, piav, pfai, piaf
    /// (default: the scenario's).
    #[arg(long)]
    control: Option<String>,
    /// Take the parameters from a scenario instead: its first controlled joint's (or
    /// `--joint`'s) Jn, g, Ki, Kd, Kf, Jv, Dv, Kv, the P/A ρ and Π, Ktn, the wall's impedance in
    /// joint space when the wall resists that joint, the realism block's delay and amplifier,
    /// ts and g_pd. Flags given as well override the scenario's values.
    #[arg(long)]
    scenario: Option<std::path::PathBuf>,
    /// Index into the scenario's controlled joints.
    #[arg(long, default_value_t = 0)]
    joint: usize,
    /// With --scenario: this realism profile instead of its own block (ideal, realistic).
    #[arg(long, value_name = "PROFILE")]
    realism: Option<patwin::scenario::Profile>,
    /// Nominal mass/inertia Mn (kg or kg m²; default 0.3).
    #[arg(long)]
    mn: Option<f64>,
    /// Nominal force/torque constant Ktn (cancels in T; default 0.24).
    #[arg(long)]
    ktn: Option<f64>,
    /// DOB (and RTOB) cutoff g (rad/s; default 500).
    #[arg(long)]
    g: Option<f64>,
    /// Position gain Ki (s⁻²; default 6400).
    #[arg(long)]
    ki: Option<f64>,
    /// Velocity gain Kd (s⁻¹; default 240).
    #[arg(long)]
    kd: Option<f64>,
    /// Force gain Kf (default 5).
    #[arg(long)]
    kf: Option<f64>,
    /// Virtual inertia Mv (default 0.1).
    #[arg(long)]
    mv: Option<f64>,
    /// Virtual viscosity Dv (default 50).
    #[arg(long)]
    dv: Option<f64>,
    /// Virtual stiffness Kv (default 800).
    #[arg(long)]
    kv: Option<f64>,
    /// ρ (rad/s; default 1).
    #[arg(long)]
    rho: Option<f64>,
    /// Π (s; default 2π).
    #[arg(long)]
    period: Option<f64>,
    /// Environment viscosity D (default 10).
    #[arg(long = "env-d")]
    env_d: Option<f64>,
    /// Environment stiffness K (default 1000).
    #[arg(long = "env-k")]
    env_k: Option<f64>,
    /// Computation delay in ticks of --ts (default 0, or the scenario's realism block).
    #[arg(long)]
    delay_ticks: Option<usize>,
    /// Sample time (s) of the delay's ticks and of the zero-order hold's Ts/2 (default 1e-4
    /// with --delay-ticks, else none; a scenario's ts_s).
    #[arg(long)]
    ts: Option<f64>,
    /// Current amplifier bandwidth (Hz); 0: an ideal current source (the default).
    #[arg(long)]
    amplifier_hz: Option<f64>,
    /// Pseudo-derivative cutoff (rad/s) of the measured velocity; 0: the true velocity (the
    /// default without a scenario).
    #[arg(long)]
    g_pd: Option<f64>,
    /// A rigid joint even where the scenario's realism makes the gear flexible
    #[arg(long, conflicts_with_all = ["gear_stiffness", "gear_damping", "rotor_inertia", "link_inertia"])]
    rigid_gears: bool,
    /// Flexible gear: torsional stiffness k (N m/rad, link side; needs the two inertias)
    #[arg(long, value_name = "N_M_PER_RAD")]
    gear_stiffness: Option<f64>,
    /// Flexible gear: torsional damping c (N m s/rad, link side; default 0)
    #[arg(long, value_name = "N_M_S_PER_RAD")]
    gear_damping: Option<f64>,
    /// Flexible gear: reflected rotor inertia J_m = Gr² J_rotor (kg m²)
    #[arg(long, value_name = "KG_M2")]
    rotor_inertia: Option<f64>,
    /// Flexible gear: link-side inertia J_l it drives (kg m²)
    #[arg(long, value_name = "KG_M2")]
    link_inertia: Option<f64>,
}

#[derive(Serialize)]
struct PasfJson<'a> {
    #[serde(flatten)]
    response: &'a patwin::analysis::PasfResponse,
    interference: Vec<interference::InterferenceComparison>,
}

/// Runs an `analyze` subcommand; returns the exit code.
pub fn run(cmd: AnalyzeCommand) -> anyhow::Result<i32> {
    match cmd {
        AnalyzeCommand::Pasf {
            period,
            rho,
            order,
            ts,
            omega_min,
            omega_max,
            points,
            json,
        } => {
            for (flag, v) in [("--period", period), ("--rho", rho)] {
                if !(v.is_finite() && v > 0.0) {
                    anyhow::bail!("analyze pasf: {flag}: {v} must be a finite positive number");
                }
            }
            if let Some(ts) = ts
                && !(ts.is_finite() && ts > 0.0 && ts <= period)
            {
                anyhow::bail!("analyze pasf: --ts: {ts} s must be positive and at most --period");
            }
            let a = PasfAnalysis {
                period,
                rho,
                order,
                ts,
                omega_min,
                omega_max,
                points,
            };
            let r = pasf_response(&a).context("analyze pasf")?;
            let orders: Vec<usize> = if order == 1 {
                vec![1, 2, 3]
            } else {
                vec![1, order]
            };
            let cmp = interference::compare(&orders, rho, period)
                .context("analyze pasf: interference")?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&PasfJson {
                        response: &r,
                        interference: cmp
                    })?
                );
            } else {
                println!(
                    "PASF order {} period {} s rho {} rad/s ts {} s",
                    r.order,
                    r.period,
                    r.rho,
                    short(r.ts)
                );
                println!(
                    "method: discrete = the filter at ts driven to steady state (harmonics,\n\
                     \x20       notches); lifted = one phase of it, one sample per period (exact\n\
                     \x20       for the discrete filter; the log grid)"
                );
                println!(
                    "{:>12} {:>12} {:>10} {:>12} {:>10}  method",
                    "omega", "analytic dB", "deg", "measured dB", "deg"
                );
                for p in &r.points {
                    println!(
                        "{:>12.5} {:>12} {:>10.3} {:>12} {:>10.3}  {}",
                        p.omega,
                        db(p.analytic.gain_db),
                        p.analytic.phase_deg,
                        db(p.measured.gain_db),
                        p.measured.phase_deg,
                        p.method
                    );
                }
                let worst = r.points.iter().map(|p| p.error).fold(0.0, f64::max);
                println!("largest |measured - analytic| = {worst:.3e}");
                println!("interference (1-F)F, eq. 7 (peak, band mean square; 5 % settling time):");
                for c in &cmp {
                    println!(
                        "  order {}: equal rho {:.4}: peak {:.3}, mean square {:.3e} ({:+.2} dB), settling {:.1} s; \
                         equal convergence rho {:.4}: mean square {:.3e} ({:+.2} dB)",
                        c.equal_rho.order,
                        c.equal_rho.rho,
                        c.equal_rho.peak,
                        c.equal_rho.mean_square,
                        c.mean_square_db_equal_rho,
                        c.equal_rho.settling_time,
                        c.equal_convergence.rho,
                        c.equal_convergence.mean_square,
                        c.mean_square_db_equal_convergence
                    );
                }
            }
            Ok(0)
        }
        AnalyzeCommand::Sensitivity {
            loop_args,
            omega_min,
            omega_max,
            points,
            json,
        } => {
            let (c, p) =
                loop_params(&loop_args).map_err(|e| anyhow::anyhow!("analyze sensitivity: {e}"))?;
            if !(omega_min > 0.0 && omega_max > omega_min) {
                anyhow::bail!("analyze sensitivity: need 0 < --omega-min < --omega-max");
            }
            let grid = if (omega_min, omega_max, points) == (1e-2, 1e4, 601) {
                default_grid()
            } else {
                log_grid(omega_min, omega_max, points.max(2))
            };
            let r = sensitivity_response(c, &p, &grid);
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("complementary sensitivity T(jw) of {c}");
                println!(
                    "  T = -(Q s + K_c)/(s + (1 - Q) Ze/Mn + K_c) as in eq. (12)-(37) (with the \
                     loop's delay, amplifier and velocity filter P Gv: \
                     -P Gv (Q s + K_c)/((1 - Q)(s + Ze/Mn) + P Gv (Q s + K_c))); the minus sign \
                     puts the phase at 180 deg at DC"
                );
                print!("{}", param_table(&p));
                println!("  gear: {}", gear_line(p.gear.as_ref()));
                if p.gear.is_some() {
                    println!(
                        "  with the gear: T = -L/(1 + L), L = P Gv Mn H (Q s + K_c)/(1 - Q), H the \
                         rotor's admittance of the two-inertia plant"
                    );
                }
                println!("{:>12} {:>10} {:>10}", "omega", "gain dB", "phase deg");
                for q in &r.points {
                    println!(
                        "{:>12.5} {:>10} {:>10.3}",
                        q.omega,
                        db(q.gain_db),
                        q.phase_deg
                    );
                }
            }
            Ok(0)
        }
        AnalyzeCommand::Response {
            loop_args,
            amplitude,
            omega_min,
            omega_max,
            points,
            settle,
            periods,
            png,
            json,
        } => response(
            &loop_args, amplitude, omega_min, omega_max, points, settle, periods, png, json,
        )
        .map_err(|e| anyhow::anyhow!("analyze response: {e}")),
        AnalyzeCommand::Stability {
            loop_args,
            g_max,
            json,
        } => {
            let (c, p) =
                loop_params(&loop_args).map_err(|e| anyhow::anyhow!("analyze stability: {e}"))?;
            if !(g_max > 1.0 && g_max.is_finite()) {
                anyhow::bail!("analyze stability: --g-max {g_max} must be a number above 1");
            }
            let m = margins(c, &p);
            let g_limit = max_stable_g(c, &p, 1.0, g_max);
            if json {
                let doc = serde_json::json!({
                    "control": c,
                    "params": p,
                    "margins": m,
                    "max_stable_g_rad_s": g_limit,
                    "g_max_searched_rad_s": g_max,
                });
                println!("{}", serde_json::to_string(&doc)?);
                return Ok(if m.stable { 0 } else { 2 });
            }
            let opt = |x: Option<f64>, unit: &str| {
                x.map(|v| format!("{v:.1} {unit}"))
                    .unwrap_or_else(|| "none".into())
            };
            println!("stability of the nominal {c} loop, 1 + L(jw) = 0");
            println!(
                "  Mn {}, g {} rad/s, Ki {}, Kd {}, Kf {}, Mv {}, Dv {}, Kv {}, environment D {} K {}",
                p.mn, p.g, p.ki, p.kd, p.kf, p.mv, p.dv, p.kv, p.d, p.k
            );
            println!(
                "  delay {:.3} ms + zero-order hold {:.3} ms, amplifier {}, velocity filter {}",
                1e3 * p.delay_s,
                0.5e3 * p.ts,
                if p.amplifier_hz > 0.0 {
                    format!("{} Hz", p.amplifier_hz)
                } else {
                    "ideal".into()
                },
                if p.g_pd > 0.0 {
                    format!("g_pd {} rad/s", p.g_pd)
                } else {
                    "none".into()
                }
            );
            println!("  gear: {}", gear_line(p.gear.as_ref()));
            println!(
                "  phase margin {} at {}",
                opt(m.phase_margin_deg, "deg"),
                opt(m.gain_crossover_rad_s, "rad/s")
            );
            println!(
                "  gain margin  {} at {}",
                opt(m.gain_margin_db, "dB"),
                opt(m.phase_crossover_rad_s, "rad/s")
            );
            if let Some(e) = m.envelope {
                println!("  (the margins of the {e} loop, the worse of the P/A law's two)");
            }
            if let Some(x) = m.comb_growth_per_s {
                println!(
                    "  slow modes at the PASF's harmonics: largest growth {x:.3e} 1/s{}",
                    if x > 0.0 {
                        format!(" (grows, e-folding in {:.0} s)", 1.0 / x)
                    } else {
                        " (all decay)".into()
                    }
                );
            }
            println!("  stable: {}", if m.stable { "yes" } else { "NO" });
            match g_limit {
                Some(g) if g >= g_max.min(0.99 * std::f64::consts::PI / p.ts.max(1e-300)) => {
                    println!(
                        "  largest stable DOB cutoff g: {g:.0} rad/s or more (the end of the \
                         search: --g-max, or the Nyquist frequency pi/ts)"
                    )
                }
                Some(g) => println!(
                    "  largest stable DOB cutoff g: {g:.0} rad/s ({:.2}x this loop's g)",
                    g / p.g
                ),
                None => println!("  largest stable DOB cutoff g: none from 1 rad/s up"),
            }
            Ok(if m.stable { 0 } else { 2 })
        }
    }
}

/// `analyze response`: T measured on the twin against the analysis (module docs of
/// [`patwin::analysis::twin_response`]).
#[allow(clippy::too_many_arguments)]
fn response(
    args: &LoopArgs,
    amplitude: Option<f64>,
    omega_min: f64,
    omega_max: Option<f64>,
    points: usize,
    settle: f64,
    periods: usize,
    png: Option<std::path::PathBuf>,
    json: bool,
) -> anyhow::Result<i32> {
    use patwin::analysis::twin_response::{ResponseOptions, measure_response, test_frequencies};
    let path = args
        .scenario
        .as_ref()
        .ok_or_else(|| anyhow::anyhow!("--scenario: needed (the twin runs it)"))?;
    let (c, mut p) = loop_params(args)?;
    let setup = patwin::scenario::Setup::from_file_as(path, Some(0.01), args.realism)?;
    let j = setup.controlled()[args.joint];
    let joint = &setup.description().joints[j];
    // Free space: the plant's environment is the joint's viscous friction (Coulomb friction
    // is a constant torque while the joint keeps moving one way), unless a wall resists it.
    let walled = setup
        .scenario()
        .wall
        .as_ref()
        .is_some_and(|w| w.joint == joint.name);
    if !walled {
        p.d = args.env_d.unwrap_or(joint.viscous_friction);
        p.k = args.env_k.unwrap_or(0.0);
    }
    let ts = setup.scenario().ts_s;
    let nyquist = std::f64::consts::PI / ts;
    let hi = omega_max.unwrap_or(0.3 * nyquist);
    if !(omega_min > 0.0 && hi > omega_min && points >= 1) {
        anyhow::bail!("need 0 < --omega-min < --omega-max and --points >= 1");
    }
    let limit = setup.joint_params()[j].nominal.current_limit;
    let opts = ResponseOptions {
        joint: args.joint,
        amplitude_a: amplitude.unwrap_or(0.15 * limit),
        omegas: test_frequencies(omega_min, hi, points),
        settle_s: settle,
        periods,
    };
    let r = measure_response(path, args.realism, c, &p, &opts)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    if let Some(png) = &png {
        response_png(&r, png)?;
    }
    if json {
        println!("{}", serde_json::to_string(&r)?);
        return Ok(0);
    }
    println!(
        "T(jw) of {c} on {}, measured on the twin: {} A sines injected into the drive behind the controller (u/d = -L/(1 + L)), least squares over {} whole periods after {} s of settling (at least 2 periods)",
        r.joint, opts.amplitude_a, periods, settle
    );
    print!("{}", param_table(&p));
    println!("  gear: {}", gear_line(p.gear.as_ref()));
    println!(
        "  truth's inertia at the posture {} kg m^2 against Mn {}{}",
        short(r.truth_inertia),
        short(p.mn),
        if (p.mn / r.truth_inertia - 1.0).abs() > 1e-3 {
            ": the nominal model is off, the twin measures the truth"
        } else {
            ""
        }
    );
    println!(
        "{:>10} {:>10} {:>9} {:>10} {:>9} {:>9} {:>9}",
        "omega", "analytic", "deg", "measured", "deg", "err dB", "err deg"
    );
    for q in &r.points {
        println!(
            "{:>10.2} {:>10.3} {:>9.2} {:>10.3} {:>9.2} {:>+9.3} {:>+9.2}",
            q.omega,
            q.analytic.gain_db,
            q.analytic.phase_deg,
            q.measured.gain_db,
            q.measured.phase_deg,
            q.gain_error_db,
            q.phase_error_deg
        );
    }
    println!(
        " (the analysis is continuous: its Tustin filters and zero-order hold depart from the sampled loop as w ts grows; Nyquist pi/ts = {nyquist:.0} rad/s)"
    );
    Ok(0)
}

/// The measured points over the analytic T, gain and phase.
fn response_png(
    r: &patwin::analysis::twin_response::TwinResponse,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    use crate::plot::render::{Figure, Line, Mark, Panel, colors, render};
    use patwin::analysis::sensitivity::complementary_sensitivity;
    use std::sync::Arc;
    let lo = r.points.first().map(|q| q.omega).unwrap_or(1.0) / 2.0;
    let hi = r.points.last().map(|q| q.omega).unwrap_or(1.0) * 2.0;
    let grid = log_grid(lo, hi, 400);
    let an: Vec<patwin::analysis::Bode> = grid
        .iter()
        .map(|&w| {
            patwin::analysis::Bode::from_complex(complementary_sensitivity(r.control, &r.params, w))
        })
        .collect();
    let x = Arc::new(grid.clone());
    let mx = Arc::new(r.points.iter().map(|q| q.omega).collect::<Vec<_>>());
    let panel = |title: &str, y_label: &str, y: Vec<f64>, m: Vec<f64>| {
        let mut p = Panel {
            title: title.into(),
            x_label: "ω (rad/s)".into(),
            y_label: y_label.into(),
            x_log: true,
            x_range: Some((lo, hi)),
            ..Default::default()
        };
        p.lines
            .push(Line::new("analytic", colors::CYCLE[0], x.clone(), y).width(2));
        p.lines.push(
            Line::new("measured on the twin", colors::CYCLE[1], mx.clone(), m).mark(Mark::Circles),
        );
        p
    };
    let fig = Figure {
        title: format!(
            "T(jω) of {} on {}: analytic and measured on the twin",
            r.control, r.joint
        ),
        width: 1200,
        height: 900,
        cols: 1,
        panels: vec![
            panel(
                "gain of T(jω)",
                "gain (dB)",
                an.iter().map(|b| b.gain_db).collect(),
                r.points.iter().map(|q| q.measured.gain_db).collect(),
            ),
            panel(
                "phase of T(jω)",
                "phase (deg)",
                an.iter().map(|b| b.phase_deg).collect(),
                r.points.iter().map(|q| q.measured.phase_deg).collect(),
            ),
        ],
    };
    render(&fig, path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// The gear of a loop in one line: its values and modes, or "rigid".
fn gear_line(g: Option<&Gear>) -> String {
    match g {
        None => "rigid".into(),
        Some(g) => format!(
            "flexible, k {} N m/rad, c {} N m s/rad, rotor J_m {} kg m^2, link J_l {} kg m^2 \
             (mode {:.0} rad/s, anti-resonance {:.0} rad/s; the encoder on the rotor, the \
             truth's inertias against Mn)",
            short(g.stiffness),
            short(g.damping),
            short(g.rotor_inertia),
            short(g.link_inertia),
            g.mode_rad_s(),
            g.antiresonance_rad_s()
        ),
    }
}

/// A gain in dB for a table: the floor of [`patwin::analysis::bode`] (an exact zero) as "zero".
fn db(x: f64) -> String {
    if x <= patwin::analysis::bode::GAIN_FLOOR_DB {
        "zero".into()
    } else {
        format!("{x:.4}")
    }
}

/// A number without float noise: 0.00010000249999999999 as 0.0001 (6 significant digits).
fn short(x: f64) -> String {
    let s = format!("{:.6e}", x);
    let v: f64 = s.parse().unwrap_or(x);
    format!("{v}")
}

/// The loop's parameters, one per line with units.
fn param_table(p: &SensitivityParams) -> String {
    let mut s = String::new();
    for (name, v, unit) in [
        ("Mn (nominal inertia)", p.mn, "kg m^2"),
        ("Ktn (cancels in T)", p.ktn, "N m/A"),
        ("g (DOB cutoff)", p.g, "rad/s"),
        ("Ki", p.ki, "1/s^2"),
        ("Kd", p.kd, "1/s"),
        ("Kf", p.kf, ""),
        ("Mv", p.mv, "kg m^2"),
        ("Dv", p.dv, "N m s/rad"),
        ("Kv", p.kv, "N m/rad"),
        ("rho", p.rho, "rad/s"),
        ("Pi (period)", p.period, "s"),
        ("environment D", p.d, "N m s/rad"),
        ("environment K", p.k, "N m/rad"),
        ("delay", p.delay_s, "s"),
        ("ts (zero-order hold)", p.ts, "s"),
        ("amplifier bandwidth (0: ideal)", p.amplifier_hz, "Hz"),
        ("g_pd (0: true velocity)", p.g_pd, "rad/s"),
    ] {
        s.push_str(&format!("  {name:<32} {:>12} {unit}\n", short(v)));
    }
    s
}

/// The flexible gear of the loop: the scenario's (`from_scenario`) with the flags' values over
/// it, none with `--rigid-gears`.
fn gear(args: &LoopArgs, from_scenario: Option<Gear>) -> anyhow::Result<Option<Gear>> {
    if args.rigid_gears {
        return Ok(None);
    }
    let flags = [
        args.gear_stiffness,
        args.gear_damping,
        args.rotor_inertia,
        args.link_inertia,
    ];
    let g = match from_scenario {
        Some(g) => g,
        None if flags.iter().all(Option::is_none) => return Ok(None),
        None => {
            let need = |v: Option<f64>, flag: &str| {
                v.ok_or_else(|| {
                    anyhow::anyhow!(
                        "{flag}: needed for a flexible gear (or give --scenario with one)"
                    )
                })
            };
            Gear {
                stiffness: need(args.gear_stiffness, "--gear-stiffness")?,
                damping: 0.0,
                rotor_inertia: need(args.rotor_inertia, "--rotor-inertia")?,
                link_inertia: need(args.link_inertia, "--link-inertia")?,
            }
        }
    };
    let g = Gear {
        stiffness: args.gear_stiffness.unwrap_or(g.stiffness),
        damping: args.gear_damping.unwrap_or(g.damping),
        rotor_inertia: args.rotor_inertia.unwrap_or(g.rotor_inertia),
        link_inertia: args.link_inertia.unwrap_or(g.link_inertia),
    };
    g.check().map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(Some(g))
}

/// The control type and loop parameters `args` describe.
fn loop_params(args: &LoopArgs) -> anyhow::Result<(ControlType, SensitivityParams)> {
    let mut p = SensitivityParams::default();
    let mut scenario_type = None;
    let mut delay_ticks = 0usize;
    if let Some(path) = &args.scenario {
        let setup = patwin::scenario::Setup::from_file_as(path, Some(0.01), args.realism)?;
        let s = &setup.scenario();
        let joint = args.joint;
        let j = *setup.controlled().get(joint).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: --joint {joint}: the scenario controls {} joints",
                path.display(),
                setup.controlled().len()
            )
        })?;
        // The controller's beliefs as the run builds them (the profile's inertia and
        // torque-constant errors included), not the raw gains.
        let nominal = &setup.joint_params()[j].nominal;
        let gains = &setup.joint_params()[j].gains;
        p.mn = nominal.jn;
        p.g = gains.g_dob;
        p.ki = gains.ki;
        p.kd = gains.kd;
        p.kf = gains.kf;
        // Impedance gains only where the scenario has them (others keep the defaults).
        if gains.mv > 0.0 {
            p.mv = gains.mv;
            p.dv = gains.dv;
            p.kv = gains.kv;
        }
        p.rho = s.control.pasf.rho;
        p.period = s.control.pasf.period;
        p.ktn = nominal.ktn;
        if let (Some(w), Some(wall)) = (&s.wall, setup.environment().wall())
            && w.joint == setup.description().joints[j].name
        {
            let (k, d) = wall.joint_impedance();
            p.k = k;
            p.d = d;
        }
        p.ts = s.ts_s;
        p.g_pd = gains.g_pd;
        p.amplifier_hz = setup.realism().amplifier_bandwidth_hz.unwrap_or(0.0);
        delay_ticks = setup.realism().delay_ticks;
        p.gear = Gear::of_joint(&setup, j);
        scenario_type = Some(s.control.control_type);
    } else if args.realism.is_some() {
        anyhow::bail!("--realism: needs --scenario");
    }
    for (dst, src) in [
        (&mut p.mn, args.mn),
        (&mut p.ktn, args.ktn),
        (&mut p.g, args.g),
        (&mut p.ki, args.ki),
        (&mut p.kd, args.kd),
        (&mut p.kf, args.kf),
        (&mut p.mv, args.mv),
        (&mut p.dv, args.dv),
        (&mut p.kv, args.kv),
        (&mut p.rho, args.rho),
        (&mut p.period, args.period),
        (&mut p.d, args.env_d),
        (&mut p.k, args.env_k),
        (&mut p.amplifier_hz, args.amplifier_hz),
        (&mut p.g_pd, args.g_pd),
    ] {
        if let Some(v) = src {
            *dst = v;
        }
    }
    p.gear = gear(args, p.gear)?;
    if let Some(d) = args.delay_ticks {
        delay_ticks = d;
    }
    if let Some(ts) = args.ts {
        p.ts = ts;
    } else if delay_ticks > 0 && p.ts == 0.0 {
        p.ts = 1e-4;
    }
    p.delay_s = delay_ticks as f64 * p.ts;
    let c: ControlType = match (&args.control, scenario_type) {
        (Some(name), _) => name.parse().map_err(|e: patwin::control::ControlError| {
            anyhow::anyhow!("--control: {}", e.reason())
        })?,
        (None, Some(t)) => t,
        (None, None) => anyhow::bail!("give --control TYPE or --scenario FILE"),
    };
    for (name, v) in [
        ("mn", p.mn),
        ("g", p.g),
        ("mv", p.mv),
        ("rho", p.rho),
        ("period", p.period),
    ] {
        if !(v.is_finite() && v > 0.0) {
            anyhow::bail!("--{name}: {v} must be a finite positive number");
        }
    }
    for (name, v) in [
        ("ts", p.ts),
        ("amplifier-hz", p.amplifier_hz),
        ("g-pd", p.g_pd),
        ("env-d", p.d),
        ("env-k", p.k),
        ("ki", p.ki),
        ("kd", p.kd),
        ("kf", p.kf),
        ("dv", p.dv),
        ("kv", p.kv),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            anyhow::bail!("--{name}: {v} must be a finite number >= 0");
        }
    }
    Ok((c, p))
}
