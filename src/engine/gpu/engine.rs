//! The GPU engine: one device with its map pipelines and buffers; runs a tile to completion in
//! submissions of adaptive length, compacting the list of running instances as they finish.

use super::buffers::MapBuffers;
use super::context::{AdapterChoice, GpuContext};
use super::convert::{gpu_job, record, tile_inputs, variant};
use super::kernels::{Compiled, MAP, WORKGROUP_SIZE};
use super::layout::{self, GpuInstance, GpuJob, GpuRecord, GpuSample, GpuState};
use super::schedule::{
    cut_tiles, dispatch_cap, dispatches, frequency_order, next_steps, FIRST_STEPS, MAX_TILE,
};
use crate::engine::{Engine, Progress};
use crate::job::{Job, Plan, Record};
use anyhow::{bail, Result};
use std::mem::size_of;
use std::ops::Range;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The GPU engine: one device with its map pipelines and buffers.
pub struct GpuEngine {
    ctx: GpuContext,
    map: Compiled,
    buffers: Mutex<Option<MapBuffers>>,
}

impl GpuEngine {
    /// Opens the adapter `choice` names and compiles the map kernel.
    pub fn new(choice: AdapterChoice) -> Result<Self> {
        let ctx = GpuContext::new(choice)?;
        let map = Compiled::new(&ctx, &MAP)?;
        Ok(GpuEngine {
            ctx,
            map,
            buffers: Mutex::new(None),
        })
    }

    /// The device context.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Most instances per tile with a window of `samples`, from the adapter's limits.
    pub fn capacity(&self, samples: u32) -> usize {
        let l = &self.ctx.limits;
        let binding = l.max_storage_buffer_binding_size.min(l.max_buffer_size);
        let per_instance = (size_of::<GpuSample>() * samples.max(1) as usize)
            .max(size_of::<GpuState>())
            .max(size_of::<GpuRecord>())
            .max(size_of::<GpuInstance>()) as u64;
        let by_binding = (binding / per_instance) as usize;
        let by_groups = l.max_compute_workgroups_per_dimension as usize * WORKGROUP_SIZE as usize;
        by_binding.min(by_groups).clamp(1, MAX_TILE)
    }

    /// Buffers holding `n` instances with a window of `samples` (reused when big enough).
    fn buffers(
        &self,
        n: usize,
        samples: u32,
    ) -> Result<std::sync::MutexGuard<'_, Option<MapBuffers>>> {
        let mut guard = self.buffers.lock().unwrap_or_else(|p| p.into_inner());
        if !guard.as_ref().is_some_and(|b| b.fits(n, samples)) {
            *guard = None;
            // Sized for this tile (a full tile is the most a job uses), reused while they fit.
            let capacity = n.max(1);
            *guard = Some(MapBuffers::new(
                &self.ctx,
                &self.map.bind_group_layout,
                capacity,
                samples,
            )?);
        }
        Ok(guard)
    }

    /// Most f32 values of the unit sine table one tile may use.
    fn table_limit(&self) -> usize {
        let l = &self.ctx.limits;
        (l.max_storage_buffer_binding_size.min(l.max_buffer_size) / 4) as usize
    }

    /// Uploads the instances `idx` of `job` as a fresh tile (initial states, zero done count).
    fn upload(
        &self,
        bufs: &mut MapBuffers,
        job: &Job,
        plan: &Plan,
        idx: &[usize],
    ) -> Result<GpuJob> {
        let (insts, states, table) = tile_inputs(job, plan, idx);
        let uniform = GpuJob {
            n_instances: idx.len() as u32,
            ..gpu_job(job, plan)
        };
        bufs.write_table(&self.ctx, &self.map.bind_group_layout, &table.values)?;
        self.ctx.scoped("uploading a tile", || {
            let q = &self.ctx.queue;
            q.write_buffer(&bufs.job, 0, bytemuck::bytes_of(&uniform));
            q.write_buffer(&bufs.instances, 0, bytemuck::cast_slice(&insts));
            q.write_buffer(&bufs.states, 0, bytemuck::cast_slice(&states));
            q.write_buffer(&bufs.done, 0, bytemuck::bytes_of(&0u32));
            let all: Vec<u32> = (0..idx.len() as u32).collect();
            q.write_buffer(&bufs.active, 0, bytemuck::cast_slice(&all));
        })?;
        Ok(uniform)
    }

    /// One submission of `steps` RK4 steps per invocation over the tile, in dispatches of at most
    /// `cap` steps; returns the steps given and the done count after it.
    fn submit(
        &self,
        bufs: &MapBuffers,
        pipeline: &wgpu::ComputePipeline,
        uniform: GpuJob,
        steps: u32,
        cap: u32,
    ) -> Result<(u64, u32)> {
        let (count, budget) = dispatches(steps, cap);
        let uniform = GpuJob {
            step_budget: budget,
            ..uniform
        };
        let groups = uniform.n_instances.div_ceil(WORKGROUP_SIZE);
        self.ctx.scoped("dispatching the map kernel", || {
            self.ctx
                .queue
                .write_buffer(&bufs.job, 0, bytemuck::bytes_of(&uniform));
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("map") });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("map"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bufs.bind_group, &[]);
                for _ in 0..count {
                    pass.dispatch_workgroups(groups, 1, 1);
                }
            }
            self.ctx.queue.submit([enc.finish()]);
        })?;
        let bytes = self.ctx.read_back(&bufs.done, &bufs.done_staging, 4)?;
        let done = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
        Ok((budget as u64 * count as u64, done))
    }

    /// Runs the instances `idx` (at most one tile) to completion and returns their records.
    fn run_tile(
        &self,
        job: &Job,
        plan: &Plan,
        idx: &[usize],
        progress: &dyn Progress,
    ) -> Result<Vec<Record>> {
        let n = idx.len();
        let mut guard = self.buffers(n, plan.samples)?;
        let bufs = guard.as_mut().expect("buffers just made");
        let pipeline = self
            .map
            .pipeline(&self.ctx, variant(job.model, job.current, plan.lyapunov))?;
        let uniform = self.upload(bufs, job, plan, idx)?;
        // Every instance stops within this many steps; a tile still running after it is an error.
        let most_steps = idx
            .iter()
            .map(|&i| {
                let f = job.instances[i].f;
                plan.schedule(f).last as u64 * plan.steps(f).get() as u64
            })
            .max()
            .unwrap_or(0);
        let cap = dispatch_cap(job, plan, idx);
        let mut steps = FIRST_STEPS;
        let (mut given, mut done, mut reported_steps) = (0u64, 0u32, 0u64);
        // Invocations run only for the instances in the active list (all at first), which is
        // compacted whenever a quarter of it has finished, so that the long-running instances of
        // a tile do not keep mostly idle workgroups busy.
        let (mut running, mut done_at_compaction) = (n as u32, 0u32);
        while (done as usize) < n {
            if given >= most_steps {
                bail!(
                    "GPU kernel on {} did not finish: {done} of {n} instances done after {given} steps (at most {most_steps} needed){}",
                    self.ctx.info.name,
                    self.first_unfinished(bufs, job, plan, idx)
                );
            }
            let started = Instant::now();
            let active = GpuJob {
                n_instances: running,
                ..uniform
            };
            let (took, now) = self.submit(bufs, &pipeline, active, steps, cap)?;
            let elapsed = started.elapsed();
            if now < done || now as usize > n {
                bail!(
                    "GPU kernel on {} reported {now} instances done (expected {done}..={n})",
                    self.ctx.info.name
                );
            }
            given += took;
            // The instances still running took exactly `took` steps; finished ones are counted
            // exactly from their records at the end.
            let still = (n - now as usize) as u64;
            progress.done((now - done) as u64, still * took);
            reported_steps += still * took;
            done = now;
            steps = next_steps(steps, elapsed);
            if (done as usize) < n && 4 * (done - done_at_compaction) >= running {
                let states = self.read_states(bufs, n)?;
                let list: Vec<u32> = (0..n as u32)
                    .filter(|&i| states[i as usize].flags & layout::FLAG_DONE == 0)
                    .collect();
                if list.len() != n - done as usize {
                    bail!(
                        "GPU kernel on {} left inconsistent states ({} running, {} expected)",
                        self.ctx.info.name,
                        list.len(),
                        n - done as usize
                    );
                }
                self.ctx
                    .queue
                    .write_buffer(&bufs.active, 0, bytemuck::cast_slice(&list));
                running = list.len() as u32;
                done_at_compaction = done;
            }
        }
        let bytes = self.ctx.read_back(
            &bufs.records,
            &bufs.records_staging,
            (n * size_of::<GpuRecord>()) as u64,
        )?;
        let raw: &[GpuRecord] = bytemuck::cast_slice(&bytes);
        let records: Vec<Record> = raw.iter().map(|r| record(r, plan.lyapunov)).collect();
        let exact: u64 = idx
            .iter()
            .zip(&records)
            .map(|(&i, r)| r.periods as u64 * plan.steps(job.instances[i].f).get() as u64)
            .sum();
        progress.done(0, exact.saturating_sub(reported_steps));
        Ok(records)
    }

    /// The states of the first `n` instances of the tile.
    fn read_states(&self, bufs: &MapBuffers, n: usize) -> Result<Vec<GpuState>> {
        let size = (n * size_of::<GpuState>()) as u64;
        let bytes = self
            .ctx
            .read_back(&bufs.states, &bufs.states_staging, size)?;
        Ok(bytemuck::cast_slice(&bytes).to_vec())
    }

    /// ": instance i (f, I_m) at period p of last, step k, flags" for the first unfinished
    /// instance of the tile (for the error message of a kernel that did not finish).
    fn first_unfinished(&self, bufs: &MapBuffers, job: &Job, plan: &Plan, idx: &[usize]) -> String {
        let Ok(states) = self.read_states(bufs, idx.len()) else {
            return String::new();
        };
        states
            .iter()
            .zip(idx)
            .find(|(st, _)| st.flags & layout::FLAG_DONE == 0)
            .map(|(st, &i)| {
                let inst = job.instances[i];
                format!(
                    "; instance {i} (f {} Hz, I_m {} A) is at period {} of {}, step {} of {}, flags {}",
                    inst.f,
                    inst.amplitude,
                    st.periods,
                    plan.schedule(inst.f).last,
                    st.k,
                    plan.steps(inst.f).get(),
                    st.flags
                )
            })
            .unwrap_or_default()
    }

    /// Wall time of the map kernel alone: the instances of `job` (one tile at most) uploaded, then
    /// `steps` RK4 steps per instance in submissions of the adaptive size (the instances must not
    /// stop before, e.g. under a long fixed transient). For throughput benchmarks.
    pub fn time_kernel(&self, job: &Job, plan: &Plan, steps: u32) -> Result<Duration> {
        let n = job.instances.len();
        if n > self.capacity(plan.samples) {
            bail!(
                "{n} instances exceed one tile ({})",
                self.capacity(plan.samples)
            );
        }
        let idx = frequency_order(job, 0..n);
        let mut guard = self.buffers(n, plan.samples)?;
        let bufs = guard.as_mut().expect("buffers just made");
        let pipeline = self
            .map
            .pipeline(&self.ctx, variant(job.model, job.current, plan.lyapunov))?;
        let uniform = self.upload(bufs, job, plan, &idx)?;
        self.ctx.wait()?;
        let started = Instant::now();
        let cap = dispatch_cap(job, plan, &idx);
        let (mut left, mut chunk) = (steps, FIRST_STEPS);
        while left > 0 {
            let t = Instant::now();
            let (took, _) = self.submit(bufs, &pipeline, uniform, chunk.min(left), cap)?;
            chunk = next_steps(chunk, t.elapsed());
            left -= took.min(left as u64) as u32;
        }
        Ok(started.elapsed())
    }
}

impl Engine for GpuEngine {
    fn describe(&self) -> String {
        format!("gpu f32 ({})", self.ctx.describe())
    }

    fn identity(&self) -> serde_json::Value {
        serde_json::json!({"backend": "gpu", "precision": "f32"})
    }

    fn tile_size(&self) -> usize {
        self.capacity(crate::job::plan::DEFAULT_SAMPLES)
    }

    fn in_flight(&self) -> usize {
        self.tile_size()
    }

    fn run(
        &self,
        job: &Job,
        plan: &Plan,
        range: Range<usize>,
        progress: &dyn Progress,
    ) -> Result<Vec<Record>> {
        if job.instances[range.clone()]
            .iter()
            .any(|i| !(i.f > 0.0 && i.f.is_finite()))
        {
            bail!("the GPU engine needs forcing frequencies > 0 Hz");
        }
        // Records are put back in job order.
        let order = frequency_order(job, range.clone());
        let mut out = vec![None; range.len()];
        let (capacity, limit) = (self.capacity(plan.samples), self.table_limit());
        for chunk in cut_tiles(job, plan, &order, capacity, limit)? {
            let records = self.run_tile(job, plan, chunk, progress)?;
            for (&i, r) in chunk.iter().zip(records) {
                out[i - range.start] = Some(r);
            }
        }
        Ok(out
            .into_iter()
            .map(|r| r.expect("every instance ran"))
            .collect())
    }
}
