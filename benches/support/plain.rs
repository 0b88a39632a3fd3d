//! The reference for the campaign's per-core speed: the paper's closed loop as a plain loop, with
//! no framework, no frames and no metrics. The 12-state plant with Ωr, the mixer, the four channel
//! laws (SMC, SMC-BLF) and RK4 with the input held, on plain arrays: the same math as quadviz's.

const M: f64 = 0.65;
const G: f64 = 9.81;
const L: f64 = 0.23;
const IX: f64 = 7.5e-3;
const IY: f64 = 7.5e-3;
const IZ: f64 = 1.3e-2;
const JR: f64 = 6e-5;
const B: f64 = 3.13e-5;
const D: f64 = 7.5e-7;
const A1: f64 = (IY - IZ) / IX;
const A2: f64 = JR / IX;
const A3: f64 = (IZ - IX) / IY;
const A4: f64 = JR / IY;
const A5: f64 = (IX - IY) / IZ;
const B1: f64 = L / IX;
const B2: f64 = L / IY;
const B3: f64 = 1.0 / IZ;

type State = [f64; 12];

/// Per channel (roll, pitch, yaw, altitude): c1, κ, L_δ, h_b, and y_d = offset + a cos(ω t).
const CHANNELS: [[f64; 7]; 4] = [
    [2.0, 5.0, 1.0, 0.25, 0.0, 0.1, 1.0],
    [2.0, 5.0, 1.0, 0.25, 0.0, -0.1, 1.0],
    [2.0, 4.0, 1.0, 0.20, 0.0, 0.2, 0.5],
    [2.0, 4.0, 1.0, 0.20, 1.0, 0.2, 1.0],
];

fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// ẋ for input `u` = [U1..U4], Ωr, and δ per channel (roll, pitch, yaw, altitude).
fn derivative(x: &State, u: &[f64; 4], wr: f64, delta: &[f64; 4]) -> State {
    let (sp, cp) = libm::sincos(x[0]);
    let (st, ct) = libm::sincos(x[2]);
    let (ss, cs) = libm::sincos(x[4]);
    let (pd, td, sd) = (x[1], x[3], x[5]);
    let t = u[0] / M;
    [
        pd,
        A1 * td * sd + A2 * td * wr + B1 * u[1] + delta[0],
        td,
        A3 * pd * sd - A4 * pd * wr + B2 * u[2] + delta[1],
        sd,
        A5 * pd * td + B3 * u[3] + delta[2],
        x[7],
        G - cp * ct * t + delta[3],
        x[9],
        -(sp * ss + cp * st * cs) * t,
        x[11],
        -(-sp * cs + cp * st * ss) * t,
    ]
}

fn axpy(x: &State, k: &State, h: f64) -> State {
    std::array::from_fn(|i| x[i] + k[i] * h)
}

/// SMC and SMC-BLF in lockstep for `steps` steps of 1 ms, each on its own plant, sharing each
/// stage's disturbance (as quadviz does). Returns a checksum.
pub fn run_pair(steps: usize) -> f64 {
    let dt = 1e-3;
    // δ = a sin(ω t) per channel (the paper's a = ω = 1 on each), opaque to the optimiser: every
    // channel has its own disturbance in general, so each is evaluated, as quadviz does.
    let [amplitude, omega] = std::hint::black_box([[1.0_f64; 4]; 2]);
    let start: State = [0.25, 1.5, -0.25, -1.5, 0.30, 1.3, 1.30, 1.5, 0.0, 0.0, 0.0, 0.0];
    let mut xs = [start; 2];
    let mut wrs = [0.0; 2];
    for k in 0..steps {
        let t = k as f64 * dt;
        let delta = |t: f64| -> [f64; 4] { std::array::from_fn(|c| amplitude[c] * (omega[c] * t).sin()) };
        let h = 0.5 * dt;
        let (first, mid, end) = (delta(t), delta(t + h), delta(t + dt));
        for (law, (x, wr)) in xs.iter_mut().zip(wrs.iter_mut()).enumerate() {
            let u = command(law == 1, x, t, wr);
            // RK4 with the input held.
            let k1 = derivative(x, &u, *wr, &first);
            let k2 = derivative(&axpy(x, &k1, h), &u, *wr, &mid);
            let k3 = derivative(&axpy(x, &k2, h), &u, *wr, &mid);
            let k4 = derivative(&axpy(x, &k3, dt), &u, *wr, &end);
            *x = std::array::from_fn(|i| x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (dt / 6.0));
        }
    }
    xs.iter().flatten().sum()
}

/// The four channel laws at state `x` and time `t`, then the mixer: the input the rotors
/// realise, with `wr` (Ωr) updated for the next sample.
fn command(blf: bool, x: &State, t: f64, wr: &mut f64) -> [f64; 4] {
    let (_, cp) = libm::sincos(x[0]);
    let (_, ct) = libm::sincos(x[2]);
    let mut u = [0.0; 4];
    for (c, [c1, kappa, ld, hb, off, a, w]) in CHANNELS.iter().enumerate() {
        let (s, co) = (w * t).sin_cos();
        let (yd, ydd, yddd) = (off + a * co, -a * w * s, -a * w * w * co);
        let (y, yr) = (x[2 * c], x[2 * c + 1]);
        let (e1, e2) = (y - yd, yr - ydd);
        let sigma = c1 * e1 + e2;
        let (f, g) = match c {
            0 => (A1 * x[3] * x[5] + A2 * x[3] * *wr, B1),
            1 => (A3 * x[1] * x[5] - A4 * x[1] * *wr, B2),
            2 => (A5 * x[1] * x[3], B3),
            _ => (G, -cp * ct / M),
        };
        let v = if blf {
            let room = hb * hb - e1 * e1;
            ld * sigma
                + (e1 * sigma / room + kappa * (2.0 * sigma).abs().sqrt() + kappa * e1.abs() / room.sqrt()) * sgn(sigma)
        } else {
            kappa * sgn(sigma)
        };
        u[(c + 1) % 4] = (-c1 * e2 - f + yddd - v) / g;
    }
    // The mixer, clamped at Ω² = 0, and the input the rotors realise.
    let th = u[0] / (4.0 * B);
    let (r, p, yw) = (u[1] / (2.0 * B), u[2] / (2.0 * B), u[3] / (4.0 * D));
    let sq = [th + p - yw, th - r + yw, th - p - yw, th + r + yw];
    let w: [f64; 4] = sq.map(|s| if s < 0.0 { 0.0 } else { s.sqrt() });
    if sq.iter().any(|s| *s < 0.0) {
        let w2 = w.map(|w| w * w);
        u = [
            B * w2.iter().sum::<f64>(),
            B * (w2[3] - w2[1]),
            B * (w2[0] - w2[2]),
            D * (-w2[0] + w2[1] - w2[2] + w2[3]),
        ];
    }
    *wr = -w[0] + w[1] - w[2] + w[3];
    u
}
