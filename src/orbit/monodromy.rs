//! The derivative of P^p: the monodromy matrix ∂P^p/∂x and the parameter derivatives ∂P^p/∂I_m,
//! ∂P^p/∂f, from the variational equations integrated by the same RK4, step and current stages as
//! the state.
//!
//! The extended state is (θ, ω; the two columns of M; ∂x/∂I_m; ∂x/∂f), ten numbers. Each tangent
//! column z obeys z' = A(x, t) z + b with A the Jacobian of the field and b the field's derivative in
//! the parameter: b = 0 for M, b = (0, u(t) g(θ)/J) for I_m (u the unit current), and b = −F(x, t)/f
//! for f. An explicit Runge–Kutta method commutes with differentiation, so integrating the extended
//! system with the same stages gives the *exact* derivative of the discrete map (up to round-off):
//! for f this holds because RK4 with step h = 1/(fN) on F is RK4 with step 1/N on F/f in the phase
//! variable, whose f-derivative is −F/f². With N fixed, P depends smoothly on f.
//!
//! Each RK4 step is differentiated on its own, from the identity (its Jacobian J_k = I + Z_k, Z_k
//! integrated from 0) and from zero (its parameter response b_k), and composed: M ← J_k M,
//! d ← J_k d + b_k (the same numbers as integrating M through, in exact arithmetic). The
//! determinant is kept as the product of the steps' det J_k, each ≈ 1 and exact to ε, so det M is
//! accurate even where M's entries are 10^5 and a ⋅ d − b ⋅ c of them would lose 10 digits.
//!
//! The derivatives of M itself (in x, f and I_m: what a curve of folds or period doublings needs)
//! come from the same run on [`Dual`] numbers ([`flow_with_derivatives`]): exact for the discrete
//! map as well (central differences lost digits where M is large and strongly curved).

use super::strobe::{is_sane, Strobe};
use crate::integrate::{rk4_step, Dual, Field, Real, Stage};
use crate::model::field::linearised;
use crate::model::{Coeffs, Current, TorqueLaw};
use crate::with_torque_law;
use nalgebra::Matrix2;

/// P^p(x) with its derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flow {
    /// P^p(x).
    pub x: [f64; 2],
    /// The monodromy matrix ∂P^p/∂x.
    pub m: Matrix2<f64>,
    /// ∂P^p/∂I_m, (rad/A, rad/s/A).
    pub d_im: [f64; 2],
    /// ∂P^p/∂f with N fixed, (rad/Hz, rad/s/Hz).
    pub d_f: [f64; 2],
    /// det M, as the product of the steps' determinants (accurate where `m`'s entries are large).
    pub det: f64,
}

/// The extended field of one RK4 step (x; Z = J − I by columns; the responses to I_m and f), over
/// any [`Real`] (f64 for the monodromy, [`Dual`] for its
/// derivatives).
struct Variational<'a, R, L> {
    co: &'a Coeffs<R>,
    /// The current at the three stage times.
    current: [R; 3],
    /// The unit current u at the three stage times (i = I_m u).
    unit: [R; 3],
    inv_f: R,
    law: std::marker::PhantomData<L>,
}

impl<R: Real, L: TorqueLaw> Field<R, 10> for Variational<'_, R, L> {
    #[inline(always)]
    fn eval(&self, stage: Stage, y: &[R; 10]) -> [R; 10] {
        let s = match stage {
            Stage::Start => 0,
            Stage::Mid => 1,
            Stage::End => 2,
        };
        let l = linearised::<R, L>(self.co, y[0], y[1], self.current[s]);
        let a = |z0: R, z1: R| l.d_theta * z0 + l.d_omega * z1;
        let one = R::from_f64(1.0);
        [
            y[1],
            l.acc,
            y[3],
            a(one + y[2], y[3]),
            one + y[5],
            a(y[4], one + y[5]),
            y[7],
            a(y[6], y[7]) + self.unit[s] * l.per_amp,
            y[9] - y[1] * self.inv_f,
            a(y[8], y[9]) - l.acc * self.inv_f,
        ]
    }
}

/// P^p(x) with the monodromy matrix and the parameter derivatives; `None` when the state diverges.
pub fn flow(map: &Strobe, x: [f64; 2], p: usize) -> Option<Flow> {
    let e = with_torque_law!(map.model, L => extended::<f64, L>(map, x, map.f, map.current.amplitude, p, |y| y))?;
    Some(e.flow(|v| v))
}

/// [`flow`] with the exact derivatives of its monodromy matrix M (of the discrete map, N fixed)
/// in the initial θ, the initial ω, f and I_m, in that order, and those of det M: the same RK4
/// run on dual numbers.
pub fn flow_with_derivatives(
    map: &Strobe,
    x: [f64; 2],
    p: usize,
) -> Option<(Flow, [Matrix2<f64>; 4], [f64; 4])> {
    let d = Dual::<4>::variable;
    let start = [d(x[0], 0), d(x[1], 1)];
    let (f, amp) = (d(map.f, 2), d(map.current.amplitude, 3));
    let e =
        with_torque_law!(map.model, L => extended::<Dual<4>, L>(map, start, f, amp, p, |y| y.re))?;
    let dm = std::array::from_fn(|j| Matrix2::from_fn(|r, c| e.m[r][c].d[j]));
    Some((e.flow(|v| v.re), dm, e.det.d))
}

/// The state after some steps with its derivatives, over any [`Real`].
struct Extended<R> {
    x: [R; 2],
    /// M by rows.
    m: [[R; 2]; 2],
    d_im: [R; 2],
    d_f: [R; 2],
    det: R,
}

impl<R: Real> Extended<R> {
    fn flow(&self, v: impl Fn(R) -> f64) -> Flow {
        Flow {
            x: self.x.map(&v),
            m: Matrix2::from_fn(|r, c| v(self.m[r][c])),
            d_im: self.d_im.map(&v),
            d_f: self.d_f.map(&v),
            det: v(self.det),
        }
    }

    /// Composes one step: x its end, z = J − I by rows, b_im and b_f its parameter responses.
    fn compose(&mut self, y: &[R; 10]) {
        let z = [[y[2], y[4]], [y[3], y[5]]];
        let apply = |v: [R; 2]| {
            [
                v[0] + z[0][0] * v[0] + z[0][1] * v[1],
                v[1] + z[1][0] * v[0] + z[1][1] * v[1],
            ]
        };
        let cols = [
            apply([self.m[0][0], self.m[1][0]]),
            apply([self.m[0][1], self.m[1][1]]),
        ];
        self.m = [[cols[0][0], cols[1][0]], [cols[0][1], cols[1][1]]];
        let (di, df) = (apply(self.d_im), apply(self.d_f));
        self.d_im = [di[0] + y[6], di[1] + y[7]];
        self.d_f = [df[0] + y[8], df[1] + y[9]];
        let det_step =
            R::from_f64(1.0) + z[0][0] + z[1][1] + (z[0][0] * z[1][1] - z[0][1] * z[1][0]);
        self.det = self.det * det_step;
        self.x = [y[0], y[1]];
    }
}

/// [`Extended`] after `p` periods from `x` at frequency `f` and amplitude `amp` (N and the rest
/// from `map`); `value` reads a number's value for the divergence check.
fn extended<R: Real, L: TorqueLaw>(
    map: &Strobe,
    x: [R; 2],
    f: R,
    amp: R,
    p: usize,
    value: impl Fn(R) -> f64,
) -> Option<Extended<R>> {
    let co = Coeffs::<R>::new(&map.params);
    let n = map.n.get();
    let inv_f = R::from_f64(1.0) / f;
    let h = R::from_f64(1.0) / (f * R::from_f64(n as f64));
    let unit = Current {
        amplitude: 1.0,
        ..map.current
    };
    let table: Vec<[R; 3]> = (0..n)
        .map(|k| unit.stage_values(k, n).map(R::from_f64))
        .collect();
    let (zero, one) = (R::from_f64(0.0), R::from_f64(1.0));
    let mut e = Extended {
        x,
        m: [[one, zero], [zero, one]],
        d_im: [zero; 2],
        d_f: [zero; 2],
        det: one,
    };
    for _ in 0..p {
        for u in &table {
            let field = Variational::<R, L> {
                co: &co,
                current: u.map(|v| amp * v),
                unit: *u,
                inv_f,
                law: std::marker::PhantomData,
            };
            let mut y = [zero; 10];
            y[..2].copy_from_slice(&e.x);
            e.compose(&rk4_step(&y, h, &field));
        }
        let finite =
            e.m.iter()
                .flatten()
                .chain(&e.d_im)
                .chain(&e.d_f)
                .all(|v| value(*v).is_finite());
        if !is_sane(&e.x.map(&value)) || !finite {
            return None;
        }
    }
    Some(e)
}
