//! `patwin inspect`: the robot model as the twin sees it (joints, limits, motors, friction,
//! armature, link masses) and, at a posture, the tool pose, the gravity torques that hold the
//! posture and the joint-space mass-matrix diagonal.
//!
//! Contract (`docs/interfaces.md`): `--json` writes one JSON document on stdout;
//! human text goes to a terminal or, when stdout is not a terminal, to stderr. SI units, URDF
//! joint order.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, bail};
use serde_json::{Value, json};

use patwin::robot::{NominalModel, RobotDescription};

/// Arguments of `patwin inspect`.
#[derive(clap::Args, Debug)]
pub struct InspectArgs {
    /// The robot's URDF (motors.json and postures.json are read from its directory).
    #[arg(long, default_value = "robot/motoman_yr_upj3.urdf")]
    pub urdf: PathBuf,
    /// A posture: joint angles q1,..,q6 in radians (URDF joint order), or the name of a posture
    /// in postures.json (e.g. `a`).
    #[arg(long, allow_hyphen_values = true)]
    pub posture: Option<String>,
    /// Write one JSON document on stdout instead of the human-readable report.
    #[arg(long)]
    pub json: bool,
}

/// A posture resolved from `--posture`.
struct Posture {
    /// The posture's name when given by name.
    name: Option<String>,
    /// Joint angles (rad).
    q: Vec<f64>,
}

fn parse_posture(desc: &RobotDescription, text: &str) -> anyhow::Result<Posture> {
    let text = text.trim();
    let numbers: Result<Vec<f64>, _> = text.split(',').map(|s| s.trim().parse::<f64>()).collect();
    if let Ok(q) = numbers {
        if q.len() != desc.dof() {
            bail!(
                "--posture: {} angles given for {} joints (radians, comma-separated, or a posture name)",
                q.len(),
                desc.dof()
            );
        }
        if let Some(x) = q.iter().find(|x| !x.is_finite()) {
            bail!("--posture: angle {x} is not finite");
        }
        return Ok(Posture { name: None, q });
    }
    let q = desc
        .posture(text)
        .map_err(|e| anyhow::anyhow!("--posture: {e}"))?
        .to_vec();
    Ok(Posture {
        name: Some(text.to_string()),
        q,
    })
}

/// Runs `patwin inspect`; returns the exit code (0).
pub fn run(args: InspectArgs) -> anyhow::Result<i32> {
    let desc = RobotDescription::load(&args.urdf).map_err(|e| anyhow::anyhow!("{e}"))?;
    let posture = args
        .posture
        .as_deref()
        .map(|p| parse_posture(&desc, p))
        .transpose()?;
    let model = NominalModel::new(&desc).map_err(|e| anyhow::anyhow!("{e}"))?;
    for w in desc.warnings() {
        eprintln!("warning: {}: {w}", args.urdf.display());
    }
    if let Some(p) = &posture {
        for w in desc.posture_warnings(&p.q) {
            eprintln!("warning: --posture: {w}");
        }
    }
    let doc = report(&desc, &model, posture.as_ref());
    if args.json {
        let mut out = std::io::stdout().lock();
        serde_json::to_writer_pretty(&mut out, &doc).context("writing JSON to stdout")?;
        writeln!(out).context("writing JSON to stdout")?;
    } else {
        print!("{}", human(&doc));
    }
    Ok(0)
}

fn report(desc: &RobotDescription, model: &NominalModel, posture: Option<&Posture>) -> Value {
    let joints: Vec<Value> = desc
        .joints
        .iter()
        .map(|j| {
            let m = &j.motor;
            json!({
                "name": j.name,
                "lower": j.lower,
                "upper": j.upper,
                "velocity_limit": j.velocity_limit,
                "effort_limit": j.effort,
                "gear_ratio": m.gear_ratio,
                "torque_constant": m.torque_constant,
                "current_limit": m.current_limit,
                "peak_torque": m.peak_torque(),
                "rotor_inertia": m.rotor_inertia,
                "armature": m.armature(),
                "coulomb_friction": j.coulomb_friction,
                "viscous_friction": j.viscous_friction,
                "encoder_counts": m.encoder_counts,
                "encoder_resolution": m.encoder_resolution(),
                "axis": [j.axis.x, j.axis.y, j.axis.z],
                "origin_xyz": [j.origin.translation.x, j.origin.translation.y, j.origin.translation.z],
            })
        })
        .collect();
    let links: Vec<Value> = desc
        .links
        .iter()
        .map(|l| {
            json!({
                "name": l.name,
                "mass": l.mass,
                "com": [l.com.x, l.com.y, l.com.z],
                "inertia_diagonal": [l.inertia[(0, 0)], l.inertia[(1, 1)], l.inertia[(2, 2)]],
            })
        })
        .collect();
    let postures: serde_json::Map<String, Value> = desc
        .postures
        .iter()
        .map(|(k, v)| (k.clone(), json!(v)))
        .collect();
    let mut doc = json!({
        "robot": desc.name,
        "urdf": desc.urdf_path.display().to_string(),
        "dof": desc.dof(),
        "joints": joints,
        "links": links,
        "moving_mass": model.moving_mass(),
        "gravity": [model.gravity.x, model.gravity.y, model.gravity.z],
        "postures": postures,
    });
    if let Some(p) = posture {
        let tool = model.tool_pose(&p.q);
        let (roll, pitch, yaw) = tool.rotation.euler_angles();
        let t = tool.translation.vector;
        doc["posture"] = json!({
            "name": p.name,
            "q": p.q,
            "gravity_torque": model.gravity_torques(&p.q),
            "mass_matrix_diagonal": model.mass_matrix_diagonal(&p.q),
            "tool_position": [t.x, t.y, t.z],
            "tool_rpy": [roll, pitch, yaw],
        });
    }
    doc
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn human(doc: &Value) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot {} ({} joints) from {}",
        doc["robot"].as_str().unwrap_or("?"),
        doc["dof"],
        doc["urdf"].as_str().unwrap_or("?")
    );
    let _ = writeln!(
        s,
        "\n{:<10} {:>8} {:>8} {:>8} {:>5} {:>6} {:>6} {:>7} {:>7} {:>7} {:>8} {:>10}",
        "joint",
        "lo(deg)",
        "hi(deg)",
        "v(dg/s)",
        "Gr",
        "Kt",
        "Imax",
        "Tpk",
        "Fc",
        "b",
        "armature",
        "enc(urad)"
    );
    let _ = writeln!(
        s,
        "{:<10} {:>8} {:>8} {:>8} {:>5} {:>6} {:>6} {:>7} {:>7} {:>7} {:>8} {:>10}",
        "", "", "", "", "", "N m/A", "A", "N m", "N m", "N m s", "kg m2", ""
    );
    for j in doc["joints"].as_array().into_iter().flatten() {
        let _ = writeln!(
            s,
            "{:<10} {:>8.1} {:>8.1} {:>8.1} {:>5} {:>6.3} {:>6.2} {:>7.2} {:>7.2} {:>7.2} {:>8.5} {:>10.3}",
            j["name"].as_str().unwrap_or("?"),
            num(&j["lower"]).to_degrees(),
            num(&j["upper"]).to_degrees(),
            num(&j["velocity_limit"]).to_degrees(),
            num(&j["gear_ratio"]),
            num(&j["torque_constant"]),
            num(&j["current_limit"]),
            num(&j["peak_torque"]),
            num(&j["coulomb_friction"]),
            num(&j["viscous_friction"]),
            num(&j["armature"]),
            num(&j["encoder_resolution"]) * 1e6,
        );
    }
    let _ = writeln!(s, "\n{:<10} {:>8}  com (m)", "link", "mass(kg)");
    for l in doc["links"].as_array().into_iter().flatten() {
        let c = &l["com"];
        let _ = writeln!(
            s,
            "{:<10} {:>8.3}  ({:.3}, {:.3}, {:.3})",
            l["name"].as_str().unwrap_or("?"),
            num(&l["mass"]),
            num(&c[0]),
            num(&c[1]),
            num(&c[2])
        );
    }
    let _ = writeln!(s, "moving mass {:.3} kg", num(&doc["moving_mass"]));
    if let Some(names) = doc["postures"].as_object() {
        let names: Vec<_> = names.keys().cloned().collect();
        let _ = writeln!(s, "named postures: {}", names.join(", "));
    }
    let p = &doc["posture"];
    if p.is_object() {
        let q: Vec<String> = p["q"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|x| format!("{:.2}", num(x).to_degrees()))
            .collect();
        let _ = writeln!(
            s,
            "\nposture {}q = [{}] deg",
            p["name"]
                .as_str()
                .map(|n| format!("'{n}': "))
                .unwrap_or_default(),
            q.join(", ")
        );
        let t = &p["tool_position"];
        let r = &p["tool_rpy"];
        let _ = writeln!(
            s,
            "tool0 at ({:.4}, {:.4}, {:.4}) m, rpy ({:.1}, {:.1}, {:.1}) deg",
            num(&t[0]),
            num(&t[1]),
            num(&t[2]),
            num(&r[0]).to_degrees(),
            num(&r[1]).to_degrees(),
            num(&r[2]).to_degrees()
        );
        let _ = writeln!(
            s,
            "{:<10} {:>14} {:>16}",
            "joint", "g(q) (N m)", "M_ii (kg m2)"
        );
        for (i, j) in doc["joints"].as_array().into_iter().flatten().enumerate() {
            let _ = writeln!(
                s,
                "{:<10} {:>14.4} {:>16.5}",
                j["name"].as_str().unwrap_or("?"),
                num(&p["gravity_torque"][i]),
                num(&p["mass_matrix_diagonal"][i])
            );
        }
    }
    s
}
