//! A scalar trait and forward-mode dual numbers.
//!
//! Kernels written once over [`Real`] give exact directional derivatives when
//! evaluated on [`Dual`]: running a gradient kernel on `x + eps v` returns the
//! gradient in `re` and the exact Hessian-vector product `H v` in `eps`. Nested
//! duals (`Dual<Dual<f64>>`) give exact second derivatives of an energy.
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// The scalar operations the kernels need.
pub trait Real:
    Copy
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Mul<f64, Output = Self>
{
    fn cst(v: f64) -> Self;
    fn re(self) -> f64;
    fn sqrt(self) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn acos(self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn acos(self) -> Self {
        f64::acos(self)
    }
}

/// `re + eps * e` with `e^2 = 0`.
#[derive(Copy, Clone, Debug, PartialEq, Default)]
pub struct Dual<T> {
    pub re: T,
    pub eps: T,
}

impl<T: Real> Dual<T> {
    #[inline(always)]
    pub fn new(re: T, eps: T) -> Self {
        Dual { re, eps }
    }
    /// A constant (zero derivative).
    #[inline(always)]
    pub fn konst(re: T) -> Self {
        Dual { re, eps: T::cst(0.0) }
    }
}

impl<T: Real> Add for Dual<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Dual::new(self.re + o.re, self.eps + o.eps)
    }
}
impl<T: Real> Sub for Dual<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Dual::new(self.re - o.re, self.eps - o.eps)
    }
}
impl<T: Real> Mul for Dual<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Dual::new(self.re * o.re, self.re * o.eps + self.eps * o.re)
    }
}
impl<T: Real> Mul<f64> for Dual<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Dual::new(self.re * o, self.eps * o)
    }
}
impl<T: Real> Div for Dual<T> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = T::cst(1.0) / o.re;
        let q = self.re * inv;
        Dual::new(q, (self.eps - q * o.eps) * inv)
    }
}
impl<T: Real> Neg for Dual<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Dual::new(-self.re, -self.eps)
    }
}
impl<T: Real> AddAssign for Dual<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<T: Real> SubAssign for Dual<T> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl<T: Real> MulAssign for Dual<T> {
    #[inline(always)]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl<T: Real> Real for Dual<T> {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        Dual::konst(T::cst(v))
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.re.re()
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        Dual::new(s, self.eps / (s * 2.0))
    }
    #[inline(always)]
    fn sin(self) -> Self {
        Dual::new(self.re.sin(), self.re.cos() * self.eps)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        Dual::new(self.re.cos(), -(self.re.sin() * self.eps))
    }
    #[inline(always)]
    fn acos(self) -> Self {
        let d = -(T::cst(1.0) / (T::cst(1.0) - self.re * self.re).sqrt());
        Dual::new(self.re.acos(), d * self.eps)
    }
}

/// `re + sum_k eps_k e_k` with `e_j e_k = 0`: `N` directional derivatives
/// in one pass (the `N` columns of a Hessian from one gradient kernel).
/// Each component follows exactly the arithmetic of [`Dual<f64>`]'s `eps`,
/// so the results are bitwise those of `N` separate dual evaluations.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct DualN<const N: usize> {
    pub re: f64,
    pub eps: [f64; N],
}

impl<const N: usize> DualN<N> {
    #[inline(always)]
    pub fn konst(re: f64) -> Self {
        DualN { re, eps: [0.0; N] }
    }
    /// `re` with a unit derivative along direction `k`.
    #[inline(always)]
    pub fn seed(re: f64, k: usize) -> Self {
        let mut eps = [0.0; N];
        eps[k] = 1.0;
        DualN { re, eps }
    }
    #[inline(always)]
    fn map(re: f64, eps: [f64; N], f: impl Fn(f64) -> f64) -> Self {
        DualN { re, eps: eps.map(f) }
    }
}

impl<const N: usize> Add for DualN<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        DualN { re: self.re + o.re, eps: std::array::from_fn(|k| self.eps[k] + o.eps[k]) }
    }
}
impl<const N: usize> Sub for DualN<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        DualN { re: self.re - o.re, eps: std::array::from_fn(|k| self.eps[k] - o.eps[k]) }
    }
}
impl<const N: usize> Mul for DualN<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        DualN { re: self.re * o.re, eps: std::array::from_fn(|k| self.re * o.eps[k] + self.eps[k] * o.re) }
    }
}
impl<const N: usize> Mul<f64> for DualN<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        DualN::map(self.re * o, self.eps, |e| e * o)
    }
}
impl<const N: usize> Div for DualN<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let q = self.re * inv;
        DualN { re: q, eps: std::array::from_fn(|k| (self.eps[k] - q * o.eps[k]) * inv) }
    }
}
impl<const N: usize> Neg for DualN<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        DualN::map(-self.re, self.eps, |e| -e)
    }
}
impl<const N: usize> AddAssign for DualN<N> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<const N: usize> SubAssign for DualN<N> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl<const N: usize> MulAssign for DualN<N> {
    #[inline(always)]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl<const N: usize> Real for DualN<N> {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        DualN::konst(v)
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        DualN::map(s, self.eps, |e| e / (s * 2.0))
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let c = self.re.cos();
        DualN::map(self.re.sin(), self.eps, |e| c * e)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let s = self.re.sin();
        DualN::map(self.re.cos(), self.eps, |e| -(s * e))
    }
    #[inline(always)]
    fn acos(self) -> Self {
        let d = -(1.0 / (1.0 - self.re * self.re).sqrt());
        DualN::map(self.re.acos(), self.eps, |e| d * e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_duals_give_second_derivatives() {
        // f(x) = x^3 / sqrt(x) + cos(x) at x = 1.3: f'' analytically
        let x0: f64 = 1.3;
        let x = Dual::new(Dual::new(x0, 1.0), Dual::new(1.0, 0.0));
        let f = x * x * x / x.sqrt() + x.cos();
        let f2 = 3.75 * x0.powf(0.5) - x0.cos();
        let f1 = 2.5 * x0.powf(1.5) - x0.sin();
        assert!((f.re.eps - f1).abs() < 1e-12);
        assert!((f.eps.re - f1).abs() < 1e-12);
        assert!((f.eps.eps - f2).abs() < 1e-12, "{} vs {}", f.eps.eps, f2);
        let a = Dual::new(0.3_f64, 1.0).acos();
        assert!((a.eps + 1.0 / (1.0 - 0.09_f64).sqrt()).abs() < 1e-14);
    }

    #[test]
    fn many_directions_at_once_equal_one_at_a_time_bitwise() {
        let f = |x: DualN<2>, y: DualN<2>| (x * y / (x + y).sqrt() - y.sin() * 3.0 + x.cos() * y - (x * 0.4).acos()) * x;
        let g = |x: Dual<f64>, y: Dual<f64>| (x * y / (x + y).sqrt() - y.sin() * 3.0 + x.cos() * y - (x * 0.4).acos()) * x;
        let (x0, y0) = (0.7, 1.9);
        let n = f(DualN::seed(x0, 0), DualN::seed(y0, 1));
        let dx = g(Dual::new(x0, 1.0), Dual::konst(y0));
        let dy = g(Dual::konst(x0), Dual::new(y0, 1.0));
        assert_eq!((n.re, n.eps[0], n.eps[1]), (dx.re, dx.eps, dy.eps));
    }
}
