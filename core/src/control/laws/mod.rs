//! The laws a scenario file can name, each declared in its own file here: its name, its gains
//! with their units and defaults, the conditions they must meet, its signals, the bound on δ it
//! assumes, its robust term and how it is built. The `registry!` line below lists them, one
//! each. The scenario file and its validation, the summary, the campaigns, the docs' law table
//! (`docs/laws.md`, [`table`]) and Python read [`Law::spec`], so that a new law is its file and
//! its line.

mod table;

pub use pid::{PidController, PidGains};
pub use table::table;

use std::sync::LazyLock;

use serde::de::{self, Deserialize, Deserializer};

use super::{Barrier, Design, DisturbanceTerm, Equations, Errors, Gains, Signal, SignalValues, SlidingController};
use super::{SlidingLaw, Slope};
use crate::channel::PerChannel;
use crate::lanes::Real;

/// Lists the laws, `Variant => file::Type`, in the order errors and the docs list them. It
/// declares each file's module and makes [`Law`] and its dispatch to each law's [`LawKind`].
macro_rules! registry {
    ($($variant:ident => $module:ident :: $kind:ident),+ $(,)?) => {
        $(mod $module;)+

        /// A law a scenario file can name, by its [`LawSpec::name`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Law {
            $($variant),+
        }

        /// How many laws there are.
        const COUNT: usize = [$(stringify!($variant)),+].len();

        impl Law {
            /// Every law, in the registry's order.
            pub const ALL: [Law; COUNT] = [$(Law::$variant),+];

            /// Every law's name, in the registry's order.
            pub const NAMES: &'static [&'static str] = &[$(<$module::$kind as LawKind>::SPEC.name),+];

            /// What the law declares in its file.
            pub fn spec(self) -> &'static LawSpec {
                match self {
                    $(Law::$variant => &<$module::$kind as LawKind>::SPEC),+
                }
            }

            /// Its [`LawKind::lyapunov`].
            #[inline(always)]
            pub fn lyapunov(self, e: &Errors, barrier: &Barrier) -> f64 {
                match self {
                    $(Law::$variant => <$module::$kind as LawKind>::lyapunov(e, barrier)),+
                }
            }

            /// Its [`LawKind::reaching_bound`].
            #[inline(always)]
            pub fn reaching_bound(self, gains: &Gains, e0: &Errors, barrier: &Barrier) -> Option<f64> {
                match self {
                    $(Law::$variant => <$module::$kind as LawKind>::reaching_bound(gains, e0, barrier)),+
                }
            }

            /// Its [`LawKind::signal_values`].
            #[inline(always)]
            pub fn signal_values(self, law: &SlidingLaw, e: &Errors, slope: &Slope, barrier: &Barrier) -> SignalValues {
                match self {
                    $(Law::$variant => <$module::$kind as LawKind>::signal_values(law, e, slope, barrier)),+
                }
            }

            /// The robust term v of `law` in each lane, and the lanes outside its barrier.
            #[inline(always)]
            pub fn robust_term<V: Real>(self, law: &SlidingLaw<V>, e: &Errors<V>, barrier: &Barrier<V>) -> (V, V::Mask) {
                match self {
                    $(Law::$variant => <$module::$kind as LawKind>::robust_term(law, e, barrier)),+
                }
            }
        }
    };
}

registry! {
    Smc => smc::Smc,
    SmcBlf => smc_blf::SmcBlf,
    SmcBlfRate => smc_blf_rate::SmcBlfRate,
    SmcSat => smc_sat::SmcSat,
    SuperTwisting => super_twisting::SuperTwisting,
    Pid => pid::Pid,
}

/// A law's file: its declaration, its robust term over lanes (generic over `f64` and the lanes,
/// so no data can hold it), and what its proof says of σ, called where they inline.
pub trait LawKind {
    const SPEC: LawSpec;

    /// v in each lane for the errors `e` within `barrier`, and the lanes outside the barrier.
    fn robust_term<V: Real>(law: &SlidingLaw<V>, e: &Errors<V>, barrier: &Barrier<V>) -> (V, V::Mask);

    /// The Lyapunov function of its proof, infinite outside the barrier: V = σ²/2 (eq. 26) unless
    /// it says otherwise.
    #[inline(always)]
    fn lyapunov(e: &Errors, _barrier: &Barrier) -> f64 {
        0.5 * e.sigma * e.sigma
    }

    /// Its theorem's bound on the time to reach σ = 0 from `e0`, s: none unless it states one.
    #[inline(always)]
    fn reaching_bound(_gains: &Gains, _e0: &Errors, _barrier: &Barrier) -> Option<f64> {
        None
    }

    /// Its signals' values on one channel, in the order of [`LawSpec::signals`]: σ and V unless it
    /// says otherwise.
    #[inline(always)]
    fn signal_values(law: &SlidingLaw, e: &Errors, _slope: &Slope, barrier: &Barrier) -> SignalValues {
        [e.sigma, law.lyapunov(e, barrier), 0.0, 0.0]
    }
}

/// What a law declares.
pub struct LawSpec {
    /// Its name in a scenario file (`law = "…"`), the summary and the campaign rows.
    pub name: &'static str,
    /// What it computes, in one line for the docs' law table.
    pub summary: &'static str,
    /// The gains it reads, each with its unit and default.
    pub gains: &'static [GainSpec],
    /// What its gains must satisfy, checked in this order before a run.
    pub conditions: &'static [Condition],
    /// What it records per channel.
    pub signals: &'static [Signal],
    /// The bound on the disturbance its guarantee assumes, warned of where a channel's δ exceeds it.
    pub assumes: Assumes,
    /// How its surface and guarantees behave, if it is a sliding law (`pid` is not).
    pub sliding: Option<Sliding>,
    /// Its controller, from the validated options and each channel's gains.
    pub build: fn(&Options) -> Design,
}

/// What a sliding law declares beside its gains.
pub struct Sliding {
    /// Whether it keeps the error inside a barrier, y_d − k_a < y < y_d + k_b: it needs |η1(0)|
    /// inside, a safety filter then holds y inside the barrier, and it takes `disturbance_term`.
    pub barrier: bool,
    /// Whether its surface's slope c1 + k̄ follows the barrier's rate (k̄ ≥ √β, `beta`).
    pub follows_barrier: bool,
    /// Whether a corridor's barrier must close no faster than e^(−c1 t) (eq. 31 on a fixed
    /// surface).
    pub closing_limit: bool,
    /// Whether it keeps an integral term w, ẇ = −k2 sgn σ.
    pub integral: bool,
}

/// The bound on δ a law's guarantee assumes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Assumes {
    /// |δ| ≤ L_δ (`l_delta`).
    Bound,
    /// |δ̇| ≤ L (`l_rate`).
    RateBound,
    /// None: the law states no bound.
    Nothing,
}

/// One gain a law reads, by its name in a `gains` table.
pub struct GainSpec {
    pub name: &'static str,
    /// Its unit, per channel where the channels differ.
    pub unit: &'static str,
    /// None: every channel's table must give it.
    pub default: Option<f64>,
    /// What it is, for the docs.
    pub meaning: &'static str,
    /// Where it lives in a channel's gains (every law that names it reads the same one).
    pub slot: fn(&mut ChannelGains) -> &mut f64,
}

/// A condition on a law's gains on one channel.
pub struct Condition {
    /// The gains it is about: one for a range, several for values that must fit together. It is
    /// reported at the first that the file gives.
    pub fields: &'static [&'static str],
    pub holds: fn(&ChannelGains) -> bool,
    /// What is wrong, and what would be valid.
    pub why: fn(&ChannelGains) -> String,
}

/// Every law's gains on one channel: what a channel's `gains` table gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelGains {
    pub sliding: Gains,
    pub pid: PidGains,
}

/// A controller of a law, as a scenario file gives it once validated.
pub struct Options {
    pub law: Law,
    pub disturbance_term: DisturbanceTerm,
    pub equations: Equations,
    pub gains: PerChannel<ChannelGains>,
}

impl Law {
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// Whether it is a sliding law ([`SlidingController`] flies it; all but `pid`).
    pub fn is_sliding(self) -> bool {
        self.spec().sliding.is_some()
    }

    /// Whether it keeps the error inside a barrier ([`Sliding::barrier`]).
    pub fn has_barrier(self) -> bool {
        self.spec().sliding.as_ref().is_some_and(|s| s.barrier)
    }

    /// Whether its surface follows the barrier ([`Sliding::follows_barrier`]).
    pub fn follows_barrier(self) -> bool {
        self.spec().sliding.as_ref().is_some_and(|s| s.follows_barrier)
    }

    /// Whether it keeps an integral term w ([`Sliding::integral`]).
    pub fn integrates(self) -> bool {
        self.spec().sliding.as_ref().is_some_and(|s| s.integral)
    }

    /// The names of its gains, in its file's order.
    pub fn gain_names(self) -> impl Iterator<Item = &'static str> {
        self.spec().gains.iter().map(|g| g.name)
    }
}

impl<'de> Deserialize<'de> for Law {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Law::ALL
            .into_iter()
            .find(|law| law.name() == name)
            .ok_or_else(|| de::Error::unknown_variant(&name, Law::NAMES))
    }
}

/// No lane outside a barrier: what a law without one returns beside its v (`like` gives the
/// lanes' type).
#[inline(always)]
fn nowhere<V: Real>(like: V) -> V::Mask {
    let zero = like.splat(0.0);
    zero.less_than(zero)
}

/// The gain of any law named `name`.
pub fn gain_named(name: &str) -> Option<&'static GainSpec> {
    Law::ALL
        .iter()
        .flat_map(|law| law.spec().gains)
        .find(|g| g.name == name)
}

/// Every law's gains, each name once, in the registry's order: what a `gains` table accepts.
pub fn gain_names() -> &'static [&'static str] {
    static NAMES: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
        let mut names: Vec<&'static str> = Vec::new();
        for gain in Law::ALL.iter().flat_map(|law| law.spec().gains) {
            if !names.contains(&gain.name) {
                names.push(gain.name);
            }
        }
        names
    });
    &NAMES
}

/// A sliding law's controller ([`LawSpec::build`]).
fn build_sliding(o: &Options) -> Design {
    Design::Sliding(SlidingController::new(
        o.law,
        o.disturbance_term,
        o.equations,
        o.gains.map(|g| g.sliding),
    ))
}

/// The surface's slope c1, which every sliding law reads.
const C1: GainSpec = GainSpec {
    name: "c1",
    unit: "1/s",
    default: None,
    meaning: "the slope of the sliding surface σ = c1 η1 + η2",
    slot: |g| &mut g.sliding.c1,
};

/// The bound L_δ ≥ |δ|, which every sliding law reads.
const L_DELTA: GainSpec = GainSpec {
    name: "l_delta",
    unit: "rad/s² or m/s²",
    default: None,
    meaning: "the bound L_δ ≥ |δ| on the disturbance",
    slot: |g| &mut g.sliding.l_delta,
};

/// κ as the paper's SMC reads it: an acceleration.
const KAPPA: GainSpec = GainSpec {
    name: "kappa",
    unit: "rad/s² or m/s²",
    default: None,
    meaning: "the reaching gain κ",
    slot: |g| &mut g.sliding.kappa,
};

/// c1 > 0, L_δ ≥ 0 and κ > 0: every sliding law's first conditions, in this order.
const C1_POSITIVE: Condition = Condition {
    fields: &["c1"],
    holds: |g| g.sliding.c1 > 0.0,
    why: |g| {
        format!(
            "c1 must be > 0 1/s (it sets the sliding surface's decay), got {}",
            crate::numbers::number(g.sliding.c1)
        )
    },
};

const L_DELTA_BOUND: Condition = Condition {
    fields: &["l_delta"],
    holds: |g| g.sliding.l_delta >= 0.0,
    why: |g| {
        format!(
            "l_delta is a bound on |δ| and must be ≥ 0, got {}",
            crate::numbers::number(g.sliding.l_delta)
        )
    },
};

const KAPPA_POSITIVE: Condition = Condition {
    fields: &["kappa"],
    holds: |g| g.sliding.kappa > 0.0,
    why: |g| format!("kappa must be > 0, got {}", g.sliding.kappa),
};

/// κ > L_δ for `law`, for the reason `why`.
fn kappa_above(law: &str, why: &str, g: &ChannelGains) -> String {
    let number = crate::numbers::number;
    format!(
        "for law = \"{law}\", kappa = {} must exceed l_delta = {} ({why}), e.g. kappa = {}",
        number(g.sliding.kappa),
        number(g.sliding.l_delta),
        number(g.sliding.l_delta + 1.0)
    )
}

/// A surface of constant slope c1 with no barrier and no integral term: what a sliding law
/// declares unless it says otherwise.
const PLAIN: Sliding = Sliding {
    barrier: false,
    follows_barrier: false,
    closing_limit: false,
    integral: false,
};

/// σ, with its units on roll, pitch, yaw and altitude.
const SIGMA: Signal = Signal {
    name: "sigma",
    symbol: "σ",
    units: PerChannel::new(["rad/s", "rad/s", "rad/s", "m/s"]),
};

/// V = σ²/2 (eq. 26): σ's units squared.
const QUADRATIC: Signal = Signal {
    name: "lyapunov",
    symbol: "V",
    units: PerChannel::new(["(rad/s)²", "(rad/s)²", "(rad/s)²", "(m/s)²"]),
};
