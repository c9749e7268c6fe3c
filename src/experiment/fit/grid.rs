//! A record on the integer step clock: the drive's steps, where each sample falls between two
//! steps, and the record cut into segments that start on steps.
//!
//! Step `k` (an integer, counted from t = 0 of the drive's clock, negative before it) lies at
//! `t = k / rate` with `rate = f N` steps per second for a periodic current (N steps per period,
//! the engines' rule, so the square current switches on step boundaries) and `1 / dt_max` for a
//! constant one. A sample at time `t` lies at the real step coordinate `s = t · rate`: between
//! steps `⌊s⌋` and `⌊s⌋ + 1`, where its θ is the cubic Hermite interpolant of the two states
//! (θ and θ' = ω at both ends). No time is accumulated.

use crate::integrate::StepsPerPeriod;
use crate::model::{Current, CurrentKind};
use std::ops::Range;

/// The step clock of one drive.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The current.
    current: Current,
    /// Its frequency (periodic currents).
    f: Option<f64>,
    /// Steps per second.
    rate: f64,
    /// Steps per period (1 for a constant current).
    n: u32,
    /// The current at the three stage times of step `k mod n`.
    table: Vec<[f64; 3]>,
}

impl Grid {
    /// The clock of `current` at frequency `f` (required for sine and square) with steps of at
    /// most `dt_max` seconds and at least `min_steps` per period, as the engines choose them.
    pub fn new(current: &Current, f: Option<f64>, dt_max: f64, min_steps: u32) -> Grid {
        match (current.kind, f) {
            (CurrentKind::Sine | CurrentKind::Square, Some(f)) => {
                let n = StepsPerPeriod::for_frequency(f, dt_max, min_steps).get();
                Grid {
                    current: *current,
                    f: Some(f),
                    rate: f * n as f64,
                    n,
                    table: (0..n).map(|k| current.stage_values(k, n)).collect(),
                }
            }
            _ => Grid {
                current: *current,
                f: None,
                rate: 1.0 / dt_max,
                n: 1,
                table: vec![[current.mean(1); 3]],
            },
        }
    }

    /// The step size, s.
    pub fn h(&self) -> f64 {
        1.0 / self.rate
    }

    /// The real step coordinate of time `t`.
    pub fn position(&self, t: f64) -> f64 {
        t * self.rate
    }

    /// The time of step `k`, s.
    pub fn time(&self, k: i64) -> f64 {
        k as f64 / self.rate
    }

    /// The current at the stage times (start, middle, end) of step `k`.
    #[inline]
    pub fn stages(&self, k: i64) -> [f64; 3] {
        self.table[k.rem_euclid(self.n as i64) as usize]
    }
}

/// The part-step from a time between two steps to the next step: how a state given at a
/// record's first sample reaches the clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lead {
    /// The step it ends on.
    pub step: i64,
    /// Its length, s (less than a step).
    pub h: f64,
    /// The current at its start, middle and end.
    pub current: [f64; 3],
}

impl Grid {
    /// The part-step from `t0` to the next step, `None` when `t0` lies on a step. Within it the
    /// square current keeps the value of the step it lies in; the sine current is evaluated at
    /// its three stage times (computed once from `t0`, never accumulated).
    pub fn lead_in(&self, t0: f64) -> Option<Lead> {
        let s = self.position(t0);
        let k = s.floor();
        if s == k {
            return None;
        }
        let step = k as i64 + 1;
        let t1 = self.time(step);
        let current = match (self.current.kind, self.f) {
            (CurrentKind::Sine, Some(f)) => [t0, 0.5 * (t0 + t1), t1]
                .map(|t| self.current.amplitude * (2.0 * std::f64::consts::PI * f * t).sin()),
            _ => self.stages(k as i64),
        };
        Some(Lead {
            step,
            h: t1 - t0,
            current,
        })
    }
}

/// Where a sample lies on the clock: between step `step` and `step + 1`, at `frac` in [0, 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Place {
    /// The step before the sample.
    pub step: i64,
    /// The fraction of the step at which the sample lies.
    pub frac: f64,
}

/// The places of sample times `t` on `grid`.
pub fn places(grid: &Grid, t: &[f64]) -> Vec<Place> {
    t.iter()
        .map(|&t| {
            let s = grid.position(t);
            let step = s.floor();
            Place {
                step: step as i64,
                frac: s - step,
            }
        })
        .collect()
}

/// A stretch of one record integrated from its own initial state.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// The record's index.
    pub record: usize,
    /// The segment's index within its record (0: the record's first).
    pub index: usize,
    /// Its first step.
    pub start: i64,
    /// Its number of steps (the next segment starts at `start + steps`).
    pub steps: u32,
    /// The record's samples it fits (indices).
    pub samples: Range<usize>,
}

/// Cuts a record whose samples lie at `at` (sorted) into segments of `length` steps, the first
/// starting at step `start` with sample `from` (the samples before it are not fitted); the last
/// segment ends on the step after the last sample and is merged with its predecessor if it
/// would be shorter than half a segment.
pub fn cut(record: usize, at: &[Place], from: usize, start: i64, length: u32) -> Vec<Segment> {
    let Some(last) = at.last() else {
        return vec![];
    };
    let length = length.max(1) as i64;
    let end = (last.step + 1).max(start + 1);
    let mut bounds: Vec<i64> = (0..)
        .map(|j| start + j * length)
        .take_while(|&b| b < end)
        .collect();
    if bounds.len() > 1 && end - bounds[bounds.len() - 1] < length / 2 {
        bounds.pop();
    }
    bounds.push(end);
    let mut out = Vec::with_capacity(bounds.len() - 1);
    let mut i = from;
    for (index, w) in bounds.windows(2).enumerate() {
        let from = i;
        while i < at.len() && at[i].step < w[1] {
            i += 1;
        }
        out.push(Segment {
            record,
            index,
            start: w[0],
            steps: (w[1] - w[0]) as u32,
            samples: from..i,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_fall_between_steps_and_segments_cover_them_once() {
        let c = Current {
            kind: CurrentKind::Sine,
            amplitude: 1.0,
            duty: 0.5,
        };
        let g = Grid::new(&c, Some(3.2), 2.5e-4, 400);
        assert_eq!(g.h(), 2.5e-4);
        // 500 Hz from t = 1.0013 s: 8 steps per sample, offset by 0.2 step.
        let t: Vec<f64> = (0..5000).map(|i| 1.00005 + i as f64 / 500.0).collect();
        let at = places(&g, &t);
        assert_eq!(at[0].step, 4000);
        assert!((at[0].frac - 0.2).abs() < 1e-9, "{:?}", at[0]);
        let segs = cut(0, &at, 0, at[0].step, 8000);
        assert_eq!(segs.len(), 5);
        assert_eq!(segs[0].start, 4000);
        let mut next = 0;
        for (s, w) in segs.iter().zip(segs.iter().skip(1)) {
            assert_eq!(s.start + s.steps as i64, w.start);
        }
        for s in &segs {
            assert_eq!(s.samples.start, next);
            next = s.samples.end;
            for i in s.samples.clone() {
                assert!(at[i].step >= s.start && at[i].step < s.start + s.steps as i64);
            }
        }
        assert_eq!(next, t.len());
        // The stages of step k are those of step k mod N.
        assert_eq!(g.stages(-1), c.stage_values(1249, 1250));
        // The part-step from the first sample (0.2 step past step 4000) to step 4001.
        let lead = g.lead_in(t[0]).unwrap();
        assert_eq!(lead.step, 4001);
        assert!((lead.h - 0.8 * 2.5e-4).abs() < 1e-12);
        assert!((lead.current[2] - g.stages(4001)[0]).abs() < 1e-12);
        assert_eq!(g.lead_in(1.0), None);
    }
}
