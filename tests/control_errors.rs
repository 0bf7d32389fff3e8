//! Bad parameters give errors naming the parameter, never a panic.

#[path = "control_common/mod.rs"]
mod common;

use common::joint_params;
use patwin::control::{
    ControlError, ControlType, JointControl, JointParams, LowPass, Pasf, PasfHigh,
};

fn good() -> JointParams {
    let mut p = joint_params(ControlType::Pvai);
    p.nominal.coulomb = 0.0;
    p.nominal.viscous = 0.0;
    p.gains.kf = 0.0;
    p
}

fn err(p: &JointParams) -> ControlError {
    JointControl::new(p).expect_err("must be rejected")
}

#[test]
fn good_parameters_build() {
    assert!(JointControl::new(&good()).is_ok());
}

#[test]
fn each_bad_parameter_is_named() {
    type Break = Box<dyn Fn(&mut JointParams)>;
    let cases: Vec<(Break, &str)> = vec![
        (Box::new(|p| p.pasf.rho = 0.0), "pasf.rho"),
        (Box::new(|p| p.pasf.rho = -1.0), "pasf.rho"),
        (Box::new(|p| p.pasf.rho_startup = 0.0), "pasf.rho_startup"),
        (
            Box::new(|p| p.pasf.period = 0.2 * std::f64::consts::PI),
            "pasf.period",
        ),
        (Box::new(|p| p.nominal.jn = 0.0), "nominal.jn"),
        (Box::new(|p| p.nominal.jn = -0.86), "nominal.jn"),
        (Box::new(|p| p.nominal.ktn = f64::NAN), "nominal.ktn"),
        (
            Box::new(|p| p.nominal.current_limit = 0.0),
            "nominal.current_limit",
        ),
        (Box::new(|p| p.gains.g_dob = 40000.0), "gains.g_dob"),
        (Box::new(|p| p.gains.g_rtob = 31416.0), "gains.g_rtob"),
        (Box::new(|p| p.gains.g_pd = 1e5), "gains.g_pd"),
        (Box::new(|p| p.gains.mv = 0.0), "gains.mv"),
        (Box::new(|p| p.gains.kv = -1.0), "gains.kv"),
        (Box::new(|p| p.ts = 0.0), "ts"),
        (Box::new(|p| p.pasf.order = 0), "pasf.order"),
    ];
    for (f, name) in cases {
        let mut p = good();
        f(&mut p);
        let e = err(&p);
        assert_eq!(e.param(), name, "{e}");
        assert!(e.to_string().starts_with(&format!("{name}: ")), "{e}");
    }
    let mut p = good();
    p.control = ControlType::Pvaf;
    p.gains.kf = 0.0;
    assert_eq!(err(&p).param(), "gains.kf");
}

#[test]
fn messages() {
    let e = Pasf::new(0.2 * std::f64::consts::PI, 0.01, 1e-4).unwrap_err();
    assert_eq!(
        e.to_string(),
        // The value as given, to the last digit (issue 24: "2 s" for 2.00003).
        "pasf.period: 0.6283185307179586 s is not a whole number of 0.0001 s samples"
    );
    assert!(
        Pasf::new(2.0, 0.0, 1e-4)
            .unwrap_err()
            .to_string()
            .starts_with("pasf.rho: ")
    );
    assert!(PasfHigh::new(9, 2.0, 0.01, 1e-4).is_err());
    let e = LowPass::new(40000.0, 1e-4).unwrap_err();
    assert!(e.to_string().contains("Nyquist"), "{e}");
}

#[test]
fn control_type_names() {
    for c in ControlType::ALL {
        assert_eq!(c.name().parse::<ControlType>().unwrap(), c);
        assert_eq!(
            serde_json::to_string(&c).unwrap(),
            format!("\"{}\"", c.name())
        );
    }
    let e = "pvfa".parse::<ControlType>().unwrap_err();
    assert!(e.to_string().contains("\"pvfa\""), "{e}");
    let e = serde_json::from_str::<ControlType>("\"hybrid\"").unwrap_err();
    assert!(e.to_string().contains("hybrid"), "{e}");
    // The parameter struct from JSON, unknown type and unknown field rejected.
    let mut j = serde_json::to_value(good()).unwrap();
    j["control"] = "nope".into();
    assert!(
        serde_json::from_value::<JointParams>(j.clone())
            .unwrap_err()
            .to_string()
            .contains("nope")
    );
    j["control"] = "pvai".into();
    j["gains"]["kx"] = 1.0.into();
    assert!(serde_json::from_value::<JointParams>(j).is_err());
}

#[test]
fn a_held_joint_runs_without_pasfs_and_a_pa_control_cannot() {
    // A P/A control refuses to drop its PASFs, naming `control`.
    let e = JointControl::new(&good())
        .unwrap()
        .without_separation()
        .expect_err("PVAI needs its PASFs");
    assert_eq!(e.param(), "control");
    assert!(e.to_string().contains("pvai"), "{e}");
    // A conventional control gives the same currents with or without them (its law acts on the
    // whole signals); only the reported parts go NaN.
    let mut p = good();
    p.control = ControlType::Position;
    let mut with = JointControl::new(&p).unwrap();
    let mut without = JointControl::new(&p).unwrap().without_separation().unwrap();
    let (mut i_with, mut i_without) = (0.0, 0.0);
    for k in 0..30_000 {
        let t = k as f64 * 1e-4;
        let input = |i_prev| patwin::control::JointInput {
            t,
            theta: 0.01 * (3.0 * t).sin() + 2e-6 * (k % 7) as f64,
            i_ref_prev: i_prev,
            tau_gravity: 1.0,
            cmd: patwin::control::Commands {
                theta_p: 0.02 * t.min(1.0),
                v_p: if t < 1.0 { 0.02 } else { 0.0 },
                ..Default::default()
            },
        };
        let a = with.step(&input(i_with));
        let b = without.step(&input(i_without));
        assert_eq!(a.current.to_bits(), b.current.to_bits(), "tick {k}");
        assert!(b.v_p.is_nan() && b.f_a.is_nan() && b.theta_p.is_nan());
        assert!(a.v_p.is_finite());
        (i_with, i_without) = (a.current, b.current);
    }
}
