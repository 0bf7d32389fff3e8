//! Shared helpers of the control tests (included by the `control_*` tests with `#[path]`; a
//! directory, so that cargo does not build it as a test of its own): sinusoidal measurement of
//! a discrete block, a small continuous-time LTI simulator for the paper's transfer functions,
//! and a 1-DOF linear plant. `tests/control_helpers.rs` tests the helpers themselves, once.
#![allow(dead_code)]

use nalgebra::Complex;

pub type C64 = Complex<f64>;

/// Polynomial in s with ascending coefficients, evaluated at s.
pub fn poly_at(p: &[f64], s: C64) -> C64 {
    p.iter()
        .rev()
        .fold(C64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// Product of two ascending polynomials.
pub fn pmul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            r[i + j] += x * y;
        }
    }
    r
}

/// Sum of two ascending polynomials.
pub fn padd(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    (0..n)
        .map(|i| a.get(i).copied().unwrap_or(0.0) + b.get(i).copied().unwrap_or(0.0))
        .collect()
}

/// A rational transfer function num(s)/den(s) (ascending coefficients).
#[derive(Clone, Debug)]
pub struct Tf {
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

impl Tf {
    pub fn new(num: &[f64], den: &[f64]) -> Self {
        Self {
            num: num.to_vec(),
            den: den.to_vec(),
        }
    }

    pub fn at(&self, w: f64) -> C64 {
        let s = C64::new(0.0, w);
        poly_at(&self.num, s) / poly_at(&self.den, s)
    }

    /// Response from rest to `u(t)` on t = t0 + k dt, k = 0..n (RK4, controllable canonical form).
    pub fn simulate(&self, u: impl Fn(f64) -> f64, t0: f64, dt: f64, n: usize) -> Vec<f64> {
        let mut den = self.den.clone();
        while den.last() == Some(&0.0) {
            den.pop();
        }
        let order = den.len() - 1;
        let lead = den[order];
        let den: Vec<f64> = den.iter().map(|d| d / lead).collect();
        let mut num: Vec<f64> = self.num.iter().map(|x| x / lead).collect();
        num.resize(order + 1, 0.0);
        let d = num[order];
        let c: Vec<f64> = (0..order).map(|i| num[i] - d * den[i]).collect();
        let deriv = |x: &[f64], uu: f64| -> Vec<f64> {
            let mut dx = vec![0.0; order];
            let n = order.saturating_sub(1);
            dx[..n].copy_from_slice(&x[1..n + 1]);
            let mut last = uu;
            for i in 0..order {
                last -= den[i] * x[i];
            }
            dx[order - 1] = last;
            dx
        };
        let mut x = vec![0.0; order];
        let mut out = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let t = t0 + k as f64 * dt;
            out.push(c.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>() + d * u(t));
            if k == n {
                break;
            }
            let k1 = deriv(&x, u(t));
            let x2: Vec<f64> = x.iter().zip(&k1).map(|(a, b)| a + 0.5 * dt * b).collect();
            let k2 = deriv(&x2, u(t + 0.5 * dt));
            let x3: Vec<f64> = x.iter().zip(&k2).map(|(a, b)| a + 0.5 * dt * b).collect();
            let k3 = deriv(&x3, u(t + 0.5 * dt));
            let x4: Vec<f64> = x.iter().zip(&k3).map(|(a, b)| a + dt * b).collect();
            let k4 = deriv(&x4, u(t + dt));
            for i in 0..order {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        out
    }
}

/// Drives a discrete block with cos(ω n ts) for `settle` s plus whole cycles, and fits
/// a cos + b sin over the last cycles: returns the complex gain a - j b.
pub fn measure(mut block: impl FnMut(f64) -> f64, w: f64, ts: f64, settle: f64) -> C64 {
    let n_settle = (settle / ts).ceil() as usize;
    let cycle = 2.0 * std::f64::consts::PI / w;
    // Whole cycles covering at least 0.05 s; a (near) constant input is fitted over 0.05 s.
    let n_fit = if cycle > 1e3 {
        (0.05 / ts) as usize
    } else {
        ((cycle * (1.0 + (0.05 / cycle).floor())) / ts).ceil() as usize
    };
    let (mut cc, mut ss, mut cs, mut yc, mut ys) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for n in 0..n_settle + n_fit {
        let t = n as f64 * ts;
        let (c, s) = ((w * t).cos(), (w * t).sin());
        let y = block(c);
        if n >= n_settle {
            cc += c * c;
            ss += s * s;
            cs += c * s;
            yc += y * c;
            ys += y * s;
        }
    }
    let det = cc * ss - cs * cs;
    if det.abs() <= 1e-9 * cc * ss.max(1e-300) || ss < 1e-9 * cc {
        return C64::new(yc / cc, 0.0);
    }
    let a = (yc * ss - ys * cs) / det;
    let b = (ys * cc - yc * cs) / det;
    C64::new(a, -b)
}

/// Gain error (dB) and phase error (deg) of `got` against `want`.
pub fn db_deg_error(got: C64, want: C64) -> (f64, f64) {
    let r = got / want;
    (20.0 * r.norm().log10(), r.im.atan2(r.re).to_degrees())
}

/// A 1-DOF linear plant `J θ'' = Kt Gr I - f`, `f = D θ' + K θ + f_exo(t)`, integrated with
/// RK4 over each tick with the current held (zero-order hold), encoder quantized to `q` rad.
pub struct Plant {
    pub j: f64,
    pub ktgr: f64,
    pub d: f64,
    pub k: f64,
    pub q: f64,
    pub theta: f64,
    pub omega: f64,
}

impl Plant {
    /// Reaction force (N m) at time t with the external force `fexo`.
    pub fn force(&self, fexo: f64) -> f64 {
        self.d * self.omega + self.k * self.theta + fexo
    }

    /// Quantized encoder reading (rad).
    pub fn encoder(&self) -> f64 {
        if self.q > 0.0 {
            (self.theta / self.q).round() * self.q
        } else {
            self.theta
        }
    }

    /// Advances one tick of `ts` with current `i` and external force `fexo(t)`.
    pub fn step(&mut self, i: f64, t: f64, ts: f64, fexo: &dyn Fn(f64) -> f64) {
        let acc = |th: f64, om: f64, tt: f64| {
            (self.ktgr * i - (self.d * om + self.k * th + fexo(tt))) / self.j
        };
        let (th, om) = (self.theta, self.omega);
        let h = ts;
        let a1 = acc(th, om, t);
        let (th2, om2) = (th + 0.5 * h * om, om + 0.5 * h * a1);
        let a2 = acc(th2, om2, t + 0.5 * h);
        let (th3, om3) = (th + 0.5 * h * om2, om + 0.5 * h * a2);
        let a3 = acc(th3, om3, t + 0.5 * h);
        let (th4, om4) = (th + h * om3, om + h * a3);
        let a4 = acc(th4, om4, t + h);
        self.theta = th + h / 6.0 * (om + 2.0 * om2 + 2.0 * om3 + om4);
        self.omega = om + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
}

/// A joint like Table III's joint 2 (Jn 0.86 kg m², Ktn 0.59 N m/A, Gr 120) with small nominal
/// friction and gains every control type accepts, the paper's PASF (Π = 2 s): the starting point
/// the control tests vary.
pub fn joint_params(control: patwin::control::ControlType) -> patwin::control::JointParams {
    use patwin::control::{Gains, JointParams, NominalJoint, PasfParams};
    JointParams {
        ts: 1e-4,
        control,
        nominal: NominalJoint {
            jn: 0.86,
            ktn: 0.59,
            gear_ratio: 120.0,
            current_limit: 5.0,
            coulomb: 0.5,
            viscous: 0.1,
            v_eps: 0.01,
        },
        gains: Gains {
            g_dob: 100.0,
            g_rtob: 100.0,
            g_pd: 1000.0,
            ki: 400.0,
            kd: 40.0,
            kf: 2.0,
            mv: 2.0,
            dv: 50.0,
            kv: 400.0,
        },
        pasf: PasfParams::default(),
    }
}
