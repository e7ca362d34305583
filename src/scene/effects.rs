//! The `[effects]` table: which effects a scene computes and their parameters, and the
//! combinations the material and the scheme take.

use super::build::Material;
use super::error::SceneError;
use super::parse::Validator;
use super::schema::EffectsSection;
use crate::lattice::Vec3;
use crate::scheme::continuity::DEFAULT_DELTA;
use crate::scheme::grad_h::{DEFAULT_ETA, GradH, Smoothing};
use crate::scheme::shape::ShapeScheme;
use crate::scheme::total_lagrangian::Constitutive;
use crate::scheme::{ArtificialViscosity, DensityDiffusion, DensityForm, MomentumName};

/// The `[effects]` keys.
pub(super) struct Effects {
    pub(super) density_form: DensityForm,
    pub(super) momentum: MomentumName,
    pub(super) scheme: ShapeScheme,
    pub(super) viscosity: Option<ArtificialViscosity>,
    pub(super) artificial_stress: Option<(f64, i32)>,
    pub(super) xsph: Option<f64>,
    pub(super) density_diffusion: Option<DensityDiffusion>,
    pub(super) transport_velocity: Option<f64>,
    pub(super) grad_h: Option<GradH>,
    pub(super) hourglass: f64,
    pub(super) constitutive: Constitutive,
    pub(super) body_force: Option<Vec3>,
}

/// Whether the pair forces of `scheme` take the artificial stress (the MLS schemes' do not).
fn takes_artificial_stress(scheme: ShapeScheme) -> bool {
    match scheme {
        ShapeScheme::Sph | ShapeScheme::Corrected => true,
        ShapeScheme::Mls | ShapeScheme::SymmetrisedMls | ShapeScheme::TotalLagrangian => false,
    }
}

impl Validator<'_> {
    pub(super) fn effects(
        &self,
        fx: &EffectsSection,
        dim: usize,
        material: &Material,
    ) -> Result<Effects, SceneError> {
        let solid = match material {
            Material::Fluid { .. } => false,
            Material::Solid(_) => true,
        };
        let viscosity = match &fx.viscosity {
            None => None,
            Some(v) => {
                let ok = |x: f64| (0.0..=crate::limits::MAX_VISCOSITY).contains(&x);
                Some(ArtificialViscosity {
                    alpha: self.number(
                        &v.alpha,
                        "effects.viscosity.alpha",
                        ok,
                        "a number in [0, 10]",
                    )?,
                    beta: self.number(
                        &v.beta,
                        "effects.viscosity.beta",
                        ok,
                        "a number in [0, 10]",
                    )?,
                })
            }
        };
        let artificial_stress = match &fx.artificial_stress {
            None => None,
            Some(a) => {
                let eps = self.number(
                    &a.epsilon,
                    "effects.artificial_stress.epsilon",
                    |x| (0.0..=10.0).contains(&x),
                    "a number in [0, 10]",
                )?;
                let n = match &a.n {
                    None => 4,
                    Some(n) if (1..=16).contains(n.get_ref()) => *n.get_ref() as i32,
                    Some(n) => {
                        return Err(self.at(
                            n.span(),
                            format!(
                                "effects.artificial_stress.n = {} is out of range (expected an integer in 1..=16)",
                                n.get_ref()
                            ),
                        ));
                    }
                };
                Some((eps, n))
            }
        };
        let xsph = match &fx.xsph {
            None => None,
            Some(v) => Some(self.number(
                v,
                "effects.xsph",
                |x| (0.0..=1.0).contains(&x),
                "a number in [0, 1]",
            )?),
        };
        let density_form = fx.density.unwrap_or(DensityForm::Summation);
        let density_diffusion = match &fx.density_diffusion {
            None => None,
            Some(section) => {
                let why = if solid {
                    Some("a solid takes no density diffusion (a fluid's continuity density does)")
                } else if density_form != DensityForm::Continuity {
                    Some(
                        "density diffusion acts on an integrated density: set effects.density = \"continuity\"",
                    )
                } else {
                    None
                };
                if let Some(why) = why {
                    return Err(
                        self.at(section.span(), format!("effects.density_diffusion: {why}"))
                    );
                }
                let dd = section.get_ref();
                let delta = match &dd.delta {
                    None => DEFAULT_DELTA,
                    Some(d) => self.number(
                        d,
                        "effects.density_diffusion.delta",
                        |x| (0.0..=crate::limits::MAX_DENSITY_DIFFUSION).contains(&x),
                        "a number in [0, 1]",
                    )?,
                };
                Some(DensityDiffusion {
                    delta,
                    form: dd.form.unwrap_or_default(),
                })
            }
        };
        let transport_velocity = match &fx.transport_velocity {
            None => None,
            Some(v) => {
                let why = if solid {
                    Some("a solid takes no transport velocity (a fluid does)")
                } else if density_form != DensityForm::Summation {
                    Some("the transport-velocity formulation uses summation density")
                } else {
                    None
                };
                if let Some(why) = why {
                    return Err(self.at(v.span(), format!("effects.transport_velocity: {why}")));
                }
                Some(self.number(
                    v,
                    "effects.transport_velocity",
                    |x| (0.0..=crate::limits::MAX_BACKGROUND_PRESSURE).contains(&x),
                    "a number in [0, 100] (units of ρ0c²)",
                )?)
            }
        };
        let body_force = match &fx.body_force {
            None => None,
            Some(g) => {
                Some(self.vector(g, "effects.body_force", dim, 1e6, "acceleration units")?)
            }
        };
        let momentum = match &fx.momentum {
            None => MomentumName::Symmetric,
            Some(m) => {
                if solid && *m.get_ref() != MomentumName::Symmetric {
                    return Err(self.at(
                        m.span(),
                        "effects.momentum: a solid takes the symmetric form only".into(),
                    ));
                }
                *m.get_ref()
            }
        };
        let scheme = match &fx.scheme {
            None => ShapeScheme::Sph,
            Some(v) => {
                let sch = *v.get_ref();
                let clash = if sch == ShapeScheme::Sph {
                    None
                } else if sch == ShapeScheme::TotalLagrangian {
                    total_lagrangian_clash(
                        solid,
                        viscosity.is_some(),
                        artificial_stress.is_some(),
                        xsph.is_some(),
                        fx.smoothing.is_some(),
                    )
                } else if solid {
                    Some("a solid takes scheme sph only")
                } else if viscosity.is_some() {
                    Some("effects.viscosity needs scheme sph")
                } else if artificial_stress.is_some() && !takes_artificial_stress(sch) {
                    Some("effects.artificial_stress needs scheme sph or corrected")
                } else {
                    None
                };
                if let Some(why) = clash {
                    return Err(self.at(v.span(), format!("effects.scheme = \"{sch}\": {why}")));
                }
                sch
            }
        };
        let grad_h = self.grad_h(fx, solid, density_form, momentum, scheme, &viscosity)?;
        if grad_h.is_some() && (artificial_stress.is_some() || transport_velocity.is_some()) {
            let what = if artificial_stress.is_some() {
                "effects.artificial_stress"
            } else {
                "effects.transport_velocity"
            };
            let span = fx.smoothing.as_ref().map(|s| s.span()).unwrap_or(0..0);
            return Err(self.at(
                span,
                format!("effects.smoothing = \"grad-h\" takes no {what} (they assume one fixed h)"),
            ));
        }
        let (hourglass, constitutive) = self.total_lagrangian(fx, scheme)?;
        Ok(Effects {
            grad_h,
            hourglass,
            constitutive,
            density_form,
            density_diffusion,
            transport_velocity,
            momentum,
            scheme,
            viscosity,
            artificial_stress,
            xsph,
            body_force,
        })
    }
}

/// Why scheme total-lagrangian cannot run with the other effects named, if it cannot.
fn total_lagrangian_clash(
    solid: bool,
    viscosity: bool,
    artificial_stress: bool,
    xsph: bool,
    smoothing: bool,
) -> Option<&'static str> {
    if !solid {
        Some("total Lagrangian SPH needs an elastic solid (material kind = \"solid\")")
    } else if viscosity || artificial_stress || xsph || smoothing {
        Some(
            "total Lagrangian SPH takes no effects.viscosity, artificial_stress, xsph or \
             smoothing (effects.hourglass is its stabilisation)",
        )
    } else {
        None
    }
}

impl Validator<'_> {
    /// `effects.hourglass` (α in [0, 100], default 0) and `effects.constitutive` (default
    /// saint-venant-kirchhoff): scheme total-lagrangian only.
    fn total_lagrangian(
        &self,
        fx: &EffectsSection,
        scheme: ShapeScheme,
    ) -> Result<(f64, Constitutive), SceneError> {
        if scheme != ShapeScheme::TotalLagrangian {
            if let Some(h) = &fx.hourglass {
                return Err(self.at(
                    h.span(),
                    "effects.hourglass applies to effects.scheme = \"total-lagrangian\"".into(),
                ));
            }
            if let Some(c) = &fx.constitutive {
                return Err(self.at(
                    c.span(),
                    "effects.constitutive applies to effects.scheme = \"total-lagrangian\"".into(),
                ));
            }
            return Ok((0.0, Constitutive::default()));
        }
        let hourglass = match &fx.hourglass {
            None => 0.0,
            Some(h) => self.number(
                h,
                "effects.hourglass",
                |x| (0.0..=crate::limits::MAX_HOURGLASS).contains(&x),
                "a number in [0, 100] (0: no hourglass control)",
            )?,
        };
        Ok((
            hourglass,
            fx.constitutive
                .as_ref()
                .map_or(Constitutive::default(), |c| *c.get_ref()),
        ))
    }

    /// `effects.smoothing` (fixed or grad-h) and `effects.eta` (grad-h only, default 1.2):
    /// grad-h runs a fluid with summation density, scheme sph, the symmetric form and no
    /// artificial viscosity.
    fn grad_h(
        &self,
        fx: &EffectsSection,
        solid: bool,
        density_form: DensityForm,
        momentum: MomentumName,
        scheme: ShapeScheme,
        viscosity: &Option<ArtificialViscosity>,
    ) -> Result<Option<GradH>, SceneError> {
        let smoothing = fx.smoothing.as_ref().map(|s| *s.get_ref());
        if smoothing != Some(Smoothing::GradH) {
            if let Some(e) = &fx.eta {
                return Err(self.at(
                    e.span(),
                    "effects.eta applies to effects.smoothing = \"grad-h\"".into(),
                ));
            }
            return Ok(None);
        }
        let span = fx.smoothing.as_ref().map(|s| s.span()).unwrap_or(0..0);
        let why = if solid {
            Some("a solid runs at fixed h (a fluid takes grad-h)")
        } else if density_form != DensityForm::Summation {
            Some("grad-h solves h with the summation density (effects.density = \"summation\")")
        } else if scheme != ShapeScheme::Sph {
            Some("grad-h needs scheme sph")
        } else if momentum != MomentumName::Symmetric {
            Some("grad-h has its own symmetric momentum form (effects.momentum = \"symmetric\")")
        } else if viscosity.is_some() {
            Some("grad-h takes no effects.viscosity")
        } else {
            None
        };
        if let Some(why) = why {
            return Err(self.at(span, format!("effects.smoothing = \"grad-h\": {why}")));
        }
        let (lo, hi) = crate::limits::ETA_RANGE;
        let eta = match &fx.eta {
            None => DEFAULT_ETA,
            Some(e) => self.number(
                e,
                "effects.eta",
                |x| (lo..=hi).contains(&x),
                "a number in [0.5, 4] (h ≈ η Δx)",
            )?,
        };
        Ok(Some(GradH { eta }))
    }
}
