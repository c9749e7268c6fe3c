//! One driven pendulum on the integer clock: parameters, torque law, current and N together.

use super::current::Current;
use super::field::{Coeffs, Forced, TorqueLaw};
use crate::integrate::{rk4_step, Real, StepsPerPeriod};

/// A pendulum with its forcing, ready to be stepped in precision `R`.
#[derive(Clone, Copy, Debug)]
pub struct Driven<R, L> {
    /// Model constants.
    pub co: Coeffs<R>,
    /// The coil current.
    pub current: Current,
    /// Steps per period.
    pub n: StepsPerPeriod,
    /// Step size T/N.
    pub h: R,
    law: std::marker::PhantomData<L>,
}

impl<R: Real, L: TorqueLaw> Driven<R, L> {
    /// Builds the stepper for forcing frequency `f` (Hz).
    pub fn new(co: Coeffs<R>, current: Current, f: f64, n: StepsPerPeriod) -> Self {
        Driven {
            co,
            current,
            n,
            h: R::from_f64(n.step(f)),
            law: std::marker::PhantomData,
        }
    }

    /// One RK4 step from step `k` (0 ≤ k < N) of the period.
    #[inline(always)]
    pub fn step(&self, x: &[R; 2], k: u32) -> [R; 2] {
        let field = Forced::<R, L>::new(
            &self.co,
            self.current.stage_values(k, self.n.get()).map(R::from_f64),
        );
        rk4_step(x, self.h, &field)
    }

    /// Integrates whole periods from the start of a period; returns the state at the end.
    pub fn periods(&self, mut x: [R; 2], periods: u64) -> [R; 2] {
        for _ in 0..periods {
            for k in 0..self.n.get() {
                x = self.step(&x, k);
            }
        }
        x
    }
}
