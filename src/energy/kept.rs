//! What a term keeps of one state while Hessian-vector products repeat
//! there (an inner CG, a Lanczos run): computed at the first product at a
//! state, reused while the state is the same (compared in full).
use std::sync::Mutex;

#[derive(Default)]
pub struct KeptAt<T> {
    /// The state the parts are of, and the parts.
    inner: Mutex<(Vec<f64>, T)>,
}

impl<T: Default> KeptAt<T> {
    /// Runs `f` on the parts at `x`, `refresh` having computed them first
    /// where they are of another state. A product while another holds the
    /// parts (as from a nested parallel loop) computes its own rather than
    /// wait for the lock.
    pub fn with<R>(&self, x: &[f64], refresh: impl FnOnce(&mut T), f: impl FnOnce(&mut T) -> R) -> R {
        let mut own = (Vec::new(), T::default());
        let mut guard = self.inner.try_lock().ok();
        let (state, parts) = guard.as_deref_mut().unwrap_or(&mut own);
        if state.as_slice() != x {
            state.clear();
            state.extend_from_slice(x);
            refresh(parts);
        }
        f(parts)
    }

    /// Holds the parts, as a product elsewhere would (for the tests).
    #[cfg(test)]
    pub fn hold(&self) -> std::sync::MutexGuard<'_, (Vec<f64>, T)> {
        self.inner.lock().unwrap()
    }
}
