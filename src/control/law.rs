//! The general P/A controller of Section III-A as data: Table II's selection matrices Γff,
//! Γfb and controller vector C per control type, and one evaluator for all of them.
//!
//! ```text
//! [e_p; e_a] = Γfb · [v̂_p v̂_a f̂_p f̂_a]ᵀ + Γff · [v_p^cmd v_a^cmd f_p^cmd f_a^cmd]ᵀ
//! a_ref = C_1 e_p + C_2 e_a
//! ```
//!
//! Entries of Γ are the operators 0, ±1, ±Zv (`Zv = Dv + Kv/s`) and -Hv⁻¹
//! (`Hv⁻¹ = s/(Mv s² + Dv s + Kv)`); entries of C are `Cv = Ki/s + Kd`, `Kf` and `1/Mv`.
//!
//! Position form: every signal is carried with its time integral ([`Sig`]): a velocity with
//! its angle (∫v̂_p = θ̂_p, the PASF of the encoder angle; ∫v^cmd = θ^cmd, given), Hv⁻¹ f̂
//! with `f̂/(Mv s² + Dv s + Kv)`. Then `Cv e = Ki ∫e + Kd e` and `Zv e = Dv e + Kv ∫e` need no
//! free-running integrators that could drift: the "integrator states" are the measured and
//! commanded angles, which are consistent at the start-up switch by construction.
//!
//! The conventional controls are the same data without separation (one channel acting on
//! the whole signals, which sit in the periodic slots): position = Cv on (v^cmd - v), force =
//! Kf on (f^cmd - f̂), impedance (admittance form) = Cv on (v^cmd - v - Hv⁻¹ f̂), i.e.
//! θ^ref = θ^eq - f̂/(Jv s² + Dv s + Kv) tracked by Cv.

use super::filter::ImpedanceOut;
use super::types::ControlType;

/// An entry of a selection matrix: an operator acting on one signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Atom {
    /// 0.
    Zero,
    /// +1.
    One,
    /// -1.
    MinusOne,
    /// `Zv = Dv + Kv/s` (on a velocity).
    Zv,
    /// `-Zv`.
    MinusZv,
    /// `-Hv⁻¹ = -s/(Mv s² + Dv s + Kv)` (on a force).
    MinusHvInv,
}

/// An entry of the controller vector C.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ctrl {
    /// `Cv = Ki/s + Kd`.
    Cv,
    /// `Kf`.
    Kf,
    /// `1/Mv`.
    InvMv,
}

/// One row of Γff and Γfb with its controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Channel {
    /// Row of Γff over `[v_p^cmd, v_a^cmd, f_p^cmd, f_a^cmd]`.
    pub ff: [Atom; 4],
    /// Row of Γfb over `[v̂_p, v̂_a, f̂_p, f̂_a]`.
    pub fb: [Atom; 4],
    /// Controller C_i.
    pub c: Ctrl,
}

/// A control law: two channels (periodic, aperiodic); `separated` = false for the
/// conventional controls (only the first channel is used, on the unseparated signals).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Law {
    /// `[periodic, aperiodic]` channels.
    pub channels: [Channel; 2],
    /// Whether the law acts on PASF outputs.
    pub separated: bool,
}

use Atom::{MinusHvInv as H, MinusOne as M, MinusZv as MZ, One as I, Zero as O, Zv as Z};

const NONE: Channel = Channel {
    ff: [O; 4],
    fb: [O; 4],
    c: Ctrl::Kf,
};

const fn ch(ff: [Atom; 4], fb: [Atom; 4], c: Ctrl) -> Channel {
    Channel { ff, fb, c }
}

const fn pa(p: Channel, a: Channel) -> Law {
    Law {
        channels: [p, a],
        separated: true,
    }
}

const fn conventional(c: Channel) -> Law {
    Law {
        channels: [c, NONE],
        separated: false,
    }
}

/// Table II (and the three conventional laws), indexed like [`ControlType::ALL`] (one row per
/// control type: the length is `ALL`'s, and [`table_index`] is checked against `ALL` at compile
/// time).
pub const TABLE: [Law; ControlType::ALL.len()] = [
    // position
    conventional(ch([I, O, O, O], [M, O, O, O], Ctrl::Cv)),
    // force
    conventional(ch([O, O, I, O], [O, O, M, O], Ctrl::Kf)),
    // impedance
    conventional(ch([I, O, O, O], [M, O, H, O], Ctrl::Cv)),
    // PVAF: Γff = [1 0 0 0; 0 0 0 1], Γfb = [-1 0 0 0; 0 0 0 -1], C = [Cv, Kf]
    pa(
        ch([I, O, O, O], [M, O, O, O], Ctrl::Cv),
        ch([O, O, O, I], [O, O, O, M], Ctrl::Kf),
    ),
    // PFAV: Γff = [0 0 1 0; 0 1 0 0], Γfb = [0 0 -1 0; 0 -1 0 0], C = [Kf, Cv]
    pa(
        ch([O, O, I, O], [O, O, M, O], Ctrl::Kf),
        ch([O, I, O, O], [O, M, O, O], Ctrl::Cv),
    ),
    // PVAI: Γff = [1 0 0 0; 0 1 0 0], Γfb = [-1 0 0 0; 0 -1 0 -Hv⁻¹], C = [Cv, Cv]
    pa(
        ch([I, O, O, O], [M, O, O, O], Ctrl::Cv),
        ch([O, I, O, O], [O, M, O, H], Ctrl::Cv),
    ),
    // PIAV: Γff = [1 0 0 0; 0 1 0 0], Γfb = [-1 0 -Hv⁻¹ 0; 0 -1 0 0], C = [Cv, Cv]
    pa(
        ch([I, O, O, O], [M, O, H, O], Ctrl::Cv),
        ch([O, I, O, O], [O, M, O, O], Ctrl::Cv),
    ),
    // PFAI: Γff = [0 0 1 0; 0 Zv 0 0], Γfb = [0 0 -1 0; 0 -Zv 0 -1], C = [1/Mv, 1/Mv]
    pa(
        ch([O, O, I, O], [O, O, M, O], Ctrl::InvMv),
        ch([O, Z, O, O], [O, MZ, O, M], Ctrl::InvMv),
    ),
    // PIAF: Γff = [Zv 0 0 0; 0 0 0 1], Γfb = [-Zv 0 -1 0; 0 0 0 -1], C = [1/Mv, 1/Mv]
    pa(
        ch([Z, O, O, O], [MZ, O, M, O], Ctrl::InvMv),
        ch([O, O, O, I], [O, O, O, M], Ctrl::InvMv),
    ),
];

/// Conventional impedance control in impedance form, `a_ref = (Zv (v^cmd - v) - f̂)/Mv`: PIAF's
/// periodic row on the unseparated signals (a start-up law, [`super::params::Startup`]).
pub const IMPEDANCE_FORM: Law = conventional(ch([Z, O, O, O], [MZ, O, M, O], Ctrl::InvMv));

/// The row of [`TABLE`] of a control type: an exhaustive match, so that a new control type
/// does not compile without its row, and a control type can never fall back to another's law.
pub const fn table_index(c: ControlType) -> usize {
    match c {
        ControlType::Position => 0,
        ControlType::Force => 1,
        ControlType::Impedance => 2,
        ControlType::Pvaf => 3,
        ControlType::Pfav => 4,
        ControlType::Pvai => 5,
        ControlType::Piav => 6,
        ControlType::Pfai => 7,
        ControlType::Piaf => 8,
    }
}

// Compile-time check: `table_index` is the position in `ControlType::ALL` (a bijection onto the
// rows of `TABLE`, whose length is `ALL`'s).
const _: () = {
    let mut i = 0;
    while i < ControlType::ALL.len() {
        assert!(
            table_index(ControlType::ALL[i]) == i,
            "table_index must follow ControlType::ALL"
        );
        i += 1;
    }
};

/// The law of a control type.
pub fn law(c: ControlType) -> &'static Law {
    &TABLE[table_index(c)]
}

/// Gains the laws use (joint space): Ki (s⁻²), Kd (s⁻¹), Kf (rad s⁻² per N m),
/// Mv (kg m²), Dv (N m s/rad), Kv (N m/rad).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LawGains {
    /// Position gain Ki (s⁻²).
    pub ki: f64,
    /// Velocity gain Kd (s⁻¹).
    pub kd: f64,
    /// Force gain Kf (rad s⁻² per N m).
    pub kf: f64,
    /// Virtual inertia Mv = Jv (kg m²).
    pub mv: f64,
    /// Virtual damping Dv (N m s/rad).
    pub dv: f64,
    /// Virtual stiffness Kv (N m/rad).
    pub kv: f64,
}

/// A signal with its time integral (for a velocity: rad/s and rad; a force has no integral
/// in any law, NaN marks it as unavailable).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sig {
    /// The signal (rad/s for a velocity, N m for a force).
    pub value: f64,
    /// Its time integral (rad for a velocity; NaN for a force).
    pub integral: f64,
}

impl Sig {
    /// A velocity (rad/s) with its angle (rad).
    pub fn velocity(v: f64, theta: f64) -> Self {
        Self {
            value: v,
            integral: theta,
        }
    }

    /// A force (N m), without integral.
    pub fn force(f: f64) -> Self {
        Self {
            value: f,
            integral: f64::NAN,
        }
    }
}

/// What a law acts on in one tick.
#[derive(Debug, Clone, Copy, Default)]
pub struct LawInputs {
    /// `[v̂_p, v̂_a, f̂_p, f̂_a]` (for a conventional law `[v, 0, f̂, 0]`).
    pub meas: [Sig; 4],
    /// `[v_p^cmd, v_a^cmd, f_p^cmd, f_a^cmd]` (conventional: `[v^cmd, 0, f^cmd, 0]`).
    pub cmd: [Sig; 4],
    /// Impedance-filter outputs of the force slots 2 and 3 (`Hv⁻¹ f̂` and its integral).
    pub imp: [ImpedanceOut; 2],
}

impl Law {
    /// Whether force slot `slot` (2 or 3) passes through the impedance filter.
    pub fn uses_impedance(&self, slot: usize) -> bool {
        self.channels
            .iter()
            .any(|c| c.fb[slot] == Atom::MinusHvInv || c.ff[slot] == Atom::MinusHvInv)
    }

    /// Whether the law needs the virtual impedance Mv, Dv, Kv (C = 1/Mv, Zv or Hv⁻¹).
    pub fn uses_impedance_gains(&self) -> bool {
        let n = if self.separated { 2 } else { 1 };
        self.channels[..n].iter().any(|c| {
            c.c == Ctrl::InvMv
                || c.fb
                    .iter()
                    .chain(c.ff.iter())
                    .any(|a| matches!(a, Atom::Zv | Atom::MinusZv | Atom::MinusHvInv))
        })
    }

    /// Whether a controller entry is `c`.
    pub fn uses(&self, c: Ctrl) -> bool {
        let n = if self.separated { 2 } else { 1 };
        self.channels[..n].iter().any(|ch| ch.c == c)
    }

    /// The acceleration reference (rad/s²) of this law.
    #[inline]
    pub fn evaluate(&self, x: &LawInputs, g: &LawGains) -> f64 {
        let n = if self.separated { 2 } else { 1 };
        let mut a = 0.0;
        for chan in &self.channels[..n] {
            let mut e = Sig::default();
            for j in 0..4 {
                add(&mut e, apply(chan.ff[j], x.cmd[j], imp_of(x, j), g));
                add(&mut e, apply(chan.fb[j], x.meas[j], imp_of(x, j), g));
            }
            a += match chan.c {
                Ctrl::Cv => g.ki * e.integral + g.kd * e.value,
                Ctrl::Kf => g.kf * e.value,
                Ctrl::InvMv => e.value / g.mv,
            };
        }
        a
    }
}

#[inline]
fn imp_of(x: &LawInputs, j: usize) -> ImpedanceOut {
    if j >= 2 {
        x.imp[j - 2]
    } else {
        ImpedanceOut::default()
    }
}

#[inline]
fn add(e: &mut Sig, s: Option<Sig>) {
    if let Some(s) = s {
        e.value += s.value;
        e.integral += s.integral;
    }
}

#[inline]
fn apply(a: Atom, s: Sig, imp: ImpedanceOut, g: &LawGains) -> Option<Sig> {
    match a {
        Atom::Zero => None,
        Atom::One => Some(s),
        Atom::MinusOne => Some(Sig {
            value: -s.value,
            integral: -s.integral,
        }),
        // ∫Zv v = Dv θ + Kv ∫θ is never needed (Zv only appears with C = 1/Mv).
        Atom::Zv => Some(Sig {
            value: g.dv * s.value + g.kv * s.integral,
            integral: f64::NAN,
        }),
        Atom::MinusZv => Some(Sig {
            value: -(g.dv * s.value + g.kv * s.integral),
            integral: f64::NAN,
        }),
        Atom::MinusHvInv => Some(Sig {
            value: -imp.velocity,
            integral: -imp.position,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every control type has its own row of Table II: its position in `ControlType::ALL`,
    /// no two types share a law (an unknown type cannot silently become position control), and
    /// the conventional ones are the unseparated laws.
    #[test]
    fn every_control_type_has_its_own_law() {
        for (i, c) in ControlType::ALL.into_iter().enumerate() {
            assert_eq!(table_index(c), i, "{c}");
            assert_eq!(law(c), &TABLE[i], "{c}");
            assert_eq!(law(c).separated, c.is_pa(), "{c}");
            for d in ControlType::ALL.into_iter().skip(i + 1) {
                assert_ne!(law(c), law(d), "{c} and {d} share a law");
            }
        }
        assert_eq!(law(ControlType::Position), &TABLE[0]);
        assert_eq!(law(ControlType::Piaf), &TABLE[8]);
    }

    #[test]
    fn every_law_is_finite() {
        let g = LawGains {
            ki: 1.0,
            kd: 1.0,
            kf: 1.0,
            mv: 1.0,
            dv: 1.0,
            kv: 1.0,
        };
        let x = LawInputs {
            meas: [
                Sig::velocity(1.0, 2.0),
                Sig::velocity(3.0, 4.0),
                Sig::force(5.0),
                Sig::force(6.0),
            ],
            cmd: [
                Sig::velocity(1.5, 2.5),
                Sig::velocity(3.5, 4.5),
                Sig::force(5.5),
                Sig::force(6.5),
            ],
            imp: [
                ImpedanceOut {
                    position: 0.1,
                    velocity: 0.2,
                },
                ImpedanceOut {
                    position: 0.3,
                    velocity: 0.4,
                },
            ],
        };
        for c in ControlType::ALL {
            assert!(law(c).evaluate(&x, &g).is_finite(), "{c}");
        }
    }
}
