//! argmin's L-BFGS (More-Thuente line search), driven one iteration at a
//! time by dcone's driver through argmin's `Solver::next_iter`, so it obeys
//! the same stopping rules and counters as the other methods. The model is
//! wrapped as argmin's `CostFunction` and `Gradient`; argmin asks for energy
//! and gradient separately, so each trial point costs two evaluations.
use super::driver::{Minimizer, State, Step, Termination};
use super::problem::Problem;
use argmin::core::{CostFunction, Error as ArgminError, Gradient, IterState, Problem as ArgminProblem, Solver, State as _};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;

type Vector = Vec<f64>;
type Iter = IterState<Vector, Vector, (), (), (), f64>;

/// Evaluations allowed in one argmin iteration: its More-Thuente search has
/// no limit of its own when driven step by step, and in the energy's
/// round-off it can search forever.
const EVALS_PER_ITERATION: usize = 200;

struct Op<'p, 'm> {
    p: &'p Problem<'m>,
    evals: std::cell::Cell<usize>,
    /// The iterate the line search starts from.
    from: Vec<f64>,
    /// Set when a trial point was refused as unsafe.
    refused: std::cell::Cell<bool>,
}

impl Op<'_, '_> {
    fn budget(&self) -> Result<(), ArgminError> {
        self.evals.set(self.evals.get() + 1);
        if self.evals.get() > EVALS_PER_ITERATION {
            return Err(ArgminError::msg(format!("its line search used more than {EVALS_PER_ITERATION} evaluations in one iteration")));
        }
        Ok(())
    }

    /// Conservative advancement: argmin's line search cannot be cut, so a
    /// trial point that closes a contact pair too far ends the search.
    fn safe(&self, x: &[f64]) -> Result<(), ArgminError> {
        let d: Vec<f64> = x.iter().zip(&self.from).map(|(a, b)| a - b).collect();
        if self.p.advance(&self.from, &d) < 1.0 {
            self.refused.set(true);
            return Err(ArgminError::msg("a trial step of its line search would close a contact pair by more than half its gap"));
        }
        Ok(())
    }
}

impl CostFunction for Op<'_, '_> {
    type Param = Vector;
    type Output = f64;
    fn cost(&self, x: &Vector) -> Result<f64, ArgminError> {
        self.budget()?;
        self.safe(x)?;
        Ok(self.p.energy(x))
    }
}

impl Gradient for Op<'_, '_> {
    type Param = Vector;
    type Gradient = Vector;
    fn gradient(&self, x: &Vector) -> Result<Vector, ArgminError> {
        self.budget()?;
        self.safe(x)?;
        let mut g = vec![0.0; x.len()];
        self.p.energy_gradient(x, &mut g);
        Ok(g)
    }
}

pub struct ArgminLbfgs {
    pub memory: usize,
    solver: Option<LBFGS<MoreThuenteLineSearch<Vector, Vector, f64>, Vector, Vector, f64>>,
    state: Option<Iter>,
}

impl Default for ArgminLbfgs {
    fn default() -> Self {
        ArgminLbfgs { memory: 10, solver: None, state: None }
    }
}

impl Minimizer for ArgminLbfgs {
    fn name(&self) -> &'static str {
        "lbfgs-argmin"
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        let mut problem = ArgminProblem::new(Op { p, evals: std::cell::Cell::new(0), from: s.x.clone(), refused: std::cell::Cell::new(false) });
        if self.solver.is_none() {
            let mut solver = LBFGS::new(MoreThuenteLineSearch::new(), self.memory);
            let st = Iter::new().param(s.x.clone()).cost(s.e).gradient(s.g.clone());
            match solver.init(&mut problem, st) {
                Ok((st, _)) => self.state = Some(st),
                Err(e) => return Step::Fail(Termination::LineSearchFailed, format!("argmin L-BFGS init: {e}")),
            }
            self.solver = Some(solver);
        }
        let solver = self.solver.as_mut().expect("solver");
        let st = self.state.take().expect("state");
        match solver.next_iter(&mut problem, st) {
            Ok((mut st, _)) => {
                if let (Some(x), Some(g)) = (st.take_param(), st.take_gradient()) {
                    s.e = st.get_cost();
                    s.x = x.clone();
                    s.g = g.clone();
                    self.state = Some(st.param(x).gradient(g));
                    Step::Continue
                } else {
                    let used = problem.problem.as_ref().map_or(0, |o| o.evals.get());
                    let refused = problem.problem.as_ref().is_some_and(|o| o.refused.get());
                    let why = if refused {
                        "argmin L-BFGS: a trial point of its line search would close a contact pair by more than half its gap (conservative advancement), and its line search cannot be shortened; try --method lbfgs or newton".to_string()
                    } else if used > EVALS_PER_ITERATION {
                        format!("argmin L-BFGS: its More-Thuente line search used more than {EVALS_PER_ITERATION} evaluations in one iteration (energy round-off); try --method lbfgs or newton")
                    } else {
                        "argmin L-BFGS returned no iterate".to_string()
                    };
                    Step::Fail(Termination::LineSearchFailed, why)
                }
            }
            Err(e) => Step::Fail(Termination::LineSearchFailed, format!("argmin L-BFGS: {e}; try --method lbfgs or newton")),
        }
    }
}
