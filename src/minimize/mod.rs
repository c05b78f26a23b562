//! Minimizers behind one driver ([`driver::minimize`]): FIRE, nonlinear CG,
//! L-BFGS (dcone's and argmin's), Newton-CG with a trust region, and Newton on the sparse Hessian.
//! Methods are named by string tags in one registry ([`Method`]).
pub mod cg;
pub mod driver;
pub mod fire;
pub mod lbfgs;
pub mod lbfgs_argmin;
pub mod line_search;
pub mod newton;
pub mod newton_cg;
pub mod newton_pcg;
pub mod newton_raphson;
pub mod neutral;
pub mod preconditioner;
pub mod problem;

pub use driver::{minimize, Minimizer, Params, Progress, Report, Termination};
pub use problem::{Problem, TipMode};

use serde::{Deserialize, Serialize};

/// The registry of methods, by the names the CLI and scenes use.
#[derive(Copy, Clone, Debug, Deserialize, Serialize, PartialEq, Eq, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    Newton,
    NewtonPcg,
    NewtonCg,
    Lbfgs,
    LbfgsChol,
    LbfgsArgmin,
    Cg,
    CgChol,
    Fire,
}

impl Method {
    pub const ALL: [Method; 9] =
        [Method::Newton, Method::NewtonPcg, Method::NewtonCg, Method::Lbfgs, Method::LbfgsChol, Method::LbfgsArgmin, Method::Cg, Method::CgChol, Method::Fire];

    pub fn build(self) -> Box<dyn Minimizer> {
        match self {
            Method::Newton => Box::new(newton::Newton::default()),
            Method::NewtonPcg => Box::new(newton_pcg::NewtonPcg::default()),
            Method::NewtonCg => Box::new(newton_cg::NewtonCg::default()),
            Method::Lbfgs => Box::new(lbfgs::Lbfgs::default()),
            Method::LbfgsChol => Box::new(lbfgs::Lbfgs::preconditioned(20)),
            Method::LbfgsArgmin => Box::new(lbfgs_argmin::ArgminLbfgs::default()),
            Method::Cg => Box::new(cg::Cg::default()),
            Method::CgChol => Box::new(cg::Cg::preconditioned(20)),
            Method::Fire => Box::new(fire::Fire::default()),
        }
    }

    pub fn key(self) -> &'static str {
        match self {
            Method::Newton => "newton",
            Method::NewtonPcg => "newton-pcg",
            Method::NewtonCg => "newton-cg",
            Method::Lbfgs => "lbfgs",
            Method::LbfgsChol => "lbfgs-chol",
            Method::LbfgsArgmin => "lbfgs-argmin",
            Method::Cg => "cg",
            Method::CgChol => "cg-chol",
            Method::Fire => "fire",
        }
    }
}

impl Default for Method {
    /// Chosen by `dcone bench minimize` (README): Newton on the sparse Hessian.
    fn default() -> Self {
        Method::Newton
    }
}
