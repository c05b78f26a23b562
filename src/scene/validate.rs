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

/// A relative tolerance of located points (`run.fc_tolerance`, `run.slide_tolerance`, `run.bifurcation_tolerance`).
fn tolerance(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 && v < 0.5 {
        Ok(())
    } else {
        let name = field.rsplit('.').next().unwrap_or(field);
        Err(Error::invalid(field, v, format!("0 < {name} < 0.5")))
    }
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "a finite number"))
    }
}

impl RunSpec {
    pub fn validate(&self) -> Result<()> {
        finite("run.start", self.start)?;
        positive("run.step", self.step)?;
        if self.control == Control::Displacement && self.start < 0.0 {
            return Err(Error::invalid("run.start", self.start, "z >= 0 under displacement control"));
        }
        let (lo, hi) = (self.min_step(), self.max_step());
        positive("run.min_step", lo)?;
        positive("run.max_step", hi)?;
        if !(lo <= self.step && self.step <= hi) {
            return Err(Error::invalid("run.step", self.step, format!("between run.min_step = {lo} and run.max_step = {hi}")));
        }
        if let Some(f) = self.max_force {
            if !(f.is_finite() && f > self.start) {
                return Err(Error::invalid("run.max_force", f, format!("a finite number > run.start = {}", self.start)));
            }
        }
        if let Some(z) = self.max_z {
            positive("run.max_z", z)?;
        }
        if self.max_steps == 0 {
            return Err(Error::invalid("run.max_steps", 0, ">= 1"));
        }
        if let Some(v) = self.max_dz {
            positive("run.max_dz", v)?;
        }
        tolerance("run.fc_tolerance", self.fc_tolerance)?;
        if let Some(t) = self.slide_tolerance {
            tolerance("run.slide_tolerance", t)?;
        }
        if let Some(t) = self.bifurcation_tolerance {
            tolerance("run.bifurcation_tolerance", t)?;
        }
        positive("run.perturbation", self.perturbation)?;
        if let Some(f) = self.force_scale {
            positive("run.force_scale", f)?;
        }
        if !(self.satellite_drop.is_finite() && self.satellite_drop > 1.0) {
            return Err(Error::invalid("run.satellite_drop", self.satellite_drop, "a finite number > 1"));
        }
        if !(self.plateau_slope.is_finite() && self.plateau_slope > 0.0 && self.plateau_slope < 1.0) {
            return Err(Error::invalid("run.plateau_slope", self.plateau_slope, "0 < plateau_slope < 1"));
        }
        positive("run.plateau_min_dz", self.plateau_min_dz)
    }

    /// `dcone run` needs an end: `max_force` or `max_z`.
    pub fn check_ends(&self) -> Result<()> {
        if self.max_force.is_none() && self.max_z.is_none() {
            return Err(Error::invalid("run.max_force", "missing", "run.max_force or run.max_z (or both) must end the run"));
        }
        if self.control == Control::Displacement && self.max_z.is_none() {
            return Err(Error::invalid("run.max_z", "missing", "required with control = \"displacement\""));
        }
        Ok(())
    }
}

impl MdSpec {
    pub fn validate(&self) -> Result<()> {
        positive("md.dt", self.dt)?;
        if self.dt > 0.01 {
            return Err(Error::invalid("md.dt", self.dt, "0 < dt <= 0.01 tau (the bonds' period is about 0.006 tau at k = 5.7e5)"));
        }
        for (f, v) in [("md.temperature", self.temperature), ("md.gamma", self.gamma), ("md.velocity", self.velocity)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(f, v, "a finite number >= 0"));
            }
        }
        if self.temperature > 0.0 && self.gamma == 0.0 {
            return Err(Error::invalid("md.gamma", 0.0, "> 0 when md.temperature > 0 (the thermostat needs a friction)"));
        }
        if self.steps == Some(0) {
            return Err(Error::invalid("md.steps", 0, ">= 1"));
        }
        if let Some(z) = self.max_z {
            positive("md.max_z", z)?;
        }
        if self.every == 0 {
            return Err(Error::invalid("md.every", 0, ">= 1 step"));
        }
        positive("md.checkpoint_seconds", self.checkpoint_seconds)
    }
}

impl Scene {
    pub fn validate(&self) -> Result<()> {
        self.run.validate()?;
        self.md.validate()?;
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
        // the fold's layers lie 2 fold_radius apart: no closer than a start may hold vertices
        let lo = 0.5 * crate::model::MIN_SEPARATION;
        if !(i.fold_radius >= lo && i.fold_radius <= self.sheet.radius) {
            return Err(Error::invalid("initial.fold_radius", i.fold_radius, format!("{lo} <= fold_radius <= sheet.radius = {} (sigma)", self.sheet.radius)));
        }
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
            if let Some(n) = h.count {
                if h.spacing.is_some() {
                    return Err(Error::invalid("hole.count", n, "either hole.count or hole.spacing, not both"));
                }
                if !(3..=100_000_000).contains(&n) {
                    return Err(Error::invalid("hole.count", n, "3 to 1e8 ring vertices"));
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
