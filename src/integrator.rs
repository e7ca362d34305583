//! The explicit time integrators, each defined once, as a generic step of an abstract system.
//!
//! # The system
//!
//! A second-order system with first-order fields,
//!
//! ```text
//! ẍ = a(x, v, y),   ẏ = b(x, v, y),   v = ẋ,
//! ```
//!
//! where `x` are positions, `v` velocities and `y` the fields integrated in time (an SPH
//! code's continuity density and a solid's deviatoric stress; `()` when there are none). A
//! [`System`] gives `a` ([`System::acceleration`]) and `b` ([`System::rates`]); [`step`] advances
//! a [`State`] by one step of size Δt of the named integrator. The stability analysis applies
//! it to the linear system `a = −D x − C v` of one Bloch mode (`stability::integrators`); the
//! particle solver applies it to its particles (`solver::stepper`). Units are the system's (docs/conventions.md:
//! time in h/c).
//!
//! # The integrators (h = Δt)
//!
//! - **symplectic-euler**: kick then drift, `v' = v + h a(x, v, y)`, `x' = x + h v'`;
//!   the fields by forward Euler, `y' = y + h b(x, v, y)`.
//! - **kick-drift-kick** (velocity Verlet): `v½ = v + ½h a(x, v, y)`, `x' = x + h v½`, the
//!   fields by the trapezoid (Heun) over the drift, `b₀ = b(x, v½, y)`,
//!   `b₁ = b(x', v½, y + h b₀)`, `y' = y + ½h (b₀ + b₁)`, then `v' = v½ + ½h a(x', v½, y')`.
//!   This is the particle solver's step (`solver::simulation`).
//! - **drift-kick-drift** (position Verlet): `x½ = x + ½h v`, `y½ = y + ½h b(x, v, y)`,
//!   `v' = v + h a(x½, v, y½)`, `x' = x½ + ½h v'`, the fields by the midpoint
//!   `y' = y + h b(x½, ½(v + v'), y½)`.
//! - **predictor-corrector** (Monaghan 1989, J. Comput. Phys. 82, 1; Monaghan 1992, Annu. Rev.
//!   Astron. Astrophys. 30, 543, its time-stepping section): predict to the half step,
//!   `x½ = x + ½h v`, `v½ = v + ½h a(x, v, y)`, `y½ = y + ½h b(x, v, y)`; correct with the rates
//!   there, `a½ = a(x½, v½, y½)`, `b½ = b(x½, v½, y½)`: `v' = v + h a½`, `x' = x + ½h (v + v')`,
//!   `y' = y + h b½` (Monaghan's corrected half-step values extrapolated, `f' = 2 f½ − f`).
//!   For an acceleration that does not depend on `v` this is drift-kick-drift exactly.
//! - **rk2**: the explicit midpoint rule on `(x, v, y)`: `k₁ = F(Y)`, `Y' = Y + h F(Y + ½h k₁)`.
//! - **rk4**: the classical Runge–Kutta method on `(x, v, y)`:
//!   `Y' = Y + h/6 (k₁ + 2k₂ + 2k₃ + k₄)`, `k₁ = F(Y)`, `k₂ = F(Y + ½h k₁)`,
//!   `k₃ = F(Y + ½h k₂)`, `k₄ = F(Y + h k₃)`.
//! - **epec**: PySPH's `EPECIntegrator` (pysph/sph/integrator.py, `one_timestep`: evaluate,
//!   stage 1, evaluate, stage 2) with its standard stepper `WCSPHStep`
//!   (pysph/sph/integrator_step.py): evaluate `a₀ = a(x, v, y)`, `b₀`; stage 1 to `t + ½h`,
//!   `v* = v + ½h a₀`, `x* = x + ½h v`, `y* = y + ½h b₀`; evaluate `a* = a(x*, v*, y*)`, `b*`;
//!   stage 2 from the start of the step, `v' = v + h a*`, `x' = x + h v*`, `y' = y + h b*`.
//!   (PySPH drifts with the XSPH-corrected velocity `ax`, which is `v` without XSPH.) On
//!   `ẏ = F(y)` this is the explicit midpoint rule: the same map as **rk2**, written as PySPH
//!   stages it.
//!
//! Accelerations per step: 1 for symplectic-euler, kick-drift-kick (its first kick reuses the
//! previous step's last acceleration) and drift-kick-drift; 2 for predictor-corrector, rk2 and
//! epec; 4 for rk4 ([`IntegratorName::evaluations`]).

use std::fmt;
use std::str::FromStr;

/// An integrator, by its command-line name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum IntegratorName {
    /// Kick then drift (first order, symplectic).
    SymplecticEuler,
    /// Velocity Verlet (second order, symplectic): the default.
    #[default]
    KickDriftKick,
    /// Position Verlet (second order, symplectic).
    DriftKickDrift,
    /// Monaghan's predictor–corrector (second order).
    PredictorCorrector,
    /// The explicit midpoint rule (second order).
    Rk2,
    /// The classical fourth-order Runge–Kutta method.
    Rk4,
    /// PySPH's evaluate–predict–evaluate–correct step (second order).
    Epec,
}

impl IntegratorName {
    /// Every integrator, in the order of the CLI's list.
    pub const ALL: [IntegratorName; 7] = [
        IntegratorName::SymplecticEuler,
        IntegratorName::KickDriftKick,
        IntegratorName::DriftKickDrift,
        IntegratorName::PredictorCorrector,
        IntegratorName::Rk2,
        IntegratorName::Rk4,
        IntegratorName::Epec,
    ];

    /// The name on the command line and in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            IntegratorName::SymplecticEuler => "symplectic-euler",
            IntegratorName::KickDriftKick => "kick-drift-kick",
            IntegratorName::DriftKickDrift => "drift-kick-drift",
            IntegratorName::PredictorCorrector => "predictor-corrector",
            IntegratorName::Rk2 => "rk2",
            IntegratorName::Rk4 => "rk4",
            IntegratorName::Epec => "epec",
        }
    }

    /// Evaluations of the acceleration per step (kick-drift-kick reuses the last one).
    pub fn evaluations(self) -> usize {
        match self {
            IntegratorName::SymplecticEuler
            | IntegratorName::KickDriftKick
            | IntegratorName::DriftKickDrift => 1,
            IntegratorName::PredictorCorrector | IntegratorName::Rk2 | IntegratorName::Epec => 2,
            IntegratorName::Rk4 => 4,
        }
    }
}

impl fmt::Display for IntegratorName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl serde::Serialize for IntegratorName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// A name that is not one of [`IntegratorName::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown integrator '{name}' (valid: {})", valid_names())]
pub struct UnknownIntegrator {
    /// The name given.
    pub name: String,
}

fn valid_names() -> String {
    IntegratorName::ALL
        .iter()
        .map(|i| i.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

impl FromStr for IntegratorName {
    type Err = UnknownIntegrator;
    fn from_str(s: &str) -> Result<Self, UnknownIntegrator> {
        IntegratorName::ALL
            .into_iter()
            .find(|i| i.as_str() == s)
            .ok_or_else(|| UnknownIntegrator {
                name: s.to_string(),
            })
    }
}

/// A vector space the integrators need: `self + c·d`.
pub trait Field: Clone {
    /// `self + c·d`.
    fn plus(&self, c: f64, d: &Self) -> Self;
}

impl Field for () {
    fn plus(&self, _: f64, _: &()) {}
}

impl Field for f64 {
    fn plus(&self, c: f64, d: &f64) -> f64 {
        self + c * d
    }
}

impl<T: Field, const N: usize> Field for [T; N] {
    fn plus(&self, c: f64, d: &Self) -> Self {
        std::array::from_fn(|i| self[i].plus(c, &d[i]))
    }
}

impl<T: Field> Field for Vec<T> {
    fn plus(&self, c: f64, d: &Self) -> Self {
        self.iter().zip(d).map(|(a, b)| a.plus(c, b)).collect()
    }
}

/// Positions `x`, velocities `v` and first-order fields `y` of a [`System`].
#[derive(Debug, Clone, PartialEq)]
pub struct State<V, F> {
    /// Positions.
    pub x: V,
    /// Velocities.
    pub v: V,
    /// First-order fields (`()` when there are none).
    pub y: F,
}

/// `ẍ = a(x, v, y)`, `ẏ = b(x, v, y)`: what an integrator needs of the equations of motion.
pub trait System {
    /// Positions and velocities.
    type V: Field;
    /// First-order fields.
    type F: Field;
    /// `a(x, v, y)`.
    fn acceleration(&mut self, s: &State<Self::V, Self::F>) -> Self::V;
    /// `b(x, v, y)`.
    fn rates(&mut self, s: &State<Self::V, Self::F>) -> Self::F;
}

/// `F(Y) = (v, a, b)` at one state.
struct Slope<V, F> {
    dx: V,
    dv: V,
    dy: F,
}

fn slope<S: System>(sys: &mut S, s: &State<S::V, S::F>) -> Slope<S::V, S::F> {
    Slope {
        dx: s.v.clone(),
        dv: sys.acceleration(s),
        dy: sys.rates(s),
    }
}

/// `Y + c k`.
fn along<V: Field, F: Field>(s: &State<V, F>, c: f64, k: &Slope<V, F>) -> State<V, F> {
    State {
        x: s.x.plus(c, &k.dx),
        v: s.v.plus(c, &k.dv),
        y: s.y.plus(c, &k.dy),
    }
}

/// One step of size `h` of integrator `name` from `s` (definitions in the module docs).
pub fn step<S: System>(
    name: IntegratorName,
    sys: &mut S,
    s: &State<S::V, S::F>,
    h: f64,
) -> State<S::V, S::F> {
    let half = 0.5 * h;
    match name {
        IntegratorName::SymplecticEuler => {
            let a = sys.acceleration(s);
            let b = sys.rates(s);
            let v = s.v.plus(h, &a);
            State {
                x: s.x.plus(h, &v),
                y: s.y.plus(h, &b),
                v,
            }
        }
        IntegratorName::KickDriftKick => {
            let a0 = sys.acceleration(s);
            let v_half = s.v.plus(half, &a0);
            let start = State {
                x: s.x.clone(),
                v: v_half.clone(),
                y: s.y.clone(),
            };
            let b0 = sys.rates(&start);
            let x = s.x.plus(h, &v_half);
            let predicted = State {
                x: x.clone(),
                v: v_half.clone(),
                y: s.y.plus(h, &b0),
            };
            let b1 = sys.rates(&predicted);
            let end = State {
                x,
                v: v_half,
                y: s.y.plus(half, &b0).plus(half, &b1),
            };
            let a1 = sys.acceleration(&end);
            State {
                v: end.v.plus(half, &a1),
                ..end
            }
        }
        IntegratorName::DriftKickDrift => {
            let b0 = sys.rates(s);
            let mid = State {
                x: s.x.plus(half, &s.v),
                v: s.v.clone(),
                y: s.y.plus(half, &b0),
            };
            let a = sys.acceleration(&mid);
            let v = s.v.plus(h, &a);
            let centred = State {
                v: s.v.plus(half, &a),
                ..mid
            };
            let b_half = sys.rates(&centred);
            State {
                x: centred.x.plus(half, &v),
                y: s.y.plus(h, &b_half),
                v,
            }
        }
        IntegratorName::PredictorCorrector => {
            let k0 = slope(sys, s);
            let predicted = along(s, half, &k0);
            let a_half = sys.acceleration(&predicted);
            let b_half = sys.rates(&predicted);
            let v = s.v.plus(h, &a_half);
            State {
                x: s.x.plus(half, &s.v).plus(half, &v),
                y: s.y.plus(h, &b_half),
                v,
            }
        }
        IntegratorName::Rk2 => {
            let k1 = slope(sys, s);
            let k2 = slope(sys, &along(s, half, &k1));
            along(s, h, &k2)
        }
        IntegratorName::Rk4 => {
            let k1 = slope(sys, s);
            let k2 = slope(sys, &along(s, half, &k1));
            let k3 = slope(sys, &along(s, half, &k2));
            let k4 = slope(sys, &along(s, h, &k3));
            let sixth = h / 6.0;
            let s1 = along(s, sixth, &k1);
            let s2 = along(&s1, 2.0 * sixth, &k2);
            let s3 = along(&s2, 2.0 * sixth, &k3);
            along(&s3, sixth, &k4)
        }
        IntegratorName::Epec => {
            // Evaluate at the start; stage 1 to t + h/2 (drifting with the start's velocity).
            let a0 = sys.acceleration(s);
            let b0 = sys.rates(s);
            let star = State {
                x: s.x.plus(half, &s.v),
                v: s.v.plus(half, &a0),
                y: s.y.plus(half, &b0),
            };
            // Evaluate at the predicted state; stage 2 from the start of the step.
            let a_star = sys.acceleration(&star);
            let b_star = sys.rates(&star);
            State {
                x: s.x.plus(h, &star.v),
                v: s.v.plus(h, &a_star),
                y: s.y.plus(h, &b_star),
            }
        }
    }
}
