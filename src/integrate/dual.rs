//! Forward-mode dual numbers: a value with its first partial derivatives in `K` directions.
//!
//! Running the generic RK4 and vector field on [`Dual`] differentiates the *computation* itself, so
//! what comes out is the exact derivative of the discrete map (up to round-off) — the
//! second-order variational equations of the monodromy matrix without writing them down (the
//! field's second derivatives, e.g. of the friction's tanh and the torque laws, come out of the chain
//! rule).

use super::real::Real;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A value `re` and its partial derivatives `d` in `K` directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const K: usize> {
    /// The value.
    pub re: f64,
    /// ∂/∂(direction k) of the value.
    pub d: [f64; K],
}

impl<const K: usize> Dual<K> {
    /// A constant (all derivatives zero).
    pub fn constant(re: f64) -> Self {
        Dual { re, d: [0.0; K] }
    }

    /// The independent variable of direction `k`: value `re`, derivative 1 in `k`.
    pub fn variable(re: f64, k: usize) -> Self {
        let mut d = [0.0; K];
        d[k] = 1.0;
        Dual { re, d }
    }

    /// f(self) given f(re) and f'(re) (the chain rule).
    #[inline(always)]
    fn chain(self, value: f64, slope: f64) -> Self {
        Dual {
            re: value,
            d: self.d.map(|v| v * slope),
        }
    }
}

impl<const K: usize> Add for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Dual {
            re: self.re + o.re,
            d: std::array::from_fn(|k| self.d[k] + o.d[k]),
        }
    }
}

impl<const K: usize> Sub for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Dual {
            re: self.re - o.re,
            d: std::array::from_fn(|k| self.d[k] - o.d[k]),
        }
    }
}

impl<const K: usize> Mul for Dual<K> {
    type Output = Self;
    #[inline(always)]
    #[allow(clippy::suspicious_arithmetic_impl)] // the product rule adds
    fn mul(self, o: Self) -> Self {
        Dual {
            re: self.re * o.re,
            d: std::array::from_fn(|k| self.d[k] * o.re + self.re * o.d[k]),
        }
    }
}

impl<const K: usize> Div for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let q = self.re * inv;
        Dual {
            re: q,
            d: std::array::from_fn(|k| (self.d[k] - q * o.d[k]) * inv),
        }
    }
}

impl<const K: usize> Neg for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Dual {
            re: -self.re,
            d: self.d.map(|v| -v),
        }
    }
}

impl<const K: usize> AddAssign for Dual<K> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<const K: usize> Real for Dual<K> {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        Dual::constant(x)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.chain(e, e)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        let t = self.re.tanh();
        self.chain(t, 1.0 - t * t)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.re.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline(always)]
    fn select_positive(cond: Self, a: Self, b: Self) -> Self {
        if cond.re > 0.0 {
            a
        } else {
            b
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Function = Box<dyn Fn(Dual<1>) -> Dual<1>>;

    /// The derivative of `f` at `x` from dual numbers and from a central difference.
    fn both(f: impl Fn(Dual<1>) -> Dual<1>, x: f64) -> (f64, f64) {
        let exact = f(Dual::variable(x, 0)).d[0];
        let h = 1e-6;
        let fd = (f(Dual::constant(x + h)).re - f(Dual::constant(x - h)).re) / (2.0 * h);
        (exact, fd)
    }

    #[test]
    fn derivatives_of_the_model_s_functions_match_central_differences() {
        let one = Dual::<1>::constant(1.0);
        let cases: [(&str, Function); 4] = [
            (
                "sin·cos",
                Box::new(|x: Dual<1>| x.sin_cos().0 * x.sin_cos().1),
            ),
            (
                "exp/x",
                Box::new(move |x: Dual<1>| (-(x * x)).exp() / (x + one)),
            ),
            (
                "tanh",
                Box::new(|x: Dual<1>| (x * Dual::constant(30.0)).tanh()),
            ),
            ("x√x", Box::new(|x: Dual<1>| x * x.sqrt() - x)),
        ];
        for (name, f) in cases {
            for x in [0.1, 0.7, 1.3] {
                let (exact, fd) = both(&f, x);
                assert!(
                    (exact - fd).abs() < 1e-7 * (1.0 + exact.abs()),
                    "{name} at {x}: {exact} vs {fd}"
                );
            }
        }
    }

    #[test]
    fn a_product_carries_every_direction() {
        let x = Dual::<2>::variable(2.0, 0);
        let y = Dual::<2>::variable(3.0, 1);
        let p = x * y / (x + y);
        // ∂/∂x (xy/(x+y)) = y²/(x+y)², ∂/∂y = x²/(x+y)².
        assert!((p.d[0] - 9.0 / 25.0).abs() < 1e-15);
        assert!((p.d[1] - 4.0 / 25.0).abs() < 1e-15);
    }
}
