//! The words of an [`Estimate`]: what `--estimate` prints.

use super::calibrate::CALIBRATION_S;
use super::Estimate;
use crate::io::text::num;
use crate::job::{Plan, Transient};
use std::fmt;

/// The plan in words.
pub fn plan_words(plan: &Plan) -> String {
    let transient = match plan.transient {
        Transient::Fixed { periods } => format!("fixed transient of {periods} periods"),
        Transient::Adaptive {
            min_periods,
            max_periods,
            max_time,
            check_every,
        } => format!(
            "adaptive transient ({min_periods} to {max_periods} periods, at most {} s, tested every {check_every})",
            num(max_time)
        ),
    };
    format!(
        "{transient}, {} sampled periods, dt_max {} s{}",
        plan.samples,
        num(plan.dt_max),
        if plan.lyapunov { ", with Lyapunov" } else { "" }
    )
}

fn sci(v: u64) -> String {
    format!("{:.3e}", v as f64)
}

fn mb(bytes: u64) -> String {
    format!("{:.3} MB", bytes as f64 / 1e6)
}

fn seconds(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (s, m) = (&self.steps, &self.sample);
        writeln!(
            f,
            "job: {} ({} instances); {}",
            self.job, self.instances, self.plan
        )?;
        writeln!(
            f,
            "instance-steps: at most {} ({}: every instance to its last period; --max-steps {} is checked against this{})",
            s.bound,
            sci(s.bound),
            num(self.max_steps as f64),
            if s.bound > self.max_steps { ": an unsharded run is refused, use --shard or raise --max-steps" } else { "" }
        )?;
        if m.instances == 0 {
            writeln!(
                f,
                "instance-steps: expected {} (the bound: with a fixed transient every instance integrates to its last period, unless it diverges)",
                s.expected
            )?;
        } else {
            writeln!(
                f,
                "instance-steps: expected {} ± {} ({} ± {}; {:.4} ± {:.4} of the bound, from {} of the {} instances run in full on {} in {:.1} s)",
                s.expected,
                s.error,
                sci(s.expected),
                sci(s.error),
                m.share,
                m.share_error,
                m.instances,
                m.population,
                m.engine,
                m.wall_s
            )?;
        }
        if let Some(sh) = &self.shard {
            writeln!(
                f,
                "shard {}/{}: {} of {} tiles, {} instances; instance-steps at most {}{}, expected {} ± {}; largest shard {}/{}: at most {}, expected {}",
                sh.shard.index,
                sh.shard.count,
                sh.tiles,
                sh.of_tiles,
                sh.instances,
                sh.steps.bound,
                if sh.steps.bound > self.max_steps { " (above --max-steps: refused)" } else { "" },
                sh.steps.expected,
                sh.steps.error,
                sh.largest.index,
                sh.largest.count,
                sh.largest_steps.bound,
                sh.largest_steps.expected
            )?;
        }
        writeln!(
            f,
            "memory: {} while computing (mostly {}, as the run's own check counts it)",
            mb(self.memory.0),
            self.memory.1
        )?;
        let d = &self.disk;
        writeln!(
            f,
            "disk: {} of arrays, at most {} of images, {} of tiles{}",
            mb(d.arrays),
            mb(d.images_at_most),
            mb(d.tiles),
            d.shard_tiles
                .map_or(String::new(), |t| format!(" ({} in this shard)", mb(t)))
        )?;
        let calibrated = self.times.iter().find_map(|t| t.rate.as_ref().ok());
        if let Some(r) = calibrated {
            writeln!(
                f,
                "time: calibrated on this machine: the job's instances at f = {} Hz with a fixed transient (the job's steps per period and options), as many as a tile holds or as make a run of {} s on each backend",
                num(r.f),
                num(CALIBRATION_S)
            )?;
        }
        for t in &self.times {
            let mark = if t.selected { " (selected)" } else { "" };
            match &t.rate {
                Ok(r) => {
                    let shard = self.shard.as_ref().map_or(String::new(), |sh| {
                        format!(
                            "; shard {}/{} expected {}, largest shard {}",
                            sh.shard.index,
                            sh.shard.count,
                            seconds(r.seconds(sh.steps.expected)),
                            seconds(r.seconds(sh.largest_steps.expected))
                        )
                    });
                    writeln!(
                        f,
                        "time: {}{mark}: {} expected, at most {}{shard} ({} at {:.3e} instance-steps/s: {} instances x {} periods in {:.2} s)",
                        t.backend,
                        seconds(r.seconds(s.expected)),
                        seconds(r.seconds(s.bound)),
                        r.engine,
                        r.per_s(),
                        r.instances,
                        r.periods,
                        r.wall_s
                    )?;
                }
                Err(why) => writeln!(f, "time: {}{mark}: not available here ({why})", t.backend)?,
            }
        }
        for note in &self.notes {
            writeln!(f, "note: {note}")?;
        }
        Ok(())
    }
}
