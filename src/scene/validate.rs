//! Range checks for every scene value.
use super::spec::*;
use crate::error::{Error, Result};

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "a finite number > 0"))
    }
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "a finite number"))
    }
}

impl Scene {
    pub fn validate(&self) -> Result<()> {
        let s = &self.sheet;
        positive("sheet.radius", s.radius)?;
        positive("sheet.spacing", s.spacing)?;
        if s.radius < s.spacing {
            return Err(Error::invalid("sheet.radius", s.radius, format!(">= sheet.spacing = {}", s.spacing)));
        }
        match (s.shape, s.deficit_deg) {
            (Shape::Cone, None) => {
                return Err(Error::invalid("sheet.deficit_deg", "missing", "required for shape = \"cone\": 0 < deficit_deg < 360"))
            }
            (Shape::Cone, Some(a)) if !(a.is_finite() && a > 0.0 && a < 360.0) => {
                return Err(Error::invalid("sheet.deficit_deg", a, "0 < deficit_deg < 360"))
            }
            (Shape::Disk, Some(a)) => {
                return Err(Error::invalid("sheet.deficit_deg", a, "only with shape = \"cone\""))
            }
            _ => {}
        }
        let i = &self.initial;
        finite("initial.z0", i.z0)?;
        if !(i.noise.is_finite() && i.noise >= 0.0) {
            return Err(Error::invalid("initial.noise", i.noise, "a finite number >= 0"));
        }
        positive("initial.fold_radius", i.fold_radius)?;
        if let Some(t) = &self.stretch {
            positive("stretch.k", t.k)?;
        }
        if let Some(t) = &self.bend {
            positive("bend.J", t.j)?;
        }
        if let Some(t) = &self.self_avoid {
            positive("self_avoid.epsilon", t.epsilon)?;
            positive("self_avoid.sigma", t.sigma)?;
            positive("self_avoid.skin", t.skin)?;
        }
        if let Some(h) = &self.hole {
            positive("hole.radius", h.radius)?;
            if h.radius >= s.radius {
                return Err(Error::invalid(
                    "hole.radius",
                    h.radius,
                    format!("< sheet.radius = {} (a sheet smaller than the hole falls through)", s.radius),
                ));
            }
            if let Some(sp) = h.spacing {
                positive("hole.spacing", sp)?;
                if sp > h.radius {
                    return Err(Error::invalid("hole.spacing", sp, format!("<= hole.radius = {}", h.radius)));
                }
            }
            positive("hole.epsilon", h.epsilon)?;
            positive("hole.sigma", h.sigma)?;
            let rc = TWO_SIXTH * h.sigma;
            if h.model == HoleModel::Smooth && h.radius <= rc {
                return Err(Error::invalid("hole.radius", h.radius, format!("> the WCA cutoff {rc} for model = \"smooth\"")));
            }
            if !(4..=256).contains(&h.quadrature) {
                return Err(Error::invalid("hole.quadrature", h.quadrature, "4 to 256"));
            }
        }
        finite("load.force", self.load.force)?;
        let m = &self.minimize;
        positive("minimize.ftol", m.ftol)?;
        if m.max_iterations == 0 {
            return Err(Error::invalid("minimize.max_iterations", 0, ">= 1"));
        }
        if !(m.time_limit.is_finite() && m.time_limit >= 0.0) {
            return Err(Error::invalid("minimize.time_limit", m.time_limit, "a finite number of seconds >= 0 (0 = none)"));
        }
        Ok(())
    }
}
