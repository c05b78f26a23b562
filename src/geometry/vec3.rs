//! A small 3-vector over any [`Real`] scalar.
use super::dual::Real;

/// Three components of a scalar `T`.
pub type V3<T> = [T; 3];

#[inline(always)]
pub fn sub<T: Real>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
pub fn add<T: Real>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
pub fn scale<T: Real>(a: V3<T>, s: T) -> V3<T> {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline(always)]
pub fn dot<T: Real>(a: V3<T>, b: V3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
pub fn cross<T: Real>(a: V3<T>, b: V3<T>) -> V3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline(always)]
pub fn neg<T: Real>(a: V3<T>) -> V3<T> {
    [-a[0], -a[1], -a[2]]
}
/// The position of vertex `i` in a flat coordinate array.
#[inline(always)]
pub fn at(x: &[f64], i: usize) -> V3<f64> {
    [x[3 * i], x[3 * i + 1], x[3 * i + 2]]
}
