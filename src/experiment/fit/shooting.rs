//! The multiple-shooting least-squares problem: unknowns, residuals and normal equations.
//!
//! Unknowns z = (u_1 … u_P; θ_s, ω_s of every segment whose state is free): the fitted keys as
//! relative changes of their start values (value = start (1 + u)) and each segment's initial
//! state (a record's first state is fixed when the experiment gives it). Residuals, in units of
//! the record's noise level q/√12 (q its encoder step):
//! - on θ at every sample: θ_model(t_i) − θ_i;
//! - continuity between consecutive segments of a record: w (θ_end − θ_next) and
//!   w τ (ω_end − ω_next), with w the continuity weight and τ = 1/(2π f₀) (f₀ the start set's
//!   natural frequency) to put ω in the units of θ.
//!
//! With w = 100 a defect costs as much as 10⁴ samples' worth of noise, so at the optimum the
//! segments join to about 1% of the noise level and the fit is that of one trajectory per record;
//! during the iteration the defects are free to open, which is what lets long records converge
//! from far off (Bock's multiple shooting with continuity as weighted residuals).
//!
//! The Jacobian comes from the segments integrated on dual numbers (`D` = 2 + P directions: the
//! segment's initial θ and ω, then the keys); each segment's rows are folded into its local
//! normal block at once (nothing of J is stored), the blocks assembled into JᵀJ.

use super::grid::{places, Grid, Lead, Place, Segment};
use super::segment::integrate;
use super::sensitivity::{seeded_coeffs, Value};
use super::{FitRecord, FitSettings};
use crate::integrate::{rk4_step, Dual, Real};
use crate::model::field::Forced;
use crate::model::{Coeffs, Key, Params, TorqueLaw, TorqueModel};
use crate::with_torque_law;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// The problem, built once: the records on their clocks, cut into segments.
pub struct Shooting<'a> {
    /// The start set (σ, ε given directly when they are fitted).
    pub start: &'a Params,
    /// The model.
    pub model: TorqueModel,
    /// The fitted keys.
    pub keys: &'a [Key],
    /// Their start values (the scale of u).
    pub scale: Vec<f64>,
    /// The records.
    pub records: &'a [FitRecord],
    /// Each record's clock.
    pub grids: Vec<Grid>,
    /// Each record's sample places.
    pub places: Vec<Vec<Place>>,
    /// Each record's part-step from its given first state to the clock, if any.
    pub leads: Vec<Option<Lead>>,
    /// All segments, record by record.
    pub segments: Vec<Segment>,
    /// Where each segment's θ is in z (ω follows), `None` when fixed.
    pub state_at: Vec<Option<usize>>,
    /// The continuity weight w.
    pub weight: f64,
    /// τ = 1/(2π f₀), s.
    pub tau: f64,
}

/// What one segment contributes, in the local directions (θ_s, ω_s, u_1 … u_P).
struct Local {
    /// ½ Σ r².
    cost: f64,
    /// Σ g gᵀ (row-major, (2+P)²).
    a: Vec<f64>,
    /// Σ g r.
    b: Vec<f64>,
    /// The end state.
    end: [f64; 2],
    /// Its derivatives, (2+P) per component.
    d_end: [Vec<f64>; 2],
    /// When asked: Σ_i g_i cos(k φ_i) and Σ_i g_i sin(k φ_i) for k = 1..=K, φ_i = 2π θ_i / q
    /// (θ_i the model's), (2+P) each, k-major: what the quantisation's covariance needs.
    waves: Vec<f64>,
}

/// The model at a point: θ at every sample and the continuity defects.
#[derive(Clone, Debug)]
pub struct Prediction {
    /// θ_model per record and sample, rad.
    pub theta: Vec<Vec<f64>>,
    /// Per record: the largest continuity defect in θ (rad) and in ω (rad/s).
    pub defects: Vec<[f64; 2]>,
}

impl<'a> Shooting<'a> {
    /// Places the records on their clocks and cuts them into segments of about
    /// `settings.segment_seconds`.
    pub fn new(
        start: &'a Params,
        model: TorqueModel,
        keys: &'a [Key],
        records: &'a [FitRecord],
        settings: &FitSettings,
    ) -> Self {
        let grids: Vec<Grid> = records
            .iter()
            .map(|r| Grid::new(&r.current, r.f, settings.dt_max, settings.min_steps))
            .collect();
        let places: Vec<Vec<Place>> = records
            .iter()
            .zip(&grids)
            .map(|(r, g)| places(g, &r.t))
            .collect();
        let mut segments = vec![];
        let mut leads = vec![];
        for (i, (at, g)) in places.iter().zip(&grids).enumerate() {
            let length = (settings.segment_seconds / g.h()).round().max(1.0) as u32;
            // A given state at the first sample reaches the clock by a part-step.
            let lead = records[i].initial.and_then(|_| g.lead_in(records[i].t[0]));
            let start = lead.map_or(at[0].step, |l| l.step);
            let from = at.partition_point(|p| p.step < start);
            segments.extend(super::grid::cut(i, at, from, start, length));
            leads.push(lead);
        }
        let mut next = keys.len();
        let state_at = segments
            .iter()
            .map(|s| {
                if s.index == 0 && records[s.record].initial.is_some() {
                    None
                } else {
                    next += 2;
                    Some(next - 2)
                }
            })
            .collect();
        let scale = keys
            .iter()
            .map(|&k| start.get(k).expect("keys checked against the set"))
            .collect();
        Shooting {
            start,
            model,
            keys,
            scale,
            records,
            grids,
            places,
            leads,
            segments,
            state_at,
            weight: settings.continuity_weight,
            tau: 1.0 / (2.0 * std::f64::consts::PI * start.natural_frequency()),
        }
    }

    /// The number of unknowns.
    pub fn unknowns(&self) -> usize {
        self.keys.len() + 2 * self.state_at.iter().flatten().count()
    }

    /// RK4 steps of one evaluation (every segment once).
    pub fn steps(&self) -> u64 {
        self.segments.iter().map(|s| s.steps as u64).sum()
    }

    /// The parameter set at `z` (`None` if it is not a valid set).
    pub fn params(&self, z: &[f64]) -> Option<Params> {
        let mut p = self.start.clone();
        for (j, &k) in self.keys.iter().enumerate() {
            p.set(k, self.scale[j] * (1.0 + z[j]))?;
        }
        p.validate().ok()?;
        Some(p)
    }

    /// Segment `s`'s initial state in precision `R` at `z` with constants `co`: its unknowns
    /// (`var(value, direction)` makes θ direction 0 and ω direction 1), or for a record whose
    /// first state is given, that state carried by the part-step to the segment's first step.
    fn initial<R: Real, L: TorqueLaw>(
        &self,
        co: &Coeffs<R>,
        z: &[f64],
        s: usize,
        var: impl Fn(f64, usize) -> R,
    ) -> [R; 2] {
        let x = self.state(z, s);
        if self.state_at[s].is_some() {
            return [var(x[0], 0), var(x[1], 1)];
        }
        let x = x.map(R::from_f64);
        match self.leads[self.segments[s].record] {
            Some(lead) => {
                let field = Forced::<R, L>::new(co, lead.current.map(R::from_f64));
                rk4_step(&x, R::from_f64(lead.h), &field)
            }
            None => x,
        }
    }

    /// Segment `s`'s initial state at `z` (for a given first state: as given, at the first
    /// sample).
    pub fn state(&self, z: &[f64], s: usize) -> [f64; 2] {
        match self.state_at[s] {
            Some(i) => [z[i], z[i + 1]],
            None => self.records[self.segments[s].record]
                .initial
                .expect("a fixed state is given"),
        }
    }

    /// The start point: u = 0 and each segment's state from its record (`states`, one per
    /// segment).
    pub fn start_point(&self, states: &[[f64; 2]]) -> DVector<f64> {
        let mut z = DVector::zeros(self.unknowns());
        for (s, at) in self.state_at.iter().enumerate() {
            if let Some(i) = *at {
                z[i] = states[s][0];
                z[i + 1] = states[s][1];
            }
        }
        z
    }

    /// The noise unit of record `r`, rad (q/√12 for a quantised record).
    pub fn noise(&self, r: usize) -> f64 {
        self.records[r].noise
    }

    /// Whether segment `s` is followed by another of its record.
    fn continues(&self, s: usize) -> bool {
        self.segments
            .get(s + 1)
            .is_some_and(|n| n.record == self.segments[s].record)
    }

    /// Continuity residual weights (θ, ω) of record `r`.
    fn continuity(&self, r: usize) -> [f64; 2] {
        let w = self.weight / self.noise(r);
        [w, w * self.tau]
    }

    /// θ at every sample and the defects at `z`; `None` if a segment diverges.
    pub fn predict(&self, z: &[f64]) -> Option<Prediction> {
        let p = self.params(z)?;
        let co = Coeffs::<f64>::new(&p);
        let runs: Vec<Option<(Vec<f64>, [f64; 2])>> = (0..self.segments.len())
            .into_par_iter()
            .map(|s| {
                let seg = &self.segments[s];
                let mut theta = vec![0.0; seg.samples.len()];
                let first = seg.samples.start;
                let end = with_torque_law!(self.model, L => integrate::<f64, L>(
                    &co, &self.grids[seg.record], seg, &self.places[seg.record],
                    self.initial::<f64, L>(&co, z, s, |v, _| v), |v| v,
                    |i, v| theta[i - first] = v,
                ))?;
                Some((theta, end))
            })
            .collect();
        let mut theta: Vec<Vec<f64>> = self.records.iter().map(|_| vec![]).collect();
        let mut defects = vec![[0.0f64; 2]; self.records.len()];
        for (s, run) in runs.into_iter().enumerate() {
            let (th, end) = run?;
            let seg = &self.segments[s];
            theta[seg.record].extend(th);
            if self.continues(s) {
                let x = self.state(z, s + 1);
                let d = &mut defects[seg.record];
                d[0] = d[0].max((end[0] - x[0]).abs());
                d[1] = d[1].max((end[1] - x[1]).abs());
            }
        }
        Some(Prediction { theta, defects })
    }

    /// The first record with a segment that diverges at `z` (`None`: none does).
    pub fn first_divergent(&self, z: &[f64]) -> Option<usize> {
        let p = self.params(z)?;
        let co = Coeffs::<f64>::new(&p);
        (0..self.segments.len())
            .find(|&s| {
                let seg = &self.segments[s];
                with_torque_law!(self.model, L => integrate::<f64, L>(
                    &co, &self.grids[seg.record], seg, &self.places[seg.record],
                    self.initial::<f64, L>(&co, z, s, |v, _| v), |v| v, |_, _| {},
                ))
                .is_none()
            })
            .map(|s| self.segments[s].record)
    }

    /// Local contribution of segment `s` with constants `co` seeded in directions 2.. .
    fn local<const D: usize, L: TorqueLaw>(
        &self,
        co: &Coeffs<Dual<D>>,
        z: &[f64],
        s: usize,
        harmonics: Option<usize>,
    ) -> Option<Local> {
        let seg = &self.segments[s];
        let rec = &self.records[seg.record];
        let inv = 1.0 / self.noise(seg.record);
        let x0 = self.initial::<Dual<D>, L>(co, z, s, Dual::variable);
        let m = 2 + self.keys.len();
        let mut a = vec![0.0; m * m];
        let mut b = vec![0.0; m];
        let harmonics = if rec.quantum.is_some() {
            harmonics.unwrap_or(0)
        } else {
            0
        };
        let mut waves = vec![0.0; harmonics * 2 * m];
        let phase = 2.0 * std::f64::consts::PI / rec.quantum.unwrap_or(1.0);
        let mut cost = 0.0;
        let end = integrate::<Dual<D>, L>(
            co,
            &self.grids[seg.record],
            seg,
            &self.places[seg.record],
            x0,
            Value::value,
            |i, v| {
                let r = (v.re - rec.theta[i]) * inv;
                cost += 0.5 * r * r;
                let g = v.d.map(|d| d * inv);
                for p in 0..m {
                    b[p] += g[p] * r;
                    for q in p..m {
                        a[p * m + q] += g[p] * g[q];
                    }
                }
                if harmonics > 0 {
                    let (s1, c1) = (v.re * phase).sin_cos();
                    let (mut sk, mut ck) = (s1, c1);
                    for k in 0..harmonics {
                        let w = &mut waves[k * 2 * m..(k + 1) * 2 * m];
                        for p in 0..m {
                            w[p] += g[p] * ck;
                            w[m + p] += g[p] * sk;
                        }
                        (sk, ck) = (sk * c1 + ck * s1, ck * c1 - sk * s1);
                    }
                }
            },
        )?;
        for p in 0..m {
            for q in 0..p {
                a[p * m + q] = a[q * m + p];
            }
        }
        Some(Local {
            cost,
            a,
            b,
            end: end.map(|v| v.re),
            d_end: end.map(|v| v.d[..m].to_vec()),
            waves,
        })
    }

    /// Every segment's local contribution on `D`-direction dual numbers.
    fn locals<const D: usize>(&self, z: &[f64], harmonics: Option<usize>) -> Option<Vec<Local>> {
        let p = self.params(z)?;
        let co = seeded_coeffs::<D>(&p, self.keys, &self.scale, 2)?;
        (0..self.segments.len())
            .into_par_iter()
            .map(|s| with_torque_law!(self.model, L => self.local::<D, L>(&co, z, s, harmonics)))
            .collect()
    }

    /// Every segment's local contribution, on as many dual directions as the keys need.
    fn all_locals(&self, z: &[f64], harmonics: Option<usize>) -> Option<Vec<Local>> {
        match 2 + self.keys.len() {
            0..=4 => self.locals::<4>(z, harmonics),
            5..=6 => self.locals::<6>(z, harmonics),
            7..=8 => self.locals::<8>(z, harmonics),
            9..=12 => self.locals::<12>(z, harmonics),
            _ => self.locals::<18>(z, harmonics),
        }
    }

    /// Local direction `d` of segment `s` → its unknown in z (`None`: a fixed state).
    fn global(&self, s: usize, d: usize) -> Option<usize> {
        if d < 2 {
            self.state_at[s].map(|i| i + d)
        } else {
            Some(d - 2)
        }
    }

    /// The covariance of the scores Jᵀr (noise units) that the encoder's quantisation gives at
    /// `z`, its offset unknown (uniform within a count, independent between records), with
    /// `harmonics` terms of its series; `excess` (≥ 0) adds white noise of that variance.
    ///
    /// The quantisation error of a sample is e_i = q s(θ_i/q + o), s the sawtooth x − round(x)
    /// and o the offset. Averaged over o, E[e_i e_j] = q² c((θ_i − θ_j)/q) with
    /// c(d) = Σ_k cos(2πkd)/(2π²k²), so errors of samples whose θ differ by a whole number of
    /// counts are fully correlated however far apart in time (an oscillation revisits the same
    /// angles every period): the scores' covariance is
    /// Σ_k 12 c_k (C_k C_kᵀ + S_k S_kᵀ), C_k + i S_k = Σ_i g_i e^{ikφ_i}, φ_i = 2πθ_i/q, with the
    /// diagonal (i = j) terms made exact. Assuming independent errors instead (σ² (JᵀJ)⁻¹)
    /// understates the parameters' spread about twofold on quantised decays.
    pub fn score_covariance(
        &self,
        z: &[f64],
        harmonics: usize,
        excess: f64,
    ) -> Option<DMatrix<f64>> {
        let locals = self.all_locals(z, Some(harmonics))?;
        let n = self.unknowns();
        let m = 2 + self.keys.len();
        let mut out = DMatrix::<f64>::zeros(n, n);
        let series: f64 = (1..=harmonics)
            .map(|k| 12.0 / (2.0 * std::f64::consts::PI.powi(2) * (k * k) as f64))
            .sum();
        for r in 0..self.records.len() {
            let mut waves = vec![DVector::<f64>::zeros(n); 2 * harmonics];
            let mut data = DMatrix::<f64>::zeros(n, n);
            for (s, loc) in locals.iter().enumerate() {
                if self.segments[s].record != r {
                    continue;
                }
                for p in 0..m {
                    let Some(gp) = self.global(s, p) else {
                        continue;
                    };
                    for k in 0..harmonics {
                        waves[2 * k][gp] += loc.waves[k * 2 * m + p];
                        waves[2 * k + 1][gp] += loc.waves[k * 2 * m + m + p];
                    }
                    for q in 0..m {
                        if let Some(gq) = self.global(s, q) {
                            data[(gp, gq)] += loc.a[p * m + q];
                        }
                    }
                }
            }
            if self.records[r].quantum.is_none() {
                // Not quantised: the noise as independent.
                out += data * (1.0 + excess.max(0.0));
                continue;
            }
            for (k, pair) in waves.chunks(2).enumerate() {
                let c = 12.0 / (2.0 * std::f64::consts::PI.powi(2) * ((k + 1) * (k + 1)) as f64);
                out += (&pair[0] * pair[0].transpose() + &pair[1] * pair[1].transpose()) * c;
            }
            out += data * (1.0 - series + excess.max(0.0));
        }
        Some(out)
    }

    /// The cost, JᵀJ and Jᵀr at `z`; `None` if the set is invalid or a segment diverges.
    pub fn linearise(&self, z: &[f64]) -> Option<super::lm::Linear> {
        let locals = self.all_locals(z, None)?;
        let n = self.unknowns();
        let m = 2 + self.keys.len();
        let mut jtj = DMatrix::<f64>::zeros(n, n);
        let mut jtr = DVector::<f64>::zeros(n);
        let mut cost = 0.0;
        for (s, loc) in locals.iter().enumerate() {
            let global = |d: usize| self.global(s, d);
            cost += loc.cost;
            for p in 0..m {
                let Some(gp) = global(p) else { continue };
                jtr[gp] += loc.b[p];
                for q in 0..m {
                    if let Some(gq) = global(q) {
                        jtj[(gp, gq)] += loc.a[p * m + q];
                    }
                }
            }
            if !self.continues(s) {
                continue;
            }
            let seg = &self.segments[s];
            let x_next = self.state(z, s + 1);
            let next_at = self.state_at[s + 1].expect("only a record's first state is fixed");
            let w = self.continuity(seg.record);
            for c in 0..2 {
                let r = w[c] * (loc.end[c] - x_next[c]);
                cost += 0.5 * r * r;
                // The row: w ∂end/∂(local), and −w at the next state's component.
                let mut row: Vec<(usize, f64)> = (0..m)
                    .filter_map(|d| global(d).map(|g| (g, w[c] * loc.d_end[c][d])))
                    .collect();
                row.push((next_at + c, -w[c]));
                for &(i, vi) in &row {
                    jtr[i] += vi * r;
                    for &(j, vj) in &row {
                        jtj[(i, j)] += vi * vj;
                    }
                }
            }
        }
        Some(super::lm::Linear { cost, jtj, jtr })
    }
}
